"""Geodetic (lat, lon, h) <-> ECEF (X, Y, Z) on any ellipsoid of revolution.

``llh`` is ``(..., 3)`` = (geodetic latitude φ, longitude λ, ellipsoidal height h), radians unless
``degrees=True``, metres; ``xyz`` is ``(..., 3)`` ECEF metres (Z to the north pole, X through
λ = 0 on the equator). Both directions are closed form and round-off accurate everywhere.

* Forward: X = (N+h) cosφ cosλ, Y = (N+h) cosφ sinλ, Z = ((1-e²)N + h) sinφ, N = a/√(1-e² sin²φ).
  With degrees the angles are reduced exactly to ±45° about a multiple of 90°, so the poles and
  λ = ±90°, ±180° give exact zeros and sin/cos are exactly odd/even.
* Inverse: Vermeille (2002), *Direct transformation from geocentric coordinates to geodetic
  coordinates*, J. Geodesy 76, with the fixes of Karney (2011), arXiv:1102.1215, App. B: a
  cubic resolvent picked to avoid cancellation, the three-real-root branch near the centre, and
  the equatorial-plane limit. Inside the evolute of the meridian ellipse (within ~43 km of the
  centre for WGS84) several foot points exist; the result is the **principal solution, the one
  with the smallest |h|**. On the equatorial plane inside the evolute (Z = ±0) the two foot
  points tie; the hemisphere follows the sign of Z *including the sign of zero* (as atan2 does
  for longitude), so the centre (0, 0, +0) gives φ = +90°, h = -b, and (0, 0, -0) gives -90°.
  Prolate ellipsoids (f < 0) swap the roles of the axes; a sphere's centre gives φ = +90°,
  h = -a, and within 2^-50 a of it (where the closed form's powers of (r/a)² underflow) a
  sphere, or an ellipsoid with |e²| < 2^-64, takes φ = atan2(Z, R), h = r - a. Longitude is
  atan2(Y, X), so Y = -0 gives -180°.

Arrays are processed in blocks of ``_BLOCK`` points so temporaries stay in cache and memory
stays bounded; NaN and inf propagate without RuntimeWarnings (an infinite angle gives NaN);
beyond r = 2a/ε the far field φ = atan2(Z, R), h = r - ρ(φ) (ρ: the foot point's distance from
the centre) comes from hypot, so no finite input overflows; inputs are never modified.
"""

from __future__ import annotations

import math

import numpy as np

from posekit._array import EPS, as_array, blocked
from posekit._fast import kernel
from posekit._options import flag
from posekit.errors import LatitudeError
from posekit.geodesy._latitude import latitude_error, to_poles
from posekit.geodesy.ellipsoid import WGS84, Ellipsoid
from posekit.ops._geodetic import geodetic_from_ecef3

__all__ = ["ecef_from_geodetic", "geodetic_from_ecef"]

_BLOCK = 16384
_FAR = (2.0 / EPS) ** 2  # (r/a)^2 beyond which φ = atan2(Z, R), h = r - ρ(φ) (the far field)
_ROUND_E2 = 2.0**-64  # |e²| below it: a sphere to round-off, whose central region is direct
_ROUND_NEAR = 2.0**-100  # (r/a)^2 of that region (r < 2^-50 a): beyond it nothing underflows
_NEGLIGIBLE = 2.0**-400  # (Z/a)^2 (or (R/a)^2, prolate) of the equatorial plane (axis) limit
_HALF_PI = 0.5 * math.pi  # the largest latitude, rad (the float nearest pi/2)


def _check_ellipsoid(ellipsoid: object) -> Ellipsoid:
    if not isinstance(ellipsoid, Ellipsoid):
        got = type(ellipsoid).__name__
        raise TypeError(f"expected ellipsoid as a posekit Ellipsoid (e.g. WGS84), got {got}")
    return ellipsoid


