"""Shared pieces of the subcommands: their options, the input representation and numbers of a
command line (:func:`names_and_values`, :func:`numbers`, :func:`rows`), and the batch hand-off
(:func:`check_batch`, :func:`run_batch`). How answers print is :mod:`posekit.cli.output`.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

from posekit.cli.dask_option import add_dask
from posekit.cli.errors import DataError, Kernel, UsageError
from posekit.cli.grammar import NUMBER, is_number
from posekit.cli.messages import MAX_ATOL
from posekit.cli.parsing import Once, split_names, unmark
from posekit.cli.reps import Registry, Rep


def subparser(sub: Any, name: str, help_text: str, epilog: str) -> argparse.ArgumentParser:
    """A subcommand parser whose epilog keeps its layout, with ``--traceback`` (the global
    option, also taken after the command)."""
    p: argparse.ArgumentParser = sub.add_parser(
        name,
        help=help_text,
        description=help_text,
        epilog=epilog,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_traceback(p)
    p.set_defaults(parser=p)
    return p


def add_traceback(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--traceback",
        action="store_true",
        help="show the full traceback of any error (also: POSEKIT_TRACEBACK=1, true or yes)",
    )


def tolerance(text: str) -> float:
    """An ``--atol`` value: a number in [0, MAX_ATOL] (argparse turns the error into exit
    status 2); a larger one would let a scaled or skewed matrix pass as a rotation."""
    text = unmark(text)
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}") from None
    if not (math.isfinite(value) and value >= 0.0):
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {text!r}")
    if value > MAX_ATOL:
        raise argparse.ArgumentTypeError(
            f"expected at most {MAX_ATOL:g} (a tolerance for rounded matrices), got {text!r}"
        )
    return value


def add_to(p: argparse.ArgumentParser, default: Sequence[str]) -> None:
    """``--to NAME ...``: the outputs, one or more names (repeatable); the numbers may follow."""
    p.add_argument(
        "--to",
        nargs="+",
        action="extend",
        metavar="REPR",
        help=f"outputs, one or more names (default: {' '.join(default)})",
    )


def names_and_values(
    args: argparse.Namespace,
    registry: Registry,
    settings: Any,
    example: str,
    default: Sequence[str],
    example_to: str | None = None,
) -> tuple[Rep, list[Rep], list[str]]:
    """The input representation, the outputs (``--to``, else ``default``) and the numbers.

    ``--to`` takes the names that follow it; from its first number on the tokens are values
    (``rot ypr --to quat 30 20 10``). The input is ``--from``, else the first value; where
    neither names one and ``--to`` names two or more, the last of them is the input
    (``rot --to quat ypr 1 2 3``). A word after ``--to`` that names no representation is
    refused as an unknown representation, with the closest name. ``example`` (``ypr 30 20
    10``) and ``example_to`` (default: the last default output) shape the usage errors.
    """
    names, values = [[d] for d in default], list(args.values)
    if args.to:
        names, rest = split_names(args.to, registry.width, registry.unknown)
        if not names:
            raise UsageError(f"--to needs a representation name, e.g. --to {default[0]}")
        values += rest
    source: list[str] | None = None
    if args.source is not None:
        n = registry.width(args.source, values[0] if values else None) or 1
        source, values = [args.source, *values[: n - 1]], values[n - 1 :]
    elif values and not is_number(values[0]):
        n = registry.width(values[0], values[1] if len(values) > 1 else None)
        if n == 0:
            raise registry.unknown(values[0])
        source, values = values[:n], values[n:]
    elif args.to and len(names) > 1:
        source, names = names[-1], names[:-1]
    outputs = registry.parse_names(names, settings, "--to")
    if source is not None:
        return registry.parse(source, settings), outputs, values
    command = args.command
    if not values and getattr(args, "input", None) is not None:  # batch: no numbers to give
        raise UsageError(
            f"expected the representation of the rows of --input, e.g. posekit {command} "
            f"{example.split()[0]} --input {args.input}"
        )
    if not values:
        raise UsageError(f"expected a representation and its numbers, e.g. {command} {example}")
    raise UsageError(
        f"no input representation given: write e.g. posekit {command} {example} "
        f"--to {example_to or default[-1]}"
    )


def add_xyzw(p: argparse.ArgumentParser) -> None:
    """``--xyzw``: quaternions scalar last, in and out (rot, fk, ik)."""
    p.add_argument("--xyzw", action="store_true", help="quaternions scalar last (x, y, z, w)")


def add_output_options(p: argparse.ArgumentParser, *, batch: bool = True) -> None:
    """``--radians``, ``--json``, ``--precision`` and, with ``batch``, ``--input``/``--output``."""
    p.add_argument(
        "--radians", action="store_true", help="angles in and out in radians (default: degrees)"
    )
    p.add_argument("--json", action="store_true", help="machine-readable JSON on stdout")
    p.add_argument(
        "--precision",
        type=precision_arg,
        action=Once,
        metavar="N|full",
        help="decimals in text output (default 6); 'full' prints the shortest round-trip repr",
    )
    if batch:
        p.add_argument(
            "--input",
            action=Once,
            metavar="FILE",
            help="batch mode: convert every row of FILE (.csv or .txt: CSV; .npy; .zarr: a Zarr "
            "array; - for CSV on stdin)",
        )
        p.add_argument(
            "--output",
            action=Once,
            metavar="FILE",
            help="batch mode: write to FILE (.csv, .npy or .zarr; default: CSV on stdout)",
        )
        add_dask(p)


def numbers(tokens: Sequence[str], what: str) -> np.ndarray:
    """``tokens`` as float64, read with the batch files' grammar (:mod:`posekit.cli.grammar`):
    a :class:`UsageError` naming ``what`` for a non-number, a :class:`DataError` (exit status 1)
    naming the value and its position for ``inf`` or ``nan``."""
    out = []
    for i, tok in enumerate(tokens, 1):
        if NUMBER.match(tok) is None:
            raise UsageError(f"expected numbers for {what}, got {tok!r}")
        value = float(tok)
        if not math.isfinite(value):
            raise DataError(f"{what}: number {i} is {tok!r}; expected a finite number")
        out.append(value)
    return np.array(out, dtype=np.float64)


def rows(values: np.ndarray, k: int, what: str) -> np.ndarray:
    """Flat ``values`` as ``(n, k)`` rows, or a :class:`UsageError` saying how many are needed."""
    if values.size == 0 or values.size % k:
        raise UsageError(
            f"expected {what} as {k} numbers (or a multiple of {k} for several), got {values.size}"
        )
    return values.reshape(-1, k)


def dedupe(groups: Sequence[tuple[str, list[str]]]) -> list[list[str]]:
    """Column names made unique across blocks: a clashing block's names get ``KEY.`` in front."""
    seen: dict[str, int] = {}
    for _, cols in groups:
        for c in cols:
            seen[c] = seen.get(c, 0) + 1
    return [
        [f"{key}.{c}" for c in cols] if any(seen[c] > 1 for c in cols) else list(cols)
        for key, cols in groups
    ]


