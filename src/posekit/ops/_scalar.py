"""The per-element formulas of the hot kernels, written once in plain Python floats.

Each function takes and returns floats (tuples for several results) and uses only arithmetic,
comparisons and the ``math`` module, so the same source serves two paths: the single-element
fast path of :mod:`posekit.ops` (called as Python) and the optional compiled batch loops of
:mod:`posekit._fast` (the same functions compiled by numba, ``posekit[fast]``). The numpy
batch kernels beside them compute the same expressions on whole arrays; the tests hold all
three equal to a few ulp (tests/ops/test_fast.py). Keep these leaf functions: no calls into
posekit, no lists, no keyword arguments (what numba's nopython mode compiles).
"""

from __future__ import annotations

import math
from typing import Any

__all__ = [
    "HALF_ANGLE_POLY_MAX",
    "canonical_sign",
    "det9",
    "exp_matrix9",
    "finite9",
    "half_angle_libm",
    "half_angle_poly",
    "matrix_from_quat9",
    "orthonormality_error9",
    "quat_from_half_angle",
    "quat_from_matrix9",
    "quat_from_rotvec_scaled",
    "quat_multiply",
    "quat_scale",
    "rotvec_from_matrix9",
    "rotvec_from_row4",
    "rotvec_half_angle",
    "scaled_unit",
    "two_prod",
    "two_sum",
    "unit4",
]

F9 = tuple[float, float, float, float, float, float, float, float, float]


def matrix_from_quat9(w: float, x: float, y: float, z: float, scale: float) -> F9:
    """The nine entries (row-major) of the rotation of ``(w, x, y, z)``; ``scale = 2/|q|²``
    (2 for a unit quaternion). The standard expansion of ``q (0 + p) q⁻¹``."""
    x2, y2, z2 = x * scale, y * scale, z * scale
    xx, yy, zz = x * x2, y * y2, z * z2
    xy, xz, yz = x * y2, x * z2, y * z2
    wx, wy, wz = w * x2, w * y2, w * z2
    return (
        1.0 - (yy + zz), xy - wz, xz + wy,
        xy + wz, 1.0 - (xx + zz), yz - wx,
        xz - wy, yz + wx, 1.0 - (xx + yy),
    )  # fmt: skip


#: ``|q|²`` where the plain ``2/|q|²`` of :func:`quat_scale` is exact enough (no overflow or
#: underflow of the squares): ``|q|`` in ``[1e-146, 1e146]``, as in :func:`unit4`.
SS_LOW, SS_HIGH = 1e-292, 1e292


def quat_scale(w: float, x: float, y: float, z: float) -> tuple[float, float, float, float, float]:
    """``(w, x, y, z, 2/|q|²)``: a quaternion of any non-zero norm and the ``scale`` that makes
    :func:`matrix_from_quat9` its rotation (no separate normalisation: one division).

    Where ``|q|²`` leaves ``[SS_LOW, SS_HIGH]`` (``|q| < 1e-146`` or ``> 1e146``) the quaternion
    comes back divided by ``max |qᵢ|`` first, so the squares neither overflow nor underflow.
    NaN, inf and the zero quaternion: scale NaN (a NaN matrix; callers refuse zero by name).
    """
    ss = w * w + x * x + y * y + z * z
    if SS_LOW < ss < SS_HIGH:
        return w, x, y, z, 2.0 / ss
    aw, ax, ay, az = abs(w), abs(x), abs(y), abs(z)
    big = max(max(aw, ax), max(ay, az))
    if aw != aw or ax != ax or ay != ay or az != az or big == 0 or big == math.inf:
        return w, x, y, z, math.nan
    w, x, y, z = w / big, x / big, y / big, z / big
    return w, x, y, z, 2.0 / (w * w + x * x + y * y + z * z)


def quat_rows9(
    r00: float, r01: float, r02: float, r10: float, r11: float, r12: float,
    r20: float, r21: float, r22: float,
) -> tuple[float, float, float, float]:  # fmt: skip
    """Row of ``K`` (``4 q_k q``) for the largest diagonal entry, ties to the first (Shepperd
    1978; as :func:`posekit.ops._quat_matrix.quat_rows_from_matrix` selects it), not normalised."""
    t, u, p, n = r11 + r22, r11 - r22, 1.0 + r00, 1.0 - r00
    d0, d1, d2, d3 = p + t, p - t, n + u, n - u  # 4w², 4x², 4y², 4z²
    c1 = d1 > d0
    c3 = d3 > d2
    hi = (d3 if c3 else d2) > (d1 if c1 else d0)
    if hi and c3:
        return r10 - r01, r02 + r20, r12 + r21, d3
    if hi:
        return r02 - r20, r01 + r10, d2, r12 + r21
    if c1:
        return r21 - r12, d1, r01 + r10, r02 + r20
    return d0, r21 - r12, r02 - r20, r10 - r01


