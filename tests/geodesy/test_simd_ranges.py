"""geodetic_from_ecef keeps latitude in [-90°, 90°] and longitude in [-180°, 180°] even where
numpy's arctan2 rounds past them: on AVX-512 CPUs numpy computes it with SVML, which may land
1 ulp beyond the float nearest pi/2 or pi, where glibc's stops (this machine's numpy is glibc's,
so the SIMD rounding is simulated here: every arctan2 result moved 1 ulp away from zero). A
latitude past the range would make the round trip refuse its own output."""

import math

import numpy as np
import pytest

from posekit import _fast
from posekit.geodesy import ecef_from_geodetic, geodetic_from_ecef


@pytest.fixture()
def svml_like_arctan2(monkeypatch):
    plain = np.arctan2

    def away(y, x, *args, **kwargs):
        r = plain(y, x, *args, **kwargs)
        return np.nextafter(r, np.copysign(np.inf, r))

    monkeypatch.setattr(np, "arctan2", away)
    _fast.disable()  # the numpy path (the compiled one calls libm's atan2)
    yield
    _fast.enable()


@pytest.mark.parametrize("degrees", [False, True])
def test_axis_and_antimeridian_stay_in_range(svml_like_arctan2, degrees):
    xyz = np.array(
        [[0.0, 0.0, 6356752.314245], [0.0, 0.0, -7e6], [-6378137.0, 0.0, 0.0],
         [-6378137.0, -0.0, 1.0], [1.0, 0.0, 6.4e6]]
    )  # fmt: skip
    llh = geodetic_from_ecef(xyz, degrees=degrees)
    top, half = (90.0, 180.0) if degrees else (0.5 * math.pi, math.pi)
    assert np.all(np.abs(llh[:, 0]) <= top) and np.all(np.abs(llh[:, 1]) <= half)
    assert llh[0, 0] == top and llh[1, 0] == -top and abs(llh[2, 1]) == half
    back = ecef_from_geodetic(llh, degrees=degrees)  # the round trip is not refused
    np.testing.assert_allclose(back, xyz, atol=1e-6)


def test_nan_stays_nan(svml_like_arctan2):
    out = geodetic_from_ecef(np.array([[np.nan, 0.0, 1e6], [1e6, 2e6, 3e6]]))
    assert np.isnan(out[0]).all() and np.isfinite(out[1]).all()
