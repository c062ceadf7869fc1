"""Unit-quaternion kernels, Hamilton convention, scalar first ``(w, x, y, z)`` as in the lecture
(``q = s + v``, ``i² = j² = k² = ijk = −1``). Shapes ``(..., 4)``, broadcasting.

``q`` and ``−q`` are the same rotation. Lecture table "Quaternionen (2)": inverse ``s − v``,
change of frame ``0 + x' = q (0 + x) q⁻¹``, composition ``q₁ q₂``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit._array import blocked
from posekit._fast import kernel
from posekit.errors import InputError
from posekit.ops import _scalar
from posekit.ops._scalar import matrix_from_quat9, quat_from_matrix9, quat_scale, rotvec_from_quat4
from posekit.ops.vec import norm, unit

_F64 = np.dtype(np.float64)

__all__ = [
    "angle_between",
    "canonical",
    "canonical_quat_from_matrix",
    "conjugate",
    "inverse",
    "matrix_from_any_quat",
    "matrix_from_quat",
    "multiply",
    "normalize",
    "quat_from_axis_angle",
    "quat_from_matrix",
    "quat_from_rotvec",
    "rotate",
    "rotate_sandwich",
    "rotvec_from_quat",
    "slerp",
    "write_matrix_from_quat",
    "write_quat_from_matrix",
    "write_rotvec_from_quat",
    "write_rotvec_from_rows",
]


def multiply(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Hamilton product ``q₁ q₂`` (apply q₂ first, then q₁), ``(..., 4)``, broadcasting.

    Raises ``InputError`` for arrays whose last axis is not 4 (NaN and inf give NaN entries).
    """
    if type(q1) is np.ndarray and type(q2) is np.ndarray and q1.dtype is _F64 is q2.dtype:
        s = q1.shape
        if s == q2.shape and len(s) == 2 and s[1] == 4:  # the common call: (n, 4) x (n, 4)
            rows = kernel("quat_multiply_rows", 8 * s[0])  # its fixed cost counts at 10³ rows
            if rows is not None and (out := rows(q1, q2)) is not None:
                return out
    else:
        q1, q2 = np.asarray(q1, dtype=np.float64), np.asarray(q2, dtype=np.float64)
    if q1.ndim == 1 and q2.ndim == 1 and q1.size == 4 == q2.size:  # one: Python floats, 8x faster
        (w1, x1, y1, z1), (w2, x2, y2, z2) = q1.tolist(), q2.tolist()
        return np.array(
            [
                w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            ]
        )  # (posekit.ops._scalar.quat_multiply written out: a call costs ~0.2 µs of ~2)
    if q1.shape[-1:] != (4,) or q2.shape[-1:] != (4,):
        raise InputError(f"expected quaternions of shape (..., 4), got {q1.shape} and {q2.shape}")
    fast = kernel("quat_multiply", q1.size + q2.size)
    if fast is not None and (out := fast(q1, q2)) is not None:
        return out
    w1, x1, y1, z1 = np.moveaxis(q1, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(q2, -1, 0)
    with np.errstate(invalid="ignore", over="ignore"):  # inf/NaN: NaN out, no warning
        try:
            return _product(w1, x1, y1, z1, w2, x2, y2, z2)
        except ValueError:
            raise _mismatch("multiply", "quaternions", q1.shape, q2.shape) from None


def _mismatch(what: str, second: str, a: tuple[int, ...], b: tuple[int, ...]) -> InputError:
    return InputError(
        f"cannot {what} quaternions of shape {a} and {second} of shape {b}: their batch shapes "
        f"{a[:-1]} and {b[:-1]} do not broadcast"
    )


def _product(*c: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1, w2, x2, y2, z2 = c
    return np.stack(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ],
        axis=-1,
    )


def _rows(x: Any, k: int, name: str) -> np.ndarray:
    """``x`` as float64 ``(..., k)``; ``InputError`` saying what came otherwise."""
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"expected {name} of shape (..., {k}), got {type(x).__name__}") from exc
    if a.shape[-1:] != (k,):
        raise InputError(f"expected {name} of shape (..., {k}), got shape {a.shape}")
    return a


def _check_quats(q: np.ndarray) -> None:
    """``InputError`` unless ``q`` is ``(..., 4)`` (the batch kernels would read other rows)."""
    if q.shape[-1:] != (4,):
        raise InputError(f"expected quaternions of shape (..., 4), got shape {q.shape}")


def _quats(q: Any) -> np.ndarray:
    return _rows(q, 4, "quaternions")


def _points(p: Any) -> np.ndarray:
    return _rows(p, 3, "points")


def conjugate(q: np.ndarray) -> np.ndarray:
    """``s − v``: the inverse of a unit quaternion, ``(..., 4)``."""
    return _quats(q) * np.array([1.0, -1.0, -1.0, -1.0])


