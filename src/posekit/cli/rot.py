"""``posekit rot``: convert rotations between representations (see :mod:`posekit.cli.rotreps`)."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from posekit.cli import rotreps
from posekit.cli._common import (
    Block,
    add_output_options,
    add_xyzw,
    block_json,
    check_batch,
    dedupe,
    digits,
    emit_json,
    lock_note,
    numbers,
    refuse_duplicate_outputs,
    render,
    rows,
    run_batch,
    source_and_tokens,
    spread_to,
    subparser,
    tolerance,
    units,
)
from posekit.cli.errors import Kernel, UsageError
from posekit.cli.rotreps import RotRep
from posekit.ops.so3 import DEFAULT_ATOL

DEFAULT_TO = ("matrix", "quat", "ypr", "axis-angle", "rotvec")

EPILOG = """\
representations (FROM and --to):
  matrix          r11 r12 r13 r21 ... r33 (row-major)
  quat            w x y z (scalar first; --xyzw: x y z w in and out)
  axis-angle      ax ay az angle (the axis is normalised)
  rotvec          rx ry rz (axis * angle)
  ypr             yaw pitch roll, the lecture's zy'x''
  euler SEQ       any of the 24 conventions, also written euler:SEQ[:CONVENTION]:
                  primes mean rotated axes (intrinsic): "zy'x''", "zx'z''";
                  unprimed needs a convention: euler:xyz:extrinsic, or --extrinsic/--intrinsic
Angles are degrees unless --radians. Several rows: give a multiple of the numbers.

examples:
  posekit rot euler "zy'x''" 30 20 10 --to matrix quat
  posekit rot quat 0.5 0.5 0.5 0.5 --to euler:zyx:extrinsic axis-angle
  posekit rot --from quat 0 0 0.7071068 0.7071068 --xyzw --to ypr --json
  posekit rot axis-angle 1 1 0 120 --to quat rotvec --precision full
  posekit rot ypr 90 0 0 0 90 0 --to quat
  posekit rot euler:zxz:intrinsic --input angles.csv --output quats.npy --to quat
"""


def register(sub: Any) -> None:
    p = subparser(sub, "rot", "Convert rotations between representations.", EPILOG)
    p.add_argument(
        "values",
        nargs="*",
        metavar="[FROM] NUMBER",
        help="the representation (unless --from) followed by its numbers",
    )
    p.add_argument("--from", dest="source", metavar="FROM", help="the input representation")
    p.add_argument(
        "--to",
        action="append",
        metavar="REPR",
        help=f"outputs, one or more names (default: {' '.join(DEFAULT_TO)})",
    )
    conv = p.add_mutually_exclusive_group()
    conv.add_argument(
        "--intrinsic",
        dest="convention",
        action="store_const",
        const="intrinsic",
        help="unprimed Euler sequences are about rotated axes",
    )
    conv.add_argument(
        "--extrinsic",
        dest="convention",
        action="store_const",
        const="extrinsic",
        help="unprimed Euler sequences are about fixed axes",
    )
    add_xyzw(p)
    p.add_argument(
        "--atol",
        type=tolerance,
        help=f"tolerance for matrix input, max |RᵀR − I|, 0..0.1 (default {DEFAULT_ATOL:g})",
    )
    p.add_argument(
        "--lock",
        action="store_true",
        help="batch mode: a column 'lock' (1 at gimbal lock, else 0) after each Euler/ypr output",
    )
    add_output_options(p)
    p.set_defaults(run=run, prepare=prepare)


def prepare(argv: list[str]) -> list[str]:
    """``--to`` stops at the first token that is not a representation (see spread_to)."""
    return spread_to(argv, rotreps.width)


def _source(args: argparse.Namespace) -> tuple[RotRep, list[str]]:
    spec, rest = source_and_tokens(args, "rot", "ypr 30 20 10")
    rep, used = rotreps.parse(spec, rest[0] if rest else None, args.convention)
    return rep, rest[used - 1 :]


def _outputs(args: argparse.Namespace) -> list[RotRep]:
    specs = list(args.to or DEFAULT_TO)
    out, i = [], 0
    while i < len(specs):
        nxt = specs[i + 1] if i + 1 < len(specs) else None
        rep, used = rotreps.parse(specs[i], nxt, args.convention)
        out.append(rep)
        i += used
    refuse_duplicate_outputs([o.key for o in out])
    return out


def make_kernel(
    source: RotRep,
    outputs: list[RotRep],
    *,
    degrees: bool,
    xyzw: bool,
    atol: float,
    lock: bool = False,
) -> Kernel:
    """``(n, source.size) -> (n, sum of output sizes)``: the rows converted through SO3; with
    ``lock``, each Euler / yaw-pitch-roll output followed by its gimbal-lock flag (1.0 / 0.0)."""

    def kernel(a: np.ndarray) -> np.ndarray:
        R = rotreps.to_so3(source, a, degrees=degrees, xyzw=xyzw, atol=atol)
        parts = []
        for o in outputs:
            parts.append(rotreps.from_so3(o, R, degrees=degrees, xyzw=xyzw))
            flag = rotreps.gimbal_lock(o, R) if lock else None
            if flag is not None:
                parts.append(flag.reshape(-1, 1).astype(np.float64))
        return np.concatenate(parts, axis=-1)

    return kernel


def _batch_columns(outputs: list[RotRep], xyzw: bool, lock: bool) -> list[str]:
    """The output file's header: each output's columns (``lock`` after Euler / ypr ones with
    ``lock``), prefixed with the output's key where names clash."""
    groups = []
    for o in outputs:
        flag = lock and o.name in ("euler", "ypr")
        groups.append((o.key, o.columns(xyzw) + (["lock"] if flag else [])))
    return [c for cols in dedupe(groups) for c in cols]


