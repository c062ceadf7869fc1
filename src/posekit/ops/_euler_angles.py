"""Euler angles from rotation matrices: the kernels of :func:`posekit.ops.euler.euler_from_matrix`.

β from a well-conditioned ``atan2``, γ straight from the matrix entries, α from the residual
``R_a(α) = R R_c(γ)ᵀ R_b(β)ᵀ``, all read from the template entries of the sequence
(:class:`~posekit.ops._euler_sequence.EulerSequence`). The formulas are written once over a
maths namespace: :class:`NumpyOps` (ufuncs, a batch) or :class:`MathOps` (``math``, one
element), so both paths do the same operations (equal bits where numpy's ``sin``, ``cos``,
``atan2`` round as libm's; AVX-512 builds use SVML, a few ulp apart: numpy#23523). Also
here: the gimbal-lock rule (γ = 0 where the lock measure is at most :data:`GIMBAL_LOCK_TOL`)
and :func:`follow`, the branch and unwrapping closest to a previous sample.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from posekit._array import EPS, as_array
from posekit.errors import InputError
from posekit.ops._euler_sequence import EulerSequence

__all__ = [
    "GIMBAL_LOCK_TOL",
    "MathOps",
    "NumpyOps",
    "alpha_residual",
    "beta_gamma",
    "euler_batch",
    "euler_one",
    "follow",
]

#: Gimbal lock threshold on ``|cos β|`` (Tait–Bryan) or ``|sin β|`` (proper), as read from
#: the matrix. At most this close, γ is set to 0; the reproduction error this costs is
#: ``≤ 2·GIMBAL_LOCK_TOL``, so the returned angles still reproduce ``R`` to ~1e-15.
GIMBAL_LOCK_TOL: float = 4 * EPS


def beta_gamma(m: list[Any], sq: EulerSequence, ops: Any) -> tuple[Any, Any, Any]:
    """β, γ (principal branch) and the lock measure ``h = |cos β|`` or ``|sin β|``.

    ``m`` holds the template entries ``M[r, c]`` in row-major order; works on floats
    (``math``) and on arrays (``numpy``) through ``ops``.
    """
    g = sq.sign
    # Template angles are sign * (α, β, γ). Proper with sign -1: conjugating by Rx(π) turns
    # (-α, -β, -γ) into (-α, β, -γ), so β stays in [0, π]; net effect: g on M02 in γ.
    if sq.proper:  # M = Rx(a) Ry(b) Rx(c): M00 = cb, M01 = sb sc, M02 = sb cc
        h = ops.hypot(m[1], m[2])
        return ops.atan2(h, m[0]), ops.half_open(ops.atan2(m[1], g * m[2])), h
    h = ops.hypot(m[0], m[1])  # M = Rx(a) Ry(b) Rz(c): M00 = cb cc, M01 = -cb sc, M02 = sb
    return ops.atan2(g * m[2], h), ops.half_open(ops.atan2(-g * m[1], m[0])), h


def alpha_residual(m: list[Any], sq: EulerSequence, gamma: Any, ops: Any) -> Any:
    """α from the residual ``Rx(a) = M Rz(c)ᵀ Ry(b)ᵀ`` (or ``M Rx(c)ᵀ Ry(b)ᵀ``), column 1.

    Consistent with the γ given, however ill-conditioned γ is near lock; β drops out.
    """
    g = sq.sign
    sc, cc = g * ops.sin(gamma), ops.cos(gamma)
    if sq.proper:
        y, x = m[7] * cc - m[8] * sc, m[4] * cc - m[5] * sc
    else:
        y, x = m[6] * sc + m[7] * cc, m[3] * sc + m[4] * cc
    return ops.half_open(ops.atan2(g * y, x))


class NumpyOps:
    """The maths of :func:`beta_gamma` and :func:`alpha_residual` on arrays (numpy ufuncs)."""

    sin, cos, atan2, hypot = np.sin, np.cos, np.arctan2, np.hypot  # ufuncs do not bind

    @staticmethod
    def half_open(x: np.ndarray) -> np.ndarray:
        """Map -π (``atan2`` of -0.0 or of -1e-17) to π: angles in (-π, π]."""
        return np.where(x == -np.pi, np.pi, x)


class MathOps:
    """The same maths on floats (``math``): one element, the batch path's operations."""

    sin, cos = staticmethod(math.sin), staticmethod(math.cos)
    atan2, hypot = staticmethod(math.atan2), staticmethod(math.hypot)

    @staticmethod
    def half_open(x: float) -> float:
        return math.pi if x == -math.pi else x


