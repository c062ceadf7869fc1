"""Numeric IK for ONE target ``(4, 4)``: the batch rules on a batch of one, without its
small-array calls (Python floats for the checks; the compiled solver once a batch has run it
in this process, else the numpy one-target loop: its batch row to rounding)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit._fast import kernel
from posekit.kinematics._numeric_compiled import _solve_compiled, _solve_compiled_one
from posekit.kinematics._numeric_finish import _finish, _toward_verified
from posekit.kinematics._numeric_residual import _beyond_one
from posekit.kinematics._numeric_restarts import _solve
from posekit.kinematics.chain import _ready
from posekit.kinematics.results import NumericIKResult

if TYPE_CHECKING:
    from posekit.kinematics.chain import Robot


def _ik_one(
    robot: Robot, T: np.ndarray, q0: np.ndarray, given: bool, q_ref: Any, W: np.ndarray,
    tol: float, max_iter: int, restarts: int, rng: Any, degrees: bool, first: int = 0,
) -> NumericIKResult:  # fmt: skip
    """:func:`posekit.kinematics.numeric.ik_numeric` for one target ``T (4, 4)`` from
    ``q0 (n,)`` (``given``: q0 was passed), global target index ``first``."""
    finite = all(map(math.isfinite, T.ravel().tolist())) and all(map(math.isfinite, q0.tolist()))
    if not finite:
        T, q0 = np.eye(4), np.zeros(robot.n)
    beyond = finite and bool(W[3] or W[4] or W[5]) and _beyond_one(robot, T, tol, W)
    live = finite and not beyond
    T1 = np.array(T[None])  # contiguous and writable: the compiled kernels' one layout
    fast = kernel("chain_solve", 0)  # only once loaded and run by a batch (chain._ready)
    fast = fast if fast is not None and _ready("chain_solve") else None
    ref = q0[None] if given else None
    if fast is not None and q_ref is None:
        q, steps, starts, e_p, e_r = _solve_compiled_one(
            robot, fast, T1, q0, live, tol, max_iter, restarts, rng, ref, W, first
        )
    else:
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            if fast is not None:
                qs, st, ss, ep, er = _solve_compiled(
                    robot, fast, T1, q0[None], np.array([live]), tol, max_iter, restarts, rng,
                    ref, W, first,
                )  # fmt: skip
                qs, ep, er = _toward_verified(robot, T1, qs, q_ref, degrees, (1,), W, tol)
            else:
                qs, st, ss = _solve(robot, T1, q0[None], np.array([live]), tol, max_iter,
                                    restarts, rng, ref, W, first)  # fmt: skip
                qs, ep, er = _finish(robot, T1, qs, ref, q_ref, degrees, (1,), W, tol)
        q, steps, starts, e_p, e_r = qs[0], int(st[0]), int(ss[0]), float(ep[0]), float(er[0])
    success = finite and e_p <= tol and e_r <= tol
    reason = (
        "" if success else "beyond_reach" if beyond else "not_converged" if finite else "not_finite"
    )
    nan = 0.0 if finite else math.nan
    return NumericIKResult(
        q=q + nan, success=np.bool_(success), iterations=np.int64(steps),
        restarts=np.int64(starts), pos_error=np.float64(e_p + nan),
        rot_error=np.float64(e_r + nan), reason=reason, tol=float(tol),
    )  # fmt: skip
