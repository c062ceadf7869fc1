"""Review 14 (geo): defects found by an adversarial review of geodesy, each pinned by a test
that failed before its fix."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fast_helpers import compiled_kernels, on_path
from posekit.geodesy import MOON, SPHERE, Ellipsoid, geodetic_from_ecef

_compiled = compiled_kernels("geodetic_from_ecef")


def _near_centre(a: float, n: int = 400) -> np.ndarray:
    """Seeded points at r = 10^-320 .. 10^-10 a from the centre, in every direction."""
    rng = np.random.default_rng(1414)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    return d * (a * 10.0 ** rng.uniform(-320.0, -10.0, n))[:, None]


@pytest.mark.parametrize("ell", [SPHERE, MOON, Ellipsoid(1.0, 0.0)], ids=lambda e: e.name)
@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_a_sphere_near_its_centre_gives_the_direction_and_h_r_minus_a(ell, path):
    # before: a point 1e-120 m from the centre of SPHERE raised ZeroDivisionError (one point)
    # or gave NaN latitude and height (a batch): the closed form's cube (r/a)^6 underflowed
    # to 0 and divided; below r = 1e-154 a the latitude came out 90° whatever the direction.
    # On a sphere the answer is exact: φ = atan2(Z, R), h = r - a.
    p = _near_centre(ell.a)
    big_r = np.hypot(p[:, 0], p[:, 1])
    lat_ref, h_ref = np.arctan2(p[:, 2], big_r), np.hypot(big_r, p[:, 2]) - ell.a

    def inverse(x):
        return geodetic_from_ecef(x, ellipsoid=ell)

    batch = on_path(path, inverse, p)
    one = np.array([on_path(path, inverse, x) for x in p[:60]])
    for got in (batch, one):
        n = got.shape[0]
        np.testing.assert_allclose(got[:, 0], lat_ref[:n], rtol=0, atol=4e-16)
        np.testing.assert_allclose(got[:, 1], np.arctan2(p[:n, 1], p[:n, 0]), rtol=0, atol=8e-16)
        np.testing.assert_allclose(got[:, 2], h_ref[:n], rtol=0, atol=2 * np.spacing(ell.a))


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_a_sphere_is_exact_on_both_sides_of_the_direct_region(path):
    # r from 2^-60 a to 2^-40 a straddles r = 2^-50 a, where the closed form takes over
    ell = SPHERE
    rng = np.random.default_rng(14)
    d = rng.normal(size=(300, 3))
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    p = d * (ell.a * 2.0 ** rng.uniform(-60.0, -40.0, 300))[:, None]
    got = on_path(path, lambda x: geodetic_from_ecef(x, ellipsoid=ell), p)
    lat_ref = np.arctan2(p[:, 2], np.hypot(p[:, 0], p[:, 1]))
    np.testing.assert_allclose(got[:, 0], lat_ref, rtol=0, atol=4e-16)
    h_ref = np.linalg.norm(p, axis=-1) - ell.a
    np.testing.assert_allclose(got[:, 2], h_ref, rtol=0, atol=2 * np.spacing(ell.a))


@pytest.mark.parametrize("z", [0.0, -0.0])
def test_the_centre_of_a_sphere_keeps_its_documented_pole(z):
    for x in ([0.0, 0.0, z], [[0.0, 0.0, z]] * 3):
        got = np.reshape(geodetic_from_ecef(x, ellipsoid=SPHERE, degrees=True), (-1, 3))
        np.testing.assert_array_equal(got[:, 0], math.copysign(90.0, z))
        np.testing.assert_array_equal(got[:, 2], -SPHERE.a)


@pytest.mark.parametrize("f", [1e-100, -1e-100, 1e-30, -1e-30, 1e-21, 1e-200])
@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_a_nearly_spherical_ellipsoid_near_its_centre_gives_h_r_minus_a(f, path):
    # before: Ellipsoid(1, 1e-100) gave h = -inf or -3.76 (a = 1) at points 2e-100 from the
    # centre, f = 1e-30 h = -1.00008 at 1e-28: e^4 times powers of (r/a)^2 underflowed. Any
    # foot point's h is within |f| a of r - a here (r < 1e-10 a), to round-off
    ell = Ellipsoid(1.0, f)
    p = _near_centre(1.0)
    got = on_path(path, lambda x: geodetic_from_ecef(x, ellipsoid=ell), p)
    assert np.isfinite(got).all()
    h_ref = np.linalg.norm(p, axis=-1) - 1.0
    np.testing.assert_allclose(got[:, 2], h_ref, rtol=0, atol=4e-16)
    assert (np.abs(got[:, 0]) <= 0.5 * math.pi).all()


@pytest.mark.parametrize(
    ("fn", "name"),
    [
        ("enu_from_geodetic", "llh"),
        ("ned_from_geodetic", "llh"),
        ("aer_from_geodetic", "llh"),
        ("ecef_from_enu", "ENU points"),
        ("geodetic_from_enu", "ENU points"),
        ("ecef_from_ned", "NED points"),
        ("geodetic_from_ned", "NED points"),
        ("ecef_from_aer", "aer"),
        ("geodetic_from_aer", "aer"),
        ("enu_from_ecef", "ECEF points"),
    ],
)
def test_a_batch_that_does_not_broadcast_with_its_origins_is_named_as_passed(fn, name):
    # before: enu_from_geodetic(llh (4, 3), llh0 (3, 3)) said "ECEF points of shape (4, 3)
    # ...", geodetic_from_aer "local points": names of internal steps the caller never passed
    import posekit.geodesy as geo
    from posekit.errors import InputError

    with pytest.raises(InputError) as info:
        getattr(geo, fn)(np.zeros((4, 3)), np.zeros((3, 3)))
    assert str(info.value) == (
        f"{name} of shape (4, 3) and origins llh0 of shape (3, 3) do not broadcast"
    )
    with pytest.raises(InputError, match=rf"^expected {name} of shape \(\.\.\., 3\)"):
        getattr(geo, fn)(np.zeros((4, 2)), np.zeros(3))


_F32_POLE = float(np.float32(np.pi / 2))  # 1.5707963705062866: 4.4e-8 rad beyond π/2


def _pole_cases():
    import posekit.geodesy as geo

    o = np.array([0.3, 0.2, 10.0])
    return {
        "ecef_from_geodetic": lambda g: geo.ecef_from_geodetic(g),
        "rotation_ecef_enu": lambda g: geo.rotation_ecef_enu(g),
        "rotation_ecef_ned": lambda g: geo.rotation_ecef_ned(g),
        "enu_frame": lambda g: geo.enu_frame(g).as_matrix(),
        "enu_from_geodetic": lambda g: geo.enu_from_geodetic(g, o),
        "ned_from_geodetic/origin": lambda g: geo.ned_from_geodetic(np.reshape(o, (1, 3)), g),
        "enu_from_ecef/origin": lambda g: geo.enu_from_ecef([1e6, 2e6, 6e6], g),
        "ecef_from_ned/origin": lambda g: geo.ecef_from_ned([1.0, 2.0, 3.0], g),
        "aer_from_geodetic": lambda g: geo.aer_from_geodetic(g, o),
    }


@pytest.mark.parametrize("case", list(_pole_cases()))
@pytest.mark.parametrize("lat", [_F32_POLE, -_F32_POLE, 1.5707964, 1.57079633, -1.5707963268])
@pytest.mark.parametrize("n", [None, 3, 3000])
@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_a_latitude_rounded_just_beyond_the_pole_is_the_pole(case, lat, n, path):
    # before: float32's π/2 (promoted: 4.4e-8 rad beyond π/2) and π/2 printed to 8 or 10
    # decimals and rounded up were refused ("expected latitudes in [-90°, 90°], got
    # 1.5707963705062866 (radians)"): a float32 latitude of the pole could not be converted,
    # nor its printed form 1.5707964.
    # Within 2^-23 rad beyond ±90° a latitude is now the pole (as PROJ reads 1e-12 rad)
    fn = _pole_cases()[case]
    g = np.array([lat, 0.7, 25.0]) if n is None else np.tile([lat, 0.7, 25.0], (n, 1))
    at_pole = g.copy()
    at_pole[..., 0] = math.copysign(0.5 * math.pi, lat)
    for x, y in ((g, at_pole), (g.astype(np.float32), at_pole.astype(np.float32))):
        before = x.copy()
        got, want = on_path(path, fn, x), on_path(path, fn, y)
        np.testing.assert_array_equal(x, before)  # the caller's latitudes are left as given
        # the round-off of another path (these points leave the one-point and compiled paths)
        atol = 1e-15 if case.startswith("rotation") else 1e-8  # (unit entries, or metres)
        np.testing.assert_allclose(got, want, rtol=1e-15, atol=atol)


def test_a_float32_pole_in_degrees_or_through_radians_is_the_pole():
    from posekit.geodesy import ecef_from_geodetic

    deg = float(np.degrees(_F32_POLE))  # 90.0000025
    assert deg > 90.0
    want = ecef_from_geodetic([90.0, 10.0, 5.0], degrees=True)
    for n in (None, 3000):
        g = np.array([deg, 10.0, 5.0]) if n is None else np.tile([deg, 10.0, 5.0], (n, 1))
        got = ecef_from_geodetic(g, degrees=True).reshape(-1, 3)
        np.testing.assert_allclose(got, np.broadcast_to(want, got.shape), rtol=1e-15, atol=1e-8)


@pytest.mark.parametrize("lat", [0.5 * math.pi + 2.0**-22, 1.5708, -1.6, 2.0])
@pytest.mark.parametrize("n", [1, 3, 3000])
def test_a_latitude_further_beyond_the_pole_is_still_refused_at_its_index(lat, n):
    from posekit.errors import LatitudeError
    from posekit.geodesy import ecef_from_geodetic, enu_from_geodetic, rotation_ecef_enu

    g = np.tile([0.1, 0.2, 3.0], (n, 1))
    g[-1, 0] = lat
    origin = [0.1, 0.2, 3.0]
    for fn in (ecef_from_geodetic, rotation_ecef_enu, lambda x: enu_from_geodetic(x, origin)):
        with pytest.raises(LatitudeError) as info:
            fn(g)
        assert info.value.index == (n - 1,) and info.value.value == lat
    with pytest.raises(LatitudeError, match=r"90.00001 .degrees"):
        ecef_from_geodetic([90.00001, 0.0, 0.0], degrees=True)


def test_an_infinite_latitude_is_still_nan_not_the_pole():
    from posekit.geodesy import ecef_from_geodetic, rotation_ecef_enu

    g = np.array([[np.inf, 0.0, 0.0], [-np.inf, 1.0, 2.0], [0.1, 0.2, 0.3]])
    for n in (1, 1000):
        x = ecef_from_geodetic(np.tile(g, (n, 1)))
        assert np.isnan(x[:2]).all() and np.isfinite(x[2]).all()
        R = rotation_ecef_enu(np.tile(g, (n, 1)))
        assert np.isnan(R[:2]).all() and np.isfinite(R[2]).all()


@pytest.mark.parametrize("n", [None, 4])
def test_an_elevation_rounded_just_beyond_the_zenith_is_the_zenith(n):
    # before: enu_from_aer(float32 [0, π/2, 10]) raised "expected elevations in [-90°, 90°]"
    from posekit.errors import OutOfRangeError
    from posekit.geodesy import enu_from_aer, ned_from_aer

    for fn in (enu_from_aer, ned_from_aer):
        for el in (_F32_POLE, -_F32_POLE):
            aer = np.array([0.4, el, 10.0]) if n is None else np.tile([0.4, el, 10.0], (n, 1))
            exact = aer.copy()
            exact[..., 1] = math.copysign(0.5 * math.pi, el)
            np.testing.assert_allclose(fn(aer), fn(exact), rtol=1e-15, atol=1e-15)
        with pytest.raises(OutOfRangeError, match="expected elevations"):
            fn([0.4, 0.5 * math.pi + 2.0**-22, 10.0])


def test_the_cli_origin_at_a_float32_pole_is_the_pole(capsys):
    from posekit.cli.main import main

    rc = main(["geo", "llh", "1.5", "0", "0", "--to", "enu", "--origin", "1.5707964", "0", "0",
               "--radians"])  # fmt: skip
    capsys.readouterr()
    assert rc == 0
    rc = main(["geo", "llh", "1.5", "0", "0", "--to", "enu", "--origin", "1.5708", "0", "0",
               "--radians"])  # fmt: skip
    _, err = capsys.readouterr()  # beyond the slack: refused, the numbers written in full
    assert rc == 1 and "[-1.5707963267948966, 1.5707963267948966] (radians), got 1.5708" in err


@pytest.mark.parametrize(
    "fn",
    [
        "enu_from_geodetic",
        "ned_from_geodetic",
        "aer_from_geodetic",
        "enu_from_ecef",
        "ned_from_ecef",
        "aer_from_ecef",
        "ecef_from_enu",
        "ecef_from_ned",
        "ecef_from_aer",
        "geodetic_from_enu",
        "geodetic_from_ned",
        "geodetic_from_aer",
    ],
)
@pytest.mark.parametrize("n", [1, 8, 5000])
@pytest.mark.parametrize("many", [True, False])
def test_a_refused_origin_latitude_says_it_is_the_origins(fn, n, many):
    # before: enu_from_geodetic(llh (8, 3), llh0 (8, 3)) with llh0[5] at 2 rad said "expected
    # latitudes in [-90°, 90°], got 2.0 (radians) at index 5": index 5 of which argument?
    import posekit.geodesy as geo
    from posekit.errors import LatitudeError

    points = np.tile([0.1, 0.2, 30.0], (n, 1))
    origins = points.copy()
    origins[-1, 0] = 2.0
    with pytest.raises(LatitudeError) as info:
        getattr(geo, fn)(points, origins if many else origins[-1])
    where = f" at index {n - 1};" if many else ";"
    assert str(info.value).startswith(
        f"expected latitudes of the origins llh0 in [-90°, 90°], got 2.0 (radians){where}"
    )
    assert info.value.index == ((n - 1,) if many else None) and info.value.value == 2.0
    if fn.endswith("from_geodetic"):  # a refused point is still named as before
        points[-1, 0] = 2.0
        with pytest.raises(LatitudeError, match=r"^expected latitudes in \[-90°, 90°\], got 2.0"):
            getattr(geo, fn)(points, [0.1, 0.2, 30.0])


@pytest.mark.parametrize(
    "ell",
    [Ellipsoid(6378137.0, 1 / 298.257223563, "WGS84"), Ellipsoid(1.0, 0.3)],
    ids=["wgs84", "f0.3"],
)
def test_a_point_a_hair_off_the_plane_inside_the_evolute_is_the_planes_limit(ell):
    # before: (1000, 0, 1e-150) m (WGS84) gave a foot point whose forward is 4.9 m from it,
    # and the fuzzed (582, -1909, 2e-153) m one 300 km off (h -6062256 m for -6356575 m):
    # (Z/a)^2 there is subnormal, not 0, so the equatorial limit was skipped and the cubic's
    # products (e^4 p q) lost every digit. Within (Z/a)^2 < 2^-400 of the plane the answer
    # is the plane's limit (Z = ±0, the hemisphere by the sign) to far below round-off
    rng = np.random.default_rng(140)
    n = 200
    big_r = ell.a * abs(ell.e2) * rng.uniform(0.0, 0.9, n)  # inside the evolute, off the cusp
    lon = rng.uniform(-3.0, 3.0, n)
    z = ell.a * 10.0 ** rng.uniform(-320.0, -101.0, n) * rng.choice([-1.0, 1.0], n)
    p = np.stack([big_r * np.cos(lon), big_r * np.sin(lon), z], -1)
    limit = p.copy()
    limit[:, 2] = np.copysign(0.0, z)
    got, want = geodetic_from_ecef(p, ellipsoid=ell), geodetic_from_ecef(limit, ellipsoid=ell)
    np.testing.assert_allclose(got[:, 0], want[:, 0], rtol=0, atol=4e-16)
    np.testing.assert_allclose(got[:, 2], want[:, 2], rtol=0, atol=4 * np.spacing(ell.a))
    assert (np.sign(got[:, 0]) == np.sign(z)).all()


def test_a_point_a_hair_off_the_axis_of_a_prolate_ellipsoid_is_the_axis_limit():
    # the prolate twin: on its axis inside the evolute the roles of R and Z swap
    ell = Ellipsoid(1.0, -0.5)
    rng = np.random.default_rng(141)
    n = 200
    zlim = abs(ell.e2) / math.sqrt(ell.e2m)  # the evolute's reach along the axis
    z = zlim * rng.uniform(-0.9, 0.9, n)
    big_r = 10.0 ** rng.uniform(-320.0, -101.0, n)
    lon = rng.uniform(-3.0, 3.0, n)
    p = np.stack([big_r * np.cos(lon), big_r * np.sin(lon), z], -1)
    axis = np.stack([np.zeros(n), np.zeros(n), z], -1)
    got, want = geodetic_from_ecef(p, ellipsoid=ell), geodetic_from_ecef(axis, ellipsoid=ell)
    np.testing.assert_allclose(got[:, 0], want[:, 0], rtol=0, atol=4e-16)
    np.testing.assert_allclose(got[:, 2], want[:, 2], rtol=0, atol=4 * np.spacing(1.0))


@pytest.mark.parametrize("f", [-1e6, -1e3, -10.0, 1 / 298.257223563, 1 - 1e-9])
@pytest.mark.parametrize("one", [True, False])
def test_the_far_field_height_on_the_axis_is_z_minus_b(f, one):
    # before: beyond r = 2a/ε the far field set h = r, dropping b = a (1 - f): on the axis of
    # Ellipsoid(1, -1e6), (0, 0, 1e16) gave h = 1e16 for 9999999999000000 (5e5 ulp; f = -10:
    # 6 ulp); off the axis the prolate Newton polish hid it. Now h = r - ρ(φ), ρ the foot
    # point's distance from the centre (b here; for an oblate ellipsoid it rounds away)
    ell = Ellipsoid(1.0, f)
    rng = np.random.default_rng(1401)
    z = 10.0 ** rng.uniform(15.96, 300.0, 40) * rng.choice([-1.0, 1.0], 40)
    z[:2] = 1e16, -1e17
    p = np.stack([np.zeros_like(z), np.zeros_like(z), z], -1)
    got = (
        np.array([geodetic_from_ecef(x, ellipsoid=ell) for x in p])
        if one
        else (geodetic_from_ecef(p, ellipsoid=ell))
    )
    np.testing.assert_array_equal(got[:, 0], np.copysign(0.5 * math.pi, z))
    want = np.abs(z) - ell.b  # exact to half an ulp
    assert np.all(np.abs(got[:, 2] - want) <= np.spacing(want)), got[:, 2] - want


@pytest.mark.parametrize("a", [1e-310, 5e-324, 2.0**-1023])
def test_a_subnormal_semi_major_axis_is_refused(a):
    # before: Ellipsoid(1e-310, 0.1) was accepted and its inverse silently wrong (the latitude
    # 0.424 for the point of latitude 0.5): 1/a, the conversions' scale, overflowed to inf
    from posekit import InputError
    from posekit.geodesy import ecef_from_geodetic

    with pytest.raises(InputError, match="subnormal"):
        Ellipsoid(a, 0.1)
    with pytest.raises(InputError, match="subnormal"):
        Ellipsoid.from_axes(a, a)
    ell = Ellipsoid(2.0**-1022, 0.1)  # the smallest normal a still round-trips
    g = np.array([[0.5, 0.5, 0.1 * ell.a], [-1.2, 3.0, 2.0 * ell.a]])
    back = geodetic_from_ecef(ecef_from_geodetic(g, ellipsoid=ell), ellipsoid=ell)
    np.testing.assert_allclose(back[:, :2], g[:, :2], rtol=0, atol=1e-15)
    np.testing.assert_allclose(back[:, 2] / ell.a, g[:, 2] / ell.a, rtol=0, atol=1e-14)
