"""Numeric inverse kinematics for any DH chain: damped Newton (Levenberg-Marquardt), batched.

The lecture ("Rückwärtskinematik Puma 560 (2)") proposes Newton's method on
``f(theta) - T = 0``. Here the residual is the 6-vector ``e = [p_T - p(q); log(R_T R(q)^T)]``
(metres, radians; both in the base frame) and each step solves
``(J^T J + lambda I) dq = J^T e`` with the geometric Jacobian ``J`` (Levenberg 1944,
Marquardt 1963); ``lambda`` shrinks after a successful step and grows after a failed one,
element by element, so singular starts such as ``q0 = 0`` on the Puma (theta5 = 0) are safe.
Joint limits: the steps themselves are unconstrained (clipping to the limit box creates
spurious local minima on its faces: measured 99.89 % instead of 99.99 % success on the Puma);
a converged solution is shifted by multiples of 2 pi into the limits and accepted only if it
then lies inside them. An attempt that has not converged after ``max_iter`` steps, whose
damping blew up (a local minimum), or whose solution lies outside the limits restarts from a
uniformly random configuration within the limits, at most ``restarts`` times. Damping is
``lambda + 0.3 E`` with ``E = |e|^2 / 2`` (after Sugihara 2011), ``lambda`` adapted per element.

**Success is verified**: ``success`` is true only where the forward kinematics of the
returned ``q`` is within ``tol`` of the target in metres (position) and in radians (rotation
angle). Nothing loops without bound: at most ``max_iter * (restarts + 1)`` steps per target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit._array import as_array
from posekit.groups import SE3
from posekit.kinematics._numeric_one import _residual as _residual_one
from posekit.kinematics._numeric_one import solve_one

if TYPE_CHECKING:
    from posekit.kinematics.dh import DHRobot

__all__ = ["NumericIKResult", "ik_numeric"]

_LAMBDA0 = 1e-6  # initial damping added to E (m^2, rad^2; the Puma's J^T J is ~0.01 .. 1)
_LAMBDA_MAX = 1e6  # damping beyond this means a local minimum: restart
_LAMBDA_MIN = 1e-12
_W_E = 0.3  # weight of E = |e|^2 / 2 in the damping (measured: fewest steps on the Puma)


@dataclass(frozen=True)
class NumericIKResult:
    """Numeric IK outcome for targets of batch shape ``(...)``.

    Attributes
    ----------
    q : (..., n) the solution, within the joint limits; on failure the best attempt, clipped
        into the limits (its errors are those of the clipped configuration).
    success : (...) FK of ``q`` is within ``tol`` of the target in m and rad.
    iterations : (...) Newton/LM steps taken, restarts included.
    restarts : (...) random restarts used.
    pos_error : (...) m, ``|p_T - p(q)|``; rot_error : (...) rad, angle of ``R_T R(q)^T``.
    reason : (...) str: ``""`` on success, ``"not_converged"`` (steps and restarts used up:
        unreachable, or outside the limits), ``"not_finite"`` (NaN in the target or q0).
    tol : float used.
    """

    q: np.ndarray
    success: np.ndarray
    iterations: np.ndarray
    restarts: np.ndarray
    pos_error: np.ndarray
    rot_error: np.ndarray
    reason: np.ndarray
    tol: float


def _target(robot: DHRobot, X: Any) -> np.ndarray:
    if isinstance(X, SE3):
        return X.as_matrix()
    return as_array(X, (4, 4), "target poses X")


def _residual(
    robot: DHRobot, q: np.ndarray, Tc: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Residual ``e (M, 6)``, Jacobian ``(M, 6, n)``, position and angle errors ``(M,)``.

    ``q (M, n)``; ``Tc (4, 3, M)``: the target's columns ``n, o, a, p``. The rotation part is
    ``log(R_T R^T)`` from ``sin(theta) u = 1/2 sum_k r_k x t_k`` and ``cos(theta) =
    (sum_k r_k . t_k - 1) / 2`` over the columns ``r_k`` of ``R`` and ``t_k`` of ``R_T``.
    """
    J, (x, y, z, p) = robot._jacobian_cf(robot._chain(q, keep=True))
    e_p = Tc[3] - p
    v = np.cross(x, Tc[0], axis=0) + np.cross(y, Tc[1], axis=0) + np.cross(z, Tc[2], axis=0)
    tr = np.sum(x * Tc[0] + y * Tc[1] + z * Tc[2], axis=0)
    s = 0.5 * np.sqrt(np.sum(v * v, axis=0))
    angle = np.arctan2(s, 0.5 * (tr - 1.0))
    k = np.where(s > 1e-300, angle / np.where(s > 1e-300, s, 1.0), 1.0)
    e = np.concatenate([e_p, 0.5 * k * v], axis=0).T
    return e, np.moveaxis(J, -1, 0), np.sqrt(np.sum(e_p * e_p, axis=0)), angle


