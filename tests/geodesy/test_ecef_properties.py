"""Properties (hypothesis), symmetries, shapes, NaN/inf, input checks, other ellipsoids."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import array_shapes, arrays

from posekit.geodesy import (
    ELLIPSOIDS,
    GRS80,
    MARS,
    MOON,
    SPHERE,
    WGS72,
    WGS84,
    Ellipsoid,
    ecef_from_geodetic,
    geodetic_from_ecef,
)

lat_deg = st.floats(-90, 90)
lon_deg = st.floats(-540, 540)
height = st.floats(-6.0e6, 4.0e7)
coord = st.floats(-5e7, 5e7)
SETTINGS = settings(max_examples=150, deadline=None)


def _scale(xyz):
    return max(1.0, float(np.linalg.norm(xyz)) / WGS84.a)


@SETTINGS
@given(lat_deg, lon_deg, height)
def test_round_trip_geodetic_ecef_geodetic(lat, lon, h):
    xyz = ecef_from_geodetic([lat, lon, h], degrees=True)
    got = geodetic_from_ecef(xyz, degrees=True)
    s = _scale(xyz)
    assert abs(got[2] - h) <= 6e-9 * s
    assert abs(got[0] - lat) <= 1e-13
    if abs(lat) < 89.99999:
        dlon = (got[1] - lon + 180.0) % 360.0 - 180.0
        assert abs(dlon) <= 1e-12 * max(1.0, 1.0 / math.cos(math.radians(lat)))


@SETTINGS
@given(coord, coord, coord)
def test_round_trip_ecef_geodetic_ecef_everywhere(x, y, z):
    """Any point, the centre region included: the principal foot point maps back to it."""
    xyz = np.array([x, y, z])
    back = ecef_from_geodetic(geodetic_from_ecef(xyz))
    assert np.max(np.abs(back - xyz)) <= 1e-8 * _scale(xyz)


@SETTINGS
@given(coord, coord, coord)
def test_exact_symmetries(x, y, z):
    """Mirror in the equator negates φ exactly; a turn about the axis keeps φ and h exactly."""
    g = geodetic_from_ecef([x, y, z])
    mirror = geodetic_from_ecef([x, y, -z])
    assert mirror[0] == -g[0]  # signed zero included: (0, 0, ±0) -> ±90°
    assert mirror[2] == g[2]
    turned = geodetic_from_ecef([-y, x, z])
    assert turned[0] == g[0] and turned[2] == g[2]


@SETTINGS
@given(lat_deg, lon_deg, height)
def test_degrees_are_exactly_odd_and_even(lat, lon, h):
    p = ecef_from_geodetic([lat, lon, h], degrees=True)
    q = ecef_from_geodetic([-lat, -lon, h], degrees=True)
    assert q[0] == p[0] and q[1] == -p[1] and q[2] == -p[2]
    r = ecef_from_geodetic([lat, lon + 360.0, h], degrees=True)  # lon + 360 rounds
    assert np.max(np.abs(r - p)) <= 4e-9 * _scale(p) + 1e-16 * 720 * math.pi / 180 * np.linalg.norm(
        p
    )


@SETTINGS
@given(
    arrays(
        np.float64,
        array_shapes(min_dims=1, max_dims=3, max_side=4).map(lambda s: s + (3,)),
        elements=st.floats(-1e7, 1e7),
    )
)
def test_batches_equal_single_points_and_inputs_are_untouched(xyz):
    before = xyz.copy()
    got = geodetic_from_ecef(xyz)
    np.testing.assert_array_equal(xyz, before)
    assert got.shape == xyz.shape
    flat = xyz.reshape(-1, 3)
    for i in range(flat.shape[0]):  # one point takes the math-module path: equal to round-off
        one = geodetic_from_ecef(flat[i])
        np.testing.assert_allclose(got.reshape(-1, 3)[i, :2], one[:2], rtol=0, atol=1e-15)
        assert abs(got.reshape(-1, 3)[i, 2] - one[2]) <= 4e-9 * _scale(flat[i])
    back = ecef_from_geodetic(got)
    np.testing.assert_array_equal(got, geodetic_from_ecef(xyz))
    assert back.shape == xyz.shape


def test_degrees_equal_radians():
    rng = np.random.default_rng(0)
    xyz = rng.uniform(-3e7, 3e7, (500, 3))
    rad, deg = geodetic_from_ecef(xyz), geodetic_from_ecef(xyz, degrees=True)
    np.testing.assert_allclose(np.radians(deg[:, :2]), rad[:, :2], rtol=1e-15, atol=0)
    np.testing.assert_array_equal(deg[:, 2], rad[:, 2])
    assert geodetic_from_ecef([0, 0, 1e7], degrees=True)[0] == 90.0


def test_nan_and_inf_propagate_without_warnings():
    xyz = np.array([[np.nan, 0, 0], [np.inf, 0, 0], [0, 0, -np.inf], [7e6, 0, 0], [0, np.nan, 1e5]])
    got = geodetic_from_ecef(xyz)
    assert np.all(np.isnan(got[0])) and np.all(np.isnan(got[4][[0, 1]]))
    np.testing.assert_array_equal(got[1], [0.0, 0.0, np.inf])
    np.testing.assert_array_equal(got[2], [-np.pi / 2, 0.0, np.inf])
    assert np.all(np.isfinite(got[3]))
    fwd = ecef_from_geodetic([[np.nan, 0, 0], [0, np.inf, 0], [0.1, 0.2, np.inf], [0.1, 0.2, 0]])
    assert np.all(np.isnan(fwd[0])) and np.all(np.isnan(fwd[1][:2])) and np.all(np.isfinite(fwd[3]))
    assert np.isinf(fwd[2]).all()


def test_huge_finite_points_have_a_finite_far_field_answer():
    """Beyond ~8e160 m x*x overflows; the far field works from scaled lengths (h = r - a = r)."""
    xyz = np.array(
        [[1e200, 0, 0], [0, -1e200, 0], [0, 0, -1e300], [3e250, 4e250, 0], [1e308, 1e308, 1e308]]
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = geodetic_from_ecef(xyz)
        one = geodetic_from_ecef(xyz[3])
    assert np.isfinite(got).all()
    np.testing.assert_array_equal(got[:3, 2], [1e200, 1e200, 1e300])  # on an axis: exact
    np.testing.assert_allclose(got[3:, 2], [5e250, math.sqrt(3) * 1e308], rtol=3e-16)
    np.testing.assert_array_equal(got[:3, 0], [0.0, 0.0, -np.pi / 2])
    np.testing.assert_allclose(got[3], [0.0, math.atan2(4, 3), 5e250], rtol=1e-15)
    np.testing.assert_allclose(got[4, 0], math.atan(1 / math.sqrt(2)), rtol=1e-15)
    np.testing.assert_array_equal(one, got[3])
    np.testing.assert_allclose(geodetic_from_ecef([1e22, 0, 0])[2], 1e22 - WGS84.a, rtol=1e-15)
    # NaN stays NaN next to huge and infinite coordinates
    nan = geodetic_from_ecef([[np.nan, 1e200, 0], [np.inf, np.nan, 0]])
    assert np.isnan(nan[:, 0]).all() and np.isnan(nan[:, 2]).all()


@pytest.mark.parametrize("degrees", [False, True])
def test_non_finite_latitude_propagates_finite_out_of_range_is_refused(degrees):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for lat in (np.inf, -np.inf, np.nan):
            assert np.isnan(ecef_from_geodetic([lat, 0.0, 0.0], degrees=degrees)).all()
            got = ecef_from_geodetic([[lat, 0.0, 0.0], [0.0, 0.0, 0.0]], degrees=degrees)
            assert np.isnan(got[0]).all() and np.isfinite(got[1]).all()
    with pytest.raises(ValueError, match="latitudes in"):
        ecef_from_geodetic([[np.inf, 0, 0], [100.0 if degrees else 2.0, 0, 0]], degrees=degrees)


def test_large_blocks_and_empty_input():
    rng = np.random.default_rng(1)
    xyz = rng.uniform(-3e7, 3e7, (40000, 3))  # more than one block
    got = geodetic_from_ecef(xyz)
    np.testing.assert_array_equal(got[30000:], geodetic_from_ecef(xyz[30000:]))
    assert geodetic_from_ecef(np.zeros((0, 3))).shape == (0, 3)
    assert ecef_from_geodetic(np.zeros((2, 0, 3))).shape == (2, 0, 3)
    assert geodetic_from_ecef(np.float32([7e6, 1, 2])).dtype == np.float64


def test_input_errors():
    with pytest.raises(ValueError, match=r"expected xyz of shape \(\.\.\., 3\), got \(4, 2\)"):
        geodetic_from_ecef(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="llh"):
        ecef_from_geodetic([1.0, 2.0])
    with pytest.raises(TypeError, match="Ellipsoid"):
        geodetic_from_ecef([1.0, 2.0, 3.0], ellipsoid=(6378137.0, 0.0033))
    with pytest.raises(ValueError, match=r"latitudes in \[-90°, 90°\], got 91.0"):
        ecef_from_geodetic([[0, 0, 0], [91.0, 0, 0]], degrees=True)
    with pytest.raises(ValueError, match="radians"):
        ecef_from_geodetic([2.0, 0, 0])
    with pytest.raises(TypeError):
        geodetic_from_ecef(["a", "b", "c"])


def test_ellipsoid_definitions_and_checks():
    assert WGS84.a == 6378137.0 and WGS84.f == 1 / 298.257223563
    assert abs(WGS84.b - 6356752.314245179) < 1e-9
    assert abs(GRS80.b - 6356752.3141403558) < 1e-9  # from the defining 1/f (mpmath)
    assert WGS72.a == 6378135.0 and SPHERE.f == 0.0 and SPHERE.a == 6371008.7714
    assert MOON.a == 1737400.0 and abs(1 / MARS.f - 169.8944472236118) < 1e-9
    assert ELLIPSOIDS["wgs84"] is WGS84 and abs(ELLIPSOIDS["clarke1866"].b - 6356583.8) < 1e-6
    assert WGS84.e2 == pytest.approx(6.69437999014e-3, rel=1e-12)
    assert WGS84.ep2 == pytest.approx(WGS84.e2 / (1 - WGS84.e2), rel=1e-15)
    with pytest.raises(dataclasses.FrozenInstanceError):
        WGS84.a = 1.0  # type: ignore[misc]
    for bad in [
        dict(a=-1.0, f=0.0),
        dict(a=math.inf, f=0.0),
        dict(a=1.0, f=1.0),
        dict(a=1.0, f=math.nan),
    ]:
        with pytest.raises(ValueError):
            Ellipsoid(**bad)
    with pytest.raises(TypeError):
        Ellipsoid("6378137", 0.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        Ellipsoid.from_axes(1.0, -2.0)
    assert Ellipsoid.from_inverse_flattening(1.0, math.inf).is_sphere


@pytest.mark.parametrize(
    "ell",
    [
        SPHERE,
        MOON,
        MARS,
        WGS72,
        Ellipsoid(6.4e6, 0.3),
        Ellipsoid(6.4e6, -0.01),
        Ellipsoid(6.4e6, -0.3),
    ],
    ids=lambda e: f"{e.name or 'f'}={e.f:.3g}",
)
def test_other_ellipsoids_round_trip(ell, ref):
    """Spheres, planets, strong oblate and prolate shapes: round trip and the mpmath foot point."""
    rng = np.random.default_rng(17)
    llh = np.stack(
        [
            np.arcsin(rng.uniform(-1, 1, 400)),
            rng.uniform(-np.pi, np.pi, 400),
            rng.uniform(-0.5, 5, 400) * ell.a,
        ],
        -1,
    )
    xyz = ecef_from_geodetic(llh, ellipsoid=ell)
    got = geodetic_from_ecef(xyz, ellipsoid=ell)
    s = np.maximum(1.0, np.linalg.norm(xyz, axis=-1) / ell.a)
    assert np.max(np.abs(got[:, 2] - llh[:, 2]) / s) <= 6e-9 * ell.a / WGS84.a + 1e-15 * ell.a
    back = ecef_from_geodetic(got, ellipsoid=ell)
    assert np.max(np.abs(back - xyz) / s[:, None]) <= 1e-8
    central = rng.uniform(-0.02, 0.02, (40, 3)) * ell.a
    want = ref.mp_inverse(central, ell.a, ell.f)
    got = geodetic_from_ecef(central, ellipsoid=ell)
    assert np.max(np.abs(got[:, 2] - want[:, 2])) <= 5e-9 * ell.a / WGS84.a
    assert np.max(np.abs(got[:, 0] - want[:, 0])) <= 1e-14


def test_sphere_is_spherical_coordinates():
    rng = np.random.default_rng(3)
    xyz = rng.uniform(-1e7, 1e7, (200, 3))
    got = geodetic_from_ecef(xyz, ellipsoid=SPHERE)
    r = np.linalg.norm(xyz, axis=-1)
    np.testing.assert_allclose(got[:, 2], r - SPHERE.a, rtol=0, atol=5e-9)
    np.testing.assert_allclose(got[:, 0], np.arcsin(xyz[:, 2] / r), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(
        geodetic_from_ecef([0, 0, 0], ellipsoid=SPHERE), [np.pi / 2, 0, -SPHERE.a]
    )


@pytest.mark.parametrize("degrees", [False, True])
def test_single_point_path_equals_the_array_path(degrees):
    """One point runs the same formulas with the math module; they agree to round-off."""
    rng = np.random.default_rng(8)
    llh = np.stack(
        [np.arcsin(rng.uniform(-1, 1, 300)), rng.uniform(-4, 4, 300), rng.uniform(-6e6, 4e7, 300)],
        -1,
    )
    if degrees:
        llh[:, :2] = np.degrees(llh[:, :2])
    xyz = ecef_from_geodetic(llh, degrees=degrees)
    geo = geodetic_from_ecef(xyz, degrees=degrees)
    for i in range(300):
        s = _scale(xyz[i])
        assert np.max(np.abs(ecef_from_geodetic(llh[i], degrees=degrees) - xyz[i])) <= 2e-9 * s
        one = geodetic_from_ecef(xyz[i], degrees=degrees)
        assert np.max(np.abs(one[:2] - geo[i, :2])) <= (1e-13 if degrees else 1e-15)
        assert abs(one[2] - geo[i, 2]) <= 4e-9 * s
    for ell in [SPHERE, Ellipsoid(6.4e6, -0.1)]:  # the sphere and the prolate branch too
        p = ecef_from_geodetic(llh[:50], degrees=degrees, ellipsoid=ell)
        many = geodetic_from_ecef(p, degrees=degrees, ellipsoid=ell)
        for i in range(50):
            one = geodetic_from_ecef(p[i], degrees=degrees, ellipsoid=ell)
            assert abs(one[2] - many[i, 2]) <= 4e-9 * _scale(p[i])


def test_huge_angles_reduce_correctly():
    """Angles far outside [-180°, 180°] (or ±π) still give the right sines and cosines."""
    lon_deg = np.array([1e6 + 30.0, -1e16, 7.5e14, 3600.0 + 90.0])
    got = ecef_from_geodetic(np.stack([np.zeros(4), lon_deg, np.zeros(4)], -1), degrees=True)
    red = np.radians(np.fmod(lon_deg, 360.0))
    np.testing.assert_allclose(
        got[:, :2], WGS84.a * np.stack([np.cos(red), np.sin(red)], -1), atol=1e-8
    )
    lon_rad = np.array([1e6, -3e7, 123456.7])
    got = ecef_from_geodetic(np.stack([np.zeros(3), lon_rad, np.zeros(3)], -1))
    np.testing.assert_allclose(
        got[:, :2], WGS84.a * np.stack([np.cos(lon_rad), np.sin(lon_rad)], -1), atol=1e-8
    )
