"""Bulk accuracy per height band against long-double and mpmath references.

Targets (reference notes, scaled by max(1, r/a) because one ulp of the input at GEO distance
is already ~7.5 nm): forward |ΔXYZ| ≤ 4e-9 m; inverse |Δh| ≤ 5e-9 m, |Δφ| ≤ 5e-16 rad.
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit.geodesy import GRS80, WGS84, Ellipsoid, ecef_from_geodetic, geodetic_from_ecef

BANDS = {  # name: (h_min, h_max) in metres
    "deep -6000 km .. -100 km": (-6.0e6, -1.0e5),
    "surface -10 km .. 10 km": (-1.0e4, 1.0e4),
    "LEO 10 km .. 2000 km": (1.0e4, 2.0e6),
    "high 2000 km .. 40000 km": (2.0e6, 4.0e7),
}
N_LD = 3000  # points per band for the long-double reference
FWD_TOL, H_TOL, LAT_TOL = 4e-9, 5e-9, 5e-16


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
    rng = np.random.default_rng(hash(band) % 2**32)
    llh = _sample(rng, N_LD, *BANDS[band])
    got = ecef_from_geodetic(llh, ellipsoid=ell)
    want = ref.ld_forward(llh, ell.a, ell.f)
    err = np.linalg.norm((got - want).astype(float), axis=-1) / ref.scale(got, ell.a)
    assert np.max(err) <= FWD_TOL, f"max |dXYZ| / scale = {np.max(err):.3g} m"


@pytest.mark.parametrize("band", list(BANDS))
def test_forward_band_degrees(ref, band):
    rng = np.random.default_rng(7 + hash(band) % 2**32)
    llh = np.degrees(_sample(rng, N_LD, *BANDS[band]))
    llh[:, 2] = rng.uniform(*BANDS[band], N_LD)
    got = ecef_from_geodetic(llh, degrees=True)
    want = ref.ld_forward(llh, WGS84.a, WGS84.f, degrees=True)
    err = np.linalg.norm((got - want).astype(float), axis=-1) / ref.scale(got, WGS84.a)
    assert np.max(err) <= FWD_TOL


@pytest.mark.parametrize("band", list(BANDS))
@pytest.mark.parametrize("ell", [WGS84, GRS80], ids=lambda e: e.name)
def test_inverse_band(ref, band, ell):
    rng = np.random.default_rng(11 + hash(band) % 2**32)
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
    """The bulk reference is itself checked on a subset against the mpmath foot point."""
    rng = np.random.default_rng(5)
    llh = np.concatenate([_sample(rng, 25, *band) for band in BANDS.values()])
    xyz = ecef_from_geodetic(llh)
    lat_r, _, h_r = ref.ld_inverse(xyz, llh[:, 0], llh[:, 2], WGS84.a, WGS84.f)
    mp = ref.mp_inverse(xyz, WGS84.a, WGS84.f)
    assert np.max(np.abs(mp[:, 2] - h_r.astype(float)) / ref.scale(xyz, WGS84.a)) < 1e-10
    assert np.max(np.abs(mp[:, 0] - lat_r.astype(float))) < 1e-16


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
    want = ref.mp_inverse(xyz, ell.a, ell.f)
    got = geodetic_from_ecef(xyz, ellipsoid=ell)
    assert np.max(np.abs(got[:, 2] - want[:, 2])) <= H_TOL
    # near Z = 0 inside the evolute φ is ill-conditioned (dφ/dZ ~ 1/distance to the evolute)
    assert np.max(np.abs(got[:, 0] - want[:, 0])) <= 2 * LAT_TOL


def test_inverse_central_region_latitude(ref):
    """Latitude in the central region, away from the equatorial plane, at round-off."""
    rng = np.random.default_rng(13)
    xyz = _central(rng, 150, 1.0e5)
    xyz = xyz[np.abs(xyz[:, 2]) > 1e3]
    want = ref.mp_inverse(xyz, WGS84.a, WGS84.f)
    got = geodetic_from_ecef(xyz)
    assert np.max(np.abs(got[:, 0] - want[:, 0])) <= LAT_TOL
    assert np.max(np.abs(got[:, 2] - want[:, 2])) <= H_TOL