def quat_from_matrix9(
    r00: float, r01: float, r02: float, r10: float, r11: float, r12: float,
    r20: float, r21: float, r22: float,
) -> tuple[float, float, float, float]:  # fmt: skip
    """Unit quaternion ``(w, x, y, z)``, ``w ≥ 0``, of a rotation given by its nine entries."""
    w, x, y, z = quat_rows9(r00, r01, r02, r10, r11, r12, r20, r21, r22)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if w < 0:
        n = -n  # w ≥ 0 on return; w = ±0 keeps the largest component > 0
    return w / n, x / n, y / n, z / n


def exp_matrix9(w: float, x: float, y: float, z: float, scale: float) -> F9:
    """The nine entries (row-major) of the rotation of the quaternion ``(w, x, y, z)``,
    ``scale = 2/|q|²``, as exp writes them: the off-diagonal entries as :func:`matrix_from_quat9`,
    the diagonal ones as ``((w² + q_i²) − (q_j² + q_k²))/|q|²`` from the normalised squares
    (each ≤ 1) instead of ``1 − 2(q_j² + q_k²)/|q|²`` (a sum up to 2 rounded in [1, 2)). The
    ``1 − 2(…)`` form was the rounding that made exp(log R) miss R by more than 1e-15 on
    ~0.1-0.4 % of random rotations (issue #11; now a few in 10⁵, docs/lie.md)."""
    x2, y2, z2 = x * scale, y * scale, z * scale
    xy, xz, yz = x * y2, x * z2, y * z2
    wx, wy, wz = w * x2, w * y2, w * z2
    n = 0.5 * scale  # 1/|q|²
    xx, yy, zz, ww = x * (x * n), y * (y * n), z * (z * n), w * (w * n)
    return (
        (ww + xx) - (yy + zz), xy - wz, xz + wy,
        xy + wz, (ww + yy) - (xx + zz), yz - wx,
        xz - wy, yz + wx, (ww + zz) - (xx + yy),
    )  # fmt: skip


#: θ² up to which :func:`half_angle_poly` holds (θ ≤ 3π/2 − 0.02: the reduced argument of
#: its far branch stays within π/4). Every logarithm (θ ≤ π) is inside.
HALF_ANGLE_POLY_MAX = 22.0

_PIO4 = 0.7853981633974483  # π/4
_PIO2_HI = 1.5707963267948966  # π/2 in two parts (Cody & Waite): hi + lo = π/2 to ~1e-33
_PIO2_LO = 6.123233995736766e-17


def half_angle_poly(theta2: float) -> tuple[float, float]:
    """``(cos(θ/2), sin(θ/2)/θ)`` from ``θ²`` for ``0 ≤ θ² ≤`` :data:`HALF_ANGLE_POLY_MAX` with
    no libm call (the compiled batch loop; branch-free, ready for SIMD): with ``h = θ/2``, the
    Taylor polynomials of ``cos r`` and ``sin r / r`` in ``u = r²`` on ``|r| ≤ π/4`` (truncation
    < 3e-18), at ``r = h`` below π/4, else at ``r = π/2 − h`` (exact by Sterbenz, π/2 in two
    parts), where ``cos h = sin r`` and ``sin h = cos r``. Within 2 ulp of the exact values
    (measured 1.3 and 1.6 ulp against mpmath, tests/ops/test_rotvec_poly.py)."""
    theta = math.sqrt(theta2)
    h = 0.5 * theta
    near = h <= _PIO4
    r = (_PIO2_HI - h) + _PIO2_LO
    u = h * h if near else r * r
    # cos r = 1 − u/2 + u² P(u), the 1 − u/2 compensated (as fdlibm's __kernel_cos);
    # sin r / r = 1 + u S(u): rounded once at the end, within 1 ulp
    p = 1.0 / 24.0 + u * (
        -1.0 / 720.0
        + u
        * (
            1.0 / 40320.0
            + u
            * (
                -1.0 / 3628800.0
                + u
                * (1.0 / 479001600.0 + u * (-1.0 / 87178291200.0 + u * (1.0 / 20922789888000.0)))
            )
        )
    )
    hz = 0.5 * u
    one = 1.0 - hz
    c = one + (((1.0 - one) - hz) + u * u * p)
    q = u * (
        -1.0 / 6.0
        + u
        * (
            1.0 / 120.0
            + u
            * (
                -1.0 / 5040.0
                + u
                * (
                    1.0 / 362880.0
                    + u
                    * (
                        -1.0 / 39916800.0
                        + u
                        * (
                            1.0 / 6227020800.0
                            + u * (-1.0 / 1307674368000.0 + u * (1.0 / 355687428096000.0))
                        )
                    )
                )
            )
        )
    )
    if near:
        return c, 0.5 + 0.5 * q  # cos h, (sin h / h) / 2
    return r + r * q, c / theta  # sin r, cos r / θ


