"""Answers as the command line prints them: :class:`Block` s, their text form and the one JSON
layout of every subcommand (docs/cli.md, "--json").

A subcommand answers with blocks, each a named representation with its column names and one
row of values per input item, ``(n, k)``. Text output prints a block as one labelled line (one
row), a labelled matrix (one row with ``shape``) or an aligned table (many rows); ``--json``
prints ``{"columns": [...], "values": [[...], ...]}`` per block, rows always nested, matrices
flattened row-major, non-finite numbers as ``null`` (:func:`answer` puts them together).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from posekit.cli.reps import Rep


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


def refuse(args: argparse.Namespace, head: dict[str, Any], message: str) -> int:
    """No answer (exit status 1): the message on stderr; with --json, also ``head`` (the
    answer's context, e.g. ik's reachability) without its ``to``, as JSON on stdout."""
    if args.json:
        head.pop("to", None)  # no answer
        emit_json({**head, "error": message})
    print(f"posekit: error: {message}", file=sys.stderr)
    return 1


def echo(values: np.ndarray) -> str:
    """Parsed numbers as the command line echoes them, the shortest repr without a trailing
    ``.0``: ``-0 -.5 -1e-3 48`` -> ``0, -0.5, -0.001, 48``."""
    return ", ".join(repr(float(v) + 0.0).removesuffix(".0") for v in values)


def units(args: argparse.Namespace) -> str:
    return "rad" if args.radians else "deg"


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