def euler_batch(M: np.ndarray, sq: EulerSequence, previous: Any, degrees: bool) -> np.ndarray:
    """Angles ``(..., 3)`` in radians of matrices ``M (..., 3, 3)`` with numpy; ``previous``
    (or None) as in :func:`posekit.ops.euler.euler_from_matrix`, in degrees if ``degrees``."""
    with np.errstate(invalid="ignore", over="ignore"):
        m = [M[..., n // 3, n % 3] for n in sq.slots]
        beta, gamma, h = beta_gamma(m, sq, NumpyOps)
        lock = h <= GIMBAL_LOCK_TOL
        if previous is None:
            gamma = np.where(lock, 0.0, gamma)
            alpha = alpha_residual(m, sq, gamma, NumpyOps)
        else:
            prev = _previous(previous, M, degrees)
            alpha, beta, gamma = follow(m, sq, beta, gamma, lock, prev)
        out = np.stack(np.broadcast_arrays(alpha, beta, gamma), axis=-1)
        finite = np.isfinite(M).all(axis=(-2, -1))
        if not finite.all():
            out = np.where(finite[..., None], out, np.nan)
    return out


def _previous(previous: Any, M: np.ndarray, degrees: bool) -> np.ndarray:
    """``previous`` as radians ``(..., 3)`` broadcasting with the batch shape of ``M``."""
    prev = as_array(previous, (3,), "previous Euler angles")
    try:
        np.broadcast_shapes(M.shape[:-2], prev.shape[:-1])
    except ValueError:
        raise InputError(
            f"previous Euler angles of shape {prev.shape} do not broadcast with "
            f"rotation matrices of shape {M.shape} (batch shapes "
            f"{prev.shape[:-1]} and {M.shape[:-2]})"
        ) from None
    prev = np.radians(prev) if degrees else prev
    if not np.isfinite(prev).all():  # an inf angle is no angle: NaN, as a NaN previous gives
        prev = np.where(np.isfinite(prev), prev, np.nan)
    return prev


def euler_one(M: np.ndarray, sq: EulerSequence, degrees: bool) -> np.ndarray:
    """One matrix with ``math`` (same formulas as the batch path)."""
    v = M.ravel().tolist()
    if not math.isfinite(sum(v)):
        return np.full(3, np.nan)
    m = [v[n] for n in sq.slots]
    beta, gamma, h = beta_gamma(m, sq, MathOps)
    if h <= GIMBAL_LOCK_TOL:
        gamma = 0.0
    alpha = alpha_residual(m, sq, gamma, MathOps)
    if degrees:
        alpha, beta, gamma = math.degrees(alpha), math.degrees(beta), math.degrees(gamma)
    return np.array([alpha + 0.0, beta + 0.0, gamma + 0.0])  # -0.0 -> 0.0


def follow(
    m: list[np.ndarray], sq: EulerSequence, beta: Any, gamma: Any, lock: Any, prev: np.ndarray
) -> tuple[Any, Any, Any]:
    """Branch closest to ``prev``, free angle from ``prev`` at lock, unwrapped to ``prev``."""
    pa, pb, pc = prev[..., 0], prev[..., 1], prev[..., 2]
    alpha = alpha_residual(m, sq, gamma, NumpyOps)
    beta2 = -beta if sq.proper else np.pi - beta
    d1 = _wrapped(alpha - pa) + _wrapped(beta - pb) + _wrapped(gamma - pc)
    d2 = _wrapped(alpha + np.pi - pa) + _wrapped(beta2 - pb) + _wrapped(gamma + np.pi - pc)
    other = (d2 < d1) & ~lock
    beta = _unwrap(np.where(other, beta2, beta), pb)
    gamma = _unwrap(np.where(lock, pc, np.where(other, gamma + np.pi, gamma)), pc)
    alpha = _unwrap(alpha_residual(m, sq, gamma, NumpyOps), pa)
    return alpha, beta, gamma


def _wrapped(d: Any) -> Any:
    """``|d|`` wrapped to [0, π]."""
    return np.abs(np.remainder(d + np.pi, 2 * np.pi) - np.pi)


def _unwrap(x: Any, ref: Any) -> Any:
    """``x + 2πk`` within π of ``ref``."""
    return x + 2 * np.pi * np.round((ref - x) / (2 * np.pi))
