"""Session 17's geodesy review: defects found by a hunt from the Earth's centre to the Moon,
each with the test that failed before its fix."""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest

from fast_helpers import compiled_on
from posekit.errors import InputError
from posekit.geodesy import (
    WGS84,
    Ellipsoid,
    aer_from_geodetic,
    ecef_from_geodetic,
    enu_from_aer,
    enu_from_geodetic,
    rotation_ecef_enu,
)

compiled = compiled_on()


def _mp_sincos(x: float, degrees: bool) -> tuple[float, float]:
    """sin and cos of the float ``x`` (rad, or degrees reduced exactly by fmod) at 60 digits."""
    with mp.workdps(60):
        t = mp.mpf(math.fmod(x, 360.0)) * mp.pi / 180 if degrees else mp.mpf(x)
        return float(mp.sin(t)), float(mp.cos(t))


@pytest.mark.parametrize(
    "degrees, angle", [(True, 1e20), (True, -3e17), (False, 1e12), (False, -1e17), (False, 3e5)]
)
@pytest.mark.parametrize("n", [4, 3000])  # the numpy path; the compiled one's left-out rows
def test_a_nan_row_does_not_spoil_the_huge_angles_of_other_rows(degrees, angle, n):
    """The exact reduction of huge angles (fmod for degrees beyond 1e14, sin/cos for radians
    beyond 1e5) was chosen by ``abs(x).max() > limit``, and a NaN anywhere in the batch made
    that max NaN: the other rows' huge longitudes went through the k·90° rounding past 2^51
    and came out wrong by up to the Earth's radius (lon = 1e20° beside a NaN row: 6.28e6 m;
    1e12 rad: 15.8 m). Each row is now its own: equal to the batch without the NaN row, and
    to mpmath's sin/cos of the angle."""
    s, c = _mp_sincos(angle, degrees)
    lat = 0.1
    g = np.tile([lat, angle, 100.0], (n, 1))
    g[1] = [np.nan, np.nan, 0.0]  # an unknown point beside them
    g[2] = [lat, np.nan, 0.0]
    got = ecef_from_geodetic(g, degrees=degrees)
    alone = ecef_from_geodetic(g[[0]], degrees=degrees)[0]
    sp, cp = _mp_sincos(lat, degrees)
    n_ = WGS84.a / math.sqrt(1 - WGS84.e2 * sp * sp)
    want = [(n_ + 100.0) * cp * c, (n_ + 100.0) * cp * s, (WGS84.e2m * n_ + 100.0) * sp]
    rows = np.delete(np.arange(n), [1, 2])
    np.testing.assert_allclose(got[rows], np.broadcast_to(want, (n - 2, 3)), rtol=0, atol=1e-8)
    np.testing.assert_allclose(got[0], alone, rtol=0, atol=1e-8)
    assert np.isnan(got[1]).all() and np.isnan(got[2, :2]).all()

    R = rotation_ecef_enu(g[:4], degrees=degrees)[0]  # the east column is (-sin λ, cos λ, 0)
    np.testing.assert_allclose(R[:2, 0], [-s, c], rtol=0, atol=4e-16)
    enu = enu_from_aer([[angle, 0.0, 1.0], [np.nan, 0.0, 1.0]], degrees=degrees)[0]
    np.testing.assert_allclose(enu[:2], [s, c], rtol=0, atol=4e-16)  # az: E = sin, N = cos
    local = enu_from_geodetic(g, [lat, angle, 0.0], degrees=degrees)[rows]
    np.testing.assert_allclose(local, np.broadcast_to([0, 0, 100.0], local.shape), atol=1e-7)


@pytest.mark.xfail(
    strict=True,
    reason="a batch's one origin p0 is computed by the one-point path (math.sin/cos), its "
    "points by the batch rows' tan(d/2) formula: the observer's own position in a batch is "
    "~1e-10 m from it, at a spurious azimuth and elevation (with an origin per point, or one "
    "point, it is (0, 0, 0)). Taking p0 from the batch formula breaks the documented 'one "
    "point is its batch row bit for bit' (test_fast) unless the one-point path also takes "
    "tan(d/2), +1 us (+50 %) on a one-point call in radians",
)
@pytest.mark.parametrize("n", [3, 3000])
def test_the_observer_in_a_batch_of_targets_is_at_range_zero(n):
    origins = [[48.137, 11.575, 519.0], [35.7, 139.8, 30.0], [-33.9, 151.2, 58.0]]
    for o in origins:
        aer = aer_from_geodetic(np.tile(o, (n, 1)), o, degrees=True)
        assert (aer == 0).all(), aer[0]


@pytest.mark.parametrize("degrees", [False, True])
def test_a_huge_angle_does_not_change_the_bits_of_the_other_rows(rng, degrees):
    """Beside a row with a huge angle (beyond 1e5 rad or 1e14°) every other row keeps the exact
    reduction's bits, as in a batch without it: before, one huge radian row sent the whole
    batch through np.sin/np.cos (1-ulp changes in rows that had nothing to do with it)."""
    unit = 90.0 if degrees else math.pi / 2
    g = np.stack(
        [rng.uniform(-unit, unit, 50), rng.uniform(-4, 4, 50) * unit, rng.uniform(0, 1e4, 50)], -1
    )
    alone = ecef_from_geodetic(g, degrees=degrees)
    with_huge = ecef_from_geodetic(np.vstack([g, [[0.1, 1e17, 0.0]]]), degrees=degrees)
    assert np.array_equal(with_huge[:-1], alone)
    R = rotation_ecef_enu(np.vstack([g, [[0.1, -3e16, 0.0]]]), degrees=degrees)
    assert np.array_equal(R[:-1], rotation_ecef_enu(g, degrees=degrees))


def test_from_axes_names_the_axes_when_b_over_a_is_below_float64():
    """Ellipsoid.from_axes(1.0, 1e-300) said 'expected a finite flattening f < 1, got 1.0'
    about a flattening the caller never wrote: b/a under 2^-53 rounds f = 1 - b/a to 1."""
    with pytest.raises(InputError, match=r"b / a above 2\^-53, got a = 1.0, b = 1e-300"):
        Ellipsoid.from_axes(1.0, 1e-300)
    assert Ellipsoid.from_axes(1.0, 2.0**-52).f == 1.0 - 2.0**-52  # the flattest that is one
