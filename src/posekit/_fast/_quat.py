"""The compiled quaternion batch kernels (numba, ``cache=True``): quaternion <-> matrix, the
quaternion product, the canonical sign and the normalisation of rows (any length; the four
floats of a quaternion in their own two-pass loop). Plain loops over the per-element formulas
of :mod:`posekit.ops._scalar`, registered with numba in :mod:`posekit._fast._shared`; merged
into :data:`posekit._fast._kernels.KERNELS`, reached only through :func:`posekit._fast.kernel`.

Each wrapper takes float64 arrays already checked by the ops function and returns the result
array, or None for a broadcasting pattern it does not loop over (the numpy path then serves).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from posekit._fast import _lanes
from posekit._fast._cache import cached_jit, formula_aware_cache
from posekit._fast._lanes import quat_multiply_row
from posekit._fast._shared import (
    PARALLEL_AT,
    as_rows,
    common_batch,
    out_rows,
    overload_of,
    parallel,
)
from posekit.ops import _scalar
from posekit.ops._scalar import (
    canonical_sign,
    matrix_from_quat9,
    quat_from_matrix9,
    quat_scale,
    scaled_unit,
    unit4,
)

__all__ = [
    "canonical",
    "canonical_quat_from_matrix",
    "matrix_from_any_quat",
    "matrix_from_quat",
    "quat_from_matrix",
    "quat_multiply_",
    "quat_multiply_rows",
    "serial_loop",
    "unit",
]

formula_aware_cache(__file__, _scalar.__file__, _lanes.__file__)
_jit = cached_jit(nogil=True, error_model="numpy")


@_jit
def _matrix_from_quat(q: Any, out: Any) -> None:
    """Flat rows ``4 i + k`` in, ``9 i + j`` out: constant strides, so LLVM vectorises the loop
    (indexed ``q[i, k]`` the row stride is a run-time value and the loop stays scalar, 1.3x
    slower)."""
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


@_jit
def _canonical_quat_from_matrix(R: Any, out: Any) -> None:
    """:func:`quat_from_matrix9` and :func:`canonical_sign` in one pass (``SO3.as_quat``)."""
    for i in range(R.shape[0]):
        m = R[i]
        w, x, y, z = quat_from_matrix9(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8])
        s = canonical_sign(w, x, y, z)
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = w * s, x * s, y * s, z * s


@_jit
def _quat_multiply(a: Any, b: Any, out: Any) -> None:
    """Rows of ``a (n|1, 4)`` times rows of ``b``, a row of one broadcasting: one row a step
    in one vector register (:func:`~posekit._fast._lanes.quat_multiply_row`, the bits of
    ``_scalar.quat_multiply``), on C-contiguous rows."""
    n = out.shape[0]
    sa = 1 if a.shape[0] == n else 0
    sb = 1 if b.shape[0] == n else 0
    for i in range(n):
        quat_multiply_row(a, sa * i, b, sb * i, out, i)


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


def matrix_from_quat(q: np.ndarray) -> np.ndarray | None:
    """Unit quaternions ``(..., 4)`` -> matrices ``(..., 3, 3)``; None for another shape."""
    if q.shape[-1:] != (4,):
        return None  # the numpy path says what is wrong (the loop would write out of bounds)
    out = np.empty(q.shape[:-1] + (3, 3))
    _matrix_from_quat(as_rows(q, 4), out.reshape(-1, 9))
    return out


def matrix_from_any_quat(q: np.ndarray) -> tuple[np.ndarray, int] | None:
    """Quaternions of any norm ``(..., 4)`` -> matrices ``(..., 3, 3)`` and the count of zero
    quaternions (their rows NaN); None for another shape."""
    if q.shape[-1:] != (4,):
        return None
    out = np.empty(q.shape[:-1] + (3, 3))
    zeros = _matrix_from_any_quat(as_rows(q, 4), out.reshape(-1, 9))
    return out, zeros


def quat_from_matrix(R: np.ndarray) -> np.ndarray | None:
    """Rotation matrices ``(..., 3, 3)`` -> quaternions ``(..., 4)``; None for another shape."""
    if R.shape[-2:] != (3, 3):
        return None
    out = np.empty(R.shape[:-2] + (4,))
    _quat_from_matrix(as_rows(R, 9), out_rows(out, 4))
    return out


def canonical_quat_from_matrix(R: np.ndarray) -> np.ndarray | None:
    """Rotation matrices ``(..., 3, 3)`` -> quaternions of canonical sign ``(..., 4)``; None
    for another shape."""
    if R.shape[-2:] != (3, 3):
        return None
    out = np.empty(R.shape[:-2] + (4,))
    _canonical_quat_from_matrix(as_rows(R, 9), out_rows(out, 4))
    return out


#: the resolved loop of :func:`serial_loop` (filled on its first call)
_SERIAL: list[Callable[..., Any]] = []


def serial_loop() -> Callable[..., Any]:
    """``loop(a, b, out)``: rows of ``a`` times rows of ``b`` into ``out``, serial, unchecked:
    the compiled overload of :func:`_quat_multiply` for three C-contiguous, aligned, writeable
    float64 ``(n, 4)`` arrays (callers check that, and fewer than ``PARALLEL_AT`` rows),
    resolved on the first call (:mod:`posekit._fast._kernels` makes it when the kernels load):
    numba's type dispatch costs ~0.1 µs a call, of ~2.4 µs at 10³ rows."""
    if not _SERIAL:
        a, out = np.zeros((1, 4)), np.empty((1, 4))
        _quat_multiply(a, a, out)
        _SERIAL.append(overload_of(_quat_multiply, a, a, out))
    return _SERIAL[0]


