"""Unit quaternion <-> rotation matrix, ``(..., 4)`` <-> ``(..., 3, 3)``: the standard expansion of
``q (0 + p) q⁻¹`` one way, Shepperd's method the other (the largest of the four ``|w|, |x|, |y|,
|z|`` decides the formula, selected by comparisons over contiguous rows). Re-exported by
:mod:`posekit.ops.quat`, where the rest of the quaternion kernels live.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit._array import blocked, floats
from posekit._fast import kernel
from posekit.errors import InputError
from posekit.ops import _scalar
from posekit.ops._quat_input import _check_quats
from posekit.ops._scalar import matrix_from_quat9, quat_from_matrix9, quat_scale

__all__ = [
    "matrix_from_any_quat",
    "matrix_from_quat",
    "quat_from_matrix",
    "quat_rows_from_matrix",
    "raw_rows_from_matrix",
    "write_matrix_from_quat",
    "write_off_diagonal",
    "write_quat_from_matrix",
]


def matrix_from_quat(q: np.ndarray) -> np.ndarray:
    """Unit ``(..., 4)`` -> ``(..., 3, 3)`` (the standard expansion of ``q (0 + p) q⁻¹``)."""
    q = floats(q, "q")
    if q.shape == (4,):
        return np.array(matrix_from_quat_one(*q.tolist()))
    _check_quats(q)
    fast = kernel("matrix_from_quat", q.size)
    if fast is not None and (out := fast(q)) is not None:
        return out
    return blocked(
        lambda qb, out: write_matrix_from_quat(qb[..., 0], qb[..., 1], qb[..., 2], qb[..., 3], out),
        q,
        1,
        (3, 3),
    )


def matrix_from_any_quat(q: np.ndarray) -> tuple[np.ndarray, int]:
    """Quaternions of any non-zero norm ``(..., 4)`` -> ``(..., 3, 3)`` in one pass, and the
    number of zero quaternions among them (their matrices are NaN; callers refuse them by name).

    No separate normalisation: the expansion of :func:`matrix_from_quat` with ``2/|q|²`` in
    place of 2 (:func:`posekit.ops._scalar.quat_scale`; rescaled by ``max |qᵢ|`` first where
    ``|q|`` leaves ``[1e-146, 1e146]``). NaN or inf in: a NaN matrix.
    """
    q = floats(q, "q")
    if q.shape == (4,):
        w, x, y, z, s = quat_scale(*q.tolist())
        m = matrix_from_quat9(w, x, y, z, s)
        zero = s != s and not (w or x or y or z)
        return np.array(m).reshape(3, 3), int(zero)
    _check_quats(q)
    fast = kernel("matrix_from_any_quat", q.size)
    if fast is not None and (out := fast(q)) is not None:
        return out
    return _any_quat_blocks(q)


def _any_quat_blocks(q: np.ndarray) -> tuple[np.ndarray, int]:
    """The numpy path of :func:`matrix_from_any_quat` in blocks of
    :data:`posekit._array.BLOCK` rows; returns the matrices and the zero count.

    No workspace: a per-call workspace of several rows cost 300-480 fresh pages (page faults)
    a call at 1e4 (measured, glibc). The kernel's temporaries are 32 KiB, well under glibc's
    mmap threshold (128 KiB) and its trim trigger (64 KiB frees), so they come from and return
    to the heap (blocks of 8192 rows, 64 KiB temporaries: measured 40-350 faults a call)."""
    zeros = [0]

    def block(qb: np.ndarray, out: np.ndarray) -> None:
        zeros[0] += _write_matrix_from_any_quat(qb, out)

    return blocked(block, q, 1, (3, 3)), zeros[0]


def _write_matrix_from_any_quat(q: np.ndarray, out: np.ndarray) -> int:
    """Kernel of :func:`matrix_from_any_quat` on a block ``q (m, 4)``, ``out (m, 3, 3)``;
    returns the zero count. ``2/|q|²`` (summed as the formula sums), then
    :func:`write_matrix_from_quat` on the strided columns of ``q`` (no transposed copy): the
    formula of :func:`posekit.ops._scalar.matrix_from_quat9` operation for operation, so equal
    to the compiled loop bit for bit."""
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    ss = w * w
    ss += x * x  # ((w² + x²) + y²) + z²
    ss += y * y
    ss += z * z
    zeros = 0
    if not (ss.min(initial=np.inf) > _scalar.SS_LOW and ss.max(initial=0.0) < _scalar.SS_HIGH):
        q4 = q.T.copy()
        zeros = _rescale_rows(q4, ss)  # NaN, inf, zero, huge or tiny norms
        w, x, y, z = q4
    np.divide(2.0, ss, out=ss)  # the scale 2/|q|²
    write_matrix_from_quat(w, x, y, z, out, ss)
    return zeros


def _rescale_rows(q4: np.ndarray, ss: np.ndarray) -> int:
    """:func:`posekit.ops._scalar.quat_scale`'s slow branch on the rows ``(4, m)`` whose ``ss``
    left its range, in place: ``q / max |qᵢ|`` and its ``|q|²``, NaN ``ss`` for NaN, inf and
    zero quaternions; returns the zero count."""
    bad = ~((ss > _scalar.SS_LOW) & (ss < _scalar.SS_HIGH))
    qb = q4[:, bad]
    big = np.max(np.abs(qb), axis=0)  # NaN propagates
    qs = qb / big
    sw, sx, sy, sz = qs
    sb = sw * sw + sx * sx + sy * sy + sz * sz
    sb[np.isnan(big) | (big == 0) | (big == np.inf)] = np.nan
    q4[:, bad] = qs
    ss[bad] = sb
    return int(np.count_nonzero(big == 0))


def matrix_from_quat_one(
    w: float, x: float, y: float, z: float, scale: float = 2.0
) -> list[list[float]]:
    """One matrix in Python floats (:func:`posekit.ops._scalar.matrix_from_quat9`, the formulas
    of :func:`write_matrix_from_quat`)."""
    m = matrix_from_quat9(w, x, y, z, scale)
    return [list(m[0:3]), list(m[3:6]), list(m[6:9])]


def write_matrix_from_quat(
    w: Any, x: Any, y: Any, z: Any, out: np.ndarray, scale: Any = None
) -> None:
    """Write the rotation matrix of ``(w, x, y, z)`` into ``out (..., 3, 3)``.

    ``scale`` is ``2/|q|²`` for a quaternion that is not unit (default: 2, unit quaternions).
    """
    if scale is None:
        x2, y2, z2 = x + x, y + y, z + z
    else:
        x2, y2, z2 = x * scale, y * scale, z * scale
    xx, yy, zz = x * x2, y * y2, z * z2
    # written straight into the output (no temporaries for the nine entries)
    np.subtract(1.0, yy + zz, out=out[..., 0, 0])
    np.subtract(1.0, xx + zz, out=out[..., 1, 1])
    np.subtract(1.0, xx + yy, out=out[..., 2, 2])
    write_off_diagonal(w, x, y, x2, y2, z2, out)


def write_off_diagonal(w: Any, x: Any, y: Any, x2: Any, y2: Any, z2: Any, out: np.ndarray) -> None:
    """The six off-diagonal entries of the rotation matrix of ``(w, x, y, z)`` into
    ``out (..., 3, 3)``, from ``x2, y2, z2`` = ``(x, y, z)`` times ``2/|q|²``."""
    xy, xz, yz = x * y2, x * z2, y * z2
    wx, wy, wz = w * x2, w * y2, w * z2
    np.subtract(xy, wz, out=out[..., 0, 1])
    np.add(xy, wz, out=out[..., 1, 0])
    np.add(xz, wy, out=out[..., 0, 2])
    np.subtract(xz, wy, out=out[..., 2, 0])
    np.subtract(yz, wx, out=out[..., 1, 2])
    np.add(yz, wx, out=out[..., 2, 1])


def quat_from_matrix(R: np.ndarray) -> np.ndarray:
    """``(..., 3, 3)`` -> unit ``(..., 4)`` with ``w ≥ 0``, robust for every rotation.

    Row k of the symmetric matrix ``K`` below equals ``4 q_k q``; take the row of the largest
    diagonal entry (``4 q_k² ≥ 1``, so never a small divisor) and normalise it (Shepperd 1978,
    in the vectorised form of Bar-Itzhack 2000). Slightly non-orthonormal input gives the
    quaternion of a nearby rotation. NaN in gives NaN out.
    """
    R = floats(R, "R")
    if R.shape == (3, 3):
        return np.array(_quat_from_matrix_one(R.tolist()))
    if R.shape[-2:] != (3, 3):
        raise InputError(f"expected rotation matrices of shape (..., 3, 3), got shape {R.shape}")
    fast = kernel("quat_from_matrix", R.size)
    if fast is not None and (out := fast(R)) is not None:
        return out
    return blocked(write_quat_from_matrix, R, 2, (4,))


def _quat_from_matrix_one(m: list[list[float]]) -> list[float]:
    """One matrix in Python floats (:func:`posekit.ops._scalar.quat_from_matrix9`, the method
    of the kernel; ~10x faster than numpy for one)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = m
    return list(quat_from_matrix9(r00, r01, r02, r10, r11, r12, r20, r21, r22))