_ROUND = 1.5 * 2.0**52  # v + _ROUND - _ROUND rounds |v| < 2^51 to an integer (half to even)
_PIO2_HI = 1.5707963267341256  # π/2 to 33 bits, so k * _PIO2_HI is exact for |k| < 2^20
_PIO2_LO = 6.077100506506192e-11  # π/2 - _PIO2_HI (Cody & Waite 1980 two-part reduction)
_S = np.array([1.0, 0.0, -1.0, 0.0])  # sin(k 90° + d) = S[k] sin d + C[k] cos d
_C = np.array([0.0, 1.0, 0.0, -1.0])  # cos(k 90° + d) = S[k] cos d - C[k] sin d


def _sincos(x: np.ndarray, degrees: bool) -> tuple[np.ndarray, np.ndarray]:
    """sin and cos of ``x`` by reduction to ``|d| ≤ 45°`` about ``k · 90°`` and tan(d/2).

    Degrees reduce exactly (``|x| - 90 k`` is exact by Sterbenz), so multiples of 90° give exact
    zeros and ±1, sin is exactly odd and cos even (sin(±180°) = ±0, cos(±90°) = +0), as
    GeographicLib's ``sincosd``. Radians use the Cody-Waite two-part π/2; beyond 1e5 rad (or
    1e14°, fmod'd by 360 first) k would not be exact, and those rows alone take libm's sin and
    cos (a NaN elsewhere in the batch does not hide them). On the reduced angle t = tan(d/2)
    gives sin d = 2t/(1+t²), cos d = 1 - 2t²/(1+t²), within ~2 ulp for |t| ≤ tan(22.5°) (numpy's
    tan is ~7x faster than sin + cos here; the forward's error is unchanged: measured).
    """
    shape = np.shape(x)
    x = np.asarray(x, dtype=np.float64).reshape(-1)  # 1-d: in-place ufuncs need arrays
    with np.errstate(invalid="ignore"):  # ±inf -> NaN silently (sin(inf), fmod(inf, 360))
        return _sincos_flat(x, degrees, shape)


def _sincos_flat(
    x: np.ndarray, degrees: bool, shape: tuple[int, ...]
) -> tuple[np.ndarray, np.ndarray]:
    ax = np.abs(x)
    lim = 1e14 if degrees else 1e5  # keep k and k·π/2 exact below it
    if ax.size and not ax.max() <= lim:  # a NaN max too: a NaN row hides the huge angles
        huge = ax > lim  # NaN: False
        if huge.any():
            if degrees:
                ax = np.fmod(ax, 360.0)  # exact: the same reduced angle below the limit
            else:  # huge radians from libm (exact reduction); each row as if alone
                sin_x, cos_x = _sincos_flat(np.where(huge, 0.0, x), False, x.shape)
                sin_x[huge], cos_x[huge] = np.sin(x[huge]), np.cos(x[huge])
                return sin_x.reshape(shape), cos_x.reshape(shape)
    if not degrees:
        ax = x
    m = ax * (1.0 / 90.0 if degrees else 2.0 / math.pi)
    m += _ROUND  # the last two mantissa bits now hold k mod 4
    ki = m.view(np.int64) & 3
    m -= _ROUND
    if degrees:
        t = m * -90.0
        t += ax
        t *= math.pi / 360.0
    else:
        t = ax - m * _PIO2_HI
        t -= m * _PIO2_LO
        t *= 0.5
    np.tan(t, out=t)
    den = t * t
    den += 1.0
    s = t / den
    s += s  # sin d
    c = s * t
    np.subtract(1.0, c, out=c)  # cos d = 1 - 2t^2/(1+t^2)
    s_k, c_k = _S[ki], _C[ki]
    sin_x = s * s_k
    sin_x += c * c_k  # -0 + +0 = +0: sin(180°) = +0
    cos_x = c * s_k
    cos_x -= s * c_k  # +0 - +0 = +0: cos(90°) = +0
    if degrees:
        sin_x *= np.copysign(1.0, x)  # odd: sin(-x) = -sin(x), sin(-0) = -0
    return sin_x.reshape(shape), cos_x.reshape(shape)


