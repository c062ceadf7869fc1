"""The ``posekit`` command: one subcommand per module, registered in ``COMMANDS``.

Each subcommand module provides ``register(sub) -> None`` (adds its parser, with
``set_defaults(run=...)`` and optionally ``prepare=`` a function rewriting its argument list
before parsing) and a ``run(args) -> int``. Options may stand anywhere after the subcommand
(between a representation and its numbers too): the subcommand's arguments are parsed with
``parse_intermixed_args``. Exit codes: 0 ok, 1 data error (values the library refuses, an
unreachable pose, a bad row in a batch file: ``posekit: error: ...`` on stderr, no traceback),
2 usage (argparse, or a :class:`~posekit.cli.errors.UsageError`), 130 interrupted (Ctrl-C),
141 when the reader of the output went away (``posekit ... | head``, as for SIGPIPE).
With ``--json`` a data error also prints ``{"command": ..., "error": message}`` on stdout.
``--traceback`` (anywhere; or ``POSEKIT_TRACEBACK=1``/``true``/``yes``) re-raises every error with
its traceback (a usage error prints it and still exits with status 2).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import traceback
from collections.abc import Sequence
from typing import Any

import posekit
from posekit.cli._common import emit_json, refuse_repeats
from posekit.cli.errors import DataError, UsageError
from posekit.cli.messages import cli_terms
from posekit.errors import InputError

# subcommand name -> module under posekit.cli (imported only when the command line is parsed)
COMMANDS = ("rot", "fk", "ik", "geo", "gnss", "tour")

EPILOG = """\
examples:
  posekit rot euler "zy'x''" 30 20 10 --to matrix quat
  posekit fk puma560 0 0 90 0 0 0 --links
  posekit ik puma560 --xyz 0.92 0.15 0 --ypr 0 90 0
  posekit geo llh 48.137 11.575 519 --to ecef enu --origin 48 11 500
  posekit tour --out figures/
Every subcommand has --help with examples. Angles are degrees unless --radians.
--version goes before the command; --traceback and the command's options anywhere after.
"""

#: the package folder: a ValueError raised in here is a value posekit refused on purpose


class Parser(argparse.ArgumentParser):
    """An argument parser that takes no abbreviated options (``--t`` for ``--to``): every
    parser of the command line, the subcommands' too (``add_subparsers(parser_class=...)``)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs["allow_abbrev"] = False
        super().__init__(*args, **kwargs)


def build() -> tuple[argparse.ArgumentParser, dict[str, argparse.ArgumentParser]]:
    """The ``posekit`` parser and its subcommand parsers by name."""
    parser = Parser(
        prog="posekit",
        description="Position and orientation for robotics.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"posekit {posekit.__version__}")
    parser.add_argument(
        "--traceback",
        action="store_true",
        help="show the full traceback of any error, before or after the command "
        "(also: POSEKIT_TRACEBACK=1, true or yes)",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for name in COMMANDS:
        importlib.import_module(f"posekit.cli.{name}").register(sub)
    return parser, dict(sub.choices)


def _pop_traceback(rest: list[str]) -> tuple[list[str], bool]:
    """``rest`` without ``--traceback`` (a global option, allowed after the command too; not
    after ``--``), and whether it was there."""
    end = rest.index("--") if "--" in rest else len(rest)
    kept = [a for a in rest[:end] if a != "--traceback"]
    return kept + rest[end:], len(kept) < end


def parse(argv: Sequence[str]) -> argparse.Namespace:
    """The parsed command line: global options, then the subcommand's, options anywhere."""
    parser, subs = build()
    argv = list(argv)
    at = next((i for i, a in enumerate(argv) if not a.startswith("-")), len(argv))
    top = parser.parse_args(argv[:at])  # --help, --version exit here
    if at == len(argv):
        parser.error(f"expected a command, one of {', '.join(COMMANDS)}")
    name = argv[at]
    if name not in subs:
        parser.error(f"unknown command {name!r}; expected one of {', '.join(COMMANDS)}")
    sub = subs[name]
    rest, late_traceback = _pop_traceback(argv[at + 1 :])
    prepare = sub.get_default("prepare") or (lambda argv: argv)
    try:
        refuse_repeats(rest, sub.get_default("once") or ())
        rest = prepare(rest)
    except UsageError as exc:
        sub.error(str(exc))  # exits with status 2
    args = sub.parse_intermixed_args(rest)
    args.command, args.traceback = name, top.traceback or late_traceback
    if not hasattr(args, "parser"):  # a subcommand not made by _common.subparser
        args.parser = sub
    return args


def traceback_wanted(args: argparse.Namespace) -> bool:
    """``--traceback`` or ``POSEKIT_TRACEBACK`` set to 1, true or yes (any case)."""
    env = os.environ.get("POSEKIT_TRACEBACK", "").strip().lower()
    return bool(args.traceback) or env in ("1", "true", "yes")


def _silence_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's final flush cannot fail again."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # a captured or replaced stream
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)


def is_data_error(exc: BaseException) -> bool:
    """The expected failures that end in exit status 1 (a message, not a traceback): a bad
    batch file (DataError), an unreadable or unwritable file (OSError), a value the library
    refuses (posekit.InputError). Any other ValueError (numpy's, say) is a bug to show."""
    return isinstance(exc, DataError | OSError | InputError)


def main(argv: Sequence[str] | None = None) -> int:
    args = parse(sys.argv[1:] if argv is None else argv)
    show = traceback_wanted(args)
    try:
        status: int = args.run(args)
    except UsageError as exc:
        if show:  # the traceback, and still the usage error's status 2
            traceback.print_exc()
        args.parser.error(str(exc))  # exits with status 2
    except BrokenPipeError:  # the reader went away (`posekit ... | head`): stop quietly, with
        _silence_stdout()  # the status of a process ended by SIGPIPE, 128 + 13, as `yes | head`
        return 141
    except KeyboardInterrupt:  # Ctrl-C: a half-written output file is already removed
        if show:
            raise
        return 130
    except Exception as exc:
        if show or not is_data_error(exc):
            raise
        message = cli_terms(str(exc), getattr(args, "atol", None))
        if getattr(args, "json", False):  # --json: the answer on stdout is an error object
            emit_json({"command": args.command, "error": message})
        print(f"posekit: error: {message}", file=sys.stderr)
        return 1
    return status


if __name__ == "__main__":
    sys.exit(main())
