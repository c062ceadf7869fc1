"""The compiled matrix batch kernels (numba, ``cache=True``): apply (``R p``, ``R p + t``; one
matrix for all points in its own loop), composition of 3x3 and 4x4 stacks, the SE(3) inverse and
the orthonormality check. Plain loops (the check over :mod:`posekit.ops._scalar`'s formulas,
registered with numba in :mod:`posekit._fast._shared`); merged into
:data:`posekit._fast._kernels.KERNELS`.

Each wrapper takes float64 arrays already checked by the ops function and returns the result
array, or None for a broadcasting pattern it does not loop over (the numpy path then serves).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit._fast._cache import cached_jit, formula_aware_cache
from posekit._fast._shared import PARALLEL_AT, as_flat, as_rows, common_batch, out_rows, parallel
from posekit.ops import _scalar
from posekit.ops._scalar import det9, finite9, orthonormality_error9

__all__ = ["compose", "orthonormality", "rotate", "rotate_offset", "se3_inverse"]

formula_aware_cache(__file__, _scalar.__file__)
_jit = cached_jit(nogil=True, error_model="numpy")


@_jit
def _rotate_one(m: Any, p: Any, add: bool, out: Any) -> None:
    """``out = m p (+ t)`` for ONE matrix ``m (3|4, 3|4)`` and all points, ``p`` and ``out``
    flat ``(3 n,)``: the nine entries (and ``t``) in registers, the ``add`` branch outside the
    loop, the rows found by ``3 i`` (LLVM packs this form into SIMD pairs, ``inspect_asm``; a
    ``range(0, 3 n, 3)`` loop stays scalar). Sums in :func:`_rotate`'s order: the same bits."""
    a, b, c = m[0, 0], m[0, 1], m[0, 2]
    d, e, f = m[1, 0], m[1, 1], m[1, 2]
    g, h, k = m[2, 0], m[2, 1], m[2, 2]
    n = out.shape[0] // 3
    if add:
        t0, t1, t2 = m[0, 3], m[1, 3], m[2, 3]
        for i in range(n):
            j = 3 * i
            x, y, z = p[j], p[j + 1], p[j + 2]
            out[j] = (a * x + b * y + c * z) + t0
            out[j + 1] = (d * x + e * y + f * z) + t1
            out[j + 2] = (g * x + h * y + k * z) + t2
    else:
        for i in range(n):
            j = 3 * i
            x, y, z = p[j], p[j + 1], p[j + 2]
            out[j] = a * x + b * y + c * z
            out[j + 1] = d * x + e * y + f * z
            out[j + 2] = g * x + h * y + k * z


