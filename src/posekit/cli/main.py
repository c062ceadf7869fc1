"""The ``posekit`` command."""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="posekit", description="Position and orientation for robotics."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("tour", help="a guided tour through the lecture, computed live")
    args = parser.parse_args(argv)
    if args.command == "tour":
        from posekit.cli.tour import run

        return run()
    return 2  # pragma: no cover - argparse rejects unknown commands


if __name__ == "__main__":
    sys.exit(main())