def inverse(q: np.ndarray) -> np.ndarray:
    """``q⁻¹ = (s − v) / |q|²`` for any non-zero quaternion, ``(..., 4)``."""
    q = _quats(q)
    n = norm(q)[..., None]  # scaled: |q|² of 1e200 (or 1e-200) would overflow (underflow)
    with np.errstate(invalid="ignore", divide="ignore"):  # zero: NaN; inf: NaN (0 · inf)
        return conjugate(q) / n / n


def normalize(q: np.ndarray) -> np.ndarray:
    """``q / |q|``; a zero quaternion gives NaN (the object layer refuses it with a message)."""
    return unit(np.asarray(q, dtype=np.float64))[0]


def canonical(q: np.ndarray) -> np.ndarray:
    """The representative with ``w > 0``; where ``w = 0``, the first non-zero of x, y, z is > 0.

    Deterministic, so equal rotations give equal quaternions (up to rounding).
    """
    q = np.asarray(q, dtype=np.float64)
    if q.shape == (4,):
        first = next((c for c in q.tolist() if c != 0), 0.0)
        return -q if first < 0 else q.copy()
    _check_quats(q)
    fast = kernel("canonical", q.size)
    if fast is not None and (out := fast(q)) is not None:
        return out
    w = q[..., 0]
    if not (w == 0).any():  # the usual case: the sign of w decides (NaN: kept)
        return q * np.where(w < 0, -1.0, 1.0)[..., None]
    sign = np.ones(q.shape[:-1])
    undecided = np.ones(q.shape[:-1], dtype=bool)
    for c in range(4):
        comp = q[..., c]
        sign = np.where(undecided & (comp < 0), -1.0, sign)
        undecided &= comp == 0
    return q * sign[..., None]


