"""SE(2) Lie kernels: hat/vee, exp/log, adjoint, left/right Jacobians and their inverses.

Tangent convention: ``ξ (..., 3) = (ω, vx, vy)`` -- rotation first, as for SE(3). Elements are
homogeneous ``X (..., 3, 3)``. ``hat(ξ) = [[0, −ω, vx], [ω, 0, vy], [0, 0, 0]]``;
``exp(ξ) = [[R(ω), V(ω) v], [0, 1]]`` with ``V = [[A, −B], [B, A]]``, ``A = sin ω/ω``,
``B = (1 − cos ω)/ω``; ``log`` returns ``ω ∈ (−π, π]`` and ``v = V⁻¹ t`` with
``V⁻¹ = [[c, ω/2], [−ω/2, c]]``, ``c = (ω/2) cot(ω/2)`` (finite at π; singular at 2π).

``Ad(X) = [[1, 0], [(t_y, −t_x)ᵀ, R]]`` ``(..., 3, 3)``: ``Ad(X) ξ = vee(X hat(ξ) X⁻¹)``.
Jacobians (Solà, Deray, Atchuthan 2018, *A micro Lie theory*, SE(2) appendix, reordered to (ω, v)):
``J_l(ξ) = [[1, 0], [q, V]]`` with ``q = ((ω − sin ω)/ω²) v + ((1 − cos ω)/ω²) (v_y, −v_x)``,
``J_r(ξ) = J_l(−ξ)``, ``J_l⁻¹ = [[1, 0], [−V⁻¹ q, V⁻¹]]`` (undefined at ``|ω| = 2πk``, k ≥ 1).
"""

from __future__ import annotations

import numpy as np

from posekit._array import floats
from posekit.ops import _lie_coeffs as cf
from posekit.ops.so2 import angle_from_matrix, matrix_from_angle

__all__ = [
    "DOF",
    "N",
    "ad",
    "adjoint",
    "exp",
    "hat",
    "jac_left",
    "jac_left_inv",
    "jac_right",
    "jac_right_inv",
    "log",
    "vee",
]


#: Tangent dimension k: vectors ``(..., 3)``, adjoints and Jacobians ``(..., 3, 3)``.
DOF = 3
#: Matrix size n of the group elements ``(..., 3, 3)``.
N = 3


def hat(xi: np.ndarray) -> np.ndarray:
    """``(ω, vx, vy) (..., 3)`` -> ``(..., 3, 3)``."""
    xi = floats(xi, "xi")
    if xi.shape[-1:] != (3,):
        raise cf.shape_error(xi, (3,), "SE(2) twists")
    X = np.zeros(xi.shape[:-1] + (3, 3))
    X[..., 1, 0] = xi[..., 0]
    X[..., 0, 1] = -xi[..., 0]
    X[..., :2, 2] = xi[..., 1:]
    return X


def vee(X: np.ndarray) -> np.ndarray:
    """``(..., 3, 3)`` -> ``(ω, vx, vy) (..., 3)`` (ω from the skew part of the 2×2 block)."""
    X = floats(X, "X")
    if X.shape[-2:] != (3, 3):
        raise cf.shape_error(X, (3, 3), "se(2) matrices")
    if X.ndim == 2:  # one, in Python floats: inf − inf is NaN without numpy's warning
        (_, x01, x02), (x10, _, x12), _ = X.tolist()
        return np.array([0.5 * (x10 - x01), x02, x12])
    w = 0.5 * (X[..., 1, 0] - X[..., 0, 1])
    return np.stack([w, X[..., 0, 2], X[..., 1, 2]], axis=-1)


#: ``|ω|`` beyond this (``ω²`` would overflow past ~1.3e154): the coefficients are written on ω
#: itself, as the closed forms read there (no series, no cancellation at such angles).
_HUGE = 1e150