def quat_multiply_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """``a b`` for float64 ``a``, ``b`` of one shape ``(n, 4)`` (the caller checked dtypes and
    shapes): no reshaping and the resolved loop where both are C-contiguous, aligned and
    writeable; the two-core loop from ``PARALLEL_AT`` rows."""
    if a.flags.carray and b.flags.carray:
        n = a.shape[0]
        out = np.empty((n, 4))
        if n >= PARALLEL_AT and (par := parallel(n)) is not None:
            par.quat_multiply(a, b, out)
        else:
            serial_loop()(a, b, out)
        return out
    return quat_multiply_(a, b)


def quat_multiply_(a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """``a b`` for ``(..., 4)`` float64 arrays of equal batch shapes or one a single element;
    None for other broadcasting (numpy serves)."""
    batch = common_batch(a, b, 1, 1)
    if batch is None:
        return None
    out = np.empty(batch + (4,))
    ra, rb, ro = as_rows(a, 4), as_rows(b, 4), out_rows(out, 4)
    par = None if ro.shape[0] < PARALLEL_AT else parallel(ro.shape[0])
    (_quat_multiply if par is None else par.quat_multiply)(ra, rb, ro)
    return out


def canonical(q: np.ndarray) -> np.ndarray | None:
    """Quaternions ``(..., 4)`` times their canonical sign; None for another shape."""
    if q.shape[-1:] != (4,):
        return None
    out = np.empty(q.shape)
    _canonical(as_rows(q, 4), out_rows(out, 4))
    return out


def unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Rows ``(..., k)`` over their norms, and the norms ``(...)``; None where ``v`` is not
    float64 (the numpy path keeps float32's dtype) or has no rows of at least one entry."""
    if v.dtype != np.float64 or v.ndim == 0 or v.shape[-1] == 0:
        return None
    k = v.shape[-1]
    out, norms = np.empty(v.shape), np.empty(v.shape[:-1])
    (_unit4 if k == 4 else _unit)(as_rows(v, k), out_rows(out, k), norms.reshape(-1))
    return out, norms
