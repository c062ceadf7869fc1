"""Numeric IK: the finish of a solve (wrap, clip, ``q_ref``, verification) and the result.

After either solver the configurations are wrapped by 2 pi into the limits nearest ``ref`` and
clipped; with ``q_ref`` a solved configuration moves inside the task's null space toward it
(:func:`_toward`); the returned ``q`` is verified by FK, and success means its masked errors
are within ``tol``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.kinematics._chain_limits import LIMIT_TOL, wrap_to_limits
from posekit.kinematics._numeric_residual import _residual
from posekit.kinematics.results import _REASON, NumericIKResult, unbatch

if TYPE_CHECKING:
    from posekit.kinematics.chain import Robot


def _toward(
    robot: Robot, T: np.ndarray, q: np.ndarray, q_ref: np.ndarray, W: np.ndarray, tol: float,
    rounds: int = 12,
) -> np.ndarray:  # fmt: skip
    """Move solved configurations toward ``q_ref`` inside the task's null space.

    Each round tries ``q + alpha N (q_ref - q)`` with ``N = I - J^+ J`` (the joint motions that
    leave the weighted task unchanged to first order; Liegeois 1977), pulls it back onto the
    task with three Gauss-Newton steps ``J^+ e``, and keeps it only if it is still verified
    within ``tol``, within the limits and nearer ``q_ref``; otherwise ``alpha`` halves.
    """
    q = q.copy()
    _, _, ep, er = _residual(robot, q, T, W)
    active = (ep <= tol) & (er <= tol) & robot.within_limits(q)
    alpha = np.where(active, 1.0, 0.0)
    eye = np.eye(robot.n)
    for _ in range(rounds):
        idx = np.flatnonzero(alpha > 1e-3)
        if not idx.size:
            break
        _, J, _, _ = _residual(robot, q[idx], T[idx], W)
        N = eye - np.linalg.pinv(J) @ J
        c = q[idx] + alpha[idx, None] * (N @ (q_ref[idx] - q[idx])[..., None])[..., 0]
        for _ in range(3):
            e_c, J_c, _, _ = _residual(robot, c, T[idx], W)
            c = c + (np.linalg.pinv(J_c) @ e_c[..., None])[..., 0]
        _, _, ep_c, er_c = _residual(robot, c, T[idx], W)
        nearer = np.linalg.norm(c - q_ref[idx], axis=-1) < np.linalg.norm(
            q[idx] - q_ref[idx], axis=-1
        )
        good = (ep_c <= tol) & (er_c <= tol) & robot.within_limits(c) & nearer
        q[idx[good]] = c[good]
        alpha[idx[~good]] *= 0.5
    return q


def _finish(
    robot: Robot, T: np.ndarray, q: np.ndarray, ref: np.ndarray | None, q_ref: Any,
    degrees: bool, shape: tuple[int, ...], W: np.ndarray, tol: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """``q (N, n)`` wrapped into the limits nearest ``ref`` and clipped, moved toward
    ``q_ref`` (:func:`_toward`) if given; returns it and its verified errors ``ep, er``."""
    q = wrap_to_limits(q, robot.qlim, robot.revolute, ref, LIMIT_TOL)  # as the compiled finish
    q = np.clip(q, robot.qlim[0], robot.qlim[1])
    if q_ref is not None:
        return _toward_verified(robot, T, q, q_ref, degrees, shape, W, tol)
    _, _, ep, er = _residual(robot, q, T, W)  # verify what is returned
    return q, ep, er


def _toward_verified(
    robot: Robot, T: np.ndarray, q: np.ndarray, q_ref: Any, degrees: bool,
    shape: tuple[int, ...], W: np.ndarray, tol: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`_toward` ``q_ref`` (numpy, after either solver), then the verified errors."""
    goal = robot.joint_array(q_ref, degrees, "q_ref")
    goal = np.broadcast_to(goal, (*shape, robot.n)).reshape(-1, robot.n)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        q = _toward(robot, T, q, goal, W, tol)
        _, _, ep, er = _residual(robot, q, T, W)  # verify what is returned
    return q, ep, er


def _batch_result(
    robot: Robot, shape: tuple[int, ...], q: np.ndarray, steps: np.ndarray, starts: np.ndarray,
    ep: np.ndarray, er: np.ndarray, finite: np.ndarray, beyond: np.ndarray, tol: float,
) -> NumericIKResult:  # fmt: skip
    """The :class:`NumericIKResult` of a batch of ``N`` targets (flat arrays) in ``shape``:
    success verified on ``ep, er``, reasons, NaN where the input was not finite."""
    success = finite & (ep <= tol) & (er <= tol)
    reason = np.where(
        success,
        "",
        np.where(beyond, "beyond_reach", np.where(finite, "not_converged", "not_finite")),
    )
    nan = np.where(finite, 0.0, np.nan)
    return NumericIKResult(
        q=(q + nan[:, None]).reshape((*shape, robot.n)),
        success=unbatch(success.reshape(shape)),
        iterations=unbatch(steps.reshape(shape)),
        restarts=unbatch(starts.reshape(shape)),
        pos_error=unbatch((ep + nan).reshape(shape)),
        rot_error=unbatch((er + nan).reshape(shape)),
        reason=unbatch(reason.astype(_REASON).reshape(shape)),
        tol=float(tol),
    )