def write_quat_from_matrix(R: np.ndarray, out: np.ndarray) -> None:
    """Kernel of :func:`quat_from_matrix`: writes ``(..., 4)`` into the C-contiguous ``out``."""
    o = out.reshape(-1, 4)
    o[:, 0], o[:, 1], o[:, 2], o[:, 3] = quat_rows_from_matrix(R)


def raw_rows_from_matrix(R: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``R (..., 3, 3)`` -> the row ``(w, x, y, z)`` of ``K`` (``4 q_k q``, Shepperd 1978) of the
    largest diagonal entry, flattened, not normalised (:func:`posekit.ops._scalar.quat_rows9`
    on arrays).

    Works on the nine entries as contiguous rows (one transposing copy), picks the largest
    diagonal entry of ``K`` by comparisons (ties: the first, like ``argmax``) and selects that
    row of ``K`` with ``np.where``: 2x faster than materialising ``K`` and gathering.
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = np.ascontiguousarray(R.reshape(-1, 9).T)
    t, u = r11 + r22, r11 - r22
    p, m = 1.0 + r00, 1.0 - r00
    d0, d1, d2, d3 = p + t, p - t, m + u, m - u  # 4w², 4x², 4y², 4z²
    s01, s02, s03 = r21 - r12, r02 - r20, r10 - r01  # 4wx, 4wy, 4wz
    s12, s13, s23 = r01 + r10, r02 + r20, r12 + r21  # 4xy, 4xz, 4yz
    c1 = d1 > d0
    c3 = d3 > d2
    hi = np.where(c3, d3, d2) > np.where(c1, d1, d0)
    k1, k2, k3 = c1 & ~hi, hi & ~c3, hi & c3
    w = np.where(k3, s03, np.where(k2, s02, np.where(k1, s01, d0)))
    x = np.where(k3, s13, np.where(k2, s12, np.where(k1, d1, s01)))
    y = np.where(k3, s23, np.where(k2, d2, np.where(k1, s12, s02)))
    z = np.where(k3, d3, np.where(k2, s23, np.where(k1, s13, s03)))
    return w, x, y, z


def quat_rows_from_matrix(R: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Unit quaternions of ``R (..., 3, 3)`` as four contiguous rows ``w, x, y, z`` (flattened),
    w ≥ 0: the row of :func:`raw_rows_from_matrix`, normalised."""
    w, x, y, z = raw_rows_from_matrix(R)
    n = np.sqrt(w * w + x * x + y * y + z * z)
    n = np.where(w < 0, -n, n)  # w ≥ 0 on return; w = ±0 keeps the largest component > 0
    return w / n, x / n, y / n, z / n
