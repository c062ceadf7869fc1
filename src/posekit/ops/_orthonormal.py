"""How far a matrix is from a rotation, and back onto one: ``|RᵀR − I|`` and ``det`` (the
lecture's "Eigenschaften von Rotationsmatrizen"), one Newton step of the polar decomposition
for rounding drift, and the SVD projection. Re-exported by :mod:`posekit.ops.so3`.
"""

from __future__ import annotations

import math

import numpy as np

from posekit._array import blocked, floats
from posekit._fast import kernel
from posekit.errors import InputError
from posekit.ops._scalar import det9, finite9, orthonormality_error9

__all__ = [
    "DEFAULT_ATOL",
    "POLAR_STEP_BELOW",
    "is_rotation",
    "orthonormality_error",
    "orthonormality_error_and_det_one",
    "polar_step",
    "project",
]

#: Default tolerance of :func:`is_rotation`: max |RᵀR − I| entry. Loose enough for
#: float32 data and matrices printed to 7 digits, tight enough to catch a wrong matrix.
DEFAULT_ATOL = 1e-6


def orthonormality_error(R: np.ndarray) -> np.ndarray:
    """Largest entry of ``|RᵀR − I|``, shape ``(...)``; NaN where R has NaN (or an inf that
    meets ``∞ · 0``), inf where finite entries overflow (``|R| ≳ 1e154``), on every path."""
    R = floats(R, "R")
    if R.ndim == 2:
        try:
            return np.float64(orthonormality_error_and_det_one(R.tolist())[0])
        except ValueError:  # not 3×3: was "too many values to unpack (expected 3)"
            raise _not_3x3(R) from None
    if R.shape[-2:] != (3, 3):
        raise _not_3x3(R)
    fast = kernel("orthonormality", R.size)
    if fast is not None and (out := fast(R, 0.0)) is not None:
        return out[0]
    with np.errstate(over="ignore", invalid="ignore"):
        E = np.matmul(np.swapaxes(R, -1, -2), R)
        E[..., (0, 1, 2), (0, 1, 2)] -= 1.0
        err: np.ndarray = np.max(np.abs(E), axis=(-2, -1))
    nan = np.isnan(err)
    if nan.any():  # ∞ − ∞ of overflowed products (a BLAS without FMA): inf where R is finite
        err[nan] = np.where(np.isfinite(R[nan]).all(axis=(-2, -1)), np.inf, np.nan)
    return err


def _not_3x3(R: np.ndarray) -> InputError:
    return InputError(f"expected rotation matrices R of shape (..., 3, 3), got {R.shape}")


def orthonormality_error_and_det_one(m: list[list[float]]) -> tuple[float, float]:
    """``max |RᵀR − I|`` and ``det R`` of one matrix in Python floats (NaN propagates; inf
    where finite entries overflow)."""
    (a, b, c), (d, e, f), (g, h, i) = m
    err = orthonormality_error9(a, b, c, d, e, f, g, h, i)
    if err != err and finite9(a, b, c, d, e, f, g, h, i):  # an overflow, not a NaN matrix
        err = math.inf
    return err, det9(a, b, c, d, e, f, g, h, i)


def is_rotation(R: np.ndarray, atol: float = DEFAULT_ATOL) -> np.ndarray:
    """``(...)`` bool: ``|RᵀR − I| ≤ atol`` entrywise and ``det R > 0`` (lecture: RᵀR = I, det R = 1)."""
    R = floats(R, "R")
    if R.shape[-2:] != (3, 3):
        raise _not_3x3(R)
    if R.ndim > 2 and isinstance(atol, int | float | np.integer | np.floating):  # else numpy's
        fast = kernel("orthonormality", R.size)
        if fast is not None and (out := fast(R, float(atol))) is not None:
            return out[1]
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):  # LAPACK's det of
        # entries ≳ 1e103 (overflow) or of subnormal ones (1/pivot): no warning, as compiled
        return (orthonormality_error(R) <= atol) & (np.linalg.det(R) > 0)


