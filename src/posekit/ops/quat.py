"""Unit-quaternion kernels, Hamilton convention, scalar first ``(w, x, y, z)`` as in the lecture
(``q = s + v``, ``i² = j² = k² = ijk = −1``). Shapes ``(..., 4)``, broadcasting.

``q`` and ``−q`` are the same rotation. Lecture table "Quaternionen (2)": inverse ``s − v``,
change of frame ``0 + x' = q (0 + x) q⁻¹``, composition ``q₁ q₂``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from posekit._array import floats
from posekit._cores import PARALLEL_AT
from posekit._fast import ACTIVE, kernel
from posekit.errors import InputError
from posekit.ops._quat_input import _check_quats, _mismatch, _points, _quats
from posekit.ops._quat_matrix import (  # re-exported: the matrix conversions' own module
    matrix_from_any_quat,
    matrix_from_quat,
    quat_from_matrix,
    write_matrix_from_quat,
    write_quat_from_matrix,
)
from posekit.ops._quat_rotvec import (  # re-exported: the rotation-vector conversions' module
    quat_from_axis_angle,
    quat_from_rotvec,
    rotvec_from_quat,
    write_rotvec_from_quat,
    write_rotvec_from_rows,
)
from posekit.ops.vec import norm, unit

_F64 = np.dtype(np.float64)
_ARRAY = np.ndarray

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
    "slerp_unit",
    "write_matrix_from_quat",
    "write_quat_from_matrix",
    "write_rotvec_from_quat",
    "write_rotvec_from_rows",
]


def multiply(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Hamilton product ``q₁ q₂`` (apply q₂ first, then q₁), ``(..., 4)``, broadcasting.

    Raises ``InputError`` for arrays whose last axis is not 4 (NaN and inf give NaN entries).
    """
    if type(q1) is _ARRAY is type(q2) and q1.dtype is _F64 is q2.dtype:
        s = q1.shape  # (each ~0.05 µs of checks counts: the compiled loop takes ~1.5 µs at 10³)
        if s == q2.shape and len(s) == 2 and s[1] == 4:  # the common call: (n, 4) x (n, 4)
            loop = ACTIVE.get("quat_multiply_serial")  # the compiled loop itself, once loaded
            if loop is not None and s[0] < PARALLEL_AT and q1.flags.carray and q2.flags.carray:
                loop(q1, q2, out := np.empty(s))  # (what _fast._quat.serial_loop asks)
                return out
            rows = kernel("quat_multiply_rows", 8 * s[0])
            if rows is not None and (out := rows(q1, q2)) is not None:
                return out
    else:
        q1, q2 = floats(q1, "q1"), floats(q2, "q2")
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


def conjugate(q: np.ndarray) -> np.ndarray:
    """``s − v``: the inverse of a unit quaternion, ``(..., 4)``."""
    return _quats(q) * np.array([1.0, -1.0, -1.0, -1.0])


def inverse(q: np.ndarray) -> np.ndarray:
    """``q⁻¹ = (s − v) / |q|²`` for any non-zero quaternion, ``(..., 4)``."""
    q = _quats(q)
    n = norm(q)[..., None]  # scaled: |q|² of 1e200 (or 1e-200) would overflow (underflow)
    # zero: NaN; inf: NaN (0 · inf); a subnormal |q| (1e-320): inf, the inverse beyond range
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        return conjugate(q) / n / n


def normalize(q: np.ndarray) -> np.ndarray:
    """``q / |q|``; a zero quaternion gives NaN (the object layer refuses it with a message)."""
    if type(q) is np.ndarray and q.dtype is _F64 and q.ndim and q.shape[-1] == 4:
        return unit(q)[0]  # (a float64 (..., 4) array as it is: 0.05 µs of checks, not 0.2)
    return unit(_quats(q))[0]


