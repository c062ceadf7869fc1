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
import re
import sys
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from posekit.cli.errors import DataError, Kernel, UsageError
from posekit.cli.grammar import NUMBER
from posekit.cli.messages import MAX_ATOL


def subparser(sub: Any, name: str, help_text: str, epilog: str) -> argparse.ArgumentParser:
    """A subcommand parser whose negative numbers are values and whose epilog keeps its layout."""
    p: argparse.ArgumentParser = sub.add_parser(
        name,
        help=help_text,
        description=help_text,
        epilog=epilog,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    # "-30", "-1e-3", "-inf" (posekit.cli.grammar): values, never options. argparse has no public switch for this;
    # its private matcher (3.10 - 3.13) is replaced only where it exists, and the test
    # test_negative_numbers_in_every_spelling_are_values_not_options guards the behaviour.
    if isinstance(getattr(p, "_negative_number_matcher", None), re.Pattern):
        p._negative_number_matcher = NUMBER
    p.set_defaults(parser=p, once=ONCE)
    return p


#: options that take one value: given twice, argparse would silently keep the last
ONCE = ("--from", "--origin", "--ellipsoid", "--precision", "--input", "--output", "--atol")


def refuse_repeats(argv: Sequence[str], options: Iterable[str]) -> None:
    """A :class:`UsageError` when one of ``options`` appears twice in ``argv`` (before ``--``)."""
    end = list(argv).index("--") if "--" in argv else len(argv)
    for opt in options:
        if sum(a == opt or a.startswith(opt + "=") for a in argv[:end]) > 1:
            raise UsageError(f"{opt} given more than once; give it once")


def tolerance(text: str) -> float:
    """An ``--atol`` value: a number in [0, MAX_ATOL] (argparse turns the error into exit
    status 2); a larger one would let a scaled or skewed matrix pass as a rotation."""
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


Width = Callable[[str, str | None], int]


def spread_to(argv: Sequence[str], width: Width) -> list[str]:
    """``argv`` with each ``--to A B ...`` written ``--to A --to B ...`` (``--to`` then takes one
    value and may be repeated), so the tokens after the outputs are left as they are.

    ``width(token, next_token)`` is how many tokens the representation starting at ``token``
    takes (``euler SEQ``: 2), 0 if ``token`` names none. ``--to`` takes the representations that
    follow it. If no input representation is written (no ``--from``, no representation outside
    ``--to``) and ``--to`` names two or more, the last of them is the input and moves to the
    front: ``rot --to quat ypr --radians 1 2 3`` is ``rot ypr --to quat --radians 1 2 3``.
    """
    out: list[str] = []
    groups: list[tuple[int, list[str]]] = []  # (where in out, tokens) per --to representation
    has_source = any(a == "--from" or a.startswith("--from=") for a in argv)
    i = 0
    while i < len(argv):
        tok = argv[i]
        if tok != "--to" and not tok.startswith("--to="):
            has_source = has_source or (not tok.startswith("-") and width(tok, None) > 0)
            out.append(tok)
            i += 1
            continue
        taken, i = _take_outputs(argv, i, width)
        if not taken:
            out.append("--to")  # argparse says "expected one argument"
        for rep in taken:
            groups.append((len(out), rep))
            out += [t for value in rep for t in ("--to", value)]
    if not has_source and len(groups) > 1:
        at, rep = groups[-1]
        del out[at : at + 2 * len(rep)]
        out = rep + out
    return out


def _take_outputs(argv: Sequence[str], i: int, width: Width) -> tuple[list[list[str]], int]:
    """The representations (each a list of tokens) of the ``--to`` at ``argv[i]``, and the
    index after them."""
    tok, i = argv[i], i + 1
    taken: list[list[str]] = []
    if tok.startswith("--to="):
        first = tok.removeprefix("--to=")
        n = max(width(first, argv[i] if i < len(argv) else None), 1)
        taken.append([first, *argv[i : i + n - 1]])
        i += n - 1
    while i < len(argv):
        n = width(argv[i], argv[i + 1] if i + 1 < len(argv) else None)
        if not n:
            break
        taken.append(list(argv[i : i + n]))
        i += n
    return taken, i


def no_source(command: str, example: str, outputs: str) -> UsageError:
    """The error for numbers without an input representation."""
    return UsageError(
        f"no input representation given: write e.g. posekit {command} {example} --to {outputs}"
    )


def add_xyzw(p: argparse.ArgumentParser) -> None:
    """``--xyzw``: quaternions scalar last, in and out (rot, fk, ik)."""
    p.add_argument("--xyzw", action="store_true", help="quaternions scalar last (x, y, z, w)")


def refuse_duplicate_outputs(names: Sequence[str], what: str = "--to") -> None:
    """A :class:`UsageError` if ``names`` (normalised keys) holds one more than once."""
    twice = sorted({n for n in names if list(names).count(n) > 1})
    if twice:
        raise UsageError(f"{what} names {', '.join(twice)} more than once")


def source_and_tokens(
    args: argparse.Namespace, command: str, example: str
) -> tuple[str, list[str]]:
    """The input representation as written (``--from`` or the first value) and the tokens
    after it; a UsageError for none, or for numbers where it should stand."""
    tokens = list(args.values)
    if args.source is not None:
        return args.source, tokens
    if not tokens:
        raise UsageError(f"expected a representation and its numbers, e.g. {command} {example}")
    if NUMBER.match(tokens[0]):
        raise no_source(command, example, "quat" if command == "rot" else "ecef")
    return tokens[0], tokens[1:]


def add_output_options(p: argparse.ArgumentParser, *, batch: bool = True) -> None:
    """``--radians``, ``--json``, ``--precision`` and, with ``batch``, ``--input``/``--output``."""
    p.add_argument(
        "--radians", action="store_true", help="angles in and out in radians (default: degrees)"
    )
    p.add_argument("--json", action="store_true", help="machine-readable JSON on stdout")
    p.add_argument(
        "--precision",
        type=precision_arg,
        metavar="N|full",
        help="decimals in text output (default 6); 'full' prints the shortest round-trip repr",
    )
    if batch:
        p.add_argument(
            "--input",
            metavar="FILE",
            help="batch mode: convert every row of FILE (.csv, .npy, or - for CSV on stdin)",
        )
        p.add_argument(
            "--output",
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
