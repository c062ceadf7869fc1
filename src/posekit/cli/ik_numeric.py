"""``posekit ik`` for a robot without a closed form (the Panda, the iiwa, any URDF chain):
numeric IK (:meth:`posekit.kinematics.Robot.ik_numeric`), one solution within the limits."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from posekit.cli._common import digits
from posekit.cli.errors import Kernel
from posekit.cli.output import Block, answer, echo, emit_json, matrix_block, refuse, render
from posekit.cli.poses import joint_columns, joint_title, joint_units
from posekit.groups import SE3, SO3
from posekit.kinematics import NumericIKResult, Robot

#: Restart key: a path of targets comes out the same on every run (``ik_numeric``'s ``rng``).
SEED = 0


def _shown(r: Robot, q: np.ndarray, degrees: bool) -> np.ndarray:
    """Radians and metres -> the output units (revolute joints in degrees unless --radians)."""
    return np.where(r.revolute, np.degrees(q), q) if degrees else q


def make_kernel(r: Robot, ref: np.ndarray | None, *, degrees: bool, xyzw: bool) -> Kernel:
    """``(n, 7)`` pose rows -> ``(n, robot.n + 1)``: the numeric solution started at ``ref``
    (``--nearest``; None: zeros) and moved toward it in a redundant arm's null space (None:
    not moved, as the single command), restarts from :data:`SEED` where the start fails,
    found; NaN and found = 0 where none."""

    def kernel(a: np.ndarray) -> np.ndarray:
        R = SO3.from_xyzw(a[:, 3:]) if xyzw else SO3.from_quat(a[:, 3:])
        sol = r.ik_numeric(SE3(R, a[:, :3]), q0=ref, q_ref=ref, degrees=degrees, rng=SEED)
        found = np.reshape(sol.success, (-1, 1))
        q = np.where(found, _shown(r, sol.q, degrees), np.nan)
        return np.concatenate([q, found.astype(np.float64)], axis=-1)

    return kernel


def run(args: argparse.Namespace, r: Robot, X: SE3, ref: np.ndarray | None) -> int:
    """One target: the solution started at ``--nearest`` and moved toward it in a redundant
    arm's null space (default: started at zeros), exit status 1 with the solver's reason where
    it finds none."""
    degrees = not args.radians
    sol: NumericIKResult = r.ik_numeric(X, q0=ref, q_ref=ref, degrees=degrees, rng=SEED)
    u = "rad" if args.radians else "deg"
    target = matrix_block("matrix", f"target T_{r.n}^0", X.reshape(1))
    head: dict[str, Any] = {
        "robot": args.robot.lower(), "solver": "numeric", "success": bool(sol.success),
        "reason": sol.reason, "iterations": sol.iterations, "restarts": sol.restarts,
        "pos_error": sol.pos_error, "rot_error": sol.rot_error, "q_ref": ref,
        "joint_units": joint_units(r, u),
    }  # fmt: skip
    if not sol.success:
        message = f"no solution within the joint limits found by numeric IK ({sol.reason})"
        return refuse(args, answer(args, "ik", target, [], **head), message)
    start = "started at zeros" if ref is None else f"nearest q_ref = ({echo(ref)})"
    q = _shown(r, sol.q, degrees).reshape(1, -1)
    block = Block("solution", f"solution {start}: {joint_title(r, u)}", joint_columns(r), q)
    if args.json:
        emit_json(answer(args, "ik", target, [block], **head))
        return 0
    p = digits(args)
    print(render([target], p))
    print(
        f"numeric IK: converged in {sol.iterations} iterations ({sol.restarts} restart"
        f"{'' if sol.restarts == 1 else 's'}); "
        f"error {float(sol.pos_error):.2g} m, {float(sol.rot_error):.2g} rad"
    )
    print(render([block], p))
    return 0