def canonical(q: np.ndarray) -> np.ndarray:
    """The representative with ``w > 0``; where ``w = 0``, the first non-zero of x, y, z is > 0.

    Deterministic, so equal rotations give equal quaternions (up to rounding).
    """
    q = floats(q, "q")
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
    """Fast equivalent of :func:`rotate_sandwich` for unit q: ``p + w t + v × t``, ``t = 2 v × p``.

    Written out by components (``np.cross``'s sums, the same numbers): one element in Python
    floats (38 µs through ``np.cross`` before, ~1.5 now), a batch in about half the time of
    two ``np.cross`` calls, under one errstate (an inf gave numpy's RuntimeWarning: NaN out).
    """
    q, p = _quats(q), _points(p)
    if q.ndim == 1 and p.ndim == 1:
        (w, x, y, z), (a, b, c) = q.tolist(), p.tolist()
        u, v, s = 2.0 * (y * c - z * b), 2.0 * (z * a - x * c), 2.0 * (x * b - y * a)
        return np.array(
            [a + w * u + (y * s - z * v), b + w * v + (z * u - x * s), c + w * s + (x * v - y * u)]
        )
    w, x, y, z = np.moveaxis(q, -1, 0)
    a, b, c = np.moveaxis(p, -1, 0)
    with np.errstate(invalid="ignore", over="ignore"):
        try:
            u, v, s = _cross(x, y, z, a, b, c)
        except ValueError:
            raise _mismatch("rotate", "points", q.shape, p.shape) from None
        u *= 2.0
        v *= 2.0
        s *= 2.0
        out = np.empty(u.shape + (3,))
        rows = zip((a, b, c), (u, v, s), _cross(x, y, z, u, v, s), strict=True)
        for k, (pk, tk, ck) in enumerate(rows):  # p + w t + v × t, into the output's columns
            np.multiply(w, tk, out=tk)
            np.add(pk, tk, out=tk)
            np.add(tk, ck, out=out[..., k])
    return out


