"""Numeric IK, numpy path: attempts in rounds, q0 first, then random restarts.

A round gives each unsolved target ``k`` parallel random starts, ``k`` growing as fewer targets
remain (``_CAPACITY`` candidates per round, at most ``_K_MAX`` each); one target runs its
restarts one at a time (:func:`posekit.kinematics._numeric_lm._solve_one`). The restart
configurations are a function of (target, restart number) only
(:mod:`posekit.kinematics._numeric_seeds`), so the rounds return what trying the restarts in
turn returns, and so does any grouping of the targets: a batch goes in chunks (``_CHUNK``,
:func:`chunk_size`), so its memory beyond the inputs and results is bounded whatever its size.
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
#: A batch goes ``_CHUNK`` targets at a time (q0, restarts, box pass, last resort), the
#: restarts of a chunk's unsolved targets in chunks of :func:`chunk_size` (fewer targets where
#: ``restarts`` is large): a round holds at most ``_CHUNK`` rows or ``_CAPACITY`` candidates,
#: and the restarts that converged beyond a limit, kept for the box pass (``n`` floats and two
#: int64 each), at most ``max(_STORE, _CAPACITY / _K_MAX * restarts)``. Before, the whole
#: batch kept them to its end: ~0.4 GB for 1e5 targets reachable only beyond the limits.
_CHUNK, _STORE = 8192, 2**19

#: The per-target arrays of a solve: ``q``, best squared error, steps, starts, solved.
_Out = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def chunk_size(restarts: int) -> int:
    """Targets per chunk of the restart rounds: ``_CHUNK``, or ``_STORE // restarts`` where
    that is smaller, at least ``_CAPACITY // _K_MAX`` (128: the rounds stay full)."""
    return max(min(_CHUNK, _STORE // max(restarts, 1)), _CAPACITY // _K_MAX)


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
    (:func:`~posekit.kinematics._numeric_lm._patient`). The targets go in chunks of
    ``_CHUNK`` (:func:`_solve_part`; the key drawn from ``rng`` once, where a restart first
    needs it), so the memory beyond the inputs and results is bounded. Returns ``q``, steps,
    starts used.
    """
    N, keys = q0.shape[0], list[np.uint64]()
    if N <= _CHUNK:
        return _solve_part(robot, T, q0, live, tol, max_iter, restarts, rng, ref, W, offset, keys)
    q_out, steps, starts = q0.copy(), np.zeros(N, np.int64), np.zeros(N, np.int64)
    for a in range(0, N, _CHUNK):
        b = a + _CHUNK
        r, off = (
            None if ref is None else ref[a:b],
            offset + a if isinstance(offset, int) else offset[a:b],
        )
        q_out[a:b], steps[a:b], starts[a:b] = _solve_part(
            robot, T[a:b], q0[a:b], live[a:b], tol, max_iter, restarts, rng, r, W, off, keys
        )
    return q_out, steps, starts


def _solve_part(
    robot: Robot, T: np.ndarray, q0: np.ndarray, live: np.ndarray, tol: float,
    max_iter: int, restarts: int, rng: Any, ref: np.ndarray | None, W: np.ndarray,
    offset: int | np.ndarray, keys: list[np.uint64],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`_solve_batch` for at most ``_CHUNK`` targets: q0 for all of them, the restarts
    of those it left unsolved in chunks of :func:`chunk_size` (:func:`_restart_rounds`),
    then the last resort. ``keys``: the call's restart key once drawn (``[]`` before)."""
    N = q0.shape[0]
    out = (q0.copy(), np.full(N, np.inf), np.zeros(N, np.int64), np.zeros(N, np.int64), ~live)
    q_out, best, steps, _, solved = out
    tid = np.flatnonzero(live)
    left = tid[:0]
    if tid.size:  # q0 (restart 0: nothing kept for the box pass)
        rix = np.zeros(tid.size, dtype=np.int64)
        _, left = _round(robot, T, q0[live], tid, rix, tol, max_iter, ref, W, restarts, out)
    if left.size:
        keys[:] = keys or [restart_key(rng)]
        index = offset + left if isinstance(offset, int) else offset[left]
        size = chunk_size(restarts)
        for a in range(0, left.size, size):
            s = left[a : a + size]
            part: _Out = tuple(x[s] for x in out)  # type: ignore[assignment]
            r = None if ref is None else ref[s]
            _restart_rounds(robot, T[s], index[a : a + size], keys[0], tol, max_iter, restarts,
                            r, W, part)  # fmt: skip
            for x, y in zip(out, part, strict=True):
                x[s] = y
    rest = np.flatnonzero(live & ~solved & (best <= _PATIENT_NEAR))  # the last resort
    if rest.size:
        r = None if ref is None else ref[rest]
        budget = patient_budget(max_iter, restarts, steps[rest])
        c, ok, err, n = _patient(robot, T[rest], q_out[rest], r, W, tol, max_iter, budget)
        take = ok | (err < best[rest])
        q_out[rest[take]], steps[rest] = c[take], steps[rest] + n
    return q_out, steps, out[3]


def _round(
    robot: Robot, T: np.ndarray, q: np.ndarray, tid: np.ndarray, rix: np.ndarray, tol: float,
    max_iter: int, ref: np.ndarray | None, W: np.ndarray, restarts: int, out: _Out,
) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], np.ndarray]:  # fmt: skip
    """One round: the attempts from ``q (M, n)`` for targets ``tid`` (rows of ``T``), restart
    numbers ``rix``; the attempts a solver trying in turn makes count (those up to a target's
    lowest-numbered success); updates ``out`` in place. Returns those of them that converged
    beyond the limits, restarts only (target, restart number, ``q``), and the targets left
    with restarts to try."""
    q_out, best, steps, starts, solved = out
    q, ok, err, n, beyond = _attempt(robot, T, q, tid, rix, tol, max_iter, ref, W)
    win = np.full(len(T), np.iinfo(np.int64).max)
    np.minimum.at(win, tid[ok], rix[ok])
    run = np.flatnonzero(rix <= win[tid])  # the attempts a solver trying in turn makes
    np.add.at(steps, tid[run], n[run])
    keep = run[beyond[run] & (rix[run] > 0)]
    err = np.where(ok, -1.0, err)  # a success beats any failure
    order = run[np.lexsort((rix[run], err[run], tid[run]))]
    t_first, i_first = np.unique(tid[order], return_index=True)
    pick = order[i_first]
    better = err[pick] < best[t_first]
    q_out[t_first[better]], best[t_first[better]] = q[pick[better]], err[pick[better]]
    won = ok[pick]
    solved[t_first[won]], starts[t_first[won]] = True, rix[pick[won]]
    left = t_first[~solved[t_first] & (starts[t_first] < restarts)]
    return (tid[keep], rix[keep], q[keep]), left


