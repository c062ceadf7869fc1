"""The ``posekit`` command: one subcommand per module, registered in ``COMMANDS``.

Each subcommand module provides ``register(sub) -> None`` (adds its parser, with
``set_defaults(run=...)``) and a ``run(args) -> int``. Exit codes: 0 ok, 1 data error (values
the library refuses, an unreachable pose, a bad row in a batch file: ``posekit: error: ...`` on
stderr, no traceback), 2 usage (argparse, or a :class:`~posekit.cli._common.UsageError`).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from posekit.cli import batch
from posekit.cli._common import UsageError

# subcommand name -> module under posekit.cli (imported only when the command line is parsed)
COMMANDS = ("rot", "fk", "ik", "geo", "tour")

EPILOG = """\
examples:
  posekit rot euler "zy'x''" 30 20 10 --to matrix quat
  posekit fk puma560 0 0 90 0 0 0 --links
  posekit ik puma560 --xyz 0.92 0.15 0 --ypr 0 90 0
  posekit geo llh 48.137 11.575 519 --to ecef enu --origin 48 11 500
  posekit tour --out figures/
Every subcommand has --help with examples. Angles are degrees unless --radians.
"""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="posekit",
        description="Position and orientation for robotics.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"posekit.cli.{name}").register(sub)
    return parser


#: The expected failures that end in exit status 1 (a message, not a traceback): values the
#: library refuses (ValueError), bad batch files (DataError), unreadable or unwritable files.
DATA_ERRORS = (ValueError, batch.DataError, OSError)


def _silence_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's final flush cannot fail again."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # a captured or replaced stream
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        status: int = args.run(args)
    except (UsageError, batch.UsageError) as exc:
        getattr(args, "parser", parser).error(str(exc))  # exits with status 2
    except BrokenPipeError:  # the reader went away (`posekit ... | head`): stop quietly
        _silence_stdout()
        return 1
    except DATA_ERRORS as exc:
        print(f"posekit: error: {exc}", file=sys.stderr)
        return 1
    return status


if __name__ == "__main__":
    sys.exit(main())
