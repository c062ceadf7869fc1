"""Numeric IK: the masks and the weighted residual (numpy), and the reach test.

The residual is the twist-order 6-vector ``e = [log(R_T R(q)^T); p_T - p(q)]`` (radians, metres,
base axes; ``log`` is ``posekit.ops.so3.log``), weighted by the mask ``W`` (6 weights in the
order (omega, v)), with the ``base_aligned`` Jacobian weighted alike. Success is measured on
the masked-in components only: the position error ``ep`` (m) and the rotation angle ``er``
(rad).
"""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit._array import blocked
from posekit.errors import InputError
from posekit.kinematics import _chain_jacobian as jac
from posekit.kinematics._chain_fk import forward, pack
from posekit.ops import so3
from posekit.ops.so3 import _rotvec_from_matrix_block  # the batch log, never compiled

if TYPE_CHECKING:
    from posekit.kinematics.chain import Robot

__all__ = ["MASKS", "mask_weights"]

#: Named masks, twist order (omega, v).
MASKS = {
    "pose": (1.0, 1.0, 1.0, 1.0, 1.0, 1.0),
    "position": (0.0, 0.0, 0.0, 1.0, 1.0, 1.0),
    "orientation": (1.0, 1.0, 1.0, 0.0, 0.0, 0.0),
}


def mask_weights(mask: Any) -> np.ndarray:
    """``mask`` (``None``, a name of :data:`MASKS` or 6 weights >= 0 in the order (omega, v))
    as a float64 ``(6,)``; roboticstoolbox's ``(x, y, z, rx, ry, rz)`` is ``m[[3, 4, 5, 0, 1, 2]]``."""
    if mask is None:
        return np.ones(6)
    if isinstance(mask, str):
        if mask not in MASKS:
            raise InputError(f"expected mask in {tuple(MASKS)} or 6 weights, got {mask!r}")
        return np.array(MASKS[mask])
    try:
        w = np.array(mask, dtype=np.float64)
    except (TypeError, ValueError):
        w = np.full(0, np.nan)
    if w.shape != (6,) or not np.all(np.isfinite(w) & (w >= 0)) or not np.any(w > 0):
        raise InputError(
            "expected mask as 'position', 'orientation' or 6 finite weights >= 0, not all 0, "
            f"in the twist order (wx, wy, wz, vx, vy, vz), got {mask!r}"
        )
    return w


def solver_weights(robot: Robot, W: np.ndarray) -> np.ndarray:
    """The mask ``W (6,)`` as the solver weighs it: scaled to a largest weight of 1 (only the
    ratios matter), the position rows then divided by the chain's size ``L``, the power of 2
    nearest :meth:`Robot.reach` (1 for reaches in [0.71, 1.41) m, the typical arms': their
    bits; 1 where the reach is unbounded or 0).

    The damping's constants (``lambda0 = 1e-6``, the blow-up at 1e6, Sugihara's ``0.3 E`` with
    ``E`` summing m^2 and rad^2) are calibrated on metre-sized arms: a Panda scaled to a 12 cm
    reach solved 78 % of 500 reachable targets (717 steps each), to 1.2 cm 8 %, a Puma at 0.9 cm
    46 %; in units of ``L`` every scale solves as the metre-sized arm (a power of 2: exactly the
    same steps)."""
    top = max(W.tolist())  # ~1 us for the whole function: one target's solve is 30-70 us
    W = W if top == 1.0 else W / top
    s = _size_scale(robot.reach())
    return W if s == 1.0 else W * np.array([1.0, 1.0, 1.0, s, s, s])


@functools.lru_cache(maxsize=64)
def _size_scale(L: float) -> float:
    """``1 / size`` of a chain of reach ``L``: the nearest power of 2 (1 if unbounded or 0)."""
    return 2.0 ** -round(math.log2(L)) if math.isfinite(L) and L > 0.0 else 1.0