def rotate_sandwich(q: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The lecture's ``0 + p' = q (0 + p) q⁻¹`` literally, ``(..., 4)``, ``(..., 3)`` -> ``(..., 3)``."""
    q, p = _quats(q), _points(p)
    p0 = np.concatenate([np.zeros(p.shape[:-1] + (1,)), p], axis=-1)
    try:
        qp = multiply(q, p0)
    except InputError:
        raise _mismatch("rotate", "points", q.shape, p.shape) from None
    return multiply(qp, inverse(q))[..., 1:]


def rotate(q: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Fast equivalent of :func:`rotate_sandwich` for unit q: ``p + w t + v × t``, ``t = 2 v × p``."""
    q, p = _quats(q), _points(p)
    w = q[..., :1]
    v = q[..., 1:]
    try:
        t = 2.0 * np.cross(v, p)
    except ValueError:
        raise _mismatch("rotate", "points", q.shape, p.shape) from None
    return p + w * t + np.cross(v, t)


def matrix_from_quat(q: np.ndarray) -> np.ndarray:
    """Unit ``(..., 4)`` -> ``(..., 3, 3)`` (the standard expansion of ``q (0 + p) q⁻¹``)."""
    q = np.asarray(q, dtype=np.float64)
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
    q = np.asarray(q, dtype=np.float64)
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
    R = np.asarray(R, dtype=np.float64)
    if R.shape == (3, 3):
        return np.array(_quat_from_matrix_one(R.tolist()))
    if R.shape[-2:] != (3, 3):
        raise InputError(f"expected rotation matrices of shape (..., 3, 3), got shape {R.shape}")
    fast = kernel("quat_from_matrix", R.size)
    if fast is not None and (out := fast(R)) is not None:
        return out
    return blocked(write_quat_from_matrix, R, 2, (4,))


def canonical_quat_from_matrix(R: np.ndarray) -> np.ndarray:
    """``canonical(quat_from_matrix(R))`` in one pass where compiled (``SO3.as_quat``):
    ``(..., 3, 3)`` -> ``(..., 4)``, ``w > 0``; at ``w = 0`` the first non-zero of x, y, z > 0."""
    R = np.asarray(R, dtype=np.float64)
    fast = kernel("canonical_quat_from_matrix", R.size) if R.ndim > 2 else None
    if fast is not None and (out := fast(R)) is not None:
        return out
    return canonical(quat_from_matrix(R))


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


def quat_from_rotvec(v: np.ndarray) -> np.ndarray:
    """Rotation vector ``(..., 3)`` -> ``(..., 4)``: ``(cos θ/2, sin(θ/2)/θ · v)``, series near 0."""
    v = np.asarray(v, dtype=np.float64)
    theta = np.asarray(norm(v))  # scaled: |v| of 1e200 does not overflow to inf (NaN q)
    half = 0.5 * theta
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # the unused branch
        k = np.where(
            theta < 1e-4,
            0.5 - theta * theta / 48.0,
            np.sin(half) / np.where(theta == 0, 1.0, theta),
        )
    return np.concatenate([np.cos(half)[..., None], k[..., None] * v], axis=-1)


def quat_from_axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Lecture: ``s = cos(θ/2)``, ``v = n sin(θ/2)``; the axis is normalised."""
    n = unit(np.asarray(axis, dtype=np.float64))[0]
    half = 0.5 * np.asarray(angle)[..., None]
    return np.concatenate([np.cos(half), np.sin(half) * n], axis=-1)


def rotvec_from_quat(q: np.ndarray) -> np.ndarray:
    """``(..., 4)`` -> rotation vector ``(..., 3)`` with angle in ``[0, π]``.

    ``θ = 2 atan2(|v|, |w|)``, ``v · θ/|v|``; the factor ``2 atan(x)/x / |w|`` by series where
    ``x = |v|/|w|`` is tiny, so angles near 0 keep full relative accuracy. At exactly π
    (``w = ±0``) the sign follows :func:`canonical` (first non-zero of x, y, z positive), so ``q``
    and ``−q`` give the same vector.
    """
    q = np.asarray(q, dtype=np.float64)
    if q.ndim == 1:
        return np.array(_rotvec_from_quat_one(q.tolist()))
    return blocked(write_rotvec_from_quat, q, 1, (3,))


def _rotvec_from_quat_one(q: list[float]) -> list[float]:
    """One quaternion in Python floats (:func:`posekit.ops._scalar.rotvec_from_quat4`)."""
    w, x, y, z = q
    return list(rotvec_from_quat4(w, x, y, z))


def write_rotvec_from_quat(q: np.ndarray, out: np.ndarray) -> None:
    """Kernel of :func:`rotvec_from_quat`: writes ``(..., 3)`` into the C-contiguous ``out``."""
    w, x, y, z = np.ascontiguousarray(q.reshape(-1, 4).T)
    write_rotvec_from_rows(w, x, y, z, out)


def write_rotvec_from_rows(
    w: np.ndarray, x: np.ndarray, y: np.ndarray, z: np.ndarray, out: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Rotation vectors of quaternion rows (any sign) into ``out (..., 3)``; see :func:`rotvec_from_quat`.

    Returns the unsigned factor ``2 atan2(|v|, |w|)/|v|`` (``θ/sin(θ/2)`` for a unit ``q``) and
    ``|w|``: their product over 2 is ``(θ/2) cot(θ/2)``, which the SE(3) logarithm reuses.
    """
    flip = w < 0
    at_pi = w == 0
    if np.any(at_pi):  # canonical sign at π: the first non-zero of x, y, z positive
        first = np.where(x != 0, x, np.where(y != 0, y, z))
        flip = flip | (at_pi & (first < 0))
    sign = np.where(flip, -1.0, 1.0)
    w = np.abs(w)  # also turns −0.0 into +0.0, so r below is +inf, not −inf
    n = np.sqrt(x * x + y * y + z * z)
    tiny = n < 1e-146  # the squares underflowed (|v| < ~1e-154): the scaled norm there
    if tiny.any():
        n = np.where(tiny, np.hypot(np.hypot(x, y), z), n)
    r = n / w
    closed = 2.0 * np.arctan2(n, w) / n
    series = 2.0 / w * (1.0 - r * r * (1.0 / 3.0 - r * r / 5.0))
    factor = np.where(r < 1e-3, series, closed)
    if np.any(n == 0):  # the identity (any w ≠ 0, even subnormal) or the zero quaternion (NaN)
        factor = np.where(n == 0, np.where(w > 0, 0.0, np.nan), factor)
    signed = factor * sign
    o = out.reshape(-1, 3)
    o[:, 0], o[:, 1], o[:, 2] = x * signed, y * signed, z * signed
    return factor, w


def angle_between(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Rotation angle of ``q₁⁻¹ q₂`` in ``[0, π]``, ``4 atan2(|q₁ − q₂|, |q₁ + q₂|)`` on the near sign.

    Accurate for small and for near-π angles (no ``arccos`` of a dot product).
    """
    d = np.sum(q1 * q2, axis=-1, keepdims=True)
    q2 = np.where(d < 0, -q2, q2)
    return 4.0 * np.arctan2(norm(q1 - q2), norm(q1 + q2))


def slerp(q0: np.ndarray, q1: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Spherical linear interpolation on the shortest arc, ``t`` in ``[0, 1]`` (broadcasting).

    ``q1`` is replaced by ``−q1`` when ``q0 · q1 < 0`` (so antipodal endpoints, the same
    rotation, give a constant path). ``Ω = 2 atan2(|q0 − q1|, |q0 + q1|)`` is the angle between
    the two unit 4-vectors (half the rotation angle);
    weights ``sin((1−t)Ω)/sin Ω`` and ``sin(tΩ)/sin Ω``, linear (then normalised) where Ω < 1e-6.
    """
    t = np.asarray(t, dtype=np.float64)[..., None]
    d = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(d < 0, -q1, q1)
    gap = np.linalg.norm(q0 - q1, axis=-1, keepdims=True)
    omega = 2.0 * np.arctan2(gap, np.linalg.norm(q0 + q1, axis=-1, keepdims=True))
    s = np.sin(omega)
    tiny = omega < 1e-6
    with np.errstate(invalid="ignore", divide="ignore"):
        w0 = np.where(tiny, 1.0 - t, np.sin((1.0 - t) * omega) / s)
        w1 = np.where(tiny, t, np.sin(t * omega) / s)
    return normalize(w0 * q0 + w1 * q1)