DEFAULT_PRECISION = "6"


def precision_arg(text: str) -> str:
    """A ``--precision`` value: ``0``..``17`` decimals or ``full`` (else exit status 2)."""
    text = unmark(text)
    if text != "full" and not (text.isdigit() and int(text) <= 17):
        raise argparse.ArgumentTypeError(f"expected 0..17 or 'full', got {text!r}")
    return text


def digits(args: argparse.Namespace) -> str:
    """The text output's precision: ``--precision`` or the default."""
    return str(args.precision or DEFAULT_PRECISION)


def given(args: argparse.Namespace, name: str) -> bool:
    """Whether option ``name`` (its dest) was given: not left at None / False."""
    return getattr(args, name, None) not in (None, False)


def check_batch(
    args: argparse.Namespace, positional: Sequence[str], single_only: Sequence[str] = ()
) -> bool:
    """True in batch mode (``--input``); refuses values on the command line alongside it and
    the options that only shape a single answer (``--json``, ``single_only``); ``--precision``
    rounds CSV output (default there: every digit) and is refused for .npy."""
    if args.json and given(args, "precision"):
        raise UsageError("--precision shapes text output; --json holds every float64 digit")
    if args.output is not None and args.input is None:  # also --output '': not a silent no-op
        raise UsageError("--output needs --input (batch mode)")
    if getattr(args, "dask", None) is not None and args.input is None:
        raise UsageError("--dask needs --input FILE.npy or STORE.zarr (batch mode)")
    if args.input is None:  # --input '' is batch mode: its empty name is refused as a file
        return False
    if positional:
        raise UsageError(
            f"give values on the command line or --input FILE, not both (got {list(positional)})"
        )
    if args.json:
        raise UsageError("--json is for single conversions; batch output is CSV or .npy")
    if given(args, "precision") and str(args.output or "").lower().endswith((".npy", ".zarr")):
        raise UsageError("--precision rounds CSV output; .npy and Zarr hold every float64 digit")
    for name in single_only:
        if given(args, name):
            raise UsageError(f"--{name.replace('_', '-')} is for single conversions, not --input")
    return True


def run_batch(
    args: argparse.Namespace,
    kernel: Kernel,
    in_columns: Sequence[str],
    out_columns: list[str],
    *,
    aliases: Sequence[Sequence[str]] = (),
    chunk_rows: int | None = None,
) -> int:
    """Stream ``--input`` through ``kernel`` into ``--output`` (posekit.cli.batch); exit status.

    ``aliases``: other complete header name sets for ``in_columns`` (see ``batch.convert``).
    ``chunk_rows``: rows per block (default ``batch.CHUNK_ROWS``); a command whose kernel needs
    much memory per row passes fewer, which bounds the job's memory."""
    from posekit.cli.batch import CHUNK_ROWS, convert

    def rows_out(a: np.ndarray) -> np.ndarray:
        if len(a) == 1:  # a lone row (a file's last block, a CSV block of comments) is
            # solved as a batch row, beside a copy of itself: a batch of one takes the library's
            # one-element path, which may round otherwise (the compiled FK's libm sines)
            return kernel(np.concatenate([a, a]))[:1] + 0.0
        return kernel(a) + 0.0  # + 0.0: no "-0.0" in the file

    if getattr(args, "dask", None) is not None:
        from posekit.cli import dask_batch

        n = dask_batch.convert(
            args.dask, args.input, args.output, rows_out, in_columns, out_columns,
            chunk_rows=chunk_rows or CHUNK_ROWS, aliases=aliases,
        )  # fmt: skip
    else:
        n = convert(
            args.input,
            args.output,
            rows_out,
            in_columns,
            out_columns,
            aliases=aliases,
            chunk_rows=chunk_rows or CHUNK_ROWS,
            decimals=None if args.precision in (None, "full") else int(args.precision),
        )
    if n == 0:  # an empty or header-only input: say so, the output holds no row
        src = "<stdin>" if args.input == "-" else args.input
        print(f"posekit: note: {src} holds no data rows; the output has none", file=sys.stderr)
    if args.output not in (None, "-"):
        print(f"posekit: {n} row{'' if n == 1 else 's'} -> {args.output}", file=sys.stderr)
    return 0
