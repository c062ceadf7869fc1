"""High-precision references for the geodesy tests (independent of posekit's algorithms).

* ``ld_forward``: the forward formula in 80-bit long double (x86-64 Linux; ~1e-19 relative).
* ``ld_inverse``: Newton's method on (φ, h) in long double, started from a nearby (φ, h); exact
  for the float64 input to ~1e-12 m. Used where the foot point is unique (outside the evolute).
* ``lat_condition``: the condition number of φ, for tolerances in the ill-conditioned sliver.
* ``mp_inverse``: the closest point of the meridian ellipse found with mpmath (dense scan of the
  parametric angle, then root refinement at 40 digits); the principal, min-|h| solution by
  construction, valid everywhere including the central region. Slow: a few hundred points.
"""

from __future__ import annotations

from types import SimpleNamespace

import mpmath as mp
import numpy as np
import pytest

LD = np.longdouble
PI_LD = LD("3.14159265358979323846264338327950288")


def ld_forward(llh: np.ndarray, a: float, f: float, degrees: bool = False) -> np.ndarray:
    g = np.asarray(llh, dtype=LD)
    k = PI_LD / 180 if degrees else LD(1)
    lat, lon, h = g[..., 0] * k, g[..., 1] * k, g[..., 2]
    a_, f_ = LD(a), LD(f)
    e2 = f_ * (2 - f_)
    s, c = np.sin(lat), np.cos(lat)
    n = a_ / np.sqrt(1 - e2 * s * s)
    return np.stack(
        [(n + h) * c * np.cos(lon), (n + h) * c * np.sin(lon), ((1 - e2) * n + h) * s], -1
    )


def ld_inverse(xyz: np.ndarray, lat0: np.ndarray, h0: np.ndarray, a: float, f: float) -> tuple:
    """(lat, lon, h) in long double for float64 ``xyz``, Newton from (lat0, h0) in radians."""
    x = np.asarray(xyz, dtype=LD)
    big_r = np.sqrt(x[..., 0] ** 2 + x[..., 1] ** 2)
    z = x[..., 2]
    a_, f_ = LD(a), LD(f)
    e2 = f_ * (2 - f_)
    lat, h = np.asarray(lat0, dtype=LD).copy(), np.asarray(h0, dtype=LD).copy()
    for _ in range(6):
        s, c = np.sin(lat), np.cos(lat)
        w = np.sqrt(1 - e2 * s * s)
        n = a_ / w
        m = a_ * (1 - e2) / w**3  # meridian radius of curvature
        dr, dz = big_r - (n + h) * c, z - ((1 - e2) * n + h) * s
        h = h + c * dr + s * dz
        lat = lat + (c * dz - s * dr) / (m + h)
    return lat, np.arctan2(x[..., 1], x[..., 0]), h


def mp_inverse(
    xyz: np.ndarray,
    a: float,
    f: float,
    dps: int = 40,
    inv_f: str | None = None,
    dtype: type = np.float64,
) -> np.ndarray:
    """(lat, lon, h), the min-|h| foot point, by mpmath (slow, a few hundred points).

    The ellipsoid is the float64 ``f`` exactly (the one posekit holds), or with ``inv_f`` the
    decimal definition (e.g. "298.257223563"), to ``dps`` digits. ``dtype=np.longdouble``
    keeps 64 bits of the result (to compare with another reference without rounding both to
    float64, which alone can differ by one float64 ulp).
    """
    out = np.empty(np.shape(xyz), dtype=dtype)
    conv = float if dtype is np.float64 else (lambda v: dtype(mp.nstr(v, 30)))
    b = a * (1 - f)
    beta = np.linspace(-np.pi / 2, np.pi / 2, 4001)
    with mp.workdps(dps):
        fm = mp.mpf(f) if inv_f is None else 1 / mp.mpf(inv_f)
        am, bm = mp.mpf(a), mp.mpf(a) * (1 - fm)
        for i, (x, y, z) in enumerate(np.asarray(xyz, float).reshape(-1, 3)):
            big_r = mp.sqrt(mp.mpf(x) ** 2 + mp.mpf(y) ** 2)
            zm = mp.mpf(z)

            def g(t, big_r=big_r, zm=zm):  # derivative of the squared distance / 2
                return (
                    am * big_r * mp.sin(t)
                    - bm * zm * mp.cos(t)
                    - (am**2 - bm**2) * mp.sin(t) * mp.cos(t)
                )

            rf, zf = float(big_r), float(zm)
            gs = (
                a * rf * np.sin(beta)
                - b * zf * np.cos(beta)
                - (a * a - b * b) * np.sin(beta) * np.cos(beta)
            )
            idx = np.nonzero(np.sign(gs[:-1]) != np.sign(gs[1:]))[0]
            roots = [
                mp.findroot(g, (mp.mpf(beta[j]), mp.mpf(beta[j + 1])), solver="anderson")
                for j in idx
            ]
            roots += [mp.mpf(beta[0]), mp.mpf(beta[-1])]
            best = min(
                roots, key=lambda t: (big_r - am * mp.cos(t)) ** 2 + (zm - bm * mp.sin(t)) ** 2
            )
            dist = mp.sqrt((big_r - am * mp.cos(best)) ** 2 + (zm - bm * mp.sin(best)) ** 2)
            inside = (big_r / am) ** 2 + (zm / bm) ** 2 < 1
            out[i] = (
                conv(mp.atan2(am * mp.sin(best), bm * mp.cos(best))),
                conv(mp.atan2(mp.mpf(y), mp.mpf(x))),
                conv(-dist if inside else dist),
            )
    return out.reshape(np.shape(xyz))


def lat_condition(xyz: np.ndarray, llh: np.ndarray, a: float, f: float) -> np.ndarray:
    """κ = (R|sin φ| + |Z| cos φ) / |M + h|: the change of φ (rad) per unit relative change of
    the input, from dP = (M + h) t dφ + n dh (M the meridian radius of curvature, t the
    meridian tangent). Large only near the cusp of the evolute on the equator (M + h → 0)."""
    x = np.asarray(xyz, float)
    big_r, z = np.sqrt(x[..., 0] ** 2 + x[..., 1] ** 2), x[..., 2]
    phi, h = llh[..., 0], llh[..., 2]
    e2 = f * (2 - f)
    m = a * (1 - e2) / np.sqrt(1 - e2 * np.sin(phi) ** 2) ** 3
    return (big_r * np.abs(np.sin(phi)) + np.abs(z) * np.cos(phi)) / np.abs(m + h)


def scale(xyz: np.ndarray, a: float) -> np.ndarray:
    """max(1, r/a): the scaled tolerances of the issue (one ulp grows with distance)."""
    return np.maximum(1.0, np.linalg.norm(np.asarray(xyz, float), axis=-1) / a)


@pytest.fixture(scope="session")
def ref() -> SimpleNamespace:
    if np.finfo(np.longdouble).nmant < 63:
        pytest.skip("needs 80-bit long double (x86-64 Linux) for the bulk references")
    return SimpleNamespace(
        ld_forward=ld_forward,
        ld_inverse=ld_inverse,
        mp_inverse=mp_inverse,
        scale=scale,
        lat_condition=lat_condition,
    )
