"""The compiled rotation-vector batch kernels (numba, ``cache=True``): the exponential (rotation
vector -> matrix, two SIMD passes over blocks of :data:`_ROTVEC_BLOCK` rows and a libm fix-up of
the rows the polynomials cannot take) and the logarithm (matrix -> rotation vector). Plain loops
over the per-element formulas of :mod:`posekit.ops._scalar` (registered with numba in
:mod:`posekit._fast._shared`); merged into :data:`posekit._fast._kernels.KERNELS`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit._fast._cache import cached_jit, formula_aware_cache
from posekit._fast._shared import PARALLEL_AT, as_flat, as_rows, out_rows, parallel
from posekit.ops import _scalar
from posekit.ops._scalar import (
    exp_matrix9,
    half_angle_poly,
    quat_from_half_angle,
    quat_from_rotvec_scaled,
    rotvec_from_matrix9,
)

__all__ = ["matrix_from_rotvec", "rotvec_from_matrix"]

formula_aware_cache(__file__, _scalar.__file__)
_jit = cached_jit(nogil=True, error_model="numpy")

_POLY_MAX = _scalar.HALF_ANGLE_POLY_MAX
_ROTVEC_BLOCK = 256  # rows per block: the polynomial passes, then (rarely) the libm fix-up
_RB = _ROTVEC_BLOCK


@_jit
def _half_angle_pass(v: Any, T: Any) -> int:
    """Pass 1 of :func:`_matrix_from_rotvec` over one block: flat rows ``v (3m,)`` -> the
    quaternion ``(w, kx, ky, kz, 2/|q|²)`` into the planes of ``T (5 * _ROTVEC_BLOCK,)``, with no
    libm call (:func:`half_angle_poly`); returns how many rows it could not take (θ² > 22, NaN,
    inf: those rows hold the identity's polynomial values and are redone in libm)."""
    far = 0
    for j in range(v.shape[0] // 3):
        x, y, z = v[3 * j], v[3 * j + 1], v[3 * j + 2]
        t2 = x * x + y * y + z * z
        ok = t2 <= _POLY_MAX  # False for NaN
        far += not ok
        t2 = t2 if ok else 0.0
        c, k = half_angle_poly(t2)
        w, kx, ky, kz, s = quat_from_half_angle(c, k, x, y, z, np.sqrt(t2))
        T[j], T[_RB + j], T[2 * _RB + j], T[3 * _RB + j], T[4 * _RB + j] = w, kx, ky, kz, s
    return far


@_jit
def _exp_matrix_pass(T: Any, out: Any) -> None:
    """Pass 2: :func:`exp_matrix9` of the planes of ``T`` into flat rows ``out (9m,)``."""
    for j in range(out.shape[0] // 9):
        r = exp_matrix9(T[j], T[_RB + j], T[2 * _RB + j], T[3 * _RB + j], T[4 * _RB + j])
        for i in range(9):
            out[9 * j + i] = r[i]


@_jit
def _matrix_from_rotvec(v: Any, out: Any) -> None:
    """Blocks of :data:`_ROTVEC_BLOCK` rows in two SIMD passes (structure of arrays: the
    half-angle quaternion into block-local planes, then the nine entries), then the rows the
    polynomials could not take (θ² > 22, NaN, inf) again through :func:`quat_from_rotvec_scaled`
    (libm), as the one-element path. The passes index flat 1-D arrays so that the row strides
    (3 and 9) are constants: on ``(m, 3)`` arrays numba's row stride is a run-time value, LLVM
    versions the loop on "stride == 1" and the vector body never runs (measured 3.5x slower)."""
    n = v.shape[0]
    vf, of = v.reshape(-1), out.reshape(-1)
    T = np.empty(5 * _RB)
    for b in range(0, n, _RB):
        e = min(b + _RB, n)
        far = _half_angle_pass(vf[3 * b : 3 * e], T)
        _exp_matrix_pass(T, of[9 * b : 9 * e])
        if far:
            for i in range(b, e):
                x, y, z = v[i, 0], v[i, 1], v[i, 2]
                if not x * x + y * y + z * z <= _POLY_MAX:
                    w, kx, ky, kz, s = quat_from_rotvec_scaled(x, y, z)
                    r = exp_matrix9(w, kx, ky, kz, s)
                    for j in range(9):
                        out[i, j] = r[j]


@_jit
def _rotvec_from_matrix(R: Any, out: Any) -> None:
    for i in range(R.shape[0]):
        m = R[i]
        v = rotvec_from_matrix9(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8])
        out[i, 0], out[i, 1], out[i, 2] = v


def matrix_from_rotvec(v: np.ndarray) -> np.ndarray | None:
    """Rotation vectors ``(..., 3)`` -> matrices ``(..., 3, 3)`` (the exponential); None for
    another shape (the numpy path serves it; the loop would write out of bounds)."""
    if v.shape[-1:] != (3,):
        return None
    out = np.empty(v.shape[:-1] + (3, 3))
    par = None if v.size < 3 * PARALLEL_AT else parallel(v.size // 3)
    if par is not None:
        par.matrix_from_rotvec(as_flat(v), out.reshape(-1))
        return out
    _matrix_from_rotvec(as_rows(v, 3), out.reshape(-1, 9))
    return out


def rotvec_from_matrix(R: np.ndarray) -> np.ndarray | None:
    """Rotation matrices ``(..., 3, 3)`` -> rotation vectors ``(..., 3)`` (the logarithm); None
    for another shape."""
    if R.shape[-2:] != (3, 3):
        return None
    out = np.empty(R.shape[:-2] + (3,))
    _rotvec_from_matrix(as_rows(R, 9), out_rows(out, 3))
    return out
