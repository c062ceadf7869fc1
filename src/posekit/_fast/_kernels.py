"""The compiled batch kernels (numba, ``cache=True``): plain loops over the per-element formulas
of :mod:`posekit.ops._scalar`, which numba compiles from the same source the single-element
path runs as Python. Imported only by :func:`posekit._fast.kernel`, on the first batch call.

Each public wrapper takes float64 arrays already checked by the ops function and returns the
result array, or None for a broadcasting pattern it does not loop over (the numpy path then
serves). ``error_model="numpy"``: division by zero gives inf/NaN as in numpy, never an
exception; no ``fastmath``, so NaN and inf propagate and rounding follows IEEE.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from typing import Any

import numba
import numpy as np
from numba.extending import register_jitable

from posekit._fast import _geodesy
from posekit._fast._cache import formula_aware_cache
from posekit.ops import _scalar
from posekit.ops._scalar import (
    canonical_sign,
    det9,
    exp_matrix9,
    half_angle_poly,
    matrix_from_quat9,
    orthonormality_error9,
    quat_from_half_angle,
    quat_from_matrix9,
    quat_from_rotvec_scaled,
    quat_multiply,
    quat_scale,
    rotvec_from_matrix9,
    scaled_unit,
    unit4,
)

__all__ = ["KERNELS"]

for _f in (
    canonical_sign,
    scaled_unit,
    _scalar.quat_rows9,
    _scalar.rotvec_from_quat4,
    _scalar.two_prod,
    _scalar.two_sum,
    _scalar.rotvec_from_row4,
    det9,
    exp_matrix9,
    half_angle_poly,
    matrix_from_quat9,
    orthonormality_error9,
    quat_from_half_angle,
    quat_from_matrix9,
    quat_from_rotvec_scaled,
    quat_multiply,
    quat_scale,
    rotvec_from_matrix9,
    _scalar.half_angle_libm,
    _scalar.rotvec_half_angle,
    unit4,
):
    register_jitable(error_model="numpy")(_f)  # callable from the compiled loops below


formula_aware_cache(__file__, _scalar.__file__)
_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def _matrix_from_quat(q: Any, out: Any) -> None:
    """Flat rows ``4 i + k`` in, ``9 i + j`` out: constant strides, so LLVM vectorises the loop
    (see :func:`_quat_multiply`; 2D indexing keeps it scalar, 1.3x slower)."""
    qf, of = q.reshape(q.size), out.reshape(out.size)
    for i in range(q.shape[0]):
        r = matrix_from_quat9(qf[4 * i], qf[4 * i + 1], qf[4 * i + 2], qf[4 * i + 3], 2.0)
        for j in range(9):
            of[9 * i + j] = r[j]


@_jit
def _matrix_from_any_quat(q: Any, out: Any) -> int:
    """Matrices of quaternions of any norm, ``scale = 2/|q|²`` (:func:`quat_scale`); returns the
    count of zero quaternions (NaN rows). Two passes: the plain formula with no branch on every
    row (flat rows, vectorised as :func:`_matrix_from_quat`), then :func:`quat_scale` itself on
    the rows whose ``|q|²`` left its range (same bits)."""
    qf, of = q.reshape(q.size), out.reshape(out.size)
    slow = False
    for i in range(q.shape[0]):
        w, x, y, z = qf[4 * i], qf[4 * i + 1], qf[4 * i + 2], qf[4 * i + 3]
        ss = w * w + x * x + y * y + z * z
        r = matrix_from_quat9(w, x, y, z, 2.0 / ss)
        for j in range(9):
            of[9 * i + j] = r[j]
        slow |= not _scalar.SS_LOW < ss < _scalar.SS_HIGH
    zeros = 0
    for i in range(q.shape[0] if slow else 0):
        w, x, y, z = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
        if not _scalar.SS_LOW < w * w + x * x + y * y + z * z < _scalar.SS_HIGH:
            a, b, c, d, s = quat_scale(w, x, y, z)
            r = matrix_from_quat9(a, b, c, d, s)
            for j in range(9):
                out[i, j] = r[j]
            zeros += s != s and w == 0.0 and x == 0.0 and y == 0.0 and z == 0.0
    return zeros


@_jit
def _quat_from_matrix(R: Any, out: Any) -> None:
    for i in range(R.shape[0]):
        m = R[i]
        q = quat_from_matrix9(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8])
        for j in range(4):
            out[i, j] = q[j]


_POLY_MAX = _scalar.HALF_ANGLE_POLY_MAX
_ROTVEC_BLOCK = 256  # rows per block: the polynomial passes, then (rarely) the libm fix-up
_RB = _ROTVEC_BLOCK


@_jit
def _canonical_quat_from_matrix(R: Any, out: Any) -> None:
    """:func:`quat_from_matrix9` and :func:`canonical_sign` in one pass (``SO3.as_quat``)."""
    for i in range(R.shape[0]):
        m = R[i]
        w, x, y, z = quat_from_matrix9(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8])
        s = canonical_sign(w, x, y, z)
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = w * s, x * s, y * s, z * s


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


@_jit
def _quat_multiply(a: Any, b: Any, out: Any) -> None:
    """Rows of ``a (n|1, 4)`` times rows of ``b``, a row of one broadcasting. The rows are read
    through flat views at ``4 i + k``: a constant row stride, so LLVM vectorises the loop (four
    rows per AVX2 step, the same operations in the same order: the same bits). Indexed
    ``a[i, k]`` the row stride is a run-time value and the loop stays scalar (1.2x slower)."""
    af, bf, of = a.reshape(a.size), b.reshape(b.size), out.reshape(out.size)
    if a.shape[0] == b.shape[0]:
        for i in range(out.shape[0]):
            j = 4 * i
            r = quat_multiply(
                af[j], af[j + 1], af[j + 2], af[j + 3], bf[j], bf[j + 1], bf[j + 2], bf[j + 3]
            )
            of[j], of[j + 1], of[j + 2], of[j + 3] = r
    elif a.shape[0] == 1:
        w, x, y, z = af[0], af[1], af[2], af[3]
        for i in range(out.shape[0]):
            j = 4 * i
            r = quat_multiply(w, x, y, z, bf[j], bf[j + 1], bf[j + 2], bf[j + 3])
            of[j], of[j + 1], of[j + 2], of[j + 3] = r
    else:
        w, x, y, z = bf[0], bf[1], bf[2], bf[3]
        for i in range(out.shape[0]):
            j = 4 * i
            r = quat_multiply(af[j], af[j + 1], af[j + 2], af[j + 3], w, x, y, z)
            of[j], of[j + 1], of[j + 2], of[j + 3] = r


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
def _compose(A: Any, B: Any, out: Any) -> None:
    """``out = A B`` for stacks of k x k (k = 3 or 4), a stack of one broadcasting; the sums in
    numpy's matmul order (left to right). Unrolled per k, ``B``'s entries in registers: 4x
    faster than the generic triple loop (kept for other k)."""
    k = A.shape[1]
    if k == 3:
        _compose3(A, B, out)
    elif k == 4:
        _compose4(A, B, out)
    else:
        sa, sb = A.shape[0] > 1, B.shape[0] > 1
        for i in range(out.shape[0]):
            a, b = A[i if sa else 0], B[i if sb else 0]
            for r in range(k):
                for c in range(k):
                    acc = a[r, 0] * b[0, c]
                    for j in range(1, k):
                        acc += a[r, j] * b[j, c]
                    out[i, r, c] = acc


@_jit
def _compose3(A: Any, B: Any, out: Any) -> None:
    sa, sb = A.shape[0] > 1, B.shape[0] > 1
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


@_jit
def _compose4(A: Any, B: Any, out: Any) -> None:
    sa, sb = A.shape[0] > 1, B.shape[0] > 1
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


@_jit
def _se3_inverse(X: Any, out: Any) -> None:
    for i in range(X.shape[0]):
        m, o = X[i], out[i]
        x, y, z = m[0, 3], m[1, 3], m[2, 3]
        for r in range(3):
            o[r, 0], o[r, 1], o[r, 2] = m[0, r], m[1, r], m[2, r]
            o[r, 3] = -(m[0, r] * x + m[1, r] * y + m[2, r] * z)
        o[3, 0], o[3, 1], o[3, 2], o[3, 3] = 0.0, 0.0, 0.0, 1.0


@_jit
def _orthonormality(R: Any, atol: float, err: Any, ok: Any) -> None:
    for i in range(R.shape[0]):
        m = R[i]
        e = orthonormality_error9(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8])
        err[i] = e
        ok[i] = e <= atol and det9(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]) > 0.0


@_jit
def _canonical(q: Any, out: Any) -> None:
    for i in range(q.shape[0]):
        p = q[i]
        s = canonical_sign(p[0], p[1], p[2], p[3])
        for j in range(4):
            out[i, j] = p[j] * s


@_jit
def _unit(v: Any, out: Any, norms: Any) -> None:
    for i in range(v.shape[0]):
        norms[i] = scaled_unit(v[i], out[i])


@_jit
def _unit4(v: Any, out: Any, norms: Any) -> None:
    """Two passes: the plain ``q / √Σq²`` of :func:`unit4` with no branch (vectorised), then
    :func:`unit4` itself on the rows whose norm left [1e-146, 1e146] (the same bits)."""
    for i in range(v.shape[0]):
        w, x, y, z = v[i, 0], v[i, 1], v[i, 2], v[i, 3]
        n = np.sqrt(w * w + x * x + y * y + z * z)
        out[i, 0], out[i, 1], out[i, 2], out[i, 3], norms[i] = w / n, x / n, y / n, z / n, n
    for i in range(v.shape[0]):
        if not 1e-146 < norms[i] < 1e146:
            w, x, y, z, n = unit4(v[i, 0], v[i, 1], v[i, 2], v[i, 3])
            out[i, 0], out[i, 1], out[i, 2], out[i, 3], norms[i] = w, x, y, z, n


def _rows(x: np.ndarray, k: int) -> np.ndarray:
    """``x`` as C-contiguous float64 rows ``(m, k)``: the array itself when it is one already
    (each numpy call saved is ~0.3 µs of a 10³-element batch's ~5 µs)."""
    if x.ndim == 2 and x.shape[1] == k and x.dtype == np.float64 and x.flags.c_contiguous:
        return x
    return np.ascontiguousarray(x, dtype=np.float64).reshape(-1, k)


def _flat_rows(x: np.ndarray) -> np.ndarray:
    """``x`` as one flat C-contiguous float64 array (a view when it is one already)."""
    if x.dtype == np.float64 and x.flags.c_contiguous:
        return x.reshape(-1)
    return np.ascontiguousarray(x, dtype=np.float64).reshape(-1)


def _flat(out: np.ndarray, k: int) -> np.ndarray:
    """A fresh output as rows ``(m, k)`` (a view)."""
    return out if out.ndim == 2 else out.reshape(-1, k)


def matrix_from_quat(q: np.ndarray) -> np.ndarray:
    out = np.empty(q.shape[:-1] + (3, 3))
    _matrix_from_quat(_rows(q, 4), out.reshape(-1, 9))
    return out


def matrix_from_any_quat(q: np.ndarray) -> tuple[np.ndarray, int]:
    out = np.empty(q.shape[:-1] + (3, 3))
    zeros = _matrix_from_any_quat(_rows(q, 4), out.reshape(-1, 9))
    return out, zeros


def quat_from_matrix(R: np.ndarray) -> np.ndarray:
    out = np.empty(R.shape[:-2] + (4,))
    _quat_from_matrix(_rows(R, 9), _flat(out, 4))
    return out


def canonical_quat_from_matrix(R: np.ndarray) -> np.ndarray:
    out = np.empty(R.shape[:-2] + (4,))
    _canonical_quat_from_matrix(_rows(R, 9), _flat(out, 4))
    return out


def matrix_from_rotvec(v: np.ndarray) -> np.ndarray:
    out = np.empty(v.shape[:-1] + (3, 3))
    par = None if v.size < 3 * PARALLEL_AT else parallel(v.size // 3)
    if par is not None:
        par.matrix_from_rotvec(_flat_rows(v), out.reshape(-1))
        return out
    _matrix_from_rotvec(_rows(v, 3), out.reshape(-1, 9))
    return out


def rotvec_from_matrix(R: np.ndarray) -> np.ndarray:
    out = np.empty(R.shape[:-2] + (3,))
    _rotvec_from_matrix(_rows(R, 9), _flat(out, 3))
    return out


def _pair(a: np.ndarray, b: np.ndarray, ka: int, kb: int) -> tuple[int, ...] | None:
    """The common batch shape when ``a`` and ``b`` (core dims ``ka``, ``kb``) have equal batch
    shapes or one is a single element; None otherwise (numpy broadcasts those)."""
    sa, sb = a.shape[: a.ndim - ka], b.shape[: b.ndim - kb]
    if sa == sb or not sb:
        return sa
    return sb if not sa else None


def _overload(dispatcher: Any, *examples: np.ndarray) -> Callable[..., Any]:
    """The compiled overload of ``dispatcher`` (already called) for the types of ``examples``,
    to call without the dispatcher's type resolution (~0.6 µs a call, of ~5 µs at 10³ rows);
    the dispatcher itself where numba keeps its overloads elsewhere. Callers pass only arrays
    of exactly those types (here: C-contiguous, aligned, writeable float64 of that ndim)."""
    try:
        sig = tuple(numba.typeof(x) for x in examples)  # type: ignore[no-untyped-call]
        entry: Callable[..., Any] = dispatcher.overloads[sig].entry_point
    except (AttributeError, KeyError, TypeError):  # pragma: no cover - numba internals moved
        fallback: Callable[..., Any] = dispatcher
        return fallback
    return entry


#: Rows from which ``rotate`` (one matrix), ``matrix_from_rotvec``, ``quat_multiply`` and
#: ``compose`` run on all of numba's threads (:mod:`posekit._fast._parallel`, measured in
#: docs/performance.md).
PARALLEL_AT = 1 << 16
#: ``POSEKIT_THREADS=1`` keeps the serial kernels (as does ``NUMBA_NUM_THREADS=1``); ``pid``:
#: the process that imported this module (a forked child keeps the serial kernels: numba's
#: ``omp`` layer, GNU OpenMP, is not fork-safe and would terminate the child).
_THREADS = {"on": os.environ.get("POSEKIT_THREADS", "").strip() != "1", "pid": os.getpid()}


def parallel(rows: int) -> Any:
    """The module of two-core kernels (:mod:`posekit._fast._parallel`, imported on the first
    call that wants it) for a batch of ``rows`` rows, or None for the serial kernels: fewer than
    :data:`PARALLEL_AT` rows, ``POSEKIT_THREADS=1``, one numba thread, a forked child, or a
    thread other than the main thread (numba's ``workqueue`` layer aborts the process when two
    threads launch parallel kernels at once: Dask's and thread pools' threads stay serial)."""
    if rows < PARALLEL_AT or not _THREADS["on"] or os.getpid() != _THREADS["pid"]:
        return None
    if threading.current_thread() is not threading.main_thread() or numba.get_num_threads() < 2:
        return None
    from posekit._fast import _parallel

    return _parallel


#: name -> the resolved overload of a kernel's common case (filled on its first call)
_RESOLVED: dict[str, Callable[..., Any]] = {}
_F64 = np.dtype(np.float64)


def quat_multiply_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """``a b`` for float64 ``a``, ``b`` of one shape ``(n, 4)`` (the caller checked dtypes and
    shapes): no reshaping and the resolved overload where both are C-contiguous, aligned and
    writeable. At 10³ rows the loop takes ~2 µs and every ~0.1 µs of checks counts."""
    if a.flags.carray and b.flags.carray:
        out = np.empty(a.shape)
        if a.shape[0] >= PARALLEL_AT and (par := parallel(a.shape[0])) is not None:
            par.quat_multiply(a, b, out)
        elif (call := _RESOLVED.get("quat_multiply")) is not None:
            call(a, b, out)
        else:
            _quat_multiply(a, b, out)
            _RESOLVED["quat_multiply"] = _overload(_quat_multiply, a, b, out)
        return out
    return quat_multiply_(a, b)


def quat_multiply_(a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """``a b`` for ``(..., 4)`` float64 arrays of equal batch shapes or one a single element;
    None for other broadcasting (numpy serves)."""
    batch = _pair(a, b, 1, 1)
    if batch is None:
        return None
    out = np.empty(batch + (4,))
    ra, rb, ro = _rows(a, 4), _rows(b, 4), _flat(out, 4)
    par = None if ro.shape[0] < PARALLEL_AT else parallel(ro.shape[0])
    (_quat_multiply if par is None else par.quat_multiply)(ra, rb, ro)
    return out


def rotate(R: np.ndarray, p: np.ndarray, translate: bool = False) -> np.ndarray | None:
    """``R p`` for ``R (..., 3, 3)``, or ``R p + t`` for ``X (..., 4, 4)`` with ``translate``."""
    if R.ndim == 2:  # one matrix for all points: the specialised loop, no reshaping of R
        out = np.empty(p.shape)
        m = R if R.flags.c_contiguous and R.dtype == np.float64 else np.ascontiguousarray(R, float)
        par = None if out.size < 3 * PARALLEL_AT else parallel(out.size // 3)
        (_rotate_one if par is None else par.rotate_one)(
            m, _flat_rows(p), translate, out.reshape(-1)
        )
        return out
    batch = _pair(R, p, 2, 1)
    if batch is None:
        return None
    k = R.shape[-1]
    out = np.empty(batch + (3,))
    Rf = np.ascontiguousarray(R, dtype=np.float64).reshape(-1, k, k)
    _rotate(Rf, _rows(p, 3), translate, _flat(out, 3))
    return out


def compose(A: np.ndarray, B: np.ndarray) -> np.ndarray | None:
    batch = _pair(A, B, 2, 2)
    if batch is None or A.shape[-2:] != B.shape[-2:]:
        return None
    k = A.shape[-1]
    out = np.empty(batch + (k, k))
    Af = np.ascontiguousarray(A, dtype=np.float64).reshape(-1, k, k)
    Bf = np.ascontiguousarray(B, dtype=np.float64).reshape(-1, k, k)
    of = out.reshape(-1, k, k)
    par = None if of.shape[0] < PARALLEL_AT else parallel(of.shape[0])
    (_compose if par is None else par.compose)(Af, Bf, of)
    return out


def se3_inverse(X: np.ndarray) -> np.ndarray:
    out = np.empty(X.shape)
    _se3_inverse(np.ascontiguousarray(X, dtype=np.float64).reshape(-1, 4, 4), out.reshape(-1, 4, 4))
    return out


def orthonormality(R: np.ndarray, atol: float) -> tuple[np.ndarray, np.ndarray]:
    """``max |RᵀR − I|`` and ``(error ≤ atol) & (det R > 0)``, both ``(...)``."""
    err = np.empty(R.shape[:-2])
    ok = np.empty(R.shape[:-2], dtype=np.bool_)
    _orthonormality(_rows(R, 9), atol, err.reshape(-1), ok.reshape(-1))
    return err, ok


def canonical(q: np.ndarray) -> np.ndarray:
    out = np.empty(q.shape)
    _canonical(_rows(q, 4), _flat(out, 4))
    return out


def unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    k = v.shape[-1]
    out, norms = np.empty(v.shape), np.empty(v.shape[:-1])
    (_unit4 if k == 4 else _unit)(_rows(v, k), _flat(out, k), norms.reshape(-1))
    return out, norms


KERNELS: dict[str, Callable[..., Any]] = {
    **_geodesy.KERNELS,
    "matrix_from_quat": matrix_from_quat,
    "matrix_from_any_quat": matrix_from_any_quat,
    "quat_from_matrix": quat_from_matrix,
    "canonical_quat_from_matrix": canonical_quat_from_matrix,
    "matrix_from_rotvec": matrix_from_rotvec,
    "rotvec_from_matrix": rotvec_from_matrix,
    "quat_multiply": quat_multiply_,
    "quat_multiply_rows": quat_multiply_rows,
    "rotate": rotate,
    "compose": compose,
    "se3_inverse": se3_inverse,
    "orthonormality": orthonormality,
    "canonical": canonical,
    "unit": unit,
}


def _closed_form(loop: Callable[..., None], leaves: Any) -> Callable[..., None]:
    """The closed-form IK loops of posekit.kinematics, compiled (posekit._fast._closed_form)."""
    from posekit._fast._closed_form import compiled

    return compiled(loop, leaves)


KERNELS["closed_form"] = _closed_form

# the Lie kernels (their own module, compiled after the registrations above)
from posekit._fast._lie import KERNELS as _LIE  # noqa: E402

KERNELS.update(_LIE)

# The serial-chain kernels (kinematics FK, Jacobians, numeric IK): they call the formulas
# registered above, so they are imported after them.
from posekit._fast import _chain  # noqa: E402

KERNELS.update(_chain.KERNELS)


def _gnss(name: str) -> Callable[..., Any]:
    """A ``gnss_*`` kernel of :mod:`posekit._fast._gnss`, imported on its first call (so the
    other kernels' load does not pay for it)."""

    def call(*args: Any) -> Any:
        from posekit._fast._gnss import KERNELS as _GNSS

        return _GNSS[name](*args)

    return call


GNSS = ("gnss_satellites", "gnss_model", "gnss_wls_step", "gnss_bancroft_roots", "gnss_dop")
KERNELS.update({k: _gnss(k) for k in GNSS})
