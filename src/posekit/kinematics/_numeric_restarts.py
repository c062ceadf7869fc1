"""Numeric IK, numpy path: attempts in rounds, q0 first, then random restarts.

A round gives each unsolved target ``k`` parallel random starts, ``k`` growing as fewer targets
remain (``_CAPACITY`` candidates per round, at most ``_K_MAX`` each); one target runs its
restarts one at a time (:func:`posekit.kinematics._numeric_lm._solve_one`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.kinematics._numeric_lm import _attempt, _solve_one

if TYPE_CHECKING:
    from posekit.kinematics.chain import Robot

_CAPACITY, _K_MAX = 2048, 16  # parallel random starts per round (see _solve_batch)


def _solve_batch(
    robot: Robot, T: np.ndarray, q0: np.ndarray, live: np.ndarray, tol: float,
    max_iter: int, restarts: int, gen: np.random.Generator, ref: np.ndarray | None,
    W: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Attempts in rounds: q0 first, then random starts for the targets still unsolved.
    Returns ``q``, steps, starts used."""
    N = q0.shape[0]
    q_out, best = q0.copy(), np.full(N, np.inf)
    steps, starts = np.zeros(N, dtype=np.int64), np.zeros(N, dtype=np.int64)
    solved = ~live
    tid, q = np.flatnonzero(live), q0[live]
    while tid.size:
        q, ok, err, n = _attempt(robot, T, q, tid, tol, max_iter, ref, W)
        np.add.at(steps, tid, n)
        err = np.where(ok, -1.0, err)  # a success beats any failure
        order = np.lexsort((err, tid))
        t_first, i_first = np.unique(tid[order], return_index=True)
        pick = order[i_first]
        better = err[pick] < best[t_first]
        q_out[t_first[better]], best[t_first[better]] = q[pick[better]], err[pick[better]]
        solved[t_first[ok[pick]]] = True
        left = t_first[~solved[t_first] & (starts[t_first] < restarts)]
        k = np.clip(_CAPACITY // max(left.size, 1), 1, _K_MAX)
        k = np.minimum(k, restarts - starts[left])
        starts[left] += k
        tid = np.repeat(left, k)
        q = robot.random_q(gen, tid.size)
    return q_out, steps, starts


def _solve(
    robot: Robot, T: np.ndarray, q0: np.ndarray, live: np.ndarray, tol: float, max_iter: int,
    restarts: int, rng: Any, ref: np.ndarray | None, W: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The numpy solver for ``T (N, 4, 4)`` (one target: :func:`_solve_one`). Returns
    ``q (N, n)``, steps, starts."""
    if len(T) == 1 and live[0]:
        r = None if ref is None else ref[0]
        return _solve_one(robot, T[0], q0[0], tol, max_iter, restarts, rng, r, W)
    gen = np.random.default_rng(rng)
    return _solve_batch(robot, T, q0, live, tol, max_iter, restarts, gen, ref, W)
