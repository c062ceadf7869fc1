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
        np.testing.assert_allclose(got[:, 1], np.arctan2(p[:n, 1], p[:n, 0]), rtol=0, atol=0)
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
