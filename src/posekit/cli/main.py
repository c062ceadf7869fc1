"""The ``posekit`` command: one subcommand per module, registered in ``COMMANDS``.

Each subcommand module provides ``register(sub) -> None`` (adds its parser, with
``set_defaults(run=...)``) and a ``run(args) -> int``. Exit codes: 0 ok, 1 data error, 2 usage.
"""

from __future__ import annotations

import argparse
import importlib
import sys

# subcommand name -> module under posekit.cli (imported only when the command line is parsed)
COMMANDS = ("tour",)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="posekit",
        description="Position and orientation for robotics.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"posekit.cli.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    status: int = args.run(args)
    return status


if __name__ == "__main__":
    sys.exit(main())