def run(args: argparse.Namespace) -> int:
    outputs = _outputs(args)
    source, tokens = _source(args)
    degrees = not args.radians
    if args.atol is not None and source.name != "matrix":
        raise UsageError(f"--atol is for matrix input, not {source.key}")
    atol = DEFAULT_ATOL if args.atol is None else args.atol
    if check_batch(args, tokens):
        if args.lock and not any(o.name in ("euler", "ypr") for o in outputs):
            raise UsageError("--lock flags Euler and ypr outputs; --to names none")
        kernel = make_kernel(
            source, outputs, degrees=degrees, xyzw=args.xyzw, atol=atol, lock=args.lock
        )
        columns = _batch_columns(outputs, args.xyzw, args.lock)
        return run_batch(
            args, kernel, source.columns(args.xyzw), columns, aliases=source.aliases(args.xyzw)
        )
    if args.lock:
        raise UsageError("--lock is for batch files (text and JSON output flag gimbal lock)")
    return _single(args, source, outputs, tokens, atol)


def _single(
    args: argparse.Namespace, source: RotRep, outputs: list[RotRep], tokens: list[str], atol: float
) -> int:
    """Convert the numbers on the command line; print text or JSON."""
    degrees = not args.radians
    a = rows(numbers(tokens, source.key), source.size, source.key)
    R = rotreps.to_so3(source, a, degrees=degrees, xyzw=args.xyzw, atol=atol)
    blocks = []
    for o in outputs:
        lock = rotreps.gimbal_lock(o, R)
        blocks.append(
            Block(
                key=o.key,
                label=o.label(args.xyzw, units(args)),
                columns=o.columns(args.xyzw),
                values=rotreps.from_so3(o, R, degrees=degrees, xyzw=args.xyzw),
                shape=(3, 3) if o.name == "matrix" else None,
                extra=None if lock is None else {"gimbal_lock": lock},
            )
        )
    if args.json:
        emit_json(
            {
                "command": "rot",
                "units": units(args),
                "from": {"repr": source.key, "columns": source.columns(args.xyzw), "values": a},
                "to": {b.key: block_json(b) for b in blocks},
            }
        )
        return 0
    print(render(blocks, digits(args)))
    note = lock_note(blocks)
    if note:
        print(note)
    return 0
