"""Shared pieces of the subcommands: number parsing, output blocks (text and JSON), batch hand-off.

Output model: a subcommand answers with :class:`Block` s, each a named representation with its
column names and one row of values per input item, ``(n, k)``. Text output prints a block as one
labelled line (one row), a labelled matrix (one row with ``shape``) or an aligned table (many
rows); ``--json`` prints ``{"columns": [...], "values": [[...], ...]}`` per block, rows always
nested, matrices flattened row-major, non-finite numbers as ``null``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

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
            help="batch mode: convert every row of FILE (.csv or .txt: CSV; .npy; - for CSV "
            "on stdin)",
        )
        p.add_argument(
            "--output",
            action=Once,
            metavar="FILE",
            help="batch mode: write to FILE (.csv or .npy; default: CSV on stdout)",
        )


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


@dataclass(frozen=True)
class Block:
    """One answer: ``values (n, len(columns))``; ``shape`` set for a matrix printed as a grid."""

    key: str
    label: str
    columns: list[str]
    values: np.ndarray
    shape: tuple[int, int] | None = None
    extra: dict[str, Any] | None = None  # JSON-only fields (e.g. a gimbal-lock mask)


#: from this magnitude on, text output writes numbers with an exponent (``1.000000e+308``)
FIXED_LIMIT = 1e15


def fmt(x: float, precision: str) -> str:
    """One number: fixed decimals (``-0`` printed as ``0``; with an exponent from
    :data:`FIXED_LIMIT` on) or the shortest round-trip repr."""
    if not math.isfinite(x):
        return str(x)
    if precision == "full":
        return repr(float(x) + 0.0)  # + 0.0: no "-0.0"
    if abs(x) >= FIXED_LIMIT:  # 1e308 in fixed point would print 309 digits
        return f"{x:.{int(precision)}e}"
    text = f"{x:.{int(precision)}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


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


def grid(cells: list[list[str]], header: list[str] | None = None, indent: str = "  ") -> str:
    """Right-aligned columns (a header, if given, aligned with them)."""
    table = ([header] if header else []) + cells
    widths = [max(len(r[j]) for r in table) for j in range(len(table[0]))]
    return "\n".join(
        indent + "  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in table
    )


def render(blocks: Iterable[Block], precision: str) -> str:
    """The text form of ``blocks``: a label line, then a matrix grid per row for blocks with a
    ``shape`` (labelled ``[k]`` when there are several), else the columns' names above one
    aligned line per row."""
    parts = []
    for b in blocks:
        cells = [[fmt(v, precision) for v in row] for row in b.values.tolist()]
        if b.shape is not None:
            r, c = b.shape
            for k, row in enumerate(cells, 1):
                label = b.label if len(cells) == 1 else f"{b.label} [{k}]"
                parts.append(f"{label}:\n" + grid([row[i * c : (i + 1) * c] for i in range(r)]))
        else:
            parts.append(f"{b.label}:\n" + grid(cells, b.columns))
    return "\n".join(parts)


def jsonable(x: Any) -> Any:
    """numpy arrays and scalars as plain lists / floats / bools; NaN and inf as ``None``."""
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, dict):
        return {k: jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [jsonable(v) for v in x]
    if isinstance(x, np.bool_ | bool):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, float | np.floating):
        return float(x) + 0.0 if math.isfinite(x) else None  # + 0.0: no "-0.0"
    return x


def block_json(b: Block) -> dict[str, Any]:
    out: dict[str, Any] = {"columns": b.columns, "values": b.values}
    out.update(b.extra or {})
    return out


def rep_block(rep: Rep, base: Any, values: np.ndarray | None = None, flags: bool = True) -> Block:
    """The block of representation ``rep``: ``values`` (default: ``rep`` of ``base``), its
    per-row flags (a gimbal-lock mask) unless ``flags`` is False."""
    extra = rep.flags(base) if flags and rep.flags is not None else None
    rows_ = rep.from_base(base) if values is None else values
    return Block(rep.key, rep.label, list(rep.columns), rows_, rep.shape, extra)


def answer(
    args: argparse.Namespace, command: str, source: Block, blocks: Iterable[Block], **context: Any
) -> dict[str, Any]:
    """The one JSON layout of every subcommand (docs/cli.md): ``command``, ``units``, the
    command's context (robot, ellipsoid, origin, ...), ``from`` (the input as a block with its
    ``repr``) and ``to`` (the answers, one block per key)."""
    return {
        "command": command,
        "units": {"angles": units(args), "lengths": "m"},
        **context,
        "from": {"repr": source.key, **block_json(source)},
        "to": {b.key: block_json(b) for b in blocks},
    }


def dumps(obj: Any, indent: str = "") -> str:
    """JSON with objects indented and lists of numbers on one line (``obj`` already jsonable)."""
    inner = indent + "  "
    if isinstance(obj, dict):
        if not obj:
            return "{}"
        items = [f"{inner}{json.dumps(k)}: {dumps(v, inner)}" for k, v in obj.items()]
        return "{\n" + ",\n".join(items) + "\n" + indent + "}"
    if isinstance(obj, list) and any(isinstance(v, dict | list) for v in obj):
        if all(isinstance(v, list) and not any(isinstance(w, dict | list) for w in v) for v in obj):
            rows_ = [inner + json.dumps(v, allow_nan=False) for v in obj]  # a table: a row a line
        else:
            rows_ = [inner + dumps(v, inner) for v in obj]
        return "[\n" + ",\n".join(rows_) + "\n" + indent + "]"
    return json.dumps(obj, allow_nan=False, ensure_ascii=False)


def emit_json(obj: dict[str, Any]) -> None:
    print(dumps(jsonable(obj)))


def echo(values: np.ndarray) -> str:
    """Parsed numbers as the command line echoes them, the shortest repr without a trailing
    ``.0``: ``-0 -.5 -1e-3 48`` -> ``0, -0.5, -0.001, 48``."""
    return ", ".join(repr(float(v) + 0.0).removesuffix(".0") for v in values)


def units(args: argparse.Namespace) -> str:
    return "rad" if args.radians else "deg"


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
    if args.output and not args.input:
        raise UsageError("--output needs --input (batch mode)")
    if not args.input:
        return False
    if positional:
        raise UsageError(
            f"give values on the command line or --input FILE, not both (got {list(positional)})"
        )
    if args.json:
        raise UsageError("--json is for single conversions; batch output is CSV or .npy")
    if given(args, "precision") and str(args.output or "").lower().endswith(".npy"):
        raise UsageError("--precision rounds CSV output; a .npy file holds every float64 digit")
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
        return kernel(a) + 0.0  # + 0.0: no "-0.0" in the file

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


def lock_note(blocks: list[Block]) -> str | None:
    """The text output's gimbal-lock line (blocks whose ``extra`` holds a
    ``gimbal_lock`` mask), naming the rows (1-based) when there are several."""
    parts = []
    for b in blocks:
        mask = np.asarray((b.extra or {}).get("gimbal_lock", []), dtype=bool)
        if not mask.any():
            continue
        rows_ = np.flatnonzero(mask) + 1
        where = f" (row{'s' if len(rows_) > 1 else ''} {', '.join(map(str, rows_))})"
        parts.append(b.key + (where if len(mask) > 1 else ""))
    if not parts:
        return None
    return f"gimbal lock in {'; '.join(parts)}: the third angle is set to 0 (it is free)"


def matrix_block(key: str, label: str, X: Any) -> Block:
    """A batch of 4×4 transforms (an SE3) as one block: columns ``m11 .. m44``, printed as grids."""
    cols = [f"m{i}{j}" for i in range(1, 5) for j in range(1, 5)]
    return Block(key, label, cols, X.as_matrix().reshape(len(X), 16), shape=(4, 4))
