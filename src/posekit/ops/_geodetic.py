"""The per-point geodesy formulas in plain Python floats (geodetic <-> ECEF), compiled by numba.

The twins of the numpy block kernels of :mod:`posekit.geodesy.ecef` (which stay the reference),
operation for operation in the same order, so the compiled loops of
:mod:`posekit._fast._geodesy` agree with them to an ulp or two (tests/geodesy/test_fast.py).
Leaf functions only: arithmetic, comparisons, ``math`` (what numba's nopython mode compiles).
Each returns a flag where the lean formula does not serve the point (huge or non-finite
angles, a finite latitude beyond ±90°, the central region or far field of the inverse); the
caller redoes those few points on the numpy path, which handles (or refuses) every case.
"""

from __future__ import annotations

import math

__all__ = [
    "cbrt",
    "ecef_from_geodetic3",
    "forward_finish",
    "forward_ok",
    "geodetic_from_ecef3",
    "inverse_finish",
    "inverse_start",
    "reduce_half",
    "sincos_from_tan",
    "sincos_reduced",
]

_ROUND = 1.5 * 2.0**52  # (v + _ROUND) - _ROUND rounds |v| < 2^51 to an integer (half to even)
_PIO2_HI = 1.5707963267341256  # π/2 to 33 bits (Cody & Waite 1980), as in ecef._sincos
_PIO2_LO = 6.077100506506192e-11
_FAR = (2.0 / 2.220446049250313e-16) ** 2  # ecef._FAR: (r/a)² of Karney's far field
_CBRT = getattr(math, "cbrt", None)


def cbrt(v: float) -> float:
    """Real cube root of ``v > 0`` (``math.cbrt`` from Python 3.11; compiled as libm's cbrt,
    ``np.cbrt``, the one the numpy path calls)."""
    return _CBRT(v) if _CBRT is not None else math.exp(math.log(v) / 3.0)


def reduce_half(x: float, degrees: bool) -> tuple[float, int]:
    """Half the reduced angle ``d/2`` and the quadrant ``k mod 4`` of a finite ``x`` with
    ``|x| ≤ 1e14`` degrees or ``1e5`` rad: ``x = k · 90° + d``, ``|d| ≤ 45°`` (the reduction of
    :func:`posekit.geodesy.ecef._sincos`); no library call, so a loop over it vectorises."""
    ax = abs(x) if degrees else x
    m = ax * (1.0 / 90.0 if degrees else 2.0 / math.pi)
    m = (m + _ROUND) - _ROUND
    k = int(m) & 3
    half_deg = (m * -90.0 + ax) * (math.pi / 360.0)  # half the reduced angle, exact reduction
    half_rad = ((ax - m * _PIO2_HI) - m * _PIO2_LO) * 0.5  # Cody-Waite two-part π/2
    return (half_deg if degrees else half_rad), k


def sincos_from_tan(t: float, k: int, x: float, degrees: bool) -> tuple[float, float]:
    """sin and cos of ``x`` from ``t = tan(d/2)`` and the quadrant ``k`` of
    :func:`reduce_half`: ``sin d = 2t/(1+t²)``, ``cos d = 1 − 2t²/(1+t²)``, then
    ``sin(k 90° + d) = S[k] sin d + C[k] cos d``, ``cos(k 90° + d) = S[k] cos d − C[k] sin d``
    with ``S = (1, 0, −1, 0)``, ``C = (0, 1, 0, −1)`` (exact ±1 and +0, branch-free)."""
    s = t / (t * t + 1.0)
    s = s + s
    c = 1.0 - s * t
    sk = float(((k + 1) & 1) * (1 - (k & 2)))
    ck = float((k & 1) * (1 - (k & 2)))
    sin_x = s * sk + c * ck
    cos_x = c * sk - s * ck
    if degrees:
        sin_x = sin_x * math.copysign(1.0, x)
    return sin_x, cos_x


def sincos_reduced(x: float, degrees: bool) -> tuple[float, float]:
    """sin and cos of a finite ``x`` with ``|x| ≤ 1e14`` degrees or ``1e5`` rad: reduction about
    ``k · 90°`` and ``t = tan(d/2)`` (the formulas and rounding order of
    :func:`posekit.geodesy.ecef._sincos`): :func:`reduce_half`, ``tan``, :func:`sincos_from_tan`."""
    half, k = reduce_half(x, degrees)
    return sincos_from_tan(math.tan(half), k, x, degrees)


def forward_ok(lat: float, lon: float, degrees: bool) -> bool:
    """Whether the lean forward serves the point: ``|lat| ≤ 90°`` and ``|lon|`` within the
    exact reduction's range (False for inf and NaN)."""
    lim = 1e14 if degrees else 1e5  # ecef._sincos reduces exactly below these
    pole = 90.0 if degrees else 0.5 * math.pi
    return abs(lat) <= pole and abs(lon) <= lim


