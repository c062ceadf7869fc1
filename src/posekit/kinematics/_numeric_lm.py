"""Numeric IK: the damped Levenberg-Marquardt attempt (numpy batch and one target).

Each step solves ``(J^T W^2 J + lambda' I) dq = J^T W^2 e`` with the ``base_aligned``
Jacobian (Levenberg 1944, Marquardt 1963); ``lambda' = lambda + 0.3 E``, ``E = |W e|^2 / 2``
(after Sugihara 2011), ``lambda`` shrinking after a successful step and growing after a failed
one, per candidate. A converged attempt is wrapped by 2 pi into the limits (nearest ``ref``)
and clipped into them, and succeeds only if it then still meets ``tol`` (:func:`_accepted`).
:mod:`posekit._fast._chain` compiles the same rules (``_attempt`` there).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.kinematics._chain_limits import LIMIT_TOL, wrap_to_limits
from posekit.kinematics._numeric_residual import _residual, _residual_one
from posekit.kinematics._numeric_seeds import restart_key, restart_q

if TYPE_CHECKING:
    from posekit.kinematics.chain import Robot

_LAMBDA0 = 1e-6  # initial damping added to E (m^2, rad^2; a Puma's J^T J is ~0.01 .. 1)
_LAMBDA_MAX = 1e6  # damping beyond this means a local minimum: restart
_LAMBDA_MIN = 1e-12
_W_E = 0.3  # weight of E in the damping (measured: fewest steps on the Puma)
_POLISH_RATE = 0.25  # _accepted goes on while each step at least halves the error
#: The last resort of a target whose attempts all failed (:func:`_patient`): at most
#: ``_PATIENT * max_iter`` more steps from the best of them, the damping halved after a
#: successful step and doubled after a failed one, 4x after two in a row, ... (Nielsen 1999).
#: The attempts' x0.1 / x10 pins the damping to a decade: in a near-singular valley every
#: other step is rejected and the accepted ones are damped up to 10x too much (the error
#: falls ~1e-3 of itself per step on iCub's shoulder-to-hand chain; 14 of 2,000 targets failed).
_PATIENT = 10
_PATIENT_RATE = 2.0
#: ... and only where the best attempt came this near (``ep**2 + er**2``, m^2 + rad^2: 1e-4 m
#: or rad): a near-singular solution's attempts end within ~1e-5 of it; an unreachable
#: target's, centimetres away or more, never pay for it.
_PATIENT_NEAR = 1e-8


def _attempt(
    robot: Robot, T: np.ndarray, q: np.ndarray, tid: np.ndarray, rix: np.ndarray, tol: float,
    max_iter: int, ref: np.ndarray | None, W: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """At most ``max_iter`` LM steps for candidates ``q (M, n)`` aiming at targets ``tid``,
    ``rix (M,)`` their restart numbers (0: ``q0``).

    A candidate stops when it converges (then :func:`_accepted`: wrapped into the limits
    nearest ``ref[tid]`` and clipped, ``ok`` if still within ``tol``), when its damping blows
    up, or when a sibling candidate of the same target with a lower restart number has
    succeeded (a sequential solver, trying the restarts in turn, would never have run it).
    Returns ``q``, ``ok (M,)``, squared error, steps taken (polishing at a limit included),
    ``beyond (M,)``: converged beyond the limits (``q`` then the converged iterate, unclipped:
    :mod:`._numeric_box` may go on from it).
    """
    q = q.copy()
    e, J, ep, er = _residual(robot, q, T[tid], W)
    lam = np.full(len(q), _LAMBDA0)
    ok, beyond = np.zeros(len(q), dtype=bool), np.zeros(len(q), dtype=bool)
    steps = np.zeros(len(q), dtype=np.int64)
    won_at = np.full(len(T), np.iinfo(np.int64).max)  # lowest restart number solved
    idx = np.arange(len(q))
    eye = np.eye(robot.n)
    for it in range(max_iter + 1):
        conv = (ep[idx] <= tol) & (er[idx] <= tol)
        c_idx = idx[conv]
        if c_idx.size:
            c, legal, polish = _accepted(robot, q[c_idx], None if ref is None else ref[tid[c_idx]],
                                         T[tid[c_idx]], W, tol, max_iter)  # fmt: skip
            steps[c_idx] += polish
            good = c_idx[legal]
            q[good], ok[good], beyond[c_idx[~legal]] = c[legal], True, True
            np.minimum.at(won_at, tid[good], rix[good])
        idx = idx[~conv & (lam[idx] <= _LAMBDA_MAX) & (rix[idx] < won_at[tid[idx]])]
        if not idx.size or it == max_iter:
            break
        Jt = np.swapaxes(J[idx], -1, -2)
        damp = lam[idx] + _W_E * 0.5 * np.sum(e[idx] ** 2, axis=-1)
        A = Jt @ J[idx] + damp[:, None, None] * eye
        q_new = q[idx] + np.linalg.solve(A, Jt @ e[idx, :, None])[..., 0]
        e_n, J_n, ep_n, er_n = _residual(robot, q_new, T[tid[idx]], W)
        better = np.sum(e_n * e_n, axis=-1) < np.sum(e[idx] ** 2, axis=-1)
        acc = idx[better]
        q[acc], e[acc], J[acc], ep[acc], er[acc] = (
            q_new[better], e_n[better], J_n[better], ep_n[better], er_n[better]
        )  # fmt: skip
        lam[idx] = np.where(better, np.maximum(lam[idx] * 0.1, _LAMBDA_MIN), lam[idx] * 10.0)
        steps[idx] += 1
    return q, ok, ep * ep + er * er, steps, beyond


def _accepted(
    robot: Robot, q: np.ndarray, ref: np.ndarray | None, T: np.ndarray, W: np.ndarray,
    tol: float, max_iter: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Converged ``q (M, n)``: wrapped by 2 pi into the limits (``LIMIT_TOL``) nearest ``ref``
    and clipped into them; returns it, whether it meets ``tol`` and the polishing steps taken.

    Where the clip moved a joint (a solution at a limit converges up to ~1e-9 rad past it, the
    other joints compensating; a redundant arm's converges anywhere on its self-motion), the
    clipped joints stay at their limits while at most ``max_iter`` more damped steps
    (``lambda0``, clipped) move the others, each checked by FK, as long as each at least
    halves the error (``_POLISH_RATE`` of the squared error; a 6-joint arm whose solution lies
    elsewhere stops after a step or two): the solution at the limit, or on the self-motion
    inside the limits, is accepted instead of costing a restart."""
    w = wrap_to_limits(q, robot.qlim, robot.revolute, ref, LIMIT_TOL)
    c = np.clip(w, robot.qlim[0], robot.qlim[1])
    free = c == w
    ok = np.all(free, axis=-1)
    steps = np.zeros(len(q), dtype=np.int64)
    m = np.flatnonzero(~ok)
    eye = np.eye(robot.n)
    last = np.full(len(q), np.inf)  # the previous check's squared error
    for it in range(max_iter + 1):
        if not m.size:
            break
        e, J, ep, er = _residual(robot, c[m], T[m], W)
        good = (ep <= tol) & (er <= tol)
        ok[m[good]] = True
        err = ep * ep + er * er
        on = ~good & (err < _POLISH_RATE * last[m])  # still converging (NaN: not)
        last[m] = err
        m, e, J = m[on], e[on], J[on] * free[m[on], None, :]
        if it == max_iter or not m.size:
            break
        Jt = np.swapaxes(J, -1, -2)
        step = np.linalg.solve(Jt @ J + _LAMBDA0 * eye, Jt @ e[..., None])[..., 0]
        c[m] = np.clip(c[m] + step, robot.qlim[0], robot.qlim[1])
        steps[m] += 1
    return c, ok, steps


