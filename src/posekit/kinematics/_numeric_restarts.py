"""Numeric IK, numpy path: attempts in rounds, q0 first, then random restarts.

A round gives each unsolved target ``k`` parallel random starts, ``k`` growing as fewer targets
remain (``_CAPACITY`` candidates per round, at most ``_K_MAX`` each); one target runs its
restarts one at a time (:func:`posekit.kinematics._numeric_lm._solve_one`). The restart
configurations are a function of (target, restart number) only
(:mod:`posekit.kinematics._numeric_seeds`), so the rounds return what trying the restarts in
turn returns.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.kinematics._numeric_lm import (
    _BOX,
    _PATIENT_NEAR,
    _attempt,
    _patient,
    _projected,
    _solve_one,
    box_start,
    patient_budget,
)  # fmt: skip
from posekit.kinematics._numeric_seeds import restart_key, restart_q

if TYPE_CHECKING:
    from posekit.kinematics.chain import Robot

_CAPACITY, _K_MAX = 2048, 16  # parallel random starts per round (see _solve_batch)


def _solve_batch(
    robot: Robot, T: np.ndarray, q0: np.ndarray, live: np.ndarray, tol: float,
    max_iter: int, restarts: int, rng: Any, ref: np.ndarray | None, W: np.ndarray,
    offset: int | np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Attempts in rounds: q0 first, then random starts for the targets still unsolved.

    Restart ``r`` of target ``t`` starts from ``restart_q(robot, key, offset + t, r)`` (``offset``:
    the global index of target 0, see ``ik_numeric``'s ``first_index``; an array ``(N,)``:
    ``offset[t]``, each target's own index); a target ends on
    its lowest-numbered successful restart, counting the steps and restarts of those up to it,
    or (all failed) on the attempt with the smallest error, the first of equals: what trying
    them in turn gives (the compiled path and one target), continued by the last resort
    (:func:`~posekit.kinematics._numeric_lm._patient`). Returns ``q``, steps, starts used.
    """
    N = q0.shape[0]
    q_out, best = q0.copy(), np.full(N, np.inf)
    steps, starts = np.zeros(N, dtype=np.int64), np.zeros(N, dtype=np.int64)
    solved = ~live
    tid, q = np.flatnonzero(live), q0[live]
    rix = np.zeros(tid.size, dtype=np.int64)
    key: np.uint64 | None = None
    box_t: list[np.ndarray] = []  # restarts converged beyond the limits (the box pass)
    box_r: list[np.ndarray] = []
    box_q: list[np.ndarray] = []
    while tid.size:
        q, ok, err, n, out = _attempt(robot, T, q, tid, rix, tol, max_iter, ref, W)
        win = np.full(N, np.iinfo(np.int64).max)
        np.minimum.at(win, tid[ok], rix[ok])
        run = np.flatnonzero(rix <= win[tid])  # the attempts a solver trying in turn makes
        np.add.at(steps, tid[run], n[run])
        keep = run[out[run] & (rix[run] > 0)]
        box_t.append(tid[keep])
        box_r.append(rix[keep])
        box_q.append(q[keep])
        err = np.where(ok, -1.0, err)  # a success beats any failure
        order = run[np.lexsort((rix[run], err[run], tid[run]))]
        t_first, i_first = np.unique(tid[order], return_index=True)
        pick = order[i_first]
        better = err[pick] < best[t_first]
        q_out[t_first[better]], best[t_first[better]] = q[pick[better]], err[pick[better]]
        won = ok[pick]
        solved[t_first[won]], starts[t_first[won]] = True, rix[pick[won]]
        left = t_first[~solved[t_first] & (starts[t_first] < restarts)]
        k = np.clip(_CAPACITY // max(left.size, 1), 1, _K_MAX)
        k = np.minimum(k, restarts - starts[left])
        tid = np.repeat(left, k)
        first = np.repeat(np.cumsum(k) - k, k)  # each target's first slot in tid
        rix = starts[tid] + 1 + np.arange(tid.size) - first
        starts[left] += k
        if tid.size:
            key = restart_key(rng) if key is None else key
            index = offset + tid if isinstance(offset, int) else offset[tid]
            q = restart_q(robot, key, index, rix)
    if box_t and restarts:
        cand = (np.concatenate(box_t), np.concatenate(box_r), np.concatenate(box_q))
        _box_pass(robot, T, cand, ref, W, tol, max_iter, restarts, solved, steps, best, q_out)
    rest = np.flatnonzero(live & ~solved & (best <= _PATIENT_NEAR))  # the last resort
    if rest.size:
        r = None if ref is None else ref[rest]
        budget = patient_budget(max_iter, restarts, steps[rest])
        c, ok, err, n = _patient(robot, T[rest], q_out[rest], r, W, tol, max_iter, budget)
        take = ok | (err < best[rest])
        q_out[rest[take]], steps[rest] = c[take], steps[rest] + n
    return q_out, steps, starts


def _box_pass(
    robot: Robot, T: np.ndarray, cand: tuple[np.ndarray, np.ndarray, np.ndarray],
    ref: np.ndarray | None, W: np.ndarray, tol: float, max_iter: int, restarts: int,
    solved: np.ndarray, steps: np.ndarray, best: np.ndarray, q_out: np.ndarray,
) -> None:  # fmt: skip
    """The unsolved targets' restarts that converged beyond the limits, ``cand`` (target,
    restart number, converged ``q``), each target's in turn (rounds of one per target):
    :func:`~posekit.kinematics._numeric_lm._projected` from it wrapped and clipped, at most
    ``_BOX max_iter`` steps, while the target's steps stay within ``max_iter (restarts + 1)``
    (what the attempts left of their budget), until one meets ``tol``. Updates ``solved``,
    ``steps``, ``best`` and ``q_out`` in place."""
    t_c, r_c, q_c = cand
    keep = np.flatnonzero(~solved[t_c])
    keep = keep[np.lexsort((r_c[keep], t_c[keep]))]
    t_c, q_c = t_c[keep], q_c[keep]
    _, first, count = np.unique(t_c, return_index=True, return_counts=True)
    rank = np.arange(t_c.size) - np.repeat(first, count)  # the place in its target's turn
    bound = max_iter * (restarts + 1)  # the attempts' budget: what they left
    for j in range(int(rank.max(initial=-1)) + 1):
        sel = np.flatnonzero(rank == j)
        sel = sel[~solved[t_c[sel]] & (steps[t_c[sel]] < bound)]
        if not sel.size:
            break
        t = t_c[sel]
        budget = np.minimum(_BOX * max_iter, bound - steps[t])
        c = box_start(robot, q_c[sel], None if ref is None else ref[t])
        c, ok, n = _projected(robot, c, T[t], W, tol, budget)
        steps[t] += n
        q_out[t[ok]], best[t[ok]], solved[t[ok]] = c[ok], -1.0, True


def _solve(
    robot: Robot, T: np.ndarray, q0: np.ndarray, live: np.ndarray, tol: float, max_iter: int,
    restarts: int, rng: Any, ref: np.ndarray | None, W: np.ndarray,
    first: int | np.ndarray = 0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The numpy solver for ``T (N, 4, 4)`` (one target: :func:`_solve_one`, its batch row to
    rounding), target ``t`` drawing the restarts of global index ``first + t`` (an array
    ``(N,)``: ``first[t]``). Returns ``q (N, n)``, steps, starts."""
    if len(T) == 1 and live[0]:
        r, one = None if ref is None else ref[0], first if isinstance(first, int) else first[0]
        return _solve_one(robot, T[0], q0[0], tol, max_iter, restarts, rng, r, W, int(one))
    return _solve_batch(robot, T, q0, live, tol, max_iter, restarts, rng, ref, W, first)