#: Below this orthonormality error one Newton step of the polar decomposition (:func:`polar_step`)
#: reaches machine precision; above it :func:`project` uses the SVD.
POLAR_STEP_BELOW = 1e-8


def polar_step(R: np.ndarray) -> np.ndarray:
    """One Newton step towards the nearest rotation: ``R (3I − RᵀR) / 2``, ``(..., 3, 3)``.

    Quadratic: an orthonormality error ``e`` becomes ~``e²``; from ``e ≤ 1e-8`` one step gives
    ~1e-16 (Higham, *Functions of Matrices*, 8.3, the Newton–Schulz iteration). 10x cheaper
    than the SVD for the rounding drift of long products of rotations.
    """
    try:
        one = R.ndim == 2
    except AttributeError:  # a list: float64 (was "'list' object has no attribute 'ndim'")
        R = floats(R, "R")
        one = R.ndim == 2
    if one:  # one matrix in Python floats: 3x faster than four small numpy calls
        return np.array(_polar_step_one(R.tolist()))
    # entry by entry over contiguous rows, blocked: 3-4x faster than two stacked 3x3 matmuls
    return blocked(_polar_step_block, R, 2, (3, 3))


def _polar_step_block(R: np.ndarray, out: np.ndarray) -> None:
    c = np.ascontiguousarray(R.reshape(-1, 9).T)
    a, b, cc, d, e, f, g, h, i = c
    n00 = 1.5 - 0.5 * (a * a + d * d + g * g)  # N = (3I − RᵀR)/2, symmetric
    n11 = 1.5 - 0.5 * (b * b + e * e + h * h)
    n22 = 1.5 - 0.5 * (cc * cc + f * f + i * i)
    n01 = -0.5 * (a * b + d * e + g * h)
    n02 = -0.5 * (a * cc + d * f + g * i)
    n12 = -0.5 * (b * cc + e * f + h * i)
    o = np.empty_like(c)
    for r, (x, y, z) in enumerate(((a, b, cc), (d, e, f), (g, h, i))):
        o[3 * r] = x * n00 + y * n01 + z * n02
        o[3 * r + 1] = x * n01 + y * n11 + z * n12
        o[3 * r + 2] = x * n02 + y * n12 + z * n22
    out[...] = o.T.reshape(out.shape)


def _polar_step_one(m: list[list[float]]) -> list[list[float]]:
    """:func:`polar_step` of one matrix: ``R N`` with ``N = (3I − RᵀR)/2`` (symmetric)."""
    (a, b, c), (d, e, f), (g, h, i) = m
    n00 = 1.5 - 0.5 * (a * a + d * d + g * g)
    n11 = 1.5 - 0.5 * (b * b + e * e + h * h)
    n22 = 1.5 - 0.5 * (c * c + f * f + i * i)
    n01 = -0.5 * (a * b + d * e + g * h)
    n02 = -0.5 * (a * c + d * f + g * i)
    n12 = -0.5 * (b * c + e * f + h * i)
    return [
        [x * n00 + y * n01 + z * n02, x * n01 + y * n11 + z * n12, x * n02 + y * n12 + z * n22]
        for x, y, z in m
    ]


def project(M: np.ndarray) -> np.ndarray:
    """Nearest rotation to ``M`` in the Frobenius norm (polar factor via SVD), ``(..., 3, 3)``.

    ``U diag(1, 1, det(U Vᵀ)) Vᵀ`` for ``M = U S Vᵀ`` (Higham, *Functions of Matrices*, 8.1):
    also right for a reflection-contaminated ``M`` whose det is negative. Elements with NaN or
    inf come back as NaN (the rest of the batch is unaffected).
    """
    M = floats(M, "M")
    finite = np.isfinite(M).all(axis=(-2, -1))
    U, _, Vt = np.linalg.svd(np.where(finite[..., None, None], M, 0.0))
    d = np.sign(np.linalg.det(np.matmul(U, Vt)))
    U[..., :, 2] *= d[..., None]
    return np.where(finite[..., None, None], np.matmul(U, Vt), np.nan)
