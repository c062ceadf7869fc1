"""``posekit ik`` for a robot without a closed form (the Panda, the iiwa, any URDF chain):
numeric IK (:meth:`posekit.kinematics.Robot.ik_numeric`), one solution within the limits.

A target's answer depends on its pose, ``--nearest`` and :data:`SEED` only, not on where it
stands: its restarts are drawn at the index :func:`pose_index` (a hash of its pose matrix,
``ik_numeric``'s ``first_index`` as an array), and every batch block takes one solver path
(the compiled one wherever numba is installed, loaded for any number of rows, else numpy's
batch path, a lone row solved beside a copy of itself). So a row's answer is the same, bit
for bit, whatever its place, the file's length, its chunks, its order, CSV or ``.npy``,
stdin or a file, Dask or one process. The single command draws the same restarts but does
not load numba (~0.7 s): it equals the row to rounding (~1e-9 rad), where numba is installed.
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from posekit import _fast
from posekit._fast._seeds import GOLDEN, mix
from posekit.cli._common import digits
from posekit.cli.errors import Kernel
from posekit.cli.output import Block, answer, echo, emit_json, matrix_block, refuse, render
from posekit.cli.poses import joint_columns, joint_title, joint_units
from posekit.groups import SE3, SO3
from posekit.kinematics import NumericIKResult, Robot

#: Restart key: a target comes out the same on every run (``ik_numeric``'s ``rng``), on any
#: row (its index: :func:`pose_index`).
SEED = 0
_TWO = np.uint64(2)


def pose_index(T: np.ndarray) -> np.ndarray:
    """``(N,)`` int64 in [0, 2**62): the restart index of each target ``T (N, 4, 4)``, a hash
    (splitmix64, :mod:`posekit._fast._seeds`) of the bits of its 12 rotation and translation
    entries (``-0.0`` as ``0.0``): the same pose, the same restarts, wherever it stands."""
    bits = np.ascontiguousarray(T[:, :3, :] + 0.0).view(np.uint64).reshape(len(T), 12)
    h = np.full(len(T), GOLDEN)
    for c in range(12):
        h = mix(h ^ bits[:, c]) + GOLDEN
    return (h >> _TWO).astype(np.int64)


def _solve(r: Robot, T: np.ndarray, ref: np.ndarray | None, degrees: bool) -> np.ndarray:
    """``ik_numeric`` of the targets ``T (N, 4, 4)``, started at ``ref`` (None: zeros) and
    moved toward it, the restarts of :data:`SEED` at :func:`pose_index`, on one solver path
    for every ``N``: the solution ``q (N, n)`` (radians and metres), NaN where none."""
    fast = _fast.available()  # loads numba's cached kernels (~0.7 s once): any N compiled
    pad = len(T) == 1 and not fast  # numpy: one target would take its own loop (its rounding)
    T = np.concatenate([T, T]) if pad else T
    sol = r.ik_numeric(T, q0=ref, q_ref=ref, degrees=degrees, rng=SEED, first_index=pose_index(T))
    q = np.where(np.reshape(sol.success, (-1, 1)), sol.q, np.nan)
    return q[:1] if pad else q


def _shown(r: Robot, q: np.ndarray, degrees: bool) -> np.ndarray:
    """Radians and metres -> the output units (revolute joints in degrees unless --radians)."""
    return np.where(r.revolute, np.degrees(q), q) if degrees else q


def make_kernel(r: Robot, ref: np.ndarray | None, *, degrees: bool, xyzw: bool) -> Kernel:
    """``(n, 7)`` pose rows -> ``(n, robot.n + 1)``: the numeric solution started at ``ref``
    (``--nearest``; None: zeros) and moved toward it in a redundant arm's null space (None:
    not moved, as the single command), restarts from :data:`SEED` where the start fails
    (:func:`_solve`), found; NaN and found = 0 where none."""

    def kernel(a: np.ndarray) -> np.ndarray:
        R = SO3.from_xyzw(a[:, 3:]) if xyzw else SO3.from_quat(a[:, 3:])
        q = _shown(r, _solve(r, SE3(R, a[:, :3]).as_matrix(), ref, degrees), degrees)
        found = np.isfinite(q[:, :1])
        return np.concatenate([q, found.astype(np.float64)], axis=-1)

    return kernel


def run(args: argparse.Namespace, r: Robot, X: SE3, ref: np.ndarray | None) -> int:
    """One target: the solution started at ``--nearest`` and moved toward it in a redundant
    arm's null space (default: started at zeros), exit status 1 with the solver's reason where
    it finds none."""
    degrees = not args.radians
    index = int(pose_index(X.as_matrix()[None])[0])  # a file's row's restarts
    sol: NumericIKResult = r.ik_numeric(
        X, q0=ref, q_ref=ref, degrees=degrees, rng=SEED, first_index=index
    )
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