def _cross(
    x: np.ndarray, y: np.ndarray, z: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(x, y, z) × (a, b, c)`` by components, ``np.cross``'s products and differences."""
    return y * c - z * b, z * a - x * c, x * b - y * a


def canonical_quat_from_matrix(R: np.ndarray) -> np.ndarray:
    """``canonical(quat_from_matrix(R))`` in one pass where compiled (``SO3.as_quat``):
    ``(..., 3, 3)`` -> ``(..., 4)``, ``w > 0``; at ``w = 0`` the first non-zero of x, y, z > 0."""
    R = floats(R, "R")
    fast = kernel("canonical_quat_from_matrix", R.size) if R.ndim > 2 else None
    if fast is not None and (out := fast(R)) is not None:
        return out
    return canonical(quat_from_matrix(R))


def angle_between(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Rotation angle of ``q₁⁻¹ q₂`` in ``[0, π]``, ``4 atan2(|q₁ − q₂|, |q₁ + q₂|)`` on the near sign.

    Accurate for small and for near-π angles (no ``arccos`` of a dot product). Quaternions of
    any non-zero norm: those not unit to 1e-15 in ``|q|²`` are normalised first (of unequal
    norms the formula's angle is no rotation's); a zero quaternion gives NaN.
    """
    q1, q2 = _quats(q1), _quats(q2)
    if q1.shape == (4,) == q2.shape:  # one pair: Python floats
        return np.float64(_angle_one(q1.tolist(), q2.tolist()))
    if not (_unit_rows(q1) and _unit_rows(q2)):
        q1, q2 = normalize(q1), normalize(q2)
    try:
        d = np.einsum("...i,...i->...", q1, q2)[..., None]
    except ValueError:
        raise _mismatch("compare", "quaternions", q1.shape, q2.shape) from None
    q2 = np.where(d < 0, -q2, q2)
    a, b = q1 - q2, q1 + q2  # unit quaternions: the plain norms (no overflow, no underflow)
    return 4.0 * np.arctan2(
        np.sqrt(np.einsum("...i,...i->...", a, a)), np.sqrt(np.einsum("...i,...i->...", b, b))
    )


def _angle_one(q1: list[float], q2: list[float]) -> float:
    """:func:`angle_between` of one pair in Python floats (the batch's steps)."""
    a, b, c, d = q1
    e, f, g, h = q2
    if not (
        abs(a * a + b * b + c * c + d * d - 1.0) <= 1e-15
        and abs(e * e + f * f + g * g + h * h - 1.0) <= 1e-15
    ):
        (a, b, c, d), (e, f, g, h) = _unit_one(q1), _unit_one(q2)
    if a * e + b * f + c * g + d * h < 0:
        e, f, g, h = -e, -f, -g, -h
    gap = math.sqrt((a - e) * (a - e) + (b - f) * (b - f) + (c - g) * (c - g) + (d - h) * (d - h))
    span = math.sqrt((a + e) * (a + e) + (b + f) * (b + f) + (c + g) * (c + g) + (d + h) * (d + h))
    return 4.0 * math.atan2(gap, span)


def slerp(q0: np.ndarray, q1: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Spherical linear interpolation on the shortest arc, ``t`` in ``[0, 1]`` (broadcasting).

    Quaternions ``(..., 4)`` of any non-zero norm: those not unit to ~1e-15 are normalised
    first (a zero one gives NaN), as the interpolated rotation does not depend on the norms (on
    the raw 4-vectors the angle ``Ω`` of :func:`slerp_unit` would be wrong). ``t`` outside
    ``[0, 1]`` continues the same arc.
    """
    if type(q0) is not np.ndarray or q0.dtype is not _F64:  # (arrays: no conversion, 0.1 µs)
        q0 = _quats(q0)
    if type(q1) is not np.ndarray or q1.dtype is not _F64:
        q1 = _quats(q1)
    if type(t) is float and q0.shape == (4,) == q1.shape:  # one: Python floats, 8x faster
        return np.array(_slerp_one(q0.tolist(), q1.tolist(), t, True))
    t = _times(t)
    if q0.shape == (4,) == q1.shape and t.ndim == 0:
        return np.array(_slerp_one(q0.tolist(), q1.tolist(), float(t), True))
    _check_quats(q0)
    _check_quats(q1)
    if not (_unit_rows(q0) and _unit_rows(q1)):
        q0, q1 = normalize(q0), normalize(q1)
    return _slerp_checked(q0, q1, t)


def slerp_unit(q0: np.ndarray, q1: np.ndarray, t: np.ndarray) -> np.ndarray:
    """:func:`slerp` of unit quaternions ``(..., 4)`` (float64 arrays), trusted to be unit and
    not checked (``SO3.slerp``: the quaternions of its matrices).

    ``q1`` is replaced by ``−q1`` when ``q0 · q1 < 0`` (so antipodal endpoints, the same
    rotation, give a constant path). ``Ω = 2 atan2(|q0 − q1|, |q0 + q1|)`` is the angle between
    the two unit 4-vectors (half the rotation angle);
    weights ``sin((1−t)Ω)/sin Ω`` and ``sin(tΩ)/sin Ω``, linear (then normalised) where Ω < 1e-6.
    """
    t = floats(t, "t")
    if q0.shape == (4,) == q1.shape and t.ndim == 0:  # one: Python floats, 8x faster
        return np.array(_slerp_one(q0.tolist(), q1.tolist(), float(t)))
    return _slerp_checked(q0, q1, t)


def _unit_rows(q: np.ndarray) -> bool:
    """Every row of ``q`` unit to 1e-15 in ``|q|²`` (False for NaN: :func:`normalize` keeps it)."""
    ss = np.einsum("...i,...i->...", q, q)
    return bool(ss.max(initial=1.0) <= 1.0 + 1e-15 and ss.min(initial=1.0) >= 1.0 - 1e-15)


def _times(t: Any) -> np.ndarray:
    try:
        return floats(t, "t")
    except TypeError as exc:  # text, bools, complex, None: an InputError, as quaternions get
        raise InputError(str(exc)) from None


def _slerp_checked(q0: np.ndarray, q1: np.ndarray, t: np.ndarray) -> np.ndarray:
    """:func:`_slerp_rows`; shapes that do not broadcast are an ``InputError`` naming them."""
    try:
        return _slerp_rows(q0, q1, t)
    except ValueError:
        try:
            np.broadcast_shapes(q0.shape[:-1], q1.shape[:-1])
        except ValueError:
            raise _mismatch("interpolate", "quaternions", q0.shape, q1.shape) from None
        raise InputError(
            f"cannot interpolate quaternions of shapes {q0.shape} and {q1.shape} at t of shape "
            f"{t.shape}: the batch shapes do not broadcast"
        ) from None


def _slerp_rows(q0: np.ndarray, q1: np.ndarray, t: np.ndarray) -> np.ndarray:
    t = t[..., None]
    d = np.einsum("...i,...i->...", q0, q1)[..., None]
    q1 = np.where(d < 0, -q1, q1)
    gap, span = q0 - q1, q0 + q1  # (einsum: no temporaries for the squares)
    gap = np.sqrt(np.einsum("...i,...i->...", gap, gap))[..., None]
    span = np.sqrt(np.einsum("...i,...i->...", span, span))[..., None]
    omega = 2.0 * np.arctan2(gap, span)
    s = np.sin(omega)
    tiny = omega < 1e-6
    # (an inf t: sin(inf), then inf − inf in the sum; a t of 1e308: t Ω overflows; NaN out)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        w0 = np.where(tiny, 1.0 - t, np.sin((1.0 - t) * omega) / s)
        w1 = np.where(tiny, t, np.sin(t * omega) / s)
        q = w0 * q0 + w1 * q1
    return normalize(q)


def _unit_one(q: list[float]) -> list[float]:
    """One quaternion over its norm in Python floats; :func:`normalize` where ``|q|`` leaves
    ``(1e-146, 1e146)`` (huge, tiny, zero: NaN, NaN, inf: NaN), as the batch path does."""
    w, x, y, z = q
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if 1e-146 < n < 1e146:
        return [w / n, x / n, y / n, z / n]
    return [float(c) for c in normalize(np.array(q))]


def _slerp_one(q0: list[float], q1: list[float], t: float, check: bool = False) -> list[float]:
    """:func:`slerp` of one pair in Python floats (the same steps and sums, within ~1 ulp);
    ``check``: normalise a quaternion that is not unit to 1e-15 first (as the batch path)."""
    if not math.isfinite(t):  # numpy's sin(±inf) is NaN (math's raises): the NaN quaternion
        return [math.nan] * 4
    a, b, c, d = q0
    e, f, g, h = q1
    if check and not (
        abs(a * a + b * b + c * c + d * d - 1.0) <= 1e-15
        and abs(e * e + f * f + g * g + h * h - 1.0) <= 1e-15
    ):
        (a, b, c, d), (e, f, g, h) = _unit_one(q0), _unit_one(q1)
    if a * e + b * f + c * g + d * h < 0:
        e, f, g, h = -e, -f, -g, -h
    gap = math.sqrt((a - e) * (a - e) + (b - f) * (b - f) + (c - g) * (c - g) + (d - h) * (d - h))
    span = math.sqrt((a + e) * (a + e) + (b + f) * (b + f) + (c + g) * (c + g) + (d + h) * (d + h))
    omega = 2.0 * math.atan2(gap, span)
    if omega != omega:  # NaN in: NaN out
        return [math.nan] * 4
    if omega < 1e-6:
        w0, w1 = 1.0 - t, t
    else:
        s = math.sin(omega)
        w0, w1 = math.sin((1.0 - t) * omega) / s, math.sin(t * omega) / s
    w, x, y, z = w0 * a + w1 * e, w0 * b + w1 * f, w0 * c + w1 * g, w0 * d + w1 * h
    n = math.sqrt(w * w + x * x + y * y + z * z)  # |q| ~ 1: no scaling needed
    return [w / n, x / n, y / n, z / n]