def _restart_rounds(
    robot: Robot, T: np.ndarray, index: np.ndarray, key: np.uint64, tol: float, max_iter: int,
    restarts: int, ref: np.ndarray | None, W: np.ndarray, out: _Out,
) -> None:  # fmt: skip
    """The random restarts of targets ``T (M, 4, 4)`` that q0 left unsolved (``index (M,)``:
    their global indices, ``out``: their arrays, updated in place), in rounds, then the box
    pass of those whose restarts all failed (:func:`_box_pass`), from the restarts that
    converged beyond a limit, kept only for these ``M`` targets."""
    q_out, best, steps, starts, solved = out
    left = np.arange(len(T))
    store = []
    while left.size:  # every target left has a restart to try
        k = np.clip(_CAPACITY // left.size, 1, _K_MAX)
        k = np.minimum(k, restarts - starts[left])
        tid = np.repeat(left, k)
        first = np.repeat(np.cumsum(k) - k, k)  # each target's first slot in tid
        rix = starts[tid] + 1 + np.arange(tid.size) - first
        starts[left] += k
        q = restart_q(robot, key, index[tid], rix)
        kept, left = _round(robot, T, q, tid, rix, tol, max_iter, ref, W, restarts, out)
        store.append(kept)
    cand = (np.concatenate([c[0] for c in store]), np.concatenate([c[1] for c in store]),
            np.concatenate([c[2] for c in store]))  # fmt: skip
    _box_pass(robot, T, cand, ref, W, tol, max_iter, restarts, solved, steps, best, q_out)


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