@_jit
def _rotate_one_offset(m: Any, c: Any, p: Any, out: Any) -> None:
    """``out = m (p − c)`` for ONE matrix ``m (3, 3)``, one point ``c (3,)`` and all points,
    ``p`` and ``out`` flat ``(3 n,)`` (as :func:`_rotate_one`): the difference first, so points
    near ``c`` keep their digits (ENU of ECEF points: ``|c| ≈ 6.4e6`` m)."""
    a, b, cc = m[0, 0], m[0, 1], m[0, 2]
    d, e, f = m[1, 0], m[1, 1], m[1, 2]
    g, h, k = m[2, 0], m[2, 1], m[2, 2]
    c0, c1, c2 = c[0], c[1], c[2]
    for i in range(out.shape[0] // 3):
        j = 3 * i
        x, y, z = p[j] - c0, p[j + 1] - c1, p[j + 2] - c2
        out[j] = a * x + b * y + cc * z
        out[j + 1] = d * x + e * y + f * z
        out[j + 2] = g * x + h * y + k * z


@_jit
def _rotate(R: Any, p: Any, add: bool, out: Any) -> None:
    """``out = R p (+ t)`` with ``R (n|1, 3, 3+)``: the first three columns of 3x3 or 4x4 rows."""
    sr, sp = R.shape[0] > 1, p.shape[0] > 1
    for i in range(out.shape[0]):
        m, v = R[i if sr else 0], p[i if sp else 0]
        x, y, z = v[0], v[1], v[2]
        for r in range(3):
            acc = m[r, 0] * x + m[r, 1] * y + m[r, 2] * z
            out[i, r] = acc + m[r, 3] if add else acc


@_jit
def _compose(A: Any, B: Any, out: Any) -> float:
    """``out = A B`` for stacks of k x k (k = 3 or 4), a stack of one broadcasting; the sums in
    numpy's matmul order (left to right). Unrolled per k, ``B``'s entries in registers: 4x
    faster than the generic triple loop (kept for other k). Returns the sum of the products'
    diagonals and last columns (k = 3, 4; else 0): not finite where a homogeneous operand had a
    NaN or inf (a translation's ``NaN · 0`` spreads: ``ops.se3.exact_blocks`` repairs it)."""
    k = A.shape[1]
    if k == 3:
        return _compose3(A, B, out)
    if k == 4:
        return _compose4(A, B, out)
    sa, sb = A.shape[0] > 1, B.shape[0] > 1
    for i in range(out.shape[0]):
        a, b = A[i if sa else 0], B[i if sb else 0]
        for r in range(k):
            for c in range(k):
                acc = a[r, 0] * b[0, c]
                for j in range(1, k):
                    acc += a[r, j] * b[j, c]
                out[i, r, c] = acc
    return 0.0


@_jit
def _compose3(A: Any, B: Any, out: Any) -> float:
    sa, sb = A.shape[0] > 1, B.shape[0] > 1
    check = 0.0
    for i in range(out.shape[0]):
        a, b, o = A[i if sa else 0], B[i if sb else 0], out[i]
        b00, b01, b02 = b[0, 0], b[0, 1], b[0, 2]
        b10, b11, b12 = b[1, 0], b[1, 1], b[1, 2]
        b20, b21, b22 = b[2, 0], b[2, 1], b[2, 2]
        for r in range(3):
            a0, a1, a2 = a[r, 0], a[r, 1], a[r, 2]
            o[r, 0] = a0 * b00 + a1 * b10 + a2 * b20
            o[r, 1] = a0 * b01 + a1 * b11 + a2 * b21
            o[r, 2] = a0 * b02 + a1 * b12 + a2 * b22
        check += o[0, 0] + o[1, 1] + o[0, 2] + o[1, 2] + o[2, 2]
    return check


@_jit
def _compose4(A: Any, B: Any, out: Any) -> float:
    sa, sb = A.shape[0] > 1, B.shape[0] > 1
    check = 0.0
    for i in range(out.shape[0]):
        a, b, o = A[i if sa else 0], B[i if sb else 0], out[i]
        b00, b01, b02, b03 = b[0, 0], b[0, 1], b[0, 2], b[0, 3]
        b10, b11, b12, b13 = b[1, 0], b[1, 1], b[1, 2], b[1, 3]
        b20, b21, b22, b23 = b[2, 0], b[2, 1], b[2, 2], b[2, 3]
        b30, b31, b32, b33 = b[3, 0], b[3, 1], b[3, 2], b[3, 3]
        for r in range(4):
            a0, a1, a2, a3 = a[r, 0], a[r, 1], a[r, 2], a[r, 3]
            o[r, 0] = a0 * b00 + a1 * b10 + a2 * b20 + a3 * b30
            o[r, 1] = a0 * b01 + a1 * b11 + a2 * b21 + a3 * b31
            o[r, 2] = a0 * b02 + a1 * b12 + a2 * b22 + a3 * b32
            o[r, 3] = a0 * b03 + a1 * b13 + a2 * b23 + a3 * b33
        check += o[0, 0] + o[1, 1] + o[2, 2] + o[0, 3] + o[1, 3] + o[2, 3] + o[3, 3]
    return check


@_jit
def _se3_inverse(X: Any, out: Any) -> None:
    """The closed-form inverses; an element with a NaN or inf in its rotation is whole NaN
    (not a ``(0, 0, 0, 1)`` row under NaN blocks), as on the numpy path. The loop only notes
    an element whose entries' sum is not finite; a second pass (rare) checks those entry by
    entry, as finite entries of ~1e308 overflow the sum (a call in the loop cost 3x at 10⁵)."""
    slow = False
    for i in range(X.shape[0]):
        m, o = X[i], out[i]
        x, y, z = m[0, 3], m[1, 3], m[2, 3]
        s = 0.0
        for r in range(3):
            o[r, 0], o[r, 1], o[r, 2] = m[0, r], m[1, r], m[2, r]
            o[r, 3] = -(m[0, r] * x + m[1, r] * y + m[2, r] * z)
            s += m[0, r] + m[1, r] + m[2, r]
        o[3, 0], o[3, 1], o[3, 2], o[3, 3] = 0.0, 0.0, 0.0, 1.0
        slow |= s - s != 0.0
    for i in range(X.shape[0] if slow else 0):
        m, o = X[i], out[i]
        finite = True
        for r in range(3):
            for c in range(3):
                finite &= np.isfinite(m[r, c])
        if not finite:
            for r in range(4):
                o[r, 0], o[r, 1], o[r, 2], o[r, 3] = np.nan, np.nan, np.nan, np.nan


@_jit
def _orthonormality(R: Any, atol: float, err: Any, ok: Any) -> None:
    """``err``, ``ok`` of rows ``R (n, 9)``; a second pass (rare) turns the NaN error of
    finite entries (an overflow) into inf (:func:`~posekit.ops._scalar.finite9`)."""
    slow = False
    for i in range(R.shape[0]):
        m = R[i]
        e = orthonormality_error9(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8])
        err[i] = e
        ok[i] = e <= atol and det9(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]) > 0.0
        slow |= e != e
    for i in range(R.shape[0] if slow else 0):
        m = R[i]
        if err[i] != err[i] and finite9(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]):
            err[i] = np.inf


