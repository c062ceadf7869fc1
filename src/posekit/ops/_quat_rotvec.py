"""Quaternion <-> rotation vector, ``(..., 4)`` <-> ``(..., 3)``, and quaternions from axis and
angle: ``(cos θ/2, sin(θ/2)/θ · v)`` one way, ``2 atan2(|v|, w) v/|v|`` the other (any sign and
norm; scaled where ``|v|²`` would overflow or underflow). Re-exported by
:mod:`posekit.ops.quat`.
"""

from __future__ import annotations

import math

import numpy as np

from posekit._array import blocked, floats
from posekit.errors import InputError
from posekit.ops._quat_input import _check_quats, _quats, _rows
from posekit.ops._scalar import rotvec_from_quat4
from posekit.ops.vec import norm, unit

_F64 = np.dtype(np.float64)

__all__ = [
    "quat_from_axis_angle",
    "quat_from_rotvec",
    "rotvec_from_quat",
    "write_rotvec_from_quat",
    "write_rotvec_from_rows",
]


def quat_from_rotvec(v: np.ndarray) -> np.ndarray:
    """Rotation vector ``(..., 3)`` -> ``(..., 4)``: ``(cos θ/2, sin(θ/2)/θ · v)``, series near 0.

    NaN or inf in: a NaN quaternion (no warning)."""
    v = _rows(v, 3, "rotation vectors")
    theta = np.asarray(norm(v))  # scaled: |v| of 1e200 does not overflow to inf (NaN q)
    half = 0.5 * theta
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # the unused branch;
        k = np.where(  # inf: cos, sin of inf are NaN (numpy warns), inf · 0 NaN
            theta < 1e-4,
            0.5 - theta * theta / 48.0,
            np.sin(half) / np.where(theta == 0, 1.0, theta),
        )
        return np.concatenate([np.cos(half)[..., None], k[..., None] * v], axis=-1)


def quat_from_axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Lecture: ``s = cos(θ/2)``, ``v = n sin(θ/2)``; the axis ``(..., 3)`` is normalised (a
    zero axis gives NaN), the angle ``(...)`` broadcasts; an inf angle gives NaN (no warning)."""
    n = unit(_rows(axis, 3, "rotation axes"))[0]
    half = 0.5 * floats(angle, "angle")[..., None]
    if n.ndim == 1 and half.ndim == 1:  # one: Python floats (math.cos(inf) raises: NaN)
        h = float(half[0])
        ch, sh = (math.cos(h), math.sin(h)) if math.isfinite(h) else (math.nan, math.nan)
        x, y, z = n.tolist()
        return np.array([ch, sh * x, sh * y, sh * z])
    with np.errstate(invalid="ignore"):  # cos, sin of ±inf: NaN
        c, s = np.cos(half), np.sin(half)
    try:
        v = s * n
    except ValueError:
        raise InputError(
            f"cannot build quaternions from axes of shape {n.shape} and angles of shape "
            f"{half.shape[:-1]}: {n.shape[:-1]} and {half.shape[:-1]} do not broadcast"
        ) from None
    if c.shape[:-1] != v.shape[:-1]:  # one angle for many axes (numpy's concatenate refused)
        c = np.broadcast_to(c, v.shape[:-1] + (1,))
    return np.concatenate([c, v], axis=-1)


def rotvec_from_quat(q: np.ndarray) -> np.ndarray:
    """``(..., 4)`` -> rotation vector ``(..., 3)`` with angle in ``[0, π]``.

    ``θ = 2 atan2(|v|, |w|)``, ``v · θ/|v|``; the factor ``2 atan(x)/x / |w|`` by series where
    ``x = |v|/|w|`` is tiny, so angles near 0 keep full relative accuracy. At exactly π
    (``w = ±0``) the sign follows :func:`canonical` (first non-zero of x, y, z positive), so ``q``
    and ``−q`` give the same vector.
    """
    if type(q) is not np.ndarray or q.dtype is not _F64:
        q = _quats(q)
    if q.shape == (4,):
        return np.array(_rotvec_from_quat_one(q.tolist()))
    _check_quats(q)
    return blocked(write_rotvec_from_quat, q, 1, (3,))


def _rotvec_from_quat_one(q: list[float]) -> list[float]:
    """One quaternion in Python floats (:func:`posekit.ops._scalar.rotvec_from_quat4`); where
    ``|q|²`` leaves ``(1e-292, 1e292)`` (or is NaN), ``q`` is first scaled by a power of two
    near ``max |qᵢ|`` (exact), as the batch path does: the squares of 1e200 overflowed to a
    zero rotation vector, a subnormal quaternion's ``θ/|v|`` to inf; inf in gives NaN out."""
    w, x, y, z = q
    r = rotvec_from_quat4(w, x, y, z)
    s = r[0] + r[1] + r[2]  # (checked after the fact: no cost measured; 0.17 µs before it)
    if (s == 0 or s - s != 0) and not 1e-292 < w * w + x * x + y * y + z * z < 1e292:
        big = max(abs(w), abs(x), abs(y), abs(z))  # (a wrong result is 0, inf or NaN)
        if big == math.inf or big != big:
            return [math.nan] * 3
        if big > 0:
            e = -math.frexp(big)[1]
            w, x, y, z = math.ldexp(w, e), math.ldexp(x, e), math.ldexp(y, e), math.ldexp(z, e)
            r = rotvec_from_quat4(w, x, y, z)
    return list(r)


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
    if not (  # (three reductions, no boolean pass: the common case costs ~1 % of the kernel)
        n.min(initial=1.0) >= 1e-146 and n.max(initial=0.0) < 1e146 and w.max(initial=0.0) < np.inf
    ):
        w, x, y, z, n = _scaled_rows(w, x, y, z, n)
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


def _scaled_rows(
    w: np.ndarray, x: np.ndarray, y: np.ndarray, z: np.ndarray, n: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The rows of :func:`write_rotvec_from_rows` whose ``|v|`` left ``[1e-146, 1e146)`` or
    whose ``w`` is inf or NaN, put in range: those whose ``max |qᵢ|`` is itself outside
    ``[1e-146, 1e146]`` divided by a power of two near it (exact; no other row is scaled, so
    a tiny ``v`` beside a normal ``w`` keeps its subnormal bits), ``|v|`` by ``hypot`` (its
    squares underflowed below ~1e-154), ``w`` NaN where a component is inf (NaN out).

    Unscaled, ``|v|²`` of 1e200 overflowed to inf and gave the zero rotation vector, an inf
    ``w`` gave 0 too, and a subnormal quaternion's ``θ/|v|`` overflowed to inf."""
    odd = ~((n >= 1e-146) & (n < 1e146) & (w < np.inf))
    big = np.maximum(np.maximum(w, np.abs(x)), np.maximum(np.abs(y), np.abs(z)))
    far = odd & (big > 0) & (big < np.inf) & ~((big >= 1e-146) & (big <= 1e146))
    e = np.where(far, -np.frexp(big)[1], 0)
    w, x, y, z = np.ldexp(w, e), np.ldexp(x, e), np.ldexp(y, e), np.ldexp(z, e)
    w = np.where(big == np.inf, np.nan, w)
    n = np.where(odd, np.hypot(np.hypot(x, y), z), n)
    return w, x, y, z, n
