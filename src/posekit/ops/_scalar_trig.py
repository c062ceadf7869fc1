"""``sin`` and ``cos`` of one angle with no libm call: branch-free plain floats that numba turns
into SIMD code across a block of angles (the compiled chain FK, :mod:`posekit._fast._chain`).

glibc's ``sincos`` costs ~27 ns an angle here and cannot be vectorised; it was 60 % of the
compiled Puma FK (16.5 of 27.2 ms for 10⁵ configurations, one core). This formula runs four
angles per AVX2 step.

* Reduction (Cody & Waite): ``k = round(2t/π)``, ``r = t − k π/2`` with π/2 in three parts,
  the first two of 33 bits (``k P₁`` and ``k P₂`` exact for ``|k| < 2^20``), ``r`` kept as a
  double-double ``hi + lo`` (Knuth's two-sum). For ``|t| ≤`` :data:`SINCOS_POLY_MAX` the third
  part's truncation (``|k|`` · 1e-37) stays under 1e-17 of the smallest ``|r|`` a double that
  size can have (~1e-16).
* ``sin r``, ``cos r`` on ``|r| ≤ π/4``: the Taylor polynomials in ``u = r²`` to ``r¹⁹`` and
  ``r²⁰`` (truncation < 1e-19), the ``lo`` part to first order, ``1 − u/2`` compensated (as
  fdlibm's ``__kernel_cos``), then the quadrant ``k mod 4``.

Within 1 ulp of the exact values (measured against mpmath: tests/ops/test_sincos_poly.py).
Outside ``|t| ≤`` :data:`SINCOS_POLY_MAX` (and NaN, inf) ``ok`` is False and the caller asks libm.
"""

from __future__ import annotations

__all__ = ["SINCOS_POLY_MAX", "sincos_poly"]

#: ``|t|`` (radians) up to which :func:`sincos_poly` holds; larger angles go to libm.
SINCOS_POLY_MAX = 1e4

_TWO_OVER_PI = 0.6366197723675814
_P1 = 1.5707963267341256  # π/2 = P1 + P2 + P3 (P1, P2: 33 significant bits)
_P2 = 6.077100506303966e-11
_P3 = 2.0222662487959506e-21
_ROUND = 6755399441055744.0  # 1.5 · 2^52: (y + _ROUND) − _ROUND is y rounded to an integer


def sincos_poly(t: float) -> tuple[float, float, bool]:
    """``(sin t, cos t, ok)``; ``ok`` False (and the values meaningless) where ``|t| >``
    :data:`SINCOS_POLY_MAX` or ``t`` is NaN. ``sin(±0) = ±0``. Float operations only (the
    rounding to an integer by adding and subtracting 1.5 · 2^52): no conversion to int, which
    AVX2 has no vector instruction for."""
    ok = abs(t) <= SINCOS_POLY_MAX
    x = t if ok else 0.0
    k = (x * _TWO_OVER_PI + _ROUND) - _ROUND  # the nearest multiple of π/2
    r1 = x - k * _P1  # exact (Sterbenz for k != 0)
    w = k * _P2  # exact
    hi = r1 - w  # hi + lo = r1 - w exactly (two-sum), less the third part
    bb = hi - r1
    lo = ((r1 - (hi - bb)) + (-w - bb)) - k * _P3
    u = hi * hi
    # sin r = r + r u S(u), S to the r¹⁹ term; the lo part as lo cos(hi) ≈ lo (1 − u/2)
    s = 1.6059043836821613e-10 + u * (
        -7.647163731819816e-13 + u * (2.8114572543455206e-15 - u * 8.22063524662433e-18)
    )
    s = -0.16666666666666666 + u * (0.008333333333333333 + u * (
        -0.0001984126984126984 + u * (2.7557319223985893e-06 + u * (-2.505210838544172e-08 + u * s))
    ))  # fmt: skip
    sn = hi + (lo * (1.0 - 0.5 * u) + hi * u * s)
    # cos r = 1 − u/2 + u² P(u), P to the r²⁰ term, the 1 − u/2 compensated; the lo part as
    # −lo sin(hi) ≈ −lo hi
    p = -2.755731922398589e-07 + u * (2.08767569878681e-09 + u * (-1.1470745597729725e-11 + u * (
        4.779477332387385e-14 + u * (-1.5619206968586225e-16 + u * 4.110317623312165e-19))))  # fmt: skip
    p = 0.041666666666666664 + u * (-0.001388888888888889 + u * (2.48015873015873e-05 + u * p))
    hz = 0.5 * u
    one = 1.0 - hz
    cs = one + (((1.0 - one) - hz) + (u * u * p - hi * lo))
    j = k - 4.0 * ((0.25 * k + _ROUND) - _ROUND)  # k mod 4 as -2, -1, 0, 1 or 2
    odd = j * j == 1.0
    half = j * j == 4.0
    sn, cs = (cs, sn) if odd else (sn, cs)
    sn = -sn if half or j == -1.0 else sn
    cs = -cs if half or j == 1.0 else cs
    return (t if t == 0.0 else sn), cs, ok
