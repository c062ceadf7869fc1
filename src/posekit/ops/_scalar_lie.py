"""The per-element SE(3) exp and log, written once in plain Python floats.

Same rules as :mod:`posekit.ops._scalar` (floats and ``math`` only, no calls into posekit
beyond ``_scalar``'s leaf formulas, tuples out): the single-element path of
:mod:`posekit.ops.se3_lie` calls them as Python, :mod:`posekit._fast._lie` compiles them for
batches (``posekit[fast]``, numba). The numpy block kernels of ``se3_lie`` are the reference;
the tests hold the three paths equal to a few ulp (tests/groups/test_lie_fast.py).

``exp``: ``R`` through the half-angle quaternion ``(w, k v)`` of
:func:`~posekit.ops._scalar.rotvec_half_angle` (``w = cos(θ/2)``, ``k = sin(θ/2)/θ``),
``t = J_l(ω) v = a v + b ω × v + c (ω·v) ω`` with ``a = sin θ/θ = k w (2/|q|²)``,
``b = (1 − cos θ)/θ² = k² (2/|q|²)``, ``c = (θ − sin θ)/θ³ = (1 − a)/θ²`` read off the same
quaternion, no further trigonometric call. ``log``: ``ω`` through the quaternion (Shepperd's
largest-diagonal row, not normalised, compensated: :func:`~posekit.ops._scalar.rotvec_from_row4`),
``v = J_l(ω)⁻¹ t = e t − ω × t/2 + d (ω·t) ω`` with ``e = (θ/2) cot(θ/2) = (θ/2) w/|q_v|``
and ``d = (1 − e)/θ²`` (Barfoot 2017, ch. 7). Series below ``θ² = 1e-6`` (truncation < 1e-21).
"""

from __future__ import annotations

import math

from posekit.ops._scalar import (
    exp_matrix9,
    half_angle_libm,
    quat_rows9,
    rotvec_from_row4,
)

__all__ = ["se3_exp12", "se3_exp12_half", "se3_log6"]

F6 = tuple[float, float, float, float, float, float]
F12 = tuple[
    float, float, float, float, float, float, float, float, float, float, float, float
]  # fmt: skip

_NAN12 = (math.nan,) * 12  # a constant tuple: numba types it as the result's tuple


def se3_exp12(x: float, y: float, z: float, u: float, v: float, w: float) -> F12:
    """The top three rows of ``exp(ξ)``, ``ξ = (x, y, z, u, v, w) = (ω, v)``, row-major
    ``(R₀₀, R₀₁, R₀₂, t₀, R₁₀, …, t₂)``; all NaN for a non-finite ``ξ`` or ``|ω| > 1e154``."""
    if not (
        math.isfinite(x) and math.isfinite(y) and math.isfinite(z)
        and math.isfinite(u) and math.isfinite(v) and math.isfinite(w)
    ):  # fmt: skip
        return _NAN12
    s = x * x + y * y + z * z
    if s == math.inf:  # θ² overflowed: R would exist, t does not (as the numpy path)
        return _NAN12
    theta = math.sqrt(s)
    ch, k = half_angle_libm(s, theta)  # cos(θ/2), sin(θ/2)/θ
    return se3_exp12_half(x, y, z, u, v, w, s, theta, ch, k)


def se3_exp12_half(
    x: float, y: float, z: float, u: float, v: float, w: float,
    s: float, theta: float, ch: float, k: float,
) -> F12:  # fmt: skip
    """:func:`se3_exp12` of a finite twist from ``s = θ²``, ``θ``, ``ch = cos(θ/2)`` and
    ``k = sin(θ/2)/θ`` (libm's, or the compiled loop's polynomials)."""
    kt = k * theta  # quat_from_half_angle inlined
    q0, scale = ch, 2.0 / (ch * ch + kt * kt)
    r = exp_matrix9(q0, k * x, k * y, k * z, scale)
    if s < 1e-6:
        a = 1.0 + s * (-1.0 / 6.0 + s * (1.0 / 120.0))
        b = 0.5 + s * (-1.0 / 24.0 + s * (1.0 / 720.0))
        c = 1.0 / 6.0 + s * (-1.0 / 120.0 + s * (1.0 / 5040.0))
    else:
        a = k * q0 * scale  # sin θ/θ
        b = k * k * scale  # (1 − cos θ)/θ²
        c = (1.0 - a) / s  # (θ − sin θ)/θ³
    c *= x * u + y * v + z * w
    return (
        r[0], r[1], r[2], a * u + b * (y * w - z * v) + c * x,
        r[3], r[4], r[5], a * v + b * (z * u - x * w) + c * y,
        r[6], r[7], r[8], a * w + b * (x * v - y * u) + c * z,
    )  # fmt: skip


def se3_log6(
    r00: float, r01: float, r02: float, p: float,
    r10: float, r11: float, r12: float, q: float,
    r20: float, r21: float, r22: float, r: float,
) -> F6:  # fmt: skip
    """``log(X) = (ω, v)`` from the top three rows of ``X`` (row-major), ``|ω| ∈ [0, π]``, the
    canonical sign at π (:func:`~posekit.ops._scalar.rotvec_from_row4`, compensated)."""
    q0, qx, qy, qz = quat_rows9(r00, r01, r02, r10, r11, r12, r20, r21, r22)  # not normalised
    x, y, z = rotvec_from_row4(q0, qx, qy, qz)
    s = x * x + y * y + z * z
    if s < 1e-6:
        e = 1.0 + s * (-1.0 / 12.0 + s * (-1.0 / 720.0))
        d = 1.0 / 12.0 + s * (1.0 / 720.0 + s * (1.0 / 30240.0))
    else:
        e = 0.5 * math.sqrt(s) * abs(q0) / math.sqrt(qx * qx + qy * qy + qz * qz)
        d = (1.0 - e) / s
    d *= x * p + y * q + z * r
    return (
        x, y, z,
        e * p - 0.5 * (y * r - z * q) + d * x,
        e * q - 0.5 * (z * p - x * r) + d * y,
        e * r - 0.5 * (x * q - y * p) + d * z,
    )  # fmt: skip
