"""SO(2) kernels: ``R(θ) = [[cos θ, −sin θ], [sin θ, cos θ]]`` (lecture "2D-Rotationsmatrix").

Counter-clockwise positive; the columns are B's axes expressed in A.
"""

from __future__ import annotations

import math

import numpy as np

from posekit._array import floats
from posekit.errors import InputError

__all__ = [
    "angle_from_matrix",
    "apply",
    "compose",
    "is_rotation",
    "matrix_from_angle",
    "orthonormality_error",
    "project",
    "renormalize",
    "slerp",
]


def matrix_from_angle(theta: np.ndarray | float) -> np.ndarray:
    """``(...)`` angles (rad) -> ``(..., 2, 2)``."""
    if type(theta) in (float, np.float64) or (
        type(theta) is np.ndarray and theta.ndim == 0 and theta.dtype is _F64
    ):
        a = float(theta)  # one: libm's cos and sin in Python floats (as numpy's), 4x faster
        if not math.isfinite(a):
            return np.full((2, 2), np.nan)
        co, si = math.cos(a), math.sin(a)
        return np.fromiter((co, -si, si, co), np.float64, 4).reshape(2, 2)
    theta = floats(theta, "theta")  # True was 1 rad, a mask 0s and 1s, None numpy's ufunc error
    with np.errstate(invalid="ignore"):  # inf angle: NaN, no warning
        c, s = np.cos(theta), np.sin(theta)
    out = np.empty(np.shape(theta) + (2, 2))
    out[..., 0, 0] = c
    out[..., 0, 1] = -s
    out[..., 1, 0] = s
    out[..., 1, 1] = c
    return out


def angle_from_matrix(R: np.ndarray) -> np.ndarray:
    """``(..., 2, 2)`` -> angle in ``(−π, π]`` via ``atan2(r10 − r01, r00 + r11)`` (uses all four).

    ``+ 0.0`` turns a ``−0`` sine into ``+0``, so an exact half turn is ``+π`` and the identity
    ``+0`` whatever the signs of the matrix's zeros (``atan2(−0, −1) = −π``). NaN or inf
    anywhere in ``R``: NaN.
    """
    if not (type(R) is np.ndarray and R.dtype is _F64 and R.shape[-2:] == (2, 2)):
        R = _matrices(R)  # (inline test: the objects' hot path skips the call, ~0.1 µs)
    with np.errstate(invalid="ignore", over="ignore"):  # inf − inf: NaN; 1e308 + 1e308: inf
        c, s = R[..., 0, 0] + R[..., 1, 1], (R[..., 1, 0] - R[..., 0, 1]) + 0.0
    finite = np.isfinite(c) & np.isfinite(s)  # NaN or inf in R: NaN (atan2(0, inf) was 0)
    return np.arctan2(s, c) if finite.all() else np.where(finite, np.arctan2(s, c), np.nan)


_F64 = np.dtype(np.float64)
_errstate, _matmul = np.errstate, np.matmul  # (no module lookup on the one-element paths)


def _matrices(R: object, name: str = "R") -> np.ndarray:
    """``R`` as float64 ``(..., 2, 2)`` or the refusal naming it (a (2, 4) was read as its
    first 2 × 2 block, silently; a dict a KeyError, None "not subscriptable")."""
    a = floats(R, name)
    if a.shape[-2:] != (2, 2):
        raise InputError(
            f"expected 2D rotation matrices {name} of shape (..., 2, 2), got {a.shape}"
        )
    return a


def compose(R_AB: np.ndarray, R_BC: np.ndarray) -> np.ndarray:
    """``R_AC = R_AB R_BC`` (broadcasting); lists and other real dtypes as float64, text,
    bools, complex numbers and None refused by name (:func:`posekit._array.floats`)."""
    try:  # float64 arrays go on as they are: one test, no call
        if not (R_AB.dtype is _F64 is R_BC.dtype):
            R_AB, R_BC = floats(R_AB, "R_AB"), floats(R_BC, "R_BC")
    except AttributeError:  # a list, None
        R_AB, R_BC = floats(R_AB, "R_AB"), floats(R_BC, "R_BC")
    na, nb = R_AB.ndim, R_BC.ndim
    if na > 2 or nb > 2:  # (an errstate for inf cost ~2 µs, 8 %, at 10³)
        return np.matmul(R_AB, R_BC)
    # one pair: np.dot, 0.2 µs less (as ops.so3.compose; a 0-d operand: matmul refuses)
    return np.dot(R_AB, R_BC) if na and nb else np.matmul(R_AB, R_BC)


