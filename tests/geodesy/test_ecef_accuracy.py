"""Bulk accuracy per height band against long-double and mpmath references.

Targets (reference notes, scaled by max(1, r/a) because one ulp of the input at GEO distance
is already ~7.5 nm): forward |ΔXYZ| ≤ 4e-9 m; inverse |Δh| ≤ 5e-9 m, |Δφ| ≤ 5e-16 rad.
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit.geodesy import GRS80, WGS84, Ellipsoid, ecef_from_geodetic, geodetic_from_ecef

BANDS = {  # name: (h_min, h_max) in metres; the seeds below are fixed per band (no hash())
    "deep -6000 km .. -100 km": (-6.0e6, -1.0e5),
    "surface -10 km .. 10 km": (-1.0e4, 1.0e4),
    "LEO 10 km .. 2000 km": (1.0e4, 2.0e6),
    "high 2000 km .. 40000 km": (2.0e6, 4.0e7),
}
N_LD = 3000  # points per band for the long-double reference
FWD_TOL, H_TOL, LAT_TOL = 4e-9, 5e-9, 5e-16
EPS = float(np.finfo(np.float64).eps)


def _sample(rng: np.random.Generator, n: int, h_lo: float, h_hi: float) -> np.ndarray:
    lat = np.arcsin(rng.uniform(-1.0, 1.0, n))
    lon = rng.uniform(-np.pi, np.pi, n)
    return np.stack([lat, lon, rng.uniform(h_lo, h_hi, n)], -1)


def _check_inverse(ref, xyz, got, lat_r, lon_r, h_r, a):
    s = ref.scale(xyz, a)
    dh = np.abs(got[..., 2] - h_r).astype(float)
    dlat = np.abs(got[..., 0] - lat_r).astype(float)
    dlon = np.abs(got[..., 1] - lon_r).astype(float)
    dlon = np.minimum(dlon, 2 * np.pi - dlon)
    assert np.max(dh / s) <= H_TOL, f"max |dh| / scale = {np.max(dh / s):.3g} m"
    assert np.max(dlat) <= LAT_TOL, f"max |dlat| = {np.max(dlat):.3g} rad"
    assert np.max(dlon) <= LAT_TOL, f"max |dlon| = {np.max(dlon):.3g} rad"
    return np.max(dh / s), np.max(dlat)


@pytest.mark.parametrize("band", list(BANDS))
@pytest.mark.parametrize("ell", [WGS84, GRS80], ids=lambda e: e.name)
def test_forward_band(ref, band, ell):
    rng = np.random.default_rng(100 + list(BANDS).index(band))
    llh = _sample(rng, N_LD, *BANDS[band])
    got = ecef_from_geodetic(llh, ellipsoid=ell)
    want = ref.ld_forward(llh, ell.a, ell.f)
    err = np.linalg.norm((got - want).astype(float), axis=-1) / ref.scale(got, ell.a)
    assert np.max(err) <= FWD_TOL, f"max |dXYZ| / scale = {np.max(err):.3g} m"


@pytest.mark.parametrize("band", list(BANDS))
def test_forward_band_degrees(ref, band):
    rng = np.random.default_rng(200 + list(BANDS).index(band))
    llh = np.degrees(_sample(rng, N_LD, *BANDS[band]))
    llh[:, 2] = rng.uniform(*BANDS[band], N_LD)
    got = ecef_from_geodetic(llh, degrees=True)
    want = ref.ld_forward(llh, WGS84.a, WGS84.f, degrees=True)
    err = np.linalg.norm((got - want).astype(float), axis=-1) / ref.scale(got, WGS84.a)
    assert np.max(err) <= FWD_TOL


@pytest.mark.parametrize("band", list(BANDS))
@pytest.mark.parametrize("ell", [WGS84, GRS80], ids=lambda e: e.name)
def test_inverse_band(ref, band, ell):
    rng = np.random.default_rng(300 + list(BANDS).index(band))
    llh = _sample(rng, N_LD, *BANDS[band])
    xyz = ecef_from_geodetic(llh, ellipsoid=ell)  # float64 input; the reference is for it
    lat_r, lon_r, h_r = ref.ld_inverse(xyz, llh[:, 0], llh[:, 2], ell.a, ell.f)
    _check_inverse(ref, xyz, geodetic_from_ecef(xyz, ellipsoid=ell), lat_r, lon_r, h_r, ell.a)


def test_inverse_poles_and_axis(ref):
    rng = np.random.default_rng(3)
    n = 2000
    lat = np.copysign(np.pi / 2 - rng.uniform(0, 1e-6, n) ** 2, rng.uniform(-1, 1, n))
    llh = np.stack([lat, rng.uniform(-np.pi, np.pi, n), rng.uniform(-6e6, 4e7, n)], -1)
    xyz = ecef_from_geodetic(llh)
    xyz[: n // 4, :2] = rng.uniform(-1e-3, 1e-3, (n // 4, 2))  # axis (within a mm)
    xyz[n // 4 : n // 2, :2] = 0.0  # exactly on the axis
    lat_r, lon_r, h_r = ref.ld_inverse(xyz, llh[:, 0], llh[:, 2], WGS84.a, WGS84.f)
    _check_inverse(ref, xyz, geodetic_from_ecef(xyz), lat_r, lon_r, h_r, WGS84.a)


def test_long_double_reference_agrees_with_mpmath(ref):
    """The bulk reference is itself checked on a subset against the mpmath foot point.

    Both compared in long double: rounding each to float64 first can make two agreeing
    references differ by one float64 ulp (1.2e-10 m at h = 1e6 m, 2.2e-16 rad at φ ≈ 1.5),
    which would be a test of the rounding, not of the reference (issue #10 §1).
    """
    rng = np.random.default_rng(5)
    llh = np.concatenate([_sample(rng, 25, *band) for band in BANDS.values()])
    xyz = ecef_from_geodetic(llh)
    lat_r, _, h_r = ref.ld_inverse(xyz, llh[:, 0], llh[:, 2], WGS84.a, WGS84.f)
    mp = ref.mp_inverse(xyz, WGS84.a, WGS84.f, dtype=np.longdouble)
    # the long-double Newton reference is exact to ~1e-12 m and ~1e-19 rad (its docstring)
    dh = np.abs(mp[:, 2] - h_r).astype(float) / ref.scale(xyz, WGS84.a)
    assert np.max(dh) < 1e-11
    assert np.max(np.abs(mp[:, 0] - lat_r).astype(float)) < 1e-18


def _central(rng, n, radius):
    v = rng.normal(size=(n, 3))
    return (
        v
        / np.linalg.norm(v, axis=-1, keepdims=True)
        * radius
        * rng.uniform(0, 1, (n, 1)) ** (1 / 3)
    )


@pytest.mark.parametrize(
    "ell",
    [WGS84, Ellipsoid(6.4e6, 1 / 100, "f=1/100"), Ellipsoid(6.4e6, -1 / 100, "f=-1/100")],
    ids=lambda e: e.name,
)
def test_inverse_central_region_principal_solution(ref, ell):
    """Within 100 km of the centre (inside and around the evolute) against mpmath."""
    rng = np.random.default_rng(9)
    xyz = _central(rng, 150, 1.0e5)
    xyz[:30] *= [1.0, 1.0, 1e-4]  # close to the equatorial plane
    xyz[30:60] *= [1e-4, 1e-4, 1.0]  # close to the axis
    xyz = np.vstack([xyz, REVIEW_POINT, -REVIEW_POINT])
    want = ref.mp_inverse(xyz, ell.a, ell.f, dps=50)
    got = geodetic_from_ecef(xyz, ellipsoid=ell)
    assert np.max(np.abs(got[:, 2] - want[:, 2])) <= H_TOL
    _check_lat_within_conditioning(ref, xyz, got, want, ell)


REVIEW_POINT = np.array([30000.0, 30000.0, 1e-3])  # inside the evolute, near its cusp


def _check_lat_within_conditioning(ref, xyz, got, want, ell):
    """|Δφ| ≤ 5e-16 where φ is well conditioned (κ ≤ 2), ≤ 5e-16 + ε κ everywhere: the error
    of a one-ulp relative change of the input, which is all a float64 algorithm can promise
    near the cusp of the evolute (κ = ref.lat_condition, the change of φ per relative change)."""
    kappa = ref.lat_condition(xyz, want, ell.a, ell.f)
    dlat = np.abs(got[:, 0] - want[:, 0])
    well = kappa <= 2.0
    assert np.max(dlat[well]) <= LAT_TOL, f"max |dlat| = {np.max(dlat[well]):.3g} rad (κ ≤ 2)"
    excess = np.max(dlat / (LAT_TOL + EPS * kappa))
    assert excess <= 1.0, f"|dlat| / (5e-16 + ε κ) reaches {excess:.3g}"


def test_inverse_latitude_in_the_ill_conditioned_sliver(ref):
    """Within 10 m of the equatorial plane and 45 km of the axis: the sliver around the cusp of
    the evolute (R ≈ a e² = 42.7 km) where κ > 2; plus the review's point (30000, 30000, 1e-3).

    Against the float64 ellipsoid (the one computed with) that point is within 5e-16 (4.6e-16);
    against the decimal definition 1/f = 298.257223563 it is 1.07e-15 off, because rounding f
    to float64 alone moves φ there by 6e-16 (κ = 8.9): conditioning, not the algorithm.
    """
    rng = np.random.default_rng(17)
    n = 200
    big_r, lon = rng.uniform(0.0, 45e3, n), rng.uniform(-np.pi, np.pi, n)
    z = rng.choice([-1.0, 1.0], n) * 10.0 ** rng.uniform(-6, 1, n)
    xyz = np.stack([big_r * np.cos(lon), big_r * np.sin(lon), z], -1)
    xyz = np.vstack([xyz, REVIEW_POINT])
    want = ref.mp_inverse(xyz, WGS84.a, WGS84.f, dps=50)
    got = geodetic_from_ecef(xyz)
    kappa = ref.lat_condition(xyz, want, WGS84.a, WGS84.f)
    assert np.sum(kappa > 2.0) >= 10  # the sample reaches into the sliver
    assert np.max(np.abs(got[:, 2] - want[:, 2])) <= H_TOL
    _check_lat_within_conditioning(ref, xyz, got, want, WGS84)
    assert abs(got[-1, 0] - want[-1, 0]) <= LAT_TOL
    decimal = ref.mp_inverse(REVIEW_POINT[None], WGS84.a, WGS84.f, dps=50, inv_f="298.257223563")
    dlat = abs(got[-1, 0] - decimal[0, 0])
    assert 8e-16 < dlat <= LAT_TOL + EPS * kappa[-1]  # 1.07e-15 against 2.5e-15


def test_inverse_central_region_latitude(ref):
    """Latitude in the central region, away from the equatorial plane, at round-off."""
    rng = np.random.default_rng(13)
    xyz = _central(rng, 150, 1.0e5)
    xyz = xyz[np.abs(xyz[:, 2]) > 1e3]
    want = ref.mp_inverse(xyz, WGS84.a, WGS84.f)
    got = geodetic_from_ecef(xyz)
    assert np.max(np.abs(got[:, 0] - want[:, 0])) <= LAT_TOL
    assert np.max(np.abs(got[:, 2] - want[:, 2])) <= H_TOL