def _square(w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``ω²`` (inf where it overflows: those elements are patched by the callers), the mask
    ``|ω| > _HUGE`` and a safe ``ω`` (1 elsewhere) for the patches."""
    with np.errstate(over="ignore"):
        s = w * w
    big = (np.abs(w) > _HUGE) & np.isfinite(w)  # ±inf: the closed forms give NaN, quietly
    return s, big, np.where(big, w, 1.0)


def _v(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``A = sin ω/ω`` and ``B = (1 − cos ω)/ω`` of ``V(ω)``."""
    s, big, wb = _square(w)
    a, b = cf.sinc(s), w * cf.cosc(s)
    if big.any():
        a = np.where(big, np.sin(wb) / wb, a)
        b = np.where(big, (1.0 - np.cos(wb)) / wb, b)
    return a, b


def exp(xi: np.ndarray) -> np.ndarray:
    """``exp(ξ)``: ``(ω, vx, vy) (..., 3)`` -> ``(..., 3, 3)``."""
    xi = floats(xi, "xi")
    if xi.shape[-1:] != (3,):
        raise cf.shape_error(xi, (3,), "SE(2) twists")
    w, vx, vy = xi[..., 0], xi[..., 1], xi[..., 2]
    a, b = _v(w)
    X = np.zeros(xi.shape[:-1] + (3, 3))
    X[..., :2, :2] = matrix_from_angle(w)
    X[..., 0, 2] = a * vx - b * vy
    X[..., 1, 2] = b * vx + a * vy
    X[..., 2, 2] = 1.0
    bad = ~np.isfinite(xi).all(axis=-1)
    if bad.any():
        X[bad] = np.nan
    return X


def _v_inv(w: np.ndarray) -> np.ndarray:
    with np.errstate(over="ignore"):  # |ω| > 1.3e154 only in the Jacobians: patched there
        return cf.half_cot(w * w)


def log(X: np.ndarray) -> np.ndarray:
    """``log(X)``: ``(..., 3, 3)`` -> ``(ω, vx, vy) (..., 3)``, ``ω ∈ (−π, π]``; a NaN or inf
    in the translation makes ``v`` (both) NaN, ``ω`` stays."""
    X = floats(X, "X")
    if X.shape[-2:] != (3, 3):
        raise cf.shape_error(X, (3, 3), "SE(2) transforms")
    w = np.asarray(angle_from_matrix(X[..., :2, :2]))
    c, h = _v_inv(w), 0.5 * w
    tx, ty = X[..., 0, 2], X[..., 1, 2]
    with np.errstate(invalid="ignore", over="ignore"):  # an inf translation: quietly
        return cf.v_nan(np.stack([w, c * tx + h * ty, c * ty - h * tx], axis=-1))


def adjoint(X: np.ndarray) -> np.ndarray:
    """``Ad(X) = [[1, 0, 0], [t_y, R₀₀, R₀₁], [−t_x, R₁₀, R₁₁]]`` ``(..., 3, 3)``."""
    X = floats(X, "X")
    if X.shape[-2:] != (3, 3):
        raise cf.shape_error(X, (3, 3), "SE(2) transforms")
    A = np.zeros(X.shape[:-2] + (3, 3))
    A[..., 0, 0] = 1.0
    A[..., 1:, 1:] = X[..., :2, :2]
    A[..., 1, 0] = X[..., 1, 2]
    A[..., 2, 0] = -X[..., 0, 2]
    return cf.nan_where(X, 2, A)


def ad(xi: np.ndarray) -> np.ndarray:
    """The algebra adjoint ``ad(ξ) = [[0, 0, 0], [v_y, 0, −ω], [−v_x, ω, 0]]`` ``(..., 3, 3)``:
    ``ad(ξ) η = vee([hat ξ, hat η])``, ``Ad(exp ξ) = exp(ad ξ)``."""
    xi = floats(xi, "xi")
    if xi.shape[-1:] != (3,):
        raise cf.shape_error(xi, (3,), "SE(2) twists")
    A = np.zeros(xi.shape[:-1] + (3, 3))
    A[..., 1, 0], A[..., 2, 0] = xi[..., 2], -xi[..., 1]
    A[..., 1, 2], A[..., 2, 1] = -xi[..., 0], xi[..., 0]
    return A


def _jac(xi: np.ndarray, inverse: bool) -> np.ndarray:
    if xi.shape[-1:] != (3,):
        raise cf.shape_error(xi, (3,), "SE(2) twists")
    with np.errstate(invalid="ignore", over="ignore"):  # inf - inf of a non-finite ξ: NaN below
        J = _jac_entries(xi, inverse)
    bad = ~np.isfinite(xi).all(axis=-1)  # NaN or inf anywhere in ξ: the whole element NaN
    if bad.any():
        J[bad] = np.nan
    return J


def _jac_entries(xi: np.ndarray, inverse: bool) -> np.ndarray:
    w, vx, vy = xi[..., 0], xi[..., 1], xi[..., 2]
    s, big, wb = _square(w)
    g1, g2 = w * cf.sinc3(s), cf.cosc(s)  # (ω − sin ω)/ω², (1 − cos ω)/ω²
    if big.any():
        g1 = np.where(big, (1.0 - np.sin(wb) / wb) / wb, g1)
        g2 = np.where(big, (1.0 - np.cos(wb)) / wb / wb, g2)
    qx, qy = g1 * vx + g2 * vy, g1 * vy - g2 * vx
    J = np.zeros(xi.shape[:-1] + (3, 3))
    J[..., 0, 0] = 1.0
    if inverse:
        c, h = _v_inv(w), 0.5 * w
        if big.any():
            with np.errstate(divide="ignore"):  # tan(ω/2) = 0: the 2πk pole, inf
                c = np.where(big, 0.5 * wb / np.tan(0.5 * wb), c)
        J[..., 1, 1], J[..., 1, 2], J[..., 2, 1], J[..., 2, 2] = c, h, -h, c
        J[..., 1, 0] = -(c * qx + h * qy)
        J[..., 2, 0] = -(c * qy - h * qx)
    else:
        a, b = _v(w)
        J[..., 1, 1], J[..., 1, 2], J[..., 2, 1], J[..., 2, 2] = a, -b, b, a
        J[..., 1, 0], J[..., 2, 0] = qx, qy
    return J


def jac_left(xi: np.ndarray) -> np.ndarray:
    """``J_l(ξ)`` ``(..., 3, 3)``: ``exp(ξ + δ) ≈ exp(J_l(ξ) δ) exp(ξ)``."""
    return _jac(floats(xi, "xi"), inverse=False)


def jac_right(xi: np.ndarray) -> np.ndarray:
    """``J_r(ξ) = J_l(−ξ)`` ``(..., 3, 3)``: ``exp(ξ + δ) ≈ exp(ξ) exp(J_r(ξ) δ)``."""
    return _jac(-floats(xi, "xi"), inverse=False)


def jac_left_inv(xi: np.ndarray) -> np.ndarray:
    """``J_l(ξ)⁻¹`` ``(..., 3, 3)``; undefined at ``|ω| = 2πk``, k ≥ 1."""
    return _jac(floats(xi, "xi"), inverse=True)


def jac_right_inv(xi: np.ndarray) -> np.ndarray:
    """``J_r(ξ)⁻¹ = J_l(−ξ)⁻¹`` ``(..., 3, 3)``; undefined at ``|ω| = 2πk``, k ≥ 1."""
    return _jac(-floats(xi, "xi"), inverse=True)
