"""Poses as 12 Python floats (rotation rows, then translation) for the single-time lookup of
:mod:`posekit._stamped`: products, inverses and the interpolations of one interval, with no
small arrays (each ~1 µs)."""

from __future__ import annotations

import math

import numpy as np

from posekit.ops._scalar import exp_matrix9, quat_from_rotvec_scaled
from posekit.ops._scalar_lie import se3_exp12

__all__ = [
    "Flat", "compose_flat", "flat", "inverse_flat", "matrix_flat", "screw_flat", "slerp_flat",
]  # fmt: skip

Flat = tuple[float, ...]  # r00 r01 r02 r10 r11 r12 r20 r21 r22 px py pz


def flat(X: np.ndarray) -> Flat:
    """A ``(4, 4)`` transform as 12 Python floats (rotation rows, then translation)."""
    r = X.tolist()
    return (*r[0][:3], *r[1][:3], *r[2][:3], r[0][3], r[1][3], r[2][3])


def compose_flat(a: Flat, b: Flat) -> Flat:
    """``a @ b`` on flat transforms, in Python floats (~1 µs)."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8, ax, ay, az = a
    b0, b1, b2, b3, b4, b5, b6, b7, b8, bx, by, bz = b
    return (
        a0 * b0 + a1 * b3 + a2 * b6, a0 * b1 + a1 * b4 + a2 * b7, a0 * b2 + a1 * b5 + a2 * b8,
        a3 * b0 + a4 * b3 + a5 * b6, a3 * b1 + a4 * b4 + a5 * b7, a3 * b2 + a4 * b5 + a5 * b8,
        a6 * b0 + a7 * b3 + a8 * b6, a6 * b1 + a7 * b4 + a8 * b7, a6 * b2 + a7 * b5 + a8 * b8,
        a0 * bx + a1 * by + a2 * bz + ax, a3 * bx + a4 * by + a5 * bz + ay,
        a6 * bx + a7 * by + a8 * bz + az,
    )  # fmt: skip


def inverse_flat(a: Flat) -> Flat:
    """``a⁻¹ = (Rᵀ, −Rᵀ p)`` on a flat transform."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8, x, y, z = a
    return (
        a0, a3, a6, a1, a4, a7, a2, a5, a8,
        -(a0 * x + a3 * y + a6 * z), -(a1 * x + a4 * y + a7 * z), -(a2 * x + a5 * y + a8 * z),
    )  # fmt: skip


def matrix_flat(a: Flat) -> np.ndarray:
    r0, r1, r2, r3, r4, r5, r6, r7, r8, x, y, z = a
    return np.array(((r0, r1, r2, x), (r3, r4, r5, y), (r6, r7, r8, z), (0.0, 0.0, 0.0, 1.0)))


def slerp_flat(r: Flat, d: list[float], u: float, left: Flat | None = None) -> Flat:
    """``left @ (R exp(u φ), p + u Δp)`` with ``d = (φ, Δp)`` (``left`` None: the pose itself),
    in Python floats (Rodrigues with ``exp(ψ) = I + a hat(ψ) + b hat(ψ)²``, ``a = sin θ/θ``,
    ``b = (1 − cos θ)/θ²``; series below ``θ² = 1e-8``, truncation < 1e-17). The product
    with ``left`` is :func:`compose_flat`'s, operation for operation."""
    x, y, z = u * d[0], u * d[1], u * d[2]
    s = x * x + y * y + z * z
    if s < 1e-8:
        a, b = 1.0 - s / 6.0, 0.5 - s / 24.0
    elif s <= 1.7976931348623157e308:  # the largest float: θ² did not overflow
        th = math.sqrt(s)
        a, b = math.sin(th) / th, (1.0 - math.cos(th)) / s
    else:  # θ² overflowed (|u φ| > 1e154) or u is infinite: far beyond the stamps
        return _slerp_far(r, d, u, left)
    bxy, bxz, byz = b * x * y, b * x * z, b * y * z
    ax, ay, az = a * x, a * y, a * z
    e0, e4, e8 = 1.0 - b * (y * y + z * z), 1.0 - b * (x * x + z * z), 1.0 - b * (x * x + y * y)
    e1, e3, e2, e6, e5, e7 = bxy - az, bxy + az, bxz + ay, bxz - ay, byz - ax, byz + ax
    r0, r1, r2, r3, r4, r5, r6, r7, r8, px, py, pz = r
    b0, b1, b2 = (
        r0 * e0 + r1 * e3 + r2 * e6,
        r0 * e1 + r1 * e4 + r2 * e7,
        r0 * e2 + r1 * e5 + r2 * e8,
    )
    b3, b4, b5 = (
        r3 * e0 + r4 * e3 + r5 * e6,
        r3 * e1 + r4 * e4 + r5 * e7,
        r3 * e2 + r4 * e5 + r5 * e8,
    )
    b6, b7, b8 = (
        r6 * e0 + r7 * e3 + r8 * e6,
        r6 * e1 + r7 * e4 + r8 * e7,
        r6 * e2 + r7 * e5 + r8 * e8,
    )
    bx, by, bz = px + u * d[3], py + u * d[4], pz + u * d[5]
    if left is None:
        return (b0, b1, b2, b3, b4, b5, b6, b7, b8, bx, by, bz)
    a0, a1, a2, a3, a4, a5, a6, a7, a8, qx, qy, qz = left
    return (
        a0 * b0 + a1 * b3 + a2 * b6, a0 * b1 + a1 * b4 + a2 * b7, a0 * b2 + a1 * b5 + a2 * b8,
        a3 * b0 + a4 * b3 + a5 * b6, a3 * b1 + a4 * b4 + a5 * b7, a3 * b2 + a4 * b5 + a5 * b8,
        a6 * b0 + a7 * b3 + a8 * b6, a6 * b1 + a7 * b4 + a8 * b7, a6 * b2 + a7 * b5 + a8 * b8,
        a0 * bx + a1 * by + a2 * bz + qx, a3 * bx + a4 * by + a5 * bz + qy,
        a6 * bx + a7 * by + a8 * bz + qz,
    )  # fmt: skip


def _slerp_far(r: Flat, d: list[float], u: float, left: Flat | None) -> Flat:
    """:func:`slerp_flat` where ``θ² = |u φ|²`` overflows (an extrapolation far beyond the
    stamps, ``extrapolate=`` large): the rotation by ops.so3's one-matrix exp, which takes θ
    without squaring, as the batched path does. A pose that is not finite there (an infinite
    time, a translation past float range) is NaN whole, as a NaN time gives."""
    x, y, z = u * d[0], u * d[1], u * d[2]
    e = exp_matrix9(*quat_from_rotvec_scaled(x, y, z))  # NaN for a non-finite vector
    R, p = r[:9], (r[9] + u * d[3], r[10] + u * d[4], r[11] + u * d[5])
    X = compose_flat((*R, 0.0, 0.0, 0.0), (*e, 0.0, 0.0, 0.0))[:9] + p
    if not all(map(math.isfinite, X)):
        return (math.nan,) * 12
    return X if left is None else compose_flat(left, X)


def screw_flat(r: Flat, d: list[float], u: float) -> Flat:
    """``X exp(u ξ)`` with ``d = ξ = (ω, v)``, in Python floats: the SE(3) exponential's
    one-element formula (:func:`posekit.ops._scalar_lie.se3_exp12`, NaN where it overflows)."""
    e = se3_exp12(*(u * k for k in d))
    return compose_flat(
        r, (e[0], e[1], e[2], e[4], e[5], e[6], e[8], e[9], e[10], e[3], e[7], e[11])
    )