def patient_budget(max_iter: int, restarts: int, steps: Any) -> Any:
    """Steps of the last resort after ``steps`` (a target's steps so far): ``_PATIENT *
    max_iter``, within the bound of every target's work, ``2 * max_iter * (restarts + 1)``."""
    return np.minimum(_PATIENT * max_iter, 2 * max_iter * (restarts + 1) - steps)


def _patient(
    robot: Robot, T: np.ndarray, q: np.ndarray, ref: np.ndarray | None, W: np.ndarray,
    tol: float, max_iter: int, budget: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The last resort for targets ``T (M, 4, 4)`` whose attempts all failed: the best of
    them, ``q (M, n)``, goes on.

    A near-singular solution (Jacobian condition 1e4-1e6) lies in a narrow valley that the
    attempts' x0.1 / x10 damping creeps along: they all end at ``max_iter`` short of ``tol``.
    Here at most ``budget (M,)`` (:func:`patient_budget`) more steps go on, the damping halved
    after a successful step and multiplied by ``nu`` after a failed one (``nu`` starts at
    ``_PATIENT_RATE`` and doubles with each failure in a row: a local minimum ends in ~9
    steps); a converged one is accepted as an attempt's (:func:`_accepted`). A start that
    meets ``tol`` already (an attempt converged beyond the limits) is left as it is. Returns ``q``,
    ``ok``, squared error and steps (the compiled ``_chain._attempt`` takes the same damping
    as arguments)."""
    q = q.copy()
    e, J, ep, er = _residual(robot, q, T, W)
    lam, nu = np.full(len(q), _LAMBDA0), np.full(len(q), _PATIENT_RATE)
    ok = np.zeros(len(q), dtype=bool)
    # A best attempt that met tol converged beyond the limits: its polish (the same q, the
    # same rules) failed already (it cost up to max_iter steps, past the bound).
    done = (ep <= tol) & (er <= tol)
    steps = np.zeros(len(q), dtype=np.int64)
    eye = np.eye(robot.n)
    while True:
        c_idx = np.flatnonzero(~done & (ep <= tol) & (er <= tol))
        if c_idx.size:
            r = None if ref is None else ref[c_idx]
            c, legal, polish = _accepted(robot, q[c_idx], r, T[c_idx], W, tol, max_iter)
            steps[c_idx] += polish
            q[c_idx[legal]], ok[c_idx[legal]], done[c_idx] = c[legal], True, True
        idx = np.flatnonzero(~done & (lam <= _LAMBDA_MAX) & (steps < budget))
        if not idx.size:
            break
        Jt = np.swapaxes(J[idx], -1, -2)
        damp = lam[idx] + _W_E * 0.5 * np.sum(e[idx] ** 2, axis=-1)
        A = Jt @ J[idx] + damp[:, None, None] * eye
        q_new = q[idx] + np.linalg.solve(A, Jt @ e[idx, :, None])[..., 0]
        e_n, J_n, ep_n, er_n = _residual(robot, q_new, T[idx], W)
        better = np.sum(e_n * e_n, axis=-1) < np.sum(e[idx] ** 2, axis=-1)
        acc = idx[better]
        q[acc], e[acc], J[acc], ep[acc], er[acc] = (
            q_new[better], e_n[better], J_n[better], ep_n[better], er_n[better]
        )  # fmt: skip
        lam[idx] = np.where(better, np.maximum(lam[idx] / _PATIENT_RATE, _LAMBDA_MIN),
                            lam[idx] * nu[idx])  # fmt: skip
        nu[idx] = np.where(better, _PATIENT_RATE, nu[idx] * 2.0)
        steps[idx] += 1
    return q, ok, ep * ep + er * er, steps


#: A target whose attempts all failed, some converged beyond the limits, tries those in turn
#: with the projected LM of the limit box (:func:`_projected`), at most ``_BOX * max_iter``
#: steps each, in the steps its attempts left of ``max_iter (restarts + 1)`` (then the last
#: resort, :func:`_patient`). Measured on Panda targets at the limit box's corners (16 of
#: 300 failed): 2 max_iter each, within ``2 max_iter (restarts + 1)``, solves 12, but a
#: failing Puma target then took 1,701 steps instead of 1,494; max_iter each, in what the
#: attempts left, solves 6 and the redundant arms' targets all the same.
_BOX = 1
#: ... each accepted step lowering the squared error by this fraction at least: on a face of
#: the box, stuck, the steps gain ~1e-16 of it, where accepting follows the rounding (the
#: compiled and numpy paths then ended after different steps).
_BOX_GAIN = 1e-6


def _projected(
    robot: Robot, c: np.ndarray, T: np.ndarray, W: np.ndarray, tol: float, budget: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Projected LM in the limit box from ``c (M, n)`` (in the box) toward ``T (M, 4, 4)``, at
    most ``budget (M,)`` steps: a joint at a limit whose gradient ``J^T W^2 e`` points out of
    the box is held there, each step is clipped into the box, the damping Nielsen's (as
    :func:`_patient`). Only for attempts that converged beyond the limits, on a target whose
    attempts all failed: clipping every step makes minima on the box's faces, so the attempts
    stay unconstrained. Returns ``c``, ``ok`` (met ``tol``), steps (the compiled
    ``_chain._projected``: the same rules)."""
    lo, hi = robot.qlim
    c = c.copy()
    e, J, ep, er = _residual(robot, c, T, W)
    lam, nu = np.full(len(c), _LAMBDA0), np.full(len(c), _PATIENT_RATE)
    ok = (ep <= tol) & (er <= tol)
    steps = np.zeros(len(c), dtype=np.int64)
    eye = np.eye(robot.n)
    while True:
        idx = np.flatnonzero(~ok & (lam <= _LAMBDA_MAX) & (steps < budget))
        if not idx.size:
            return c, ok, steps
        Ji, ei, ci = J[idx], e[idx], c[idx]
        g = np.sum(Ji * ei[:, :, None], axis=1)  # J^T e, summed as the compiled loop
        hold = ((ci <= lo) & (g < 0.0)) | ((ci >= hi) & (g > 0.0))
        Ji = Ji * ~hold[:, None, :]
        Jt = np.swapaxes(Ji, -1, -2)
        E2 = np.sum(ei**2, axis=-1)
        A = Jt @ Ji + (lam[idx] + _W_E * 0.5 * E2)[:, None, None] * eye
        c_new = np.clip(ci + np.linalg.solve(A, Jt @ ei[:, :, None])[..., 0], lo, hi)
        e_n, J_n, ep_n, er_n = _residual(robot, c_new, T[idx], W)
        better = np.sum(e_n * e_n, axis=-1) < (1.0 - _BOX_GAIN) * E2
        acc = idx[better]
        c[acc], e[acc], J[acc], ep[acc], er[acc] = (
            c_new[better], e_n[better], J_n[better], ep_n[better], er_n[better]
        )  # fmt: skip
        ok[acc] = (ep[acc] <= tol) & (er[acc] <= tol)
        lam[idx] = np.where(better, np.maximum(lam[idx] / _PATIENT_RATE, _LAMBDA_MIN),
                            lam[idx] * nu[idx])  # fmt: skip
        nu[idx] = np.where(better, _PATIENT_RATE, nu[idx] * 2.0)
        steps[idx] += 1


def box_start(robot: Robot, q: np.ndarray, ref: np.ndarray | None) -> np.ndarray:
    """Converged ``q (M, n)`` beyond the limits: wrapped nearest ``ref`` and clipped (as
    :func:`_accepted`), :func:`_projected`'s start."""
    w = wrap_to_limits(q, robot.qlim, robot.revolute, ref, LIMIT_TOL)
    return np.clip(w, robot.qlim[0], robot.qlim[1])


def _solve_one(
    robot: Robot, T: np.ndarray, q0: np.ndarray, tol: float, max_iter: int, restarts: int,
    rng: Any, ref: np.ndarray | None, W: np.ndarray, first: int = 0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The batch solver's rules for ONE target: the same steps, damping, acceptance
    (:func:`_accepted`) and limit rules, restarts one at a time (a single start usually
    suffices: no parallel siblings to pay for), in Python floats and the chain's plain-float
    kernel (:func:`~posekit.kinematics._numeric_residual._residual_one`): ~5x faster than a
    batch of one, and equal to its row to rounding, not bit for bit. Restart ``r`` starts from
    ``restart_q(robot, key, first, r)`` (target index ``first``), the key made from ``rng`` at
    the first restart (entropy costs ~20 us)."""
    key: np.uint64 | None = None
    T1, t1 = T[None], np.array([first], dtype=np.int64)  # t1: the global target index
    r1 = None if ref is None else ref[None]
    q = q0
    e, J, ep, er = _residual_one(robot, q, T, W)
    best, best_err = q, np.inf
    lam, att, steps, starts = _LAMBDA0, 0, 0, 0
    beyond: list[np.ndarray] = []  # restarts converged beyond the limits
    eye = np.eye(robot.n)
    while True:
        if ep <= tol and er <= tol:
            c, ok, polish = _accepted(robot, q[None], r1, T1, W, tol, max_iter)
            steps += int(polish[0])
            if ok[0]:
                return c, np.array([steps]), np.array([starts])
            att = max_iter  # no solution within the limits here: restart
            if starts:  # a restart's, for the box pass (the batch keeps r >= 1 only)
                beyond.append(q)
        if att >= max_iter or lam > _LAMBDA_MAX:
            if ep * ep + er * er < best_err:
                best, best_err = q, ep * ep + er * er
            if starts >= restarts and beyond:  # the box pass, restarts in turn
                q_box, steps = _box_one(robot, T1, beyond, r1, W, tol, max_iter, restarts, steps)
                beyond = []
                if q_box is not None:
                    return q_box, np.array([steps]), np.array([starts])
            if starts >= restarts and best_err > _PATIENT_NEAR:
                return best[None], np.array([steps]), np.array([starts])
            if starts >= restarts:  # the last resort, from the best attempt
                budget = patient_budget(max_iter, restarts, np.array([steps]))
                c, ok, err, more = _patient(robot, T1, best[None], r1, W, tol, max_iter, budget)
                q_end = c if ok[0] or err[0] < best_err else best[None]
                return q_end, np.array([steps + int(more[0])]), np.array([starts])
            key = restart_key(rng) if key is None else key
            lam, att, starts = _LAMBDA0, 0, starts + 1
            q = restart_q(robot, key, t1, np.array([starts]))[0]
            e, J, ep, er = _residual_one(robot, q, T, W)
            continue
        E2 = float(e @ e)
        A = J.T @ J + (lam + _W_E * 0.5 * E2) * eye
        q_new = q + np.linalg.solve(A, J.T @ e)
        e_n, J_n, ep_n, er_n = _residual_one(robot, q_new, T, W)
        if float(e_n @ e_n) < E2:
            q, e, J, ep, er, lam = q_new, e_n, J_n, ep_n, er_n, max(lam * 0.1, _LAMBDA_MIN)
        else:
            lam *= 10.0
        steps, att = steps + 1, att + 1


def _box_one(
    robot: Robot, T1: np.ndarray, beyond: list[np.ndarray], r1: np.ndarray | None,
    W: np.ndarray, tol: float, max_iter: int, restarts: int, steps: int,
) -> tuple[np.ndarray | None, int]:  # fmt: skip
    """One target's box pass: :func:`_projected` from each of ``beyond`` in turn, while the
    steps stay within ``max_iter (restarts + 1)``; returns the solution (or None) and the
    steps."""
    for q in beyond:
        budget = min(_BOX * max_iter, max_iter * (restarts + 1) - steps)
        if budget <= 0:
            break
        c, ok, more = _projected(robot, box_start(robot, q[None], r1), T1, W, tol,
                                 np.array([budget]))  # fmt: skip
        steps += int(more[0])
        if ok[0]:
            return c, steps
    return None, steps