def _residual(
    robot: Robot, q: np.ndarray, T: np.ndarray, W: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Weighted residual ``W e (M, 6)``, weighted Jacobian ``(M, 6, n)``, and the masked
    position and rotation errors ``(M,)`` (m, rad) of ``q (M, n)`` against ``T (M, 4, 4)``.

    Always the numpy array kernels (the FK on arrays, the batch logarithm), for any ``M``:
    each row's bits are then its own, whatever else is in the batch (one target, a batch of
    one, a row of a batch, a round of many candidates): the plain-float FK of one row, the
    one-matrix logarithm and the compiled kernels (loaded mid-solve by a large round) each
    round differently."""
    _, axes, F = forward(robot.joints, robot._base_frame, robot._tool_terms, q)
    X = pack(F, q.shape[:-1])
    J = jac.jacobian(robot._revolute, axes, F, "base_aligned", q.shape[:-1])
    e = np.empty((len(q), 6))
    R_err = T[:, :3, :3] @ np.swapaxes(X[:, :3, :3], -1, -2)  # R_T R^T
    e[:, :3] = so3.nan_where_not_finite(R_err, blocked(_rotvec_from_matrix_block, R_err, 2, (3,)))
    e[:, 3:] = T[:, :3, 3] - X[:, :3, 3]
    used = e * (W > 0)
    ep = np.hypot(np.hypot(used[:, 3], used[:, 4]), used[:, 5])  # no overflow for huge p
    er = np.hypot(np.hypot(used[:, 0], used[:, 1]), used[:, 2])
    return e * W, J * W[:, None], ep, er


def _residual_one(
    robot: Robot, q: np.ndarray, T: np.ndarray, W: np.ndarray
) -> tuple[np.ndarray, np.ndarray, float, float]:
    """:func:`_residual` of ONE configuration ``q (n,)`` against ``T (4, 4)``, for the numpy
    one-target loop: the chain's plain-float FK and Jacobian and the one-matrix logarithm
    (5x faster than the array kernels on one row; the same values to rounding, not the same
    bits). Returns ``W e (6,)``, ``W J (6, n)`` and the two errors as floats."""
    X, J = robot.pose_and_jacobian(q, frame="base_aligned")
    e = np.empty(6)
    e[:3] = so3.log(T[:3, :3] @ X[:3, :3].T)  # R_T R^T
    e[3:] = T[:3, 3] - X[:3, 3]
    used = e * (W > 0)
    ep = math.hypot(math.hypot(used[3], used[4]), used[5])  # no overflow for huge p
    er = math.hypot(math.hypot(used[0], used[1]), used[2])
    return e * W, J * W[:, None], ep, er


def _beyond(robot: Robot, T: np.ndarray, tol: float, W: np.ndarray) -> np.ndarray:
    """``(N,)`` bool: the target positions lie beyond the chain's reach (+ tol) in the
    masked-in position axes (reference-frame axes, as the residual's: the reach ball around
    the base origin projects onto them as a ball of the same radius)."""
    d = T[..., :3, 3] - (0.0 if robot.base is None else robot.base[:3, 3])
    d = d * (W[3:] > 0)
    with np.errstate(over="ignore", invalid="ignore"):
        dist = np.hypot(np.hypot(d[..., 0], d[..., 1]), d[..., 2])
        return np.asarray(dist > robot.reach() + tol)


def _beyond_one(robot: Robot, T: np.ndarray, tol: float, W: np.ndarray) -> bool:
    """:func:`_beyond` of one target in Python floats."""
    (_, _, _, p0), (_, _, _, p1), (_, _, _, p2) = T[:3].tolist()
    if robot.base is not None:
        (_, _, _, b0), (_, _, _, b1), (_, _, _, b2) = robot.base[:3].tolist()
        p0, p1, p2 = p0 - b0, p1 - b1, p2 - b2
    w0, w1, w2 = (float(w) > 0 for w in W[3:])
    p0, p1, p2 = (p0 if w0 else 0.0), (p1 if w1 else 0.0), (p2 if w2 else 0.0)
    return math.hypot(math.hypot(p0, p1), p2) > robot.reach() + tol