def _wrap_into(q: np.ndarray, qlim: np.ndarray) -> np.ndarray:
    """Shift each angle by a multiple of 2 pi to its smallest value >= the low limit."""
    lo = np.where(np.isfinite(qlim[0]), qlim[0], -np.pi)
    return q - 2 * np.pi * np.floor((q - lo) / (2 * np.pi))


def _random_q(robot: DHRobot, rng: np.random.Generator, m: int) -> np.ndarray:
    return rng.uniform(robot._qlim_box[0], robot._qlim_box[1], size=(m, robot.n))


class _State:
    """Per-target arrays of the batched solver (flattened batch ``N``)."""

    def __init__(self, robot: DHRobot, T: np.ndarray, q0: np.ndarray) -> None:
        N = q0.shape[0]
        self.q = np.clip(q0, robot.qlim[0], robot.qlim[1])
        self.e, self.J, self.ep, self.er = _residual(robot, self.q, T)
        self.lam = np.full(N, _LAMBDA0)
        self.iters = np.zeros(N, dtype=np.int64)
        self.attempt_iters = np.zeros(N, dtype=np.int64)
        self.restarts = np.zeros(N, dtype=np.int64)
        self.best_q, self.best_ep, self.best_er = self.q.copy(), self.ep.copy(), self.er.copy()

    def keep_best(self, idx: np.ndarray) -> None:
        """Remember the current attempt of ``idx`` where it beats the best so far."""
        cur = self.ep[idx] ** 2 + self.er[idx] ** 2
        best = self.best_ep[idx] ** 2 + self.best_er[idx] ** 2
        i = idx[cur < best]
        self.best_q[i], self.best_ep[i], self.best_er[i] = self.q[i], self.ep[i], self.er[i]


def ik_numeric(
    robot: DHRobot,
    X: Any,
    *,
    q0: Any = None,
    tol: float = 1e-10,
    max_iter: int = 30,
    restarts: int = 50,
    rng: Any = None,
) -> NumericIKResult:
    """Solve ``fk(q) = X`` numerically for any :class:`DHRobot`, batched over targets.

    Parameters
    ----------
    robot : DHRobot
    X : SE3 or array_like (..., 4, 4)
        Target tool poses in the robot's reference frame.
    q0 : array_like (..., n), optional
        Start configuration(s), broadcast against the targets; default zeros.
    tol : float
        Success threshold, metres for position and radians for the rotation angle.
    max_iter : int
        Steps per attempt; restarts : int, random restarts per target after the first attempt.
    rng : numpy Generator, int or None
        Source of the restart configurations (``np.random.default_rng(rng)``).

    Returns
    -------
    NumericIKResult
    """
    T = _target(robot, X)
    q_start = np.zeros(robot.n) if q0 is None else robot._q(q0)
    if T.ndim == 2 and q_start.ndim == 1:
        return _one(robot, T, q_start, tol, max_iter, restarts, rng)
    shape = np.broadcast_shapes(T.shape[:-2], q_start.shape[:-1])
    T = np.broadcast_to(T, (*shape, 4, 4)).reshape(-1, 4, 4)
    q_start = np.broadcast_to(q_start, (*shape, robot.n)).reshape(-1, robot.n)
    finite = np.all(np.isfinite(T), axis=(-2, -1)) & np.all(np.isfinite(q_start), axis=-1)
    T = np.where(finite[:, None, None], T, np.eye(4))
    T = np.ascontiguousarray(np.moveaxis(T[:, :3, :], 0, -1).transpose(1, 0, 2))  # (4, 3, N)
    q_start = np.where(finite[:, None], q_start, 0.0)
    gen = np.random.default_rng(rng)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        st = _State(robot, T, q_start)
        active = np.flatnonzero(finite & ~((st.ep <= tol) & (st.er <= tol)))
        budget = max_iter * (restarts + 1)
        while active.size:
            active = _step(robot, T, st, active, tol, max_iter, restarts, budget, gen)
        solved = finite & (st.ep <= tol) & (st.er <= tol)
        st.keep_best(np.flatnonzero(~solved))
        q = np.where(solved[:, None], st.q, st.best_q)
        q = np.clip(_wrap_into(q, robot.qlim), robot.qlim[0], robot.qlim[1])
        _, _, ep, er = _residual(robot, q, T)  # verify what is returned
    success = finite & (ep <= tol) & (er <= tol)
    reason = np.where(success, "", np.where(finite, "not_converged", "not_finite"))
    nan = np.where(finite, 0.0, np.nan)
    return NumericIKResult(
        q=(q + nan[:, None]).reshape((*shape, robot.n)),
        success=success.reshape(shape),
        iterations=st.iters.reshape(shape),
        restarts=st.restarts.reshape(shape),
        pos_error=(ep + nan).reshape(shape),
        rot_error=(er + nan).reshape(shape),
        reason=reason.astype("<U13").reshape(shape),
        tol=float(tol),
    )