def ecef_from_geodetic(
    llh: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """ECEF position ``(..., 3)`` of geodetic ``llh`` ``(..., 3)`` = (lat, lon, h).

    Parameters
    ----------
    llh : array_like, shape (..., 3)
        Geodetic latitude, longitude (radians, or degrees with ``degrees=True``), height (m).
    ellipsoid : Ellipsoid
        Reference ellipsoid, WGS84 by default.

    Returns
    -------
    ndarray, shape (..., 3)
        ECEF (X, Y, Z) in metres; float64, a new array. Non-finite angles give NaN.

    Raises
    ------
    ValueError
        A finite latitude outside [-90°, 90°] (within 2^-23 rad beyond, e.g. float32's π/2,
        it is the pole).
    """
    if degrees is not True and degrees is not False:
        degrees = flag(degrees, "degrees")
    g = as_array(llh, (3,), "llh")
    ell = _check_ellipsoid(ellipsoid)
    if g.shape == (3,):  # one point: the same formulas with the math module (~10x faster)
        lat, lon, h = g.tolist()
        if math.isfinite(lat + lon + h) and abs(lat) <= (90.0 if degrees else 0.5 * math.pi):
            return _forward_one(lat, lon, h, ell, degrees)
    try:
        return _forward_many(g, ell, degrees)
    except LatitudeError as exc:  # say which point (the blocks do not know their offset)
        if g.ndim < 2 or exc.index is not None:
            raise
        raise latitude_error(g[..., 0], degrees) from None


def _forward_many(g: np.ndarray, ell: Ellipsoid, degrees: bool) -> np.ndarray:
    fast = kernel("ecef_from_geodetic", g.size)
    if fast is None:
        return blocked(lambda b, o: _forward_block(b, o, ell, degrees), g, 1, (3,), _BLOCK)
    out, left = fast(g, ell.a, ell.e2, ell.e2m, degrees)
    if left is not None:  # huge or non-finite angles, refused latitudes: the numpy path
        out[left] = blocked(lambda b, o: _forward_block(b, o, ell, degrees), g[left], 1, (3,))
    return out


def _forward_block(g: np.ndarray, out: np.ndarray, ell: Ellipsoid, degrees: bool) -> None:
    lon, h = g[:, 1], g[:, 2]
    lat = to_poles(g[:, 0], degrees, indexed=False)  # refused beyond ±90° (and the slack)
    sphi, cphi = _sincos(lat, degrees)
    slam, clam = _sincos(lon, degrees)
    n = ell.a / np.sqrt(1.0 - ell.e2 * (sphi * sphi))
    rho = (n + h) * cphi
    np.multiply(rho, clam, out=out[:, 0])
    np.multiply(rho, slam, out=out[:, 1])
    np.multiply(ell.e2m * n + h, sphi, out=out[:, 2])


def geodetic_from_ecef(
    xyz: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """Geodetic ``(..., 3)`` = (lat, lon, h) of ECEF ``xyz`` ``(..., 3)``, the min-|h| solution.

    Closed form (Vermeille 2002 with Karney 2011 App. B), round-off accurate at every distance
    from the centre to beyond GEO, at the poles, on the axis and on the equatorial plane.

    Parameters
    ----------
    xyz : array_like, shape (..., 3)
        ECEF position in metres.
    ellipsoid : Ellipsoid
        Reference ellipsoid, WGS84 by default (any ``-1e6 ≤ f < 1``: spheres and prolate too).
    degrees : bool
        Return latitude and longitude in degrees.

    Returns
    -------
    ndarray, shape (..., 3)
        (lat, lon, h): lat in [-90°, 90°], lon in [-180°, 180°], h in metres; a new array.
    """
    if degrees is not True and degrees is not False:
        degrees = flag(degrees, "degrees")
    p = as_array(xyz, (3,), "xyz")
    ell = _check_ellipsoid(ellipsoid)
    scale = 180.0 / math.pi if degrees else 1.0
    out = _inverse(p, ell, scale)
    if ell.f < 0:  # prolate: Vermeille's swapped branch loses digits near the equator
        _refine(p.reshape(-1, 3), out.reshape(-1, 3), ell, scale)
    return out


def _inverse(p: np.ndarray, ell: Ellipsoid, scale: float) -> np.ndarray:
    """The closed form on whichever path serves ``p (..., 3)``: one point, compiled, numpy."""
    if p.shape == (3,):  # one point outside the central region: the math module (~10x faster)
        x, y, z = p.tolist()
        one = _inverse_one(x, y, z, ell, scale)
        if one is not None:
            return one
    fast = kernel("geodetic_from_ecef", p.size)
    if fast is None:
        return blocked(lambda b, o: _inverse_block(b, o, ell, scale), p, 1, (3,), _BLOCK)
    out, left = fast(p, ell.a, ell.e2, ell.e2m, _near(ell), scale, ell.f < 0)
    if left is not None:  # the central region, the far field, inf and NaN: the numpy path
        out[left] = blocked(lambda b, o: _inverse_block(b, o, ell, scale), p[left], 1, (3,))
    return out


def _refine(p: np.ndarray, out: np.ndarray, ell: Ellipsoid, scale: float) -> None:
    """Two Newton steps on (φ, h) in place, rows ``(n, 3)``: the forward's residual (ΔR, ΔZ)
    and its Jacobian, ``Δh = ΔR cos φ + ΔZ sin φ``, ``Δφ = (ΔZ cos φ − ΔR sin φ) / (M + h)``.

    For prolate ellipsoids (f < 0), where the closed form loses ~f² ulp on the equatorial
    plane (f = -100: 5000 ulp of h; -1e6: 4e-5 relative) and ``1 − e² sin² φ ≥ 1`` has no
    cancellation. Off the axis (R > 0) and away from the evolute (M + h > M / 2: not near the
    centre of curvature, where the closed form's careful branch is the better answer) only,
    and only a small finite step (the round-off of the closed form, never another foot
    point); a zero step keeps a signed zero.
    """
    big_r = np.hypot(p[:, 0], p[:, 1])
    with np.errstate(all="ignore"):
        for _ in range(2):
            lat, h = out[:, 0] / scale, out[:, 2]
            s, c = np.sin(lat), np.cos(lat)
            w2 = 1.0 - ell.e2 * (s * s)
            n = ell.a / np.sqrt(w2)
            dr = big_r - (n + h) * c
            dz = p[:, 2] - (ell.e2m * n + h) * s
            dh = dr * c + dz * s
            m = n * ell.e2m / w2  # the meridian's radius of curvature M
            dlat = (dz * c - dr * s) / (m + h)
            ok = (big_r > 0) & (np.abs(dlat) <= 1e-3) & np.isfinite(dh) & (m + h > 0.5 * m)
            ok &= np.abs(dh) <= 1e-3 * (np.abs(h) + ell.a)
            moved = ok & (dlat != 0)
            out[moved, 0] = np.clip(lat[moved] + dlat[moved], -_HALF_PI, _HALF_PI) * scale
            out[ok & (dh != 0), 2] += dh[ok & (dh != 0)]


def _inverse_block(c: np.ndarray, out: np.ndarray, ell: Ellipsoid, scale: float) -> None:
    """One block of the Vermeille/Karney inverse; lengths are scaled by 1/a.

    The branch-free formula serves every point outside the central region (r > 0 well away from
    the evolute) and below the far field; the few others are redone by :func:`_inverse_careful`.
    """
    inv_a = 1.0 / ell.a
    x, y, z = c[:, 0] * inv_a, c[:, 1] * inv_a, c[:, 2] * inv_a
    lon = np.arctan2(c[:, 1], c[:, 0])
    pp = x * x
    pp += y * y  # (R/a)^2
    zz = z * z
    r2 = pp + zz  # (r/a)^2
    ok = (r2 > _near(ell)) & (r2 < _FAR)
    lat, h = _inverse_lean(pp, zz, z, ell)
    far = None
    if not ok.all():
        bad = ~ok
        lat[bad], h[bad] = _inverse_careful(pp[bad], zz[bad], z[bad], ell)
        if abs(ell.e2) < _ROUND_E2:  # a sphere, or nearly: the products underflow near r = 0
            _direct(c, bad & (r2 <= _near(ell)), lat, h, ell)
        far = ~(r2 < _FAR)  # far field, overflowed squares (|X| > ~8e160 m), inf and nan
        if far.any():
            lat[far], r_far = _far_field(c[far])
            h_far = r_far - _foot_distance(lat[far], ell)  # b on a prolate axis: not < ulp(r)
    # numpy's SIMD arctan2 (SVML, on AVX-512 CPUs) may round 1 ulp past pi/2 or pi, where
    # libm's stops at them: held to the documented ranges, so a round trip is never refused
    np.clip(lat, -_HALF_PI, _HALF_PI, out=lat)
    np.clip(lon, -math.pi, math.pi, out=lon)
    np.multiply(lat, scale, out=out[:, 0])
    np.multiply(lon, scale, out=out[:, 1])
    np.multiply(h, ell.a, out=out[:, 2])
    if far is not None and far.any():
        out[far, 2] = h_far  # in metres: no (r/a)^2 is formed here


def _foot_distance(lat: np.ndarray, ell: Ellipsoid) -> np.ndarray:
    """ρ(φ) = a √((cos²φ + (1-e²)² sin²φ) / (cos²φ + (1-e²) sin²φ)), the distance from the
    centre to the foot point of latitude φ (a on the equator, b at the poles): the far field's
    h = r - ρ. Oblate, ρ ≤ a < ulp(r) / 2 there and h rounds to r; a prolate b = a (1 - f) is
    up to 1e6 a, which h = r dropped (1e16 for r - b = 9999999999000000 with f = -1e6)."""
    s, c = np.sin(lat), np.cos(lat)
    w2 = c * c + ell.e2m * (s * s)  # 1 - e² sin²φ, with no cancellation as f -> 1
    return ell.a * np.sqrt((c * c + (ell.e2m * s) ** 2) / w2)


def _far_field(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """φ = atan2(Z, R) and r (metres) for r > 2a/ε, from hypot: no square overflows.

    ``np.hypot`` is slow but runs on these rare points only; NaN anywhere gives NaN (hypot
    alone would give inf for (inf, nan)).
    """
    big_r = np.hypot(c[:, 0], c[:, 1])
    r = np.hypot(big_r, c[:, 2])
    lat = np.arctan2(c[:, 2], big_r)
    nan = np.isnan(c).any(axis=-1)
    lat[nan] = np.nan
    r[nan] = np.nan
    return lat, r


def _inverse_lean(
    pp: np.ndarray, zz: np.ndarray, z: np.ndarray, ell: Ellipsoid
) -> tuple[np.ndarray, np.ndarray]:
    """Vermeille's closed form where r > 0, disc ≥ 0, u > 0 (no branch needed); h / a."""
    e2, e2m = ell.e2, ell.e2m
    e4 = e2 * e2
    qq = e2m * zz
    r = pp + qq
    r -= e4
    r *= 1.0 / 6.0
    p, q = (qq, pp) if ell.f < 0 else (pp, qq)
    s = p * q
    s *= 0.25 * e4  # Vermeille's r^3 s, with no division by r
    r2 = r * r
    r3 = r2 * r
    disc = r3 + r3
    disc += s
    disc *= s
    t = np.sqrt(disc)
    t += s
    t += r3
    np.cbrt(t, out=t)  # s + r^3 > 0 here: the + sign avoids cancellation
    u = r2 / t
    u += r
    u += t
    v = u * u
    v += e4 * q
    np.sqrt(v, out=v)
    uv = u + v
    w = uv - q
    w *= abs(e2) * 0.5
    w /= v
    np.maximum(w, 0.0, out=w)  # guards against round-off
    k = w * w
    k += uv
    np.sqrt(k, out=k)
    k += w
    np.divide(uv, k, out=k)  # k = sqrt(uv + w^2) - w, rationalised
    return _lat_h(k, pp, zz, z, ell)


def _lat_h(
    k: np.ndarray, pp: np.ndarray, zz: np.ndarray, z: np.ndarray, ell: Ellipsoid
) -> tuple[np.ndarray, np.ndarray]:
    """φ and h / a from Vermeille's k: φ = atan2(Z/k1, R/k2), h = (1 - (1-e²)/k1) √(d² + Z²)."""
    k1, k2 = (k - ell.e2, k) if ell.f < 0 else (k, k + ell.e2)
    rr = np.sqrt(pp)
    rr /= k2
    lat = np.arctan2(z / k1, rr)
    rr *= k1  # d = k1 R / k2
    rr *= rr
    rr += zz
    np.sqrt(rr, out=rr)
    h = ell.e2m / k1
    np.subtract(1.0, h, out=h)
    h *= rr
    return lat, h


def _sincos_one(x: float, degrees: bool) -> tuple[float, float]:
    """Scalar twin of :func:`_sincos` (finite ``x``): the same exact degree reduction."""
    if not degrees:
        return math.sin(x), math.cos(x)
    ax = abs(x) if abs(x) <= 1e14 else math.fmod(abs(x), 360.0)
    k = round(ax / 90.0)  # half to even, as the array version
    d = (ax - 90.0 * k) * (math.pi / 180.0)
    s, c = math.sin(d), math.cos(d)
    sin_x, cos_x = ((s, c), (c, -s), (-s, -c), (-c, s))[k & 3]
    return math.copysign(1.0, x) * (sin_x + 0.0), cos_x + 0.0


def _forward_one(lat: float, lon: float, h: float, ell: Ellipsoid, degrees: bool) -> np.ndarray:
    sphi, cphi = _sincos_one(lat, degrees)
    slam, clam = _sincos_one(lon, degrees)
    return np.array(ecef_of_sincos(sphi, cphi, slam, clam, h, ell))


def ecef_of_sincos(
    sphi: float, cphi: float, slam: float, clam: float, h: float, ell: Ellipsoid
) -> tuple[float, float, float]:
    """ECEF in Python floats from the sines and cosines of φ and λ (the batch formula)."""
    n = ell.a / math.sqrt(1.0 - ell.e2 * (sphi * sphi))
    rho = (n + h) * cphi
    return rho * clam, rho * slam, (ell.e2m * n + h) * sphi


def _inverse_one(x: float, y: float, z: float, ell: Ellipsoid, scale: float) -> np.ndarray | None:
    """One point by the compiled loops' own formula (:mod:`posekit.ops._geodetic`), or None
    where the careful path is needed."""
    lat, lon, h, ok = geodetic_from_ecef3(
        x, y, z, ell.a, ell.e2, ell.e2m, _near(ell), scale, ell.f < 0
    )
    return np.array([lat, lon, h]) if ok else None


def _near(ell: Ellipsoid) -> float:
    """(r/a)^2 below which the careful path runs: a safe margin around the evolute (r ≤ 0); for
    ``|e²| < 2^-64``, r < 2^-50 a, where the closed form's products underflow (:func:`_direct`)."""
    if abs(ell.e2) < _ROUND_E2:
        return _ROUND_NEAR
    return 4.0 * ell.e2 * ell.e2 / min(1.0, ell.e2m)


def _direct(c: np.ndarray, sel: np.ndarray, lat: np.ndarray, h: np.ndarray, ell: Ellipsoid) -> None:
    """φ = atan2(Z, R), h / a = r / a - 1 at the points ``sel`` (r < 2^-50 a, not 0) of the block
    ``c`` of a sphere (exact) or an ellipsoid with ``|e²| < 2^-64`` (within e² a of every foot
    point's h; outside the evolute, within e² of its φ). hypot: no square underflows. The
    centre itself keeps the pole of :func:`_degenerate`."""
    idx = np.flatnonzero(sel)
    lat_d, r_d = _far_field(c[idx])
    direct = r_d > 0
    lat[idx[direct]] = lat_d[direct]
    h[idx[direct]] = r_d[direct] / ell.a - 1.0


def _inverse_careful(
    pp: np.ndarray, zz: np.ndarray, z: np.ndarray, ell: Ellipsoid
) -> tuple[np.ndarray, np.ndarray]:
    """Karney's App. B branches (central region, equatorial limit); h / a."""
    e2, e2m = ell.e2, ell.e2m
    e4 = e2 * e2
    qq = e2m * zz
    r = (pp + qq - e4) / 6.0
    p, q = (qq, pp) if ell.f < 0 else (pp, qq)
    # q (the square of the distance from the equatorial plane, or from the axis if prolate)
    # below 2^-400 changes k by less than q^(1/3) (at the cusp) < 2^-133: the limit q = 0,
    # where products such as e^4 p q would otherwise sink into subnormals and lose all digits
    q = np.where(q < _NEGLIGIBLE, 0.0, q)
    u = _resolvent(p, q, r, e4)
    v = np.sqrt(u * u + e4 * q)
    uv = np.where(u < 0, e4 * q / (v - u), u + v)  # avoid cancellation when u < 0
    w = np.maximum(0.0, abs(e2) * (uv - q) / (2.0 * v))
    k = uv / (np.sqrt(uv + w * w) + w)
    lat, h = _lat_h(k, pp, zz, z, ell)
    degenerate = (e4 * q == 0) & (r <= 0)
    if degenerate.any():
        lat[degenerate], h[degenerate] = _degenerate(p[degenerate], z[degenerate], ell)
    return lat, h  # the far field is overwritten by the caller (:func:`_far_field`)


def _resolvent(p: np.ndarray, q: np.ndarray, r: np.ndarray, e4: float) -> np.ndarray:
    """Root u of Vermeille's cubic resolvent, the branch that avoids cancellation."""
    s = e4 * p * q * 0.25  # Vermeille's r^3 s, with no division by r
    r2 = r * r
    r3 = r * r2
    sr3 = s + r3
    disc = s * (s + 2.0 * r3)
    t = np.cbrt(sr3 + np.copysign(np.sqrt(np.maximum(disc, 0.0)), sr3))
    u = r + t + np.where(t != 0, r2 / np.where(t != 0, t, 1.0), 0.0)
    # three real roots (only in the central region, r < 0): the root that avoids cancellation
    theta = np.arctan2(np.sqrt(-disc), -sr3)
    result: np.ndarray = np.where(disc < 0, r + 2.0 * r * np.cos(theta / 3.0), u)
    return result


def _degenerate(p: np.ndarray, z: np.ndarray, ell: Ellipsoid) -> tuple[np.ndarray, np.ndarray]:
    """Limits on the equatorial plane (oblate) or the axis (prolate) inside the evolute; h / a.

    Oblate: k -> 0 as Z -> 0; the hemisphere is the sign of Z, signed zero included.
    """
    e2a = abs(ell.e2)
    if e2a == 0.0:  # the centre of a sphere
        return np.where(np.signbit(z), -0.5 * math.pi, 0.5 * math.pi), np.full(z.shape, -1.0)
    e4 = e2a * e2a
    if ell.f > 0:
        zeta, xi = np.sqrt((e4 - p) / ell.e2m), np.sqrt(p)
    else:
        zeta, xi = np.sqrt(p / ell.e2m), np.sqrt(e4 - p)
    hyp = np.sqrt(zeta * zeta + xi * xi)
    lat = np.arctan2(np.where(np.signbit(z), -zeta, zeta), xi)
    return lat, -(ell.e2m if ell.f > 0 else 1.0) * hyp / e2a