def rotate(R: np.ndarray, p: np.ndarray, translate: bool = False) -> np.ndarray | None:
    """``R p`` for ``R (..., 3, 3)``, or ``R p + t`` for ``X (..., 4, 4)`` with ``translate``;
    None for shapes the loops do not take (the numpy path serves them, or says what is wrong):
    points not ``(..., 3)``, fewer than 3 rows or 3 (``translate``: 4) columns, a batch of
    matrices that are not square."""
    rows, cols = R.shape[-2:] if R.ndim >= 2 else (0, 0)
    if p.shape[-1:] != (3,) or rows < 3 or cols < 3 + translate:
        return None
    if R.ndim == 2:  # one matrix for all points: the specialised loop, no reshaping of R
        out = np.empty(p.shape)
        m = R if R.flags.c_contiguous and R.dtype == np.float64 else np.ascontiguousarray(R, float)
        par = None if out.size < 3 * PARALLEL_AT else parallel(out.size // 3)
        (_rotate_one if par is None else par.rotate_one)(m, as_flat(p), translate, out.reshape(-1))
        return out
    batch = common_batch(R, p, 2, 1)
    if batch is None or rows != cols:
        return None
    k = R.shape[-1]
    out = np.empty(batch + (3,))
    Rf = np.ascontiguousarray(R, dtype=np.float64).reshape(-1, k, k)
    _rotate(Rf, as_rows(p, 3), translate, out_rows(out, 3))
    return out


def rotate_offset(R: np.ndarray, c: np.ndarray, p: np.ndarray) -> np.ndarray:
    """``R (p − c)`` for one ``R (3, 3)``, one ``c (3,)`` and points ``p (..., 3)``, float64."""
    out = np.empty(p.shape)
    m = R if R.flags.c_contiguous else np.ascontiguousarray(R)
    _rotate_one_offset(m, as_flat(c), as_flat(p), out.reshape(-1))
    return out


def compose(A: np.ndarray, B: np.ndarray) -> np.ndarray | None:
    """``A B`` for stacks ``(..., k, k)`` of equal batch shapes or one a single element;
    None for other broadcasting (numpy serves)."""
    done = compose_checked(A, B)
    return None if done is None else done[0]


def compose_checked(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, float] | None:
    """:func:`compose` and the sum of the products' diagonals and last columns (``_compose``:
    not finite where an operand had a NaN or inf)."""
    batch = common_batch(A, B, 2, 2)
    if batch is None or A.shape[-2:] != B.shape[-2:] or A.shape[-1] != A.shape[-2]:
        return None
    if np.result_type(A.dtype, B.dtype) != np.float64:
        return None  # numpy's matmul keeps int, float32, bool and object products as they are
    k = A.shape[-1]
    out = np.empty(batch + (k, k))
    Af = np.ascontiguousarray(A, dtype=np.float64).reshape(-1, k, k)
    Bf = np.ascontiguousarray(B, dtype=np.float64).reshape(-1, k, k)
    of = out.reshape(-1, k, k)
    par = None if of.shape[0] < PARALLEL_AT else parallel(of.shape[0])
    check = float((_compose if par is None else par.compose)(Af, Bf, of))
    return out, check


def se3_inverse(X: np.ndarray) -> np.ndarray | None:
    """The inverses of rigid transforms ``(..., 4, 4)``; None for another shape."""
    if X.shape[-2:] != (4, 4):
        return None
    out = np.empty(X.shape)
    _se3_inverse(np.ascontiguousarray(X, dtype=np.float64).reshape(-1, 4, 4), out.reshape(-1, 4, 4))
    return out


def orthonormality(R: np.ndarray, atol: float) -> tuple[np.ndarray, np.ndarray] | None:
    """``max |RᵀR − I|`` and ``(error ≤ atol) & (det R > 0)``, both ``(...)``; None for
    matrices that are not 3x3 (the loop would write out of bounds)."""
    if R.shape[-2:] != (3, 3):
        return None
    err = np.empty(R.shape[:-2])
    ok = np.empty(R.shape[:-2], dtype=np.bool_)
    _orthonormality(as_rows(R, 9), atol, err.reshape(-1), ok.reshape(-1))
    return err, ok