def half_angle_libm(theta2: float, theta: float) -> tuple[float, float]:
    """``(cos(θ/2), sin(θ/2)/θ)`` by libm for any finite ``θ`` (``θ² = θ·θ`` or inf); the
    series ``(1 − θ²/24 (1 − θ²/80))/2`` where ``θ² < 1e-6`` (truncation < 1e-20)."""
    h = 0.5 * theta
    if theta2 < 1e-06:
        return math.cos(h), 0.5 - theta2 / 48.0 * (1.0 - theta2 / 80.0)
    return math.cos(h), math.sin(h) / theta


def quat_from_half_angle(
    c: float, k: float, x: float, y: float, z: float, theta: float
) -> tuple[float, float, float, float, float]:
    """``(w, kx, ky, kz, 2/|q|²)`` from ``c = cos(θ/2)`` and ``k = sin(θ/2)/θ``: the quaternion
    ``(cos(θ/2), sin(θ/2)/θ · v)`` with the ``2/|q|²`` of its own computed norm (so the matrix is
    orthonormal to ~1 ulp whatever the rounding of ``c`` and ``k``)."""
    kt = k * theta
    return c, k * x, k * y, k * z, 2.0 / (c * c + kt * kt)


def rotvec_half_angle(x: float, y: float, z: float) -> tuple[float, float, float, float]:
    """``(θ², θ, cos(θ/2), sin(θ/2)/θ)`` of the rotation vector ``v = (x, y, z)``, ``θ = |v|``,
    by libm (:func:`half_angle_libm`); |v| > 1e154 overflows θ² (inf): θ then comes unsquared.
    A non-finite ``v``: θ and the two values NaN."""
    theta2 = x * x + y * y + z * z
    theta = math.hypot(math.hypot(x, y), z) if theta2 == math.inf else math.sqrt(theta2)
    if not math.isfinite(theta):
        return theta2, math.nan, math.nan, math.nan
    c, k = half_angle_libm(theta2, theta)
    return theta2, theta, c, k


def quat_from_rotvec_scaled(
    x: float, y: float, z: float
) -> tuple[float, float, float, float, float]:
    """``(w, kx, ky, kz, 2/|q|²)``: the half-angle quaternion ``(cos(θ/2), sin(θ/2)/θ · v)`` of
    the rotation vector ``v``, ``θ = |v|`` (:func:`rotvec_half_angle`, :func:`quat_from_half_angle`);
    a non-finite ``v`` gives NaN. The compiled batch loops take cos(θ/2) and sin(θ/2)/θ from
    :func:`half_angle_poly` for θ² ≤ 22 (the same values to 2 ulp), libm here. Unlike the former
    ``(1 − tan²(θ/4), 2 tan(θ/4)/θ · v)``, cos(θ/2) keeps its relative accuracy near θ = π, so
    the two ways agree near π too (a 1-ulp change of tan(θ/4) moved the matrix by 4 ulp there).
    """
    _, theta, c, k = rotvec_half_angle(x, y, z)
    return quat_from_half_angle(c, k, x, y, z, theta)