def slerp(R0: np.ndarray, R1: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The shortest arc ``R0 → R1`` at ``t``: ``R(θ0 + t δ)`` with ``δ = angle(R0ᵀ R1)`` in
    ``(−π, π]`` (so opposite rotations turn counter-clockwise). ``(..., 2, 2)``, broadcasting."""
    R0, R1, t = _matrices(R0, "R0"), _matrices(R1, "R1"), floats(t, "t")
    with np.errstate(invalid="ignore", over="ignore"):  # inf R (inf · 0), t of 1e308: NaN
        delta = angle_from_matrix(np.matmul(np.swapaxes(R0, -1, -2), R1))
        return matrix_from_angle(angle_from_matrix(R0) + t * delta)


def renormalize(R: np.ndarray) -> np.ndarray:
    """Rescale near-rotations ``(..., 2, 2)`` (rounding drift) to exactly ``c² + s² = 1``.

    ``c = (r00 + r11)/2``, ``s = (r10 − r01)/2`` divided by ``hypot(c, s)``: the rotation part of
    the polar factor, to 1 ulp, in one elementwise pass (no transcendental functions).
    """
    if not (type(R) is np.ndarray and R.dtype is _F64 and R.shape[-2:] == (2, 2)):
        R = _matrices(R)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # inf − inf, 2e308: NaN
        c = 0.5 * R[..., 0, 0] + 0.5 * R[..., 1, 1]  # halves first: entries of 1e308 (a
        s = 0.5 * R[..., 1, 0] - 0.5 * R[..., 0, 1]  # multiple of a rotation) do not overflow
        n = np.hypot(c, s)
        c, s = c / n, s / n
    out = np.empty(R.shape)
    out[..., 0, 0] = c
    out[..., 0, 1] = -s
    out[..., 1, 0] = s
    out[..., 1, 1] = c
    return out


def apply(R_AB: np.ndarray, p_B: np.ndarray) -> np.ndarray:
    """``p_A = R_AB p_B`` for ``(..., 2, 2)`` and ``(..., 2)`` (input as by :func:`compose`)."""
    try:  # float64 arrays go on as they are: one test, no call
        if not (R_AB.dtype is _F64 is p_B.dtype):
            R_AB, p_B = floats(R_AB, "R_AB"), floats(p_B, "p_B")
    except AttributeError:  # a list, None
        R_AB, p_B = floats(R_AB, "R_AB"), floats(p_B, "p_B")
    with _errstate(invalid="ignore", over="ignore"):  # (aliases: 0.03 µs less for one)
        return _matmul(R_AB, p_B[..., None])[..., 0]


def orthonormality_error(R: np.ndarray) -> np.ndarray:
    """Largest entry of ``|RᵀR − I|``, ``(...)``; NaN where R has NaN."""
    R = _matrices(R)
    with np.errstate(invalid="ignore", over="ignore"):
        E = np.matmul(np.swapaxes(R, -1, -2), R) - np.eye(2)
        return np.max(np.abs(E), axis=(-2, -1))


def is_rotation(R: np.ndarray, atol: float = 1e-6) -> np.ndarray:
    """``(...)`` bool: orthonormal within ``atol`` and ``det R > 0``."""
    R = _matrices(R)
    with np.errstate(invalid="ignore", over="ignore"):
        return (orthonormality_error(R) <= atol) & (np.linalg.det(R) > 0)


def project(M: np.ndarray) -> np.ndarray:
    """Nearest rotation in the Frobenius norm: ``R(atan2(m10 − m01, m00 + m11))``.

    For 2×2 matrices the polar factor's angle is exactly this ``atan2`` (the rotation part of
    ``M = R S`` maximises ``tr(Rᵀ M)``); NaN in gives NaN out.
    """
    M = _matrices(M, "M")
    R = matrix_from_angle(angle_from_matrix(M))
    return np.where(np.isfinite(M).all(axis=(-2, -1))[..., None, None], R, np.nan)
