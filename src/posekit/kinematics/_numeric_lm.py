"""Numeric IK: the damped Levenberg-Marquardt attempt (numpy batch and one target).

Each step solves ``(J^T W^2 J + lambda' I) dq = J^T W^2 e`` with the ``base_aligned``
Jacobian (Levenberg 1944, Marquardt 1963); ``lambda' = lambda + 0.3 E``, ``E = |W e|^2 / 2``
(after Sugihara 2011), ``lambda`` shrinking after a successful step and growing after a failed
one, per candidate. A converged attempt is wrapped by 2 pi into the limits (nearest ``ref``)
and succeeds only if it then lies inside them. :mod:`posekit._fast._chain` compiles the same
rules (``_attempt`` there).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.kinematics._numeric_residual import _residual
from posekit.kinematics._numeric_seeds import restart_key, restart_q

if TYPE_CHECKING:
    from posekit.kinematics.chain import Robot

_LAMBDA0 = 1e-6  # initial damping added to E (m^2, rad^2; a Puma's J^T J is ~0.01 .. 1)
_LAMBDA_MAX = 1e6  # damping beyond this means a local minimum: restart
_LAMBDA_MIN = 1e-12
_W_E = 0.3  # weight of E in the damping (measured: fewest steps on the Puma)


def _attempt(
    robot: Robot, T: np.ndarray, q: np.ndarray, tid: np.ndarray, rix: np.ndarray, tol: float,
    max_iter: int, ref: np.ndarray | None, W: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """At most ``max_iter`` LM steps for candidates ``q (M, n)`` aiming at targets ``tid``,
    ``rix (M,)`` their restart numbers (0: ``q0``).

    A candidate stops when it converges (then wrapped into the limits nearest ``ref[tid]``;
    ``ok`` if that is legal), when its damping blows up, or when a sibling candidate of the
    same target with a lower restart number has succeeded (a sequential solver, trying the
    restarts in turn, would never have run it). Returns ``q``, ``ok (M,)``, squared error,
    steps taken.
    """
    q = q.copy()
    e, J, ep, er = _residual(robot, q, T[tid], W)
    lam = np.full(len(q), _LAMBDA0)
    ok = np.zeros(len(q), dtype=bool)
    steps = np.zeros(len(q), dtype=np.int64)
    won_at = np.full(len(T), np.iinfo(np.int64).max)  # lowest restart number solved
    idx = np.arange(len(q))
    eye = np.eye(robot.n)
    for it in range(max_iter + 1):
        conv = (ep[idx] <= tol) & (er[idx] <= tol)
        c_idx = idx[conv]
        if c_idx.size:
            w = robot.wrap(q[c_idx], ref=None if ref is None else ref[tid[c_idx]])
            legal = robot.within_limits(w)
            good = c_idx[legal]
            q[good], ok[good] = w[legal], True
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
    return q, ok, ep * ep + er * er, steps


def _solve_one(
    robot: Robot, T: np.ndarray, q0: np.ndarray, tol: float, max_iter: int, restarts: int,
    rng: Any, ref: np.ndarray | None, W: np.ndarray, first: int = 0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The batch solver's rules for ONE target: the same steps, damping, acceptance and limit
    rules, restarts one at a time (a single start usually suffices: no parallel siblings to
    pay for); one configuration runs the chain's plain-float kernel. Restart ``r`` starts
    from ``restart_q(robot, key, first, r)`` (target index ``first``), the key made from ``rng`` at the
    first restart (entropy costs ~20 us)."""
    key: np.uint64 | None = None
    T1, t1 = T[None], np.array([first], dtype=np.int64)  # t1: the global target index
    q = q0
    e, J, ep, er = (v[0] for v in _residual(robot, q[None], T1, W))
    best, best_err = q, np.inf
    lam, att, steps, starts = _LAMBDA0, 0, 0, 0
    eye = np.eye(robot.n)
    while True:
        if ep <= tol and er <= tol:
            w = robot.wrap(q, ref=ref)
            if robot.within_limits(w):
                return w[None], np.array([steps]), np.array([starts])
            att = max_iter  # a solution outside the limits: restart
        if att >= max_iter or lam > _LAMBDA_MAX:
            if ep * ep + er * er < best_err:
                best, best_err = q, ep * ep + er * er
            if starts >= restarts:
                return best[None], np.array([steps]), np.array([starts])
            key = restart_key(rng) if key is None else key
            lam, att, starts = _LAMBDA0, 0, starts + 1
            q = restart_q(robot, key, t1, np.array([starts]))[0]
            e, J, ep, er = (v[0] for v in _residual(robot, q[None], T1, W))
            continue
        E2 = float(e @ e)
        A = J.T @ J + (lam + _W_E * 0.5 * E2) * eye
        q_new = q + np.linalg.solve(A, J.T @ e)
        e_n, J_n, ep_n, er_n = (v[0] for v in _residual(robot, q_new[None], T1, W))
        if float(e_n @ e_n) < E2:
            q, e, J, ep, er, lam = q_new, e_n, J_n, ep_n, er_n, max(lam * 0.1, _LAMBDA_MIN)
        else:
            lam *= 10.0
        steps, att = steps + 1, att + 1
