"""Numeric IK, compiled path: the driver of :func:`posekit._fast._chain._solve` (numba)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.kinematics._numeric_lm import _LAMBDA0, _LAMBDA_MAX, _LAMBDA_MIN, _W_E

if TYPE_CHECKING:
    from posekit.kinematics.chain import Robot


def _solve_compiled(
    robot: Robot, solve: Any, T: np.ndarray, q0: np.ndarray, live: np.ndarray, tol: float,
    max_iter: int, restarts: int, rng: Any, ref: np.ndarray | None, W: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The numpy solver's rules and the finish (wrap, clip, verify) for every target,
    compiled: q0 first; then, for the targets still unsolved, their ``restarts`` random starts
    drawn at once (target by target, as the one-target path draws them: one target gets exactly
    its restarts) and tried in turn until one succeeds. Returns ``q (N, n)``, steps, starts
    used, verified position and rotation errors."""
    mats, jp, lim = robot._packed()
    N = len(T)
    q, q0 = q0.copy(), q0.copy()  # writable C arrays: the kernel's one compiled signature
    info = np.zeros((N, 8))
    info[:, 3], info[:, 7] = np.inf, live
    par = np.array([_LAMBDA0, _LAMBDA_MAX, _LAMBDA_MIN, _W_E, tol, max_iter, ref is not None,
                    restarts == 0])  # fmt: skip
    R = q0 if ref is None else ref.copy()
    solve(mats, jp, lim, T, W, np.arange(N), q0[:, None], R, par, q, info)
    starts = np.zeros(N, dtype=np.int64)
    tid = np.flatnonzero(info[:, 4] == 0)
    if tid.size:  # q0 failed: the restarts
        par[7] = 1.0
        gen = np.random.default_rng(rng)
        solve(mats, jp, lim, T, W, tid, robot.random_q(gen, (tid.size, restarts)), R, par, q, info)
        starts[tid] = info[tid, 2]
    return q, info[:, 1].astype(np.int64), starts, info[:, 5], info[:, 6]
