"""``posekit rot``: convert rotations between representations (see :mod:`posekit.cli.rotreps`)."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from posekit.cli._common import (
    add_output_options,
    add_to,
    add_xyzw,
    check_batch,
    dedupe,
    digits,
    names_and_values,
    numbers,
    rows,
    run_batch,
    subparser,
    tolerance,
)
from posekit.cli.errors import Kernel, UsageError
from posekit.cli.output import answer, emit_json, lock_note, render, rep_block
from posekit.cli.parsing import Once
from posekit.cli.reps import Rep
from posekit.cli.rotreps import ROTATIONS, RotSettings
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
    p.add_argument(
        "--from", dest="source", action=Once, metavar="FROM", help="the input representation"
    )
    add_to(p, DEFAULT_TO)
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
        action=Once,
        help=f"tolerance for matrix input, max |RᵀR − I|, 0..0.1 (default {DEFAULT_ATOL:g})",
    )
    p.add_argument(
        "--lock",
        action="store_true",
        help="batch mode: a column 'lock' (1 at gimbal lock, else 0) after each Euler/ypr output",
    )
    add_output_options(p)
    p.set_defaults(run=run)


def make_kernel(source: Rep, outputs: list[Rep], *, lock: bool = False) -> Kernel:
    """``(n, source.size) -> (n, sum of output sizes)``: the rows converted through SO3; with
    ``lock``, each Euler / yaw-pitch-roll output followed by its gimbal-lock flag (1.0 / 0.0)."""

    def kernel(a: np.ndarray) -> np.ndarray:
        R = source.to_base(a)
        parts = []
        for o in outputs:
            parts.append(o.from_base(R))
            if lock and o.flags is not None:
                parts.append(o.flags(R)["gimbal_lock"].reshape(-1, 1).astype(np.float64))
        return np.concatenate(parts, axis=-1)

    return kernel


def _batch_columns(outputs: list[Rep], lock: bool) -> list[str]:
    """The output file's header: each output's columns (``lock`` after Euler / ypr ones with
    ``lock``), prefixed with the output's key where names clash."""
    groups = []
    for o in outputs:
        flag = lock and o.flags is not None
        groups.append((o.key, [*o.columns, *(["lock"] if flag else [])]))
    return [c for cols in dedupe(groups) for c in cols]


def settings(args: argparse.Namespace) -> RotSettings:
    atol = DEFAULT_ATOL if args.atol is None else args.atol
    return RotSettings(not args.radians, args.xyzw, atol, args.convention)


def run(args: argparse.Namespace) -> int:
    s = settings(args)
    source, outputs, tokens = names_and_values(
        args, ROTATIONS, s, "ypr 30 20 10", DEFAULT_TO, example_to="quat"
    )
    if args.atol is not None and source.family != "matrix":
        raise UsageError(f"--atol is for matrix input, not {source.key}")
    if check_batch(args, tokens):
        if args.lock and not any(o.flags is not None for o in outputs):
            raise UsageError("--lock flags Euler and ypr outputs; --to names none")
        kernel = make_kernel(source, outputs, lock=args.lock)
        columns = _batch_columns(outputs, args.lock)
        return run_batch(args, kernel, list(source.columns), columns, aliases=source.header_aliases)
    if args.lock:
        raise UsageError("--lock is for batch files (text and JSON output flag gimbal lock)")
    return _single(args, source, outputs, tokens)


def _single(args: argparse.Namespace, source: Rep, outputs: list[Rep], tokens: list[str]) -> int:
    """Convert the numbers on the command line; print text or JSON."""
    a = rows(numbers(tokens, source.key), source.size, source.key)
    R = source.to_base(a)
    blocks = [rep_block(o, R) for o in outputs]
    if args.json:
        emit_json(answer(args, "rot", rep_block(source, R, a), blocks))
        return 0
    print(render(blocks, digits(args)))
    note = lock_note(blocks)
    if note:
        print(note)
    return 0
