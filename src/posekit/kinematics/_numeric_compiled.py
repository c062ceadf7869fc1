"""Numeric IK, compiled path: the driver of :func:`posekit._fast._chain._solve` (numba)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from posekit._fast import kernel
from posekit.kinematics._chain_limits import LIMIT_TOL
from posekit.kinematics._numeric_lm import (
    _BOX,
    _BOX_GAIN,
    _LAMBDA0,
    _LAMBDA_MAX,
    _LAMBDA_MIN,
    _PATIENT,
    _PATIENT_NEAR,
    _PATIENT_RATE,
    _POLISH_RATE,
    _W_E,
)  # fmt: skip
from posekit.kinematics._numeric_seeds import restart_key

if TYPE_CHECKING:
    from posekit.kinematics.chain import Robot

#: Targets per thread, at least, of a compiled batch on idle cores (``posekit._fast``'s
#: ``in_parts``): ~3-10 ms of LM steps for a 6- or 7-joint arm (a thread's start: ~0.1 ms).
PART = 32


def _solve_compiled(
    robot: Robot, solve: Any, T: np.ndarray, q0: np.ndarray, live: np.ndarray, tol: float,
    max_iter: int, restarts: int, rng: Any, ref: np.ndarray | None, W: np.ndarray,
    first: int | np.ndarray = 0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The numpy solver's rules and the finish (wrap, clip, verify) for every target,
    compiled: q0 first; then the targets still unsolved try their restarts in turn
    (``restart_q(robot, key, first + t, r)``, drawn inside the kernel by the same formula:
    ``key = [restart key, first]``; ``first (N,)``, each target's index:
    ``key = [restart key, 0, *first]``), until one
    succeeds. Returns ``q (N, n)``, steps, starts used, verified position and rotation
    errors."""
    mats, jp, lim = robot._packed()
    N = len(T)
    q, q0 = q0.copy(), q0.copy()  # writable C arrays: the kernel's one compiled signature
    info = np.zeros((N, 8))
    info[:, 3], info[:, 7] = np.inf, live
    par = np.array([_LAMBDA0, _LAMBDA_MAX, _LAMBDA_MIN, _W_E, tol, max_iter, ref is not None,
                    restarts == 0, 0.0, LIMIT_TOL, _POLISH_RATE, _PATIENT, _PATIENT_RATE,
                    _PATIENT_NEAR, _BOX, _BOX_GAIN])  # fmt: skip
    R = q0 if ref is None else ref.copy()
    box = robot._sample_box()
    if isinstance(first, int):
        key = np.array([0, first], dtype=np.uint64)
    else:
        key = np.concatenate([np.zeros(2, np.uint64), first.astype(np.uint64)])

    def targets(tid: np.ndarray, starts: np.ndarray) -> None:
        """The targets ``tid`` from ``starts``; each target's rows of ``q`` and ``info`` are
        its own, so parts on idle cores give the serial loop's bits."""

        def part(a: int, b: int) -> None:
            solve(mats, jp, lim, T, W, tid[a:b], starts[a:b], R, par, q, info, box, key)

        split = kernel("in_parts")
        if split is None:
            part(0, tid.size)
        else:
            split(tid.size, part, PART)

    targets(np.arange(N), q0[:, None])
    tid = np.flatnonzero(info[:, 4] == 0)  # q0 failed: the restarts
    if tid.size:
        key[0] = restart_key(rng)  # made only where a restart needs it (as the numpy path)
        par[7], par[8] = 1.0, restarts
        targets(tid, np.empty((tid.size, 0, robot.n)))
    starts = np.maximum(info[:, 2] - 1.0, 0.0).astype(np.int64)  # attempts after q0
    return q, info[:, 1].astype(np.int64), starts, info[:, 5], info[:, 6]


def _solve_compiled_one(
    robot: Robot, solve: Any, T1: np.ndarray, q0: np.ndarray, live: bool, tol: float,
    max_iter: int, restarts: int, rng: Any, ref: np.ndarray | None, W: np.ndarray,
    first: int = 0,
) -> tuple[np.ndarray, int, int, float, float]:  # fmt: skip
    """:func:`_solve_compiled` for one target ``T1 (1, 4, 4)`` from ``q0 (n,)``, with fewer
    small-array calls (they cost as much as the solve). Returns ``q (n,)``, steps, starts,
    verified position and rotation errors."""
    mats, jp, lim = robot._packed()
    S = q0.reshape(1, 1, robot.n).copy()
    q = S[0].copy()
    info = np.array([[0.0, 0.0, 0.0, np.inf, 0.0, 0.0, 0.0, live]])
    par = np.array([_LAMBDA0, _LAMBDA_MAX, _LAMBDA_MIN, _W_E, tol, max_iter, ref is not None,
                    restarts == 0, 0.0, LIMIT_TOL, _POLISH_RATE, _PATIENT, _PATIENT_RATE,
                    _PATIENT_NEAR, _BOX, _BOX_GAIN])  # fmt: skip
    R = S[0] if ref is None else ref.reshape(1, robot.n).copy()
    box, key = robot._sample_box(), np.array([0, first], dtype=np.uint64)
    solve(mats, jp, lim, T1, W, _TID0, S, R, par, q, info, box, key)
    if info[0, 4] == 0.0:  # q0 failed: the restarts
        key[0] = restart_key(rng)
        par[7], par[8] = 1.0, restarts
        solve(mats, jp, lim, T1, W, _TID0, np.empty((1, 0, robot.n)), R, par, q, info, box, key)
    _, steps, attempts, _, _, ep, er, _ = info[0].tolist()
    return q[0], int(steps), max(int(attempts) - 1, 0), ep, er


# The target index of one target (the kernel only reads it; writable like the batch's arrays:
# numba compiles one signature, for writable C arrays).
_TID0 = np.zeros(1, dtype=np.int64)
