"""Cross-checks against pyproj and pymap3d, within *their* accuracy.

Neither is exact off the surface (reference notes §1): PROJ's one-step Bowring gives |dh| up
to ~0.3 m at GEO and ~119 m at -6000 km; pymap3d's You (2000) gives ~2e-6 rad at GEO and
wrong branches near the centre. So the tight checks are near the surface, the loose ones above.
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit.geodesy import ecef_from_geodetic, enu_from_geodetic, geodetic_from_ecef

RNG = np.random.default_rng(2024)


def _llh(n, h_lo, h_hi):
    lat = np.degrees(np.arcsin(RNG.uniform(-0.999, 0.999, n)))
    return np.stack([lat, RNG.uniform(-180, 180, n), RNG.uniform(h_lo, h_hi, n)], -1)


@pytest.fixture(scope="module")
def pyproj_transformers():
    pyproj = pytest.importorskip("pyproj")
    to_geo = pyproj.Transformer.from_crs("EPSG:4978", "EPSG:4979", always_xy=True)
    to_ecef = pyproj.Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)
    return to_geo, to_ecef


def test_pyproj_forward(pyproj_transformers):
    _, to_ecef = pyproj_transformers
    llh = _llh(2000, -1e4, 4e7)
    x, y, z = to_ecef.transform(llh[:, 1], llh[:, 0], llh[:, 2])
    np.testing.assert_allclose(
        ecef_from_geodetic(llh, degrees=True), np.stack([x, y, z], -1), rtol=0, atol=5e-8
    )


@pytest.mark.parametrize(
    ("h_lo", "h_hi", "dh", "dlat"), [(-1e4, 1e4, 1e-5, 1e-10), (1e4, 4e7, 1.0, 1e-6)]
)
def test_pyproj_inverse_within_its_accuracy(pyproj_transformers, h_lo, h_hi, dh, dlat):
    to_geo, _ = pyproj_transformers
    xyz = ecef_from_geodetic(_llh(2000, h_lo, h_hi), degrees=True)
    lon, lat, h = to_geo.transform(xyz[:, 0], xyz[:, 1], xyz[:, 2])
    got = geodetic_from_ecef(xyz, degrees=True)
    assert np.max(np.abs(got[:, 2] - h)) <= dh
    assert np.max(np.abs(got[:, 0] - lat)) <= dlat
    assert np.max(np.abs(got[:, 1] - lon)) <= 1e-12


def test_pymap3d_forward_and_inverse_near_surface():
    pm = pytest.importorskip("pymap3d")
    llh = _llh(2000, -1e4, 1e4)
    xyz = np.stack(pm.geodetic2ecef(llh[:, 0], llh[:, 1], llh[:, 2]), -1)
    np.testing.assert_allclose(ecef_from_geodetic(llh, degrees=True), xyz, rtol=0, atol=5e-8)
    lat, lon, h = pm.ecef2geodetic(xyz[:, 0], xyz[:, 1], xyz[:, 2])
    assert np.max(np.abs(geodetic_from_ecef(xyz, degrees=True)[:, 1] - lon)) <= 1e-12
    got = geodetic_from_ecef(xyz, degrees=True)
    assert np.max(np.abs(got[:, 2] - h)) <= 1e-4  # pymap3d's own accuracy, not posekit's
    assert np.max(np.abs(got[:, 0] - lat)) <= 1e-4


def test_pymap3d_enu_agrees():
    pm = pytest.importorskip("pymap3d")
    llh0 = _llh(1, -100, 1000)[0]
    llh = llh0 + np.column_stack([RNG.uniform(-1, 1, (500, 2)), RNG.uniform(-1e3, 1e4, 500)])
    llh[:, 0] = np.clip(llh[:, 0], -89.9, 89.9)
    e, n, u = pm.geodetic2enu(llh[:, 0], llh[:, 1], llh[:, 2], *llh0)
    got = enu_from_geodetic(llh, llh0, degrees=True)
    np.testing.assert_allclose(got, np.stack([e, n, u], -1), rtol=0, atol=1e-7)


def test_pyproj_topocentric_agrees():
    pyproj = pytest.importorskip("pyproj")
    lat0, lon0, h0 = 48.0, 11.0, 500.0
    pipe = (
        "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad +step +proj=cart +ellps=WGS84 "
        f"+step +proj=topocentric +ellps=WGS84 +lat_0={lat0} +lon_0={lon0} +h_0={h0}"
    )
    tr = pyproj.Transformer.from_pipeline(pipe)
    llh = np.column_stack(
        [RNG.uniform(47, 49, 500), RNG.uniform(10, 12, 500), RNG.uniform(0, 5e3, 500)]
    )
    e, n, u = tr.transform(llh[:, 1], llh[:, 0], llh[:, 2])
    got = enu_from_geodetic(llh, [lat0, lon0, h0], degrees=True)
    np.testing.assert_allclose(got, np.stack([e, n, u], -1), rtol=0, atol=1e-6)
