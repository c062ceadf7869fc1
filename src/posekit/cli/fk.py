"""``posekit fk``: forward kinematics of a named robot (pose, 4×4 matrix, every link frame)."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from posekit.cli._common import (
    add_output_options,
    add_xyzw,
    check_batch,
    digits,
    numbers,
    rows,
    run_batch,
    subparser,
)
from posekit.cli.errors import Kernel, UsageError
from posekit.cli.output import (
    Block,
    answer,
    emit_json,
    lock_note,
    matrix_block,
    render,
    rep_block,
    units,
)
from posekit.cli.parsing import Once
from posekit.cli.poses import joint_columns, joint_title, joint_units, pose_columns
from posekit.cli.robots import ROBOTS, robot, urdf_robot
from posekit.cli.rotreps import ROTATIONS, RotSettings
from posekit.groups import SE3
from posekit.kinematics import Robot

EPILOG = f"""\
robots: {", ".join(sorted(ROBOTS))}
Joint angles are degrees unless --radians; lengths and prismatic joints are metres. The pose
is the tool's in the base frame, T_n^0 (the Puma 560: X_S0_S6 = T_6^0); --urdf FILE [--tip LINK]
for any URDF chain.

examples:
  posekit fk puma560 0 0 90 0 0 0
  posekit fk puma560 20 -40 60 10 30 45 --links --precision 4
  posekit fk puma560 0 0 0 0 0 0 --json --xyzw
  posekit fk puma560 --input joints.csv --output poses.csv
  posekit fk panda 0 -17 0 -126 0 115 45
batch mode: columns q1..qn in (one per joint), x,y,z,qw,qx,qy,qz out (x,y,z,qx,qy,qz,qw with
--xyzw)
"""


def register(sub: Any) -> None:
    p = subparser(sub, "fk", "Forward kinematics: the tool pose for joint angles.", EPILOG)
    p.add_argument("robot", nargs="?", help=f"robot name ({', '.join(sorted(ROBOTS))})")
    p.add_argument(
        "--urdf", metavar="FILE", action=Once, help="a URDF file instead of a named robot"
    )
    p.add_argument("--tip", metavar="LINK", action=Once, help="with --urdf: the chain's last link")
    p.add_argument("q", nargs="*", metavar="Q", help="joint angles (a multiple for several)")
    p.add_argument("--links", action="store_true", help="also every link frame T_i^0")
    add_xyzw(p)
    add_output_options(p)
    p.set_defaults(run=run)


def pose_rows(X: SE3, xyzw: bool) -> np.ndarray:
    """``(n, 7)`` position and quaternion rows of the batch ``X``."""
    q = X.rotation.as_xyzw() if xyzw else X.rotation.as_quat()
    return np.concatenate([X.translation, q], axis=-1)


def make_kernel(r: Robot, *, degrees: bool, xyzw: bool) -> Kernel:
    """``(n, robot.n)`` joint angles -> ``(n, 7)`` pose rows."""

    def kernel(q: np.ndarray) -> np.ndarray:
        return pose_rows(r.fk(q, degrees=degrees), xyzw)

    return kernel


def run(args: argparse.Namespace) -> int:
    if (chain := urdf_robot(args.urdf, args.tip)) is not None:  # a first positional: a joint angle
        r: Robot = chain
        if args.robot is not None and args.robot.lower() in ROBOTS:
            raise UsageError(f"expected a robot name or --urdf FILE, got both ({args.robot!r})")
        args.q = [args.robot, *args.q] if args.robot is not None else args.q
        args.robot = r.name or "urdf"
    else:
        r = robot(args.robot)
    degrees = not args.radians
    if check_batch(args, args.q, single_only=("links",)):
        kernel = make_kernel(r, degrees=degrees, xyzw=args.xyzw)
        return run_batch(args, kernel, joint_columns(r), pose_columns(args.xyzw))
    q = rows(numbers(args.q, "joint angles"), r.n, f"joint angles q1..q{r.n}")
    X = r.fk(q, degrees=degrees)
    u = units(args)
    inside = {"within_limits": np.atleast_1d(r.within_limits(q, degrees=degrees)).tolist()}
    joints = Block("q", joint_title(r, u), joint_columns(r), q, extra=inside)
    rs = RotSettings(degrees, args.xyzw)
    blocks = [
        Block("position", "position [m]", ["x", "y", "z"], X.translation),
        *(rep_block(ROTATIONS.parse([name], rs), X.rotation) for name in ("quat", "ypr")),
        matrix_block("matrix", f"T_{r.n}^0", X),
    ]
    if args.links:
        for i, X_0i in enumerate(r.fk_all(q, degrees=degrees), 1):
            blocks.append(matrix_block(f"T_{i}^0", f"T_{i}^0", X_0i))
    if args.json:
        frames = list(X.frames or ())
        context = {"robot": args.robot.lower(), "frames": frames, "joint_units": joint_units(r, u)}
        emit_json(answer(args, "fk", joints, blocks, **context))
        return 0
    print(f"{r.name or args.robot}, {len(q)} configuration{'s' if len(q) > 1 else ''}")
    print(render([joints, *blocks], digits(args)))
    for note in (limits_note(r, q, degrees), lock_note(blocks)):
        if note:
            print(note)
    return 0


def limits_note(r: Robot, q: np.ndarray, degrees: bool) -> str | None:
    """A line naming every joint outside the robot's limits (rows counted from 1), or None:
    fk computes any configuration, but a real arm cannot reach one outside its limits."""
    lo, hi = (np.where(r.revolute, np.rad2deg(r.qlim), r.qlim) if degrees else r.qlim).tolist()
    # the test of within_limits (in radians): 120 deg is inside limits of radians(120), which
    # read back in degrees are 119.99999999999999
    qs = r.joint_array(q, degrees)
    inside = ((qs >= r.qlim[0]) & (qs <= r.qlim[1])).tolist()
    parts = []
    for i, (row, ok) in enumerate(zip(q.tolist(), inside, strict=True), 1):
        bad = [
            f"q{j} = {v:g} (limits {lo[j - 1]:g} .. {hi[j - 1]:g})"
            for j, (v, in_j) in enumerate(zip(row, ok, strict=True), 1)
            if not in_j
        ]
        if bad:
            parts.append((f"row {i}: " if len(q) > 1 else "") + ", ".join(bad))
    return "outside the joint limits: " + "; ".join(parts) if parts else None
