"""Numeric IK, numpy path: attempts in rounds, q0 first, then random restarts.

A round gives each unsolved target ``k`` parallel random starts, ``k`` growing as fewer targets
remain (``_CAPACITY`` candidates per round, at most ``_K_MAX`` each); one target runs its
restarts one at a time (:func:`posekit.kinematics._numeric_lm._solve_one`). The restart
configurations are a function of (target, restart number) only
(:mod:`posekit.kinematics._numeric_seeds`), so the rounds return what trying the restarts in
turn returns, and so does any grouping of the targets: q0 and the last resort go ``_CHUNK``
targets at a time, the restarts :func:`flight_size` targets at a time, so the memory beyond
the inputs and results is bounded whatever the batch (:func:`_restart_rounds`).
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
#: Targets per call of q0's attempt and of the last resort: a round holds at most ``_CHUNK``
#: rows (or ``_CAPACITY`` candidates); ``_STORE``: see :func:`flight_size`.
_CHUNK, _STORE = 8192, 2**18

#: The per-target arrays of a solve: ``q``, best squared error, steps, starts, solved.
_Out = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def flight_size(restarts: int) -> int:
    """Targets in their restart rounds at once (the others wait): ``_CHUNK``, or ``_STORE //
    restarts`` where that is smaller, at least ``_CAPACITY // _K_MAX`` (128: the rounds stay
    full). The restarts that converged beyond a limit, kept for the box pass (``n`` floats
    and two int64 each), then number at most ``2 flight_size(restarts) restarts`` (+ one
    round's): ``max(2 _STORE, 256 restarts)``. Before, the whole batch kept them to its end:
    ~0.4 GB for 1e5 targets reachable only beyond the limits (1e5 x 50 x 72 bytes)."""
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
    them in turn gives (the compiled path and one target), continued by the box pass
    (:func:`_box_pass`) and the last resort (:func:`~posekit.kinematics._numeric_lm._patient`).
    q0 and the last resort go ``_CHUNK`` targets at a time, the restarts in
    :func:`_restart_rounds`. Returns ``q``, steps, starts used.
    """
    N = q0.shape[0]
    out = (q0.copy(), np.full(N, np.inf), np.zeros(N, np.int64), np.zeros(N, np.int64), ~live)
    q_out, best, steps, starts, solved = out
    tid = np.flatnonzero(live)
    waiting = [tid[:0]]
    for a in range(0, tid.size, _CHUNK):  # q0 (restart 0: nothing kept for the box pass)
        t = tid[a : a + _CHUNK]
        rix = np.zeros(t.size, dtype=np.int64)
        waiting.append(_round(robot, T, q0[t], t, rix, tol, max_iter, ref, W, restarts, out)[1])
    queue = np.concatenate(waiting)
    if queue.size:
        key = restart_key(rng)
        _restart_rounds(robot, T, queue, key, offset, tol, max_iter, restarts, ref, W, out)
    rest = np.flatnonzero(live & ~solved & (best <= _PATIENT_NEAR))  # the last resort
    for a in range(0, rest.size, _CHUNK):
        t = rest[a : a + _CHUNK]
        r = None if ref is None else ref[t]
        budget = patient_budget(max_iter, restarts, steps[t])
        c, ok, err, n = _patient(robot, T[t], q_out[t], r, W, tol, max_iter, budget)
        take = ok | (err < best[t])
        q_out[t[take]], steps[t] = c[take], steps[t] + n
    return q_out, steps, starts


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
    robot: Robot, T: np.ndarray, queue: np.ndarray, key: np.uint64, offset: int | np.ndarray,
    tol: float, max_iter: int, restarts: int, ref: np.ndarray | None, W: np.ndarray, out: _Out,
) -> None:  # fmt: skip
    """The random restarts of the targets ``queue`` (q0 left them unsolved), in rounds of at
    most :func:`flight_size` targets, a target leaving (solved, or out of restarts) making
    room for the next: so ``k`` is 1 wherever a full batch's would be. The restarts that
    converged beyond a limit are kept until they pass ``2 flight_size restarts`` or the
    rounds end; then the targets out of restarts take the box pass (:func:`_box_pass`), the
    solved ones' are dropped, the others' kept. ``out`` is updated in place."""
    starts = out[3]
    size = flight_size(restarts)
    flight, stored = queue[:0], 0
    store: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    while flight.size or queue.size:
        room = size - flight.size
        flight, queue = np.concatenate([flight, queue[:room]]), queue[room:]
        k = np.clip(_CAPACITY // flight.size, 1, _K_MAX)
        k = np.minimum(k, restarts - starts[flight])  # every target in flight has one left
        tid = np.repeat(flight, k)
        first = np.repeat(np.cumsum(k) - k, k)  # each target's first slot in tid
        rix = starts[tid] + 1 + np.arange(tid.size) - first
        starts[flight] += k
        index = offset + tid if isinstance(offset, int) else offset[tid]
        q = restart_q(robot, key, index, rix)
        kept, flight = _round(robot, T, q, tid, rix, tol, max_iter, ref, W, restarts, out)
        store.append(kept)
        stored += kept[0].size
        if stored >= 2 * size * restarts or not (flight.size or queue.size):
            store, stored = _box_due(robot, T, store, flight, ref, W, tol, max_iter, restarts,
                                     out)  # fmt: skip


def _box_due(
    robot: Robot, T: np.ndarray, store: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
    flight: np.ndarray, ref: np.ndarray | None, W: np.ndarray, tol: float, max_iter: int,
    restarts: int, out: _Out,
) -> tuple[list[tuple[np.ndarray, np.ndarray, np.ndarray]], int]:  # fmt: skip
    """The box pass (:func:`_box_pass`) of the targets in ``store`` (restarts converged beyond
    a limit: target, restart number, ``q``) that left their rounds (out of restarts, or
    solved: skipped); returns the store of those still in ``flight`` and its size. Part by
    part, so that the store is copied once at most."""
    q_out, best, steps, _, solved = out
    keep, done = [], []
    while store:
        t_c, r_c, q_c = store.pop()
        wait = np.isin(t_c, flight)  # still in their rounds
        keep.append((t_c[wait], r_c[wait], q_c[wait]))
        done.append((t_c[~wait], r_c[~wait], q_c[~wait]))
    cand = (np.concatenate([d[0] for d in done]), np.concatenate([d[1] for d in done]),
            np.concatenate([d[2] for d in done]))  # fmt: skip
    del done
    _box_pass(robot, T, cand, ref, W, tol, max_iter, restarts, solved, steps, best, q_out)
    keep = [k for k in keep if k[0].size]
    return keep, sum(k[0].size for k in keep)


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
