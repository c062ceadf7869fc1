"""Review 12 (revgeo): defects found by an adversarial review of geodesy, each pinned by a test
that failed before its fix."""

from __future__ import annotations

import numpy as np
import pytest

from posekit.errors import LatitudeError
from posekit.geodesy import (
    ecef_from_enu_vector,
    ned_from_ecef_vector,
    rotation_ecef_enu,
    rotation_ecef_ned,
)


@pytest.mark.parametrize(
    "fn",
    [
        rotation_ecef_enu,
        rotation_ecef_ned,
        lambda g: ecef_from_enu_vector([1.0, 2.0, 3.0], g),
        lambda g: ned_from_ecef_vector([1.0, 2.0, 3.0], g),
    ],
)
@pytest.mark.parametrize("shape", [(5,), (2, 3)])
def test_a_refused_origin_latitude_is_named_in_the_message(fn, shape):
    # before: the LatitudeError's index was right but its message said nothing of it
    # ('got 2.0 (radians); ...'), where the point conversions say 'at index 3'
    g = np.zeros(shape + (3,))
    flat = g.reshape(-1, 3)
    flat[3, 0], flat[4, 0] = 2.0, 3.0
    index = tuple(int(k) for k in np.unravel_index(3, shape))
    with pytest.raises(LatitudeError) as info:
        fn(g)
    assert info.value.index == index and info.value.value == 2.0
    where = index[0] if len(index) == 1 else index
    assert f"got 2.0 (radians) at index {where};" in str(info.value)


@pytest.mark.parametrize("f", [-1e200, -2e154, -1e160, -1e8, -1.000001e6])
def test_an_ellipsoid_beyond_the_supported_prolate_range_is_refused(f):
    # before: Ellipsoid(1.0, -1e200) raised Python's bare OverflowError from (1 - f) ** 2,
    # f = -1e160 gave e2 = -inf (every conversion NaN) and f = -1e8 a height of 0 for the
    # point 2 m above the equator (3, 0, 0): silently wrong
    from posekit import InputError
    from posekit.geodesy import Ellipsoid

    with pytest.raises(InputError, match="flattening f >= -1e"):
        Ellipsoid(1.0, f)
    with pytest.raises(InputError, match="flattening f >= -1e"):
        Ellipsoid.from_inverse_flattening(1.0, 1.0 / f)
    with pytest.raises(InputError, match=r"b = a \(1 - f\) is finite"):
        Ellipsoid(1e304, -1e6)


@pytest.mark.parametrize("f", [-3.0, -10.0, -100.0, -1e3, -1e6])
@pytest.mark.parametrize("path", ["numpy", "compiled"])
@pytest.mark.parametrize("one", [True, False])
def test_prolate_heights_on_the_equatorial_plane_are_exact(f, path, one):
    # on the equatorial plane the geodetic latitude is 0 and h = R - a exactly; the closed
    # form's prolate branch lost ~f² ulp there (f = -100: 5000 ulp, f = -1e6: 4e-5 relative)
    from fast_helpers import on_path
    from posekit.geodesy import Ellipsoid, geodetic_from_ecef

    ell = Ellipsoid(6378137.0, f)
    h = np.array([1e-3, 1.0, 1e3, 1e5, 1e7, 4e7])
    lon = np.linspace(-3.0, 3.0, h.size)
    r = ell.a + h
    x = np.stack([r * np.cos(lon), r * np.sin(lon), np.zeros_like(h)], -1)
    r_exact = np.hypot(x[:, 0], x[:, 1])  # the R of the rounded point

    def inverse(p):
        return geodetic_from_ecef(p, ellipsoid=ell)

    got = np.array([on_path(path, inverse, xi) for xi in x]) if one else on_path(path, inverse, x)
    np.testing.assert_array_equal(got[:, 0], 0.0)
    assert not np.signbit(got[:, 0]).any()  # Z = +0: the northern side, as before
    err = np.abs(got[:, 2] - (r_exact - ell.a))
    assert np.all(err <= 4 * np.spacing(r)), err / np.spacing(r)


@pytest.mark.parametrize("f", [-0.5, -3.0, -100.0, -1e4, -1e6])
def test_prolate_round_trips_to_a_few_ulp(f):
    # seeded points outside the ellipsoid at every latitude, heights from 1e-6 b to 10 b;
    # the backward error (forward of the answer, in mpmath, against the input) is a few ulp
    import mpmath as mp

    from posekit.geodesy import Ellipsoid, ecef_from_geodetic, geodetic_from_ecef

    mp.mp.dps = 40
    ell = Ellipsoid(1.0, f)
    rng = np.random.default_rng(1212)
    n = 25
    llh = np.stack(
        [
            rng.uniform(-1.5, 1.5, n),
            rng.uniform(-3.0, 3.0, n),
            ell.b * 10.0 ** rng.uniform(-6.0, 1.0, n),
        ],
        -1,
    )
    x = ecef_from_geodetic(llh, ellipsoid=ell)
    g = geodetic_from_ecef(x, ellipsoid=ell)
    e2 = mp.mpf(f) * (2 - mp.mpf(f))
    for gi, xi in zip(g, x, strict=True):
        lat, lon, h = (mp.mpf(float(v)) for v in gi)
        big_n = 1 / mp.sqrt(1 - e2 * mp.sin(lat) ** 2)
        y = [
            (big_n + h) * mp.cos(lat) * mp.cos(lon),
            (big_n + h) * mp.cos(lat) * mp.sin(lon),
            (big_n * (1 - e2) + h) * mp.sin(lat),
        ]
        err = mp.sqrt(sum((yk - mp.mpf(float(xk))) ** 2 for yk, xk in zip(y, xi, strict=True)))
        # the answer's own rounding: h to an ulp, φ to an ulp times the radius of curvature
        big_m = big_n * (1 - e2) / (1 - e2 * mp.sin(lat) ** 2)
        limit = 8 * np.spacing(np.linalg.norm(xi)) + 2 * float(big_m + h) * np.spacing(gi[0])
        assert float(err) <= limit, (gi, xi, float(err), limit)