def rotvec_from_quat4(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """Rotation vector of a quaternion of any sign and norm: ``2 atan2(|v|, |w|) v/|v|``, series
    where ``|v| < 1e-3 |w|``, canonical sign at π (first non-zero of x, y, z positive)."""
    flip = w < 0
    if w == 0:
        first = x if x != 0 else (y if y != 0 else z)
        flip = first < 0
    w = abs(w)
    n = math.sqrt(x * x + y * y + z * z)
    if n < 1e-146:  # the squares underflowed: the scaled norm
        n = math.hypot(math.hypot(x, y), z)
    if n == 0:
        f = 0.0 if w > 0 else math.nan
    else:
        r = n / w if w != 0 else math.inf
        f = (
            2.0 / w * (1.0 - r * r * (1.0 / 3.0 - r * r / 5.0))
            if r < 0.001
            else 2.0 * math.atan2(n, w) / n
        )
    if flip:
        f = -f
    return x * f, y * f, z * f


#: Veltkamp's splitting constant 2²⁷ + 1: ``a = hi + lo`` with 26-bit halves (Dekker 1971).
SPLIT = 134217729.0


def two_prod(a: float, b: float) -> tuple[float, float]:
    """``(p, e)`` with ``p = fl(a b)`` and ``p + e = a b`` exactly (Dekker 1971, no fma; exact
    for ``|a|, |b|`` in about [1e-140, 1e140])."""
    p = a * b
    c = SPLIT * a
    ah = c - (c - a)
    al = a - ah
    c = SPLIT * b
    bh = c - (c - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def two_sum(a: float, b: float) -> tuple[float, float]:
    """``(s, e)`` with ``s = fl(a + b)`` and ``s + e = a + b`` exactly (Knuth)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


#: The compensated logarithm of :func:`rotvec_from_row4` holds where ``|v|²`` (and ``w``) lie
#: inside ``(LOG_SS_LOW, LOG_SS_HIGH)``: there the products of :func:`two_prod` are exact.
LOG_SS_LOW, LOG_SS_HIGH = 1e-270, 1e270


def rotvec_from_row4(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """Rotation vector ``2 atan2(|v|, |w|) v/|v|`` of an unnormalised quaternion row (any
    sign and norm, e.g. a row of ``K``), compensated: ``|v|²``, ``|v|``, the correction of
    ``atan2`` for the rounding of ``|v|`` and the factor ``atan2/|v|`` are carried in
    double-double (:func:`two_prod`, :func:`two_sum`), so the result is rounded about once
    after ``atan2`` (measured ≤ 1.8 ulp of ``|ω|`` against an exact log, mean 0.36, where the
    plain :func:`rotvec_from_quat4` gives 3.1, 0.52; docs/lie.md). Sign as
    :func:`rotvec_from_quat4` (canonical at π); tiny, huge and non-finite rows go to it."""
    flip = w < 0
    if w == 0:
        first = x if x != 0 else (y if y != 0 else z)
        flip = first < 0
    aw = abs(w)
    px, ex = two_prod(x, x)
    py, ey = two_prod(y, y)
    pz, ez = two_prod(z, z)
    s, e1 = two_sum(px, py)
    s, e2 = two_sum(s, pz)
    if not (LOG_SS_LOW < s < LOG_SS_HIGH and aw < 1e135):  # NaN too: the plain formula
        return rotvec_from_quat4(w, x, y, z)
    s_lo = (ex + ey + ez) + (e1 + e2)
    n = math.sqrt(s)  # |v| = n + n_lo
    p, e = two_prod(n, n)
    n_lo = (((s - p) - e) + s_lo) / (2.0 * n)
    a = math.atan2(n, aw)  # θ/2 = a + a_lo: atan2(n + n_lo, |w|) to first order
    a_lo = aw * n_lo / (s + aw * aw)
    f = a / n  # a/|v| = f + f_lo
    p, e = two_prod(f, n)
    f_lo = (((a - p) - e) + a_lo - f * n_lo) / n
    if flip:
        f, f_lo = -f, -f_lo
    px, ex = two_prod(x, f)
    py, ey = two_prod(y, f)
    pz, ez = two_prod(z, f)
    return 2.0 * (px + (ex + x * f_lo)), 2.0 * (py + (ey + y * f_lo)), 2.0 * (pz + (ez + z * f_lo))


def rotvec_from_matrix9(
    r00: float, r01: float, r02: float, r10: float, r11: float, r12: float,
    r20: float, r21: float, r22: float,
) -> tuple[float, float, float]:  # fmt: skip
    """The logarithm of SO(3) from the nine entries, angle in [0, π]: the row of ``K`` of the
    largest diagonal entry (:func:`quat_rows9`, not normalised: the norm cancels), then the
    compensated :func:`rotvec_from_row4`."""
    w, x, y, z = quat_rows9(r00, r01, r02, r10, r11, r12, r20, r21, r22)
    return rotvec_from_row4(w, x, y, z)


def quat_multiply(
    w1: float, x1: float, y1: float, z1: float, w2: float, x2: float, y2: float, z2: float
) -> tuple[float, float, float, float]:
    """Hamilton product ``q₁ q₂``."""
    return (
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    )


def orthonormality_error9(
    a: float, b: float, c: float, d: float, e: float, f: float, g: float, h: float, i: float
) -> float:
    """``max |RᵀR − I|`` over the six distinct entries; NaN propagates. NaN too where finite
    entries overflow (``∞ − ∞``): callers map that to inf with :func:`finite9` (rarely run,
    outside the loops, which this formula's extra branch slowed by 2-4 %)."""
    t0 = abs(a * a + d * d + g * g - 1.0)
    t1 = abs(b * b + e * e + h * h - 1.0)
    t2 = abs(c * c + f * f + i * i - 1.0)
    t3 = abs(a * b + d * e + g * h)
    t4 = abs(a * c + d * f + g * i)
    t5 = abs(b * c + e * f + h * i)
    s = t0 + t1 + t2 + t3 + t4 + t5
    if s != s:
        return math.nan
    return max(max(t0, t1, t2), max(t3, t4, t5))


def finite9(
    a: float, b: float, c: float, d: float, e: float, f: float, g: float, h: float, i: float
) -> bool:
    """All nine entries finite: an :func:`orthonormality_error9` of NaN is then an overflow
    (``1e160 R`` has ``|RᵀR − I| = 1e320``: inf, never the NaN of a NaN matrix, which passes
    every ``err > atol`` check)."""
    z = (a - a) + (b - b) + (c - c) + (d - d) + (e - e) + (f - f) + (g - g) + (h - h)
    return z + (i - i) == 0.0


def det9(
    a: float, b: float, c: float, d: float, e: float, f: float, g: float, h: float, i: float
) -> float:
    """``det R`` by cofactors along the first row."""
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)


def canonical_sign(w: float, x: float, y: float, z: float) -> float:
    """−1 where the first non-zero of ``(w, x, y, z)`` is negative, else 1 (NaN: 1)."""
    first = w if w != 0 else (x if x != 0 else (y if y != 0 else z))
    return -1.0 if first < 0 else 1.0


def scaled_unit(v: Any, out: Any) -> float:
    """Write ``v / |v|`` into ``out`` and return ``|v|``; ``v``, ``out``: one vector (a row of an
    array, or a list). The plain ``√Σvᵢ²`` where it is in [1e-146, 1e146] (exact enough there);
    elsewhere through ``v / max |vᵢ|`` (no overflow or underflow). NaN anywhere: NaN; zero: NaN
    direction, norm 0; inf: NaN direction, norm inf."""
    k = len(v)
    ss = 0.0
    for j in range(k):
        ss += v[j] * v[j]
    n = math.sqrt(ss)
    if 1e-146 < n < 1e146:
        for j in range(k):
            out[j] = v[j] / n
        return n
    big = 0.0
    for j in range(k):
        a = abs(v[j])
        if a != a:
            big = a
            break
        big = max(big, a)
    d = big if big != 0 else 1.0
    ss = 0.0
    for j in range(k):
        sj = v[j] / d
        ss += sj * sj
    m = math.sqrt(ss)
    for j in range(k):
        out[j] = (v[j] / d) / m
    return math.inf if big == math.inf else big * m


def unit4(w: float, x: float, y: float, z: float) -> tuple[float, float, float, float, float]:
    """``(q / |q|, |q|)`` of one 4-vector: :func:`scaled_unit`'s arithmetic, operation for
    operation, on four floats (the compiled quaternion loops need no row views)."""
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if 1e-146 < n < 1e146:
        return w / n, x / n, y / n, z / n, n
    aw, ax, ay, az = abs(w), abs(x), abs(y), abs(z)
    nan = aw != aw or ax != ax or ay != ay or az != az
    big = math.nan if nan else max(max(aw, ax), max(ay, az))
    d = big if big != 0 else 1.0
    sw, sx, sy, sz = w / d, x / d, y / d, z / d
    m = math.sqrt(sw * sw + sx * sx + sy * sy + sz * sz)
    return sw / m, sx / m, sy / m, sz / m, (math.inf if big == math.inf else big * m)