def _one(
    robot: DHRobot, T: np.ndarray, q0: np.ndarray, tol: float, max_iter: int, restarts: int,
    rng: Any,
) -> NumericIKResult:  # fmt: skip
    """One target through the plain-float solver (same algorithm, ~10x less overhead)."""
    Tc = [tuple(c) for c in T[:3, :].T.tolist()]
    finite = all(math.isfinite(v) for c in Tc for v in c) and all(math.isfinite(v) for v in q0)
    q, it, rs = [math.nan] * robot.n, 0, 0
    ep = er = math.nan
    if finite:
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            q, _, it, rs = solve_one(
                robot,
                Tc,
                q0.tolist(),
                tol,
                max_iter,
                restarts,
                rng,
                _LAMBDA0,
                _LAMBDA_MIN,
                _LAMBDA_MAX,
                _W_E,
            )
        q = [min(max(v, lo), hi) for v, lo, hi in zip(q, robot._lo, robot._hi, strict=True)]
        _, _, ep, er = _residual_one(robot, q, Tc)  # verify what is returned
    ok = ep <= tol and er <= tol
    reason = "" if ok else "not_converged" if finite else "not_finite"
    return NumericIKResult(
        q=np.array(q), success=np.array(ok), iterations=np.array(it), restarts=np.array(rs),
        pos_error=np.array(ep), rot_error=np.array(er), reason=np.array(reason, dtype="<U13"),
        tol=float(tol),
    )  # fmt: skip


def _step(
    robot: DHRobot,
    T: np.ndarray,
    st: _State,
    idx: np.ndarray,
    tol: float,
    max_iter: int,
    restarts: int,
    budget: int,
    gen: np.random.Generator,
) -> np.ndarray:
    """One LM step for the targets ``idx``; returns the indices still active."""
    J, e, lam = st.J[idx], st.e[idx], st.lam[idx]
    Jt = np.swapaxes(J, -1, -2)
    damp = lam + _W_E * 0.5 * np.sum(e * e, axis=-1)  # Sugihara (2011): lambda + w E
    A = Jt @ J + damp[:, None, None] * np.eye(robot.n)
    dq = np.linalg.solve(A, (Jt @ e[:, :, None]))[..., 0]
    q_new = st.q[idx] + dq
    e_new, J_new, ep_new, er_new = _residual(robot, q_new, T[:, :, idx])
    better = np.sum(e_new * e_new, axis=-1) < np.sum(e * e, axis=-1)
    acc = idx[better]
    st.q[acc], st.e[acc], st.J[acc] = q_new[better], e_new[better], J_new[better]
    st.ep[acc], st.er[acc] = ep_new[better], er_new[better]
    st.lam[idx] = np.where(better, np.maximum(lam * 0.1, _LAMBDA_MIN), lam * 10.0)
    st.iters[idx] += 1
    st.attempt_iters[idx] += 1
    done = (st.ep[idx] <= tol) & (st.er[idx] <= tol)
    w = _wrap_into(st.q[idx], robot.qlim)
    legal = np.all((w >= robot.qlim[0]) & (w <= robot.qlim[1]), axis=-1)
    st.q[idx[done & legal]] = w[done & legal]
    st.attempt_iters[idx[done & ~legal]] = max_iter  # a solution, but outside the limits
    done &= legal
    stuck = ~done & ((st.attempt_iters[idx] >= max_iter) | (st.lam[idx] > _LAMBDA_MAX))
    retry = idx[stuck & (st.restarts[idx] < restarts) & (st.iters[idx] < budget)]
    if retry.size:
        st.keep_best(retry)
        q_r = _random_q(robot, gen, retry.size)
        e_r, J_r, ep_r, er_r = _residual(robot, q_r, T[:, :, retry])
        st.q[retry], st.e[retry], st.J[retry], st.ep[retry], st.er[retry] = (
            q_r,
            e_r,
            J_r,
            ep_r,
            er_r,
        )
        st.lam[retry], st.attempt_iters[retry] = _LAMBDA0, 0
        st.restarts[retry] += 1
    keep = ~done & (~stuck | np.isin(idx, retry)) & (st.iters[idx] < budget)
    return idx[keep]
