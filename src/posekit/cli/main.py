"""The ``posekit`` command: one subcommand per module, registered in ``COMMANDS``.

Each subcommand module provides ``register(sub) -> None`` (adds its parser, with
``set_defaults(run=...)``) and a ``run(args) -> int``. Options may stand anywhere after the
subcommand (see :mod:`posekit.cli.parsing`). Exit codes: 0 ok, 1 data error (values the
library refuses, an unreachable pose, a bad row in a batch file, an answer that cannot be
written: ``posekit: error: ...`` on stderr, no traceback), 2 usage (argparse, or a
:class:`~posekit.cli.errors.UsageError`), 130 interrupted (Ctrl-C), 143 terminated (SIGTERM),
129 hung up (SIGHUP), 141 when the reader of the output went away (``posekit ... | head``, as
for SIGPIPE), 70 an internal error (a bug: its traceback and a line saying so on stderr); no
half-written output file is left by any of them.
With ``--json`` a data error also prints ``{"command": ..., "error": message}`` on stdout.
``--traceback`` (anywhere; or ``POSEKIT_TRACEBACK=1``/``true``/``yes``) re-raises every error with
its traceback (a usage error prints it and still exits with status 2).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import signal
import sys
import threading
import traceback
from collections.abc import Iterator, Sequence
from types import FrameType

import posekit
from posekit.cli._common import add_traceback
from posekit.cli.errors import DataError, UsageError
from posekit.cli.messages import cli_message
from posekit.cli.output import emit_json
from posekit.cli.parsing import Parser, protect, restore, unmark
from posekit.cli.streams import OutputError, ascii_fallback, guarded_stdout, silence_stdout
from posekit.errors import InputError

# subcommand name -> module under posekit.cli (imported only when the command line is parsed)
COMMANDS = ("rot", "fk", "ik", "geo", "gnss", "tour", "traj")

EPILOG = """\
examples:
  posekit rot euler "zy'x''" 30 20 10 --to matrix quat
  posekit fk puma560 0 0 90 0 0 0 --links
  posekit ik puma560 --xyz 0.92 0.15 0 --ypr 0 90 0
  posekit geo llh 48.137 11.575 519 --to ecef enu --origin 48 11 500
  posekit traj puma560 --from 0 0 90 0 0 0 --to 20 -40 60 10 30 45 --duration 2 --rate 100
  posekit tour --out figures/
Every subcommand has --help with examples. Angles are degrees unless --radians.
--version goes before the command; --traceback and the command's options anywhere after.
"""


def build() -> tuple[argparse.ArgumentParser, dict[str, argparse.ArgumentParser]]:
    """The ``posekit`` parser and its subcommand parsers by name."""
    parser = Parser(
        prog="posekit",
        description="Position and orientation for robotics.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"posekit {posekit.__version__}")
    add_traceback(parser)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for name in COMMANDS:
        importlib.import_module(f"posekit.cli.{name}").register(sub)
    return parser, dict(sub.choices)


def parse(argv: Sequence[str]) -> argparse.Namespace:
    """The parsed command line: global options, then the subcommand's, options anywhere."""
    parser, subs = build()
    argv = protect(argv)
    at = next((i for i, a in enumerate(argv) if not a.startswith("-")), len(argv))
    top = parser.parse_args(argv[:at])  # --help, --version exit here
    if at == len(argv):
        parser.error(f"expected a command, one of {', '.join(COMMANDS)}")
    name = argv[at]
    if name not in subs:
        parser.error(f"unknown command {unmark(name)!r}; expected one of {', '.join(COMMANDS)}")
    sub = subs[name]
    args = restore(sub.parse_intermixed_args(argv[at + 1 :]))
    args.command, args.traceback = name, top.traceback or args.traceback
    if not hasattr(args, "parser"):  # a subcommand not made by _common.subparser
        args.parser = sub
    return args


def traceback_wanted(args: argparse.Namespace) -> bool:
    """``--traceback`` or ``POSEKIT_TRACEBACK`` set to 1, true or yes (any case)."""
    env = os.environ.get("POSEKIT_TRACEBACK", "").strip().lower()
    return bool(args.traceback) or env in ("1", "true", "yes")