def forward_finish(
    sphi: float, cphi: float, slam: float, clam: float, h: float, a: float, e2: float, e2m: float
) -> tuple[float, float, float]:
    """``X = (N+h) cosφ cosλ``, ``Y = (N+h) cosφ sinλ``, ``Z = ((1−e²)N + h) sinφ``."""
    n = a / math.sqrt(1.0 - e2 * (sphi * sphi))
    rho = (n + h) * cphi
    return rho * clam, rho * slam, (e2m * n + h) * sphi


def ecef_from_geodetic3(
    lat: float, lon: float, h: float, a: float, e2: float, e2m: float, degrees: bool
) -> tuple[float, float, float, bool]:
    """``(X, Y, Z, ok)``: ECEF of one geodetic point; ``ok`` False where the numpy path must
    serve (an angle beyond the reduction's range, inf or NaN, a latitude beyond ±90°)."""
    if not forward_ok(lat, lon, degrees):
        return math.nan, math.nan, math.nan, False
    sphi, cphi = sincos_reduced(lat, degrees)
    slam, clam = sincos_reduced(lon, degrees)
    x, y, z = forward_finish(sphi, cphi, slam, clam, h, a, e2, e2m)
    return x, y, z, True


def inverse_start(
    X: float, Y: float, Z: float, a: float, e2: float, e2m: float, near: float, prolate: bool
) -> tuple[float, float, float, float, float, bool]:
    """Vermeille's closed form up to the cube root: ``(c, r, pp, zz, z, ok)`` with ``c`` the
    cube root's argument, ``r``, ``pp = (R/a)²``, ``zz = (Z/a)²``, ``z = Z/a`` for
    :func:`inverse_finish`; ``ok`` False inside the central region, in the far field, for inf
    and NaN. Arithmetic and sqrt only (a loop over it vectorises)."""
    inv_a = 1.0 / a
    x, y, z = X * inv_a, Y * inv_a, Z * inv_a
    pp = x * x + y * y
    zz = z * z
    r2 = pp + zz
    ok = r2 > near and r2 < _FAR
    e4 = e2 * e2
    qq = e2m * zz
    r = ((pp + qq) - e4) * (1.0 / 6.0)
    p, q = (qq, pp) if prolate else (pp, qq)
    s = (p * q) * (0.25 * e4)
    rr2 = r * r
    r3 = rr2 * r
    disc = ((r3 + r3) + s) * s
    disc = disc if ok else 0.0  # left-out points: no sqrt of a negative (math raises)
    return (math.sqrt(disc) + s) + r3, r, pp, zz, z, ok


def inverse_finish(
    t: float, r: float, pp: float, zz: float, z: float, e2: float, e2m: float, prolate: bool
) -> tuple[float, float, float]:
    """From the cube root ``t`` of :func:`inverse_start`'s ``c``: ``(z/k1, R/k2, h/a)``, the
    latitude being ``atan2(z/k1, R/k2)``. Arithmetic and sqrt only."""
    e4 = e2 * e2
    q = pp if prolate else e2m * zz
    u = ((r * r / t) + r) + t
    v = math.sqrt(u * u + e4 * q)
    uv = u + v
    w = max(((uv - q) * (abs(e2) * 0.5)) / v, 0.0)
    k = uv / (math.sqrt(w * w + uv) + w)
    k1, k2 = (k - e2, k) if prolate else (k, k + e2)
    rr = math.sqrt(pp) / k2
    d = rr * k1
    return z / k1, rr, (1.0 - e2m / k1) * math.sqrt(d * d + zz)


def geodetic_from_ecef3(
    X: float, Y: float, Z: float, a: float, e2: float, e2m: float, near: float, scale: float,
    prolate: bool,
) -> tuple[float, float, float, bool]:  # fmt: skip
    """``(lat, lon, h, ok)``: Vermeille's closed form (Karney 2011, App. B) for one point, the
    operations of :func:`posekit.geodesy.ecef._inverse_lean`; ``ok`` False inside the central
    region (``(r/a)² ≤ near``), in the far field, for inf and NaN. ``prolate`` (f < 0) swaps
    the roles of the axes; ``scale``: 1 (radians) or 180/π (degrees). The compiled loop runs
    the same three stages as separate passes over a block (:mod:`posekit._fast._geodesy`)."""
    c, r, pp, zz, z, ok = inverse_start(X, Y, Z, a, e2, e2m, near, prolate)
    if not ok:
        return math.nan, math.nan, math.nan, False
    zk, rr, h = inverse_finish(cbrt(c), r, pp, zz, z, e2, e2m, prolate)
    return math.atan2(zk, rr) * scale, math.atan2(Y, X) * scale, h * a, True