def is_data_error(exc: BaseException) -> bool:
    """The expected failures that end in exit status 1 (a message, not a traceback): a bad
    batch file (DataError), an unreadable or unwritable file (OSError), a value the library
    refuses (posekit.InputError), an answer stdout cannot take (OutputError). Any other
    ValueError (numpy's, say) is a bug to show."""
    return isinstance(exc, DataError | OSError | InputError | OutputError)


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived: unwinds like Ctrl-C (removing a half-written output file)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _terminate(signum: int, frame: FrameType | None) -> None:
    raise Terminated(signum)


@contextlib.contextmanager
def signals_unwind() -> Iterator[None]:
    """SIGTERM and SIGHUP raise :class:`Terminated` inside the block (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    wanted = [getattr(signal, n) for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n)]
    before = {s: signal.signal(s, _terminate) for s in wanted}
    try:
        yield
    finally:
        for s, handler in before.items():
            signal.signal(s, handler)


def message(exc: BaseException, args: argparse.Namespace) -> str:
    """A data error's one line, the library's advice in command-line terms."""
    atol = getattr(args, "atol", None)
    if isinstance(exc, DataError) and exc.refused is not None:
        return f"{exc.where}: {cli_message(exc.refused, atol, with_index=False)}"
    return cli_message(exc, atol)


def main(argv: Sequence[str] | None = None) -> int:
    if sys.stderr is None:  # started with stderr closed: messages must not land on stdout
        sys.stderr = open(os.devnull, "w")  # noqa: SIM115 (the process's stream until exit)
    for stream in (sys.stdout, sys.stderr):
        ascii_fallback(stream)
    args = parse(sys.argv[1:] if argv is None else argv)
    with signals_unwind(), guarded_stdout():
        return _run(args, traceback_wanted(args))


def _run(args: argparse.Namespace, show: bool) -> int:
    try:
        status: int = args.run(args)
        sys.stdout.flush()  # a full disk or a closed stdout fails here, not at exit
    except UsageError as exc:
        if show:  # the traceback, and still the usage error's status 2
            traceback.print_exc()
        args.parser.error(str(exc))  # exits with status 2
    except BrokenPipeError:  # the reader went away (`posekit ... | head`): stop quietly, with
        silence_stdout()  # the status of a process ended by SIGPIPE, 128 + 13, as `yes | head`
        return 141
    except KeyboardInterrupt:  # Ctrl-C: a half-written output file is already removed
        if show:
            raise
        return 130
    except Terminated as exc:  # SIGTERM / SIGHUP: likewise, with the shell's status 128 + N
        return 128 + exc.signum
    except Exception as exc:
        if show:
            raise
        bug = not is_data_error(exc)  # a bug: its traceback, and a status of its own
        text = f"internal error: {type(exc).__name__}: {exc}" if bug else message(exc, args)
        if isinstance(exc, OutputError):
            silence_stdout()  # what is left in stdout's buffer cannot fail again at exit
        elif getattr(args, "json", False):  # --json: the answer on stdout is an error object
            try:
                with contextlib.suppress(OutputError):
                    emit_json({"command": args.command, "error": text})
                    sys.stdout.flush()
            except BrokenPipeError:  # the reader went away: as for any answer, 141 quietly
                silence_stdout()  # (ik's refusals, written by the command, do the same)
                return 141
        if bug:
            return internal_error(exc, text)
        print(f"posekit: error: {text}", file=sys.stderr)
        return 1
    return status


#: The exit status of an internal error (a bug in posekit): EX_SOFTWARE of sysexits.h, so that
#: a script can tell it from bad data (1) and usage (2).
INTERNAL_ERROR = 70


def internal_error(exc: BaseException, text: str) -> int:
    """Print ``exc``'s traceback and ``text`` with a line that says it is a bug;
    :data:`INTERNAL_ERROR`."""
    traceback.print_exception(exc, file=sys.stderr)
    print(
        f"posekit: {text}\nposekit: this is a bug in posekit, not in your data; please "
        "report it with the traceback above",
        file=sys.stderr,
    )
    return INTERNAL_ERROR


if __name__ == "__main__":
    sys.exit(main())
