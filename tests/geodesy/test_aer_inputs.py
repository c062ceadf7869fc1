"""AER hardening (issue #10 §3): the zenith's azimuth whatever the zero signs, and the refusal
of negative slant ranges and elevations beyond ±90° by every function that takes AER."""

from __future__ import annotations

import itertools

import numpy as np
import pymap3d
import pytest

from posekit import InputError, enu_frame
from posekit.geodesy import (
    aer_from_ecef,
    aer_from_enu,
    aer_from_ned,
    ecef_from_aer,
    ecef_from_geodetic,
    enu_from_aer,
    geodetic_from_aer,
    ned_from_aer,
)

LLH0 = np.array([48.137, 11.575, 519.0])  # Munich, degrees


@pytest.mark.parametrize("degrees", [False, True])
def test_straight_up_or_down_has_azimuth_zero_for_every_zero_sign(degrees):
    for e, n, u in itertools.product((0.0, -0.0), (0.0, -0.0), (1.0, -3.0)):
        one = aer_from_enu([e, n, u], degrees=degrees)
        for aer in (one, aer_from_enu([[e, n, u]], degrees=degrees)[0]):
            assert aer[0] == 0.0 and not np.signbit(aer[0]), (e, n, u)
            np.testing.assert_allclose(abs(aer[1]), 90.0 if degrees else np.pi / 2, rtol=1e-15)
        ned = aer_from_ned([n, e, -u], degrees=degrees)
        assert ned[0] == 0.0 and not np.signbit(ned[0])
    # the atan2 convention this replaces: atan2(0, -0) = π
    assert np.arctan2(0.0, -0.0) == np.pi
    # tiny but non-zero horizontal components keep their azimuth (nothing trimmed)
    np.testing.assert_allclose(aer_from_enu([1e-300, 0.0, 1.0], degrees=True)[0], 90.0)
    np.testing.assert_allclose(aer_from_enu([0.0, -1e-300, 1.0], degrees=True)[0], 180.0)


AER_FUNCTIONS = {
    "enu_from_aer": lambda aer, **kw: enu_from_aer(aer, **kw),
    "ned_from_aer": lambda aer, **kw: ned_from_aer(aer, **kw),
    "geodetic_from_aer": lambda aer, **kw: geodetic_from_aer(aer, LLH0, degrees=True),
    "ecef_from_aer": lambda aer, **kw: ecef_from_aer(aer, LLH0, degrees=True),
}


@pytest.mark.parametrize("name", list(AER_FUNCTIONS))
def test_negative_range_and_steep_elevation_are_refused(name):
    fn = AER_FUNCTIONS[name]
    batch = np.array([[10.0, 20.0, 100.0], [30.0, 40.0, -5.5], [0.0, 0.0, 1.0]])
    keep = batch.copy()
    with pytest.raises(InputError, match=r"slant ranges ≥ 0, got -5\.5 at index 1\b"):
        fn(batch, degrees=True)
    with pytest.raises(InputError, match=r"got -1e-09 at index \(0, 1\)"):
        fn(np.array([[[10.0, 20.0, 1.0], [10.0, 20.0, -1e-9]]]), degrees=True)
    with pytest.raises(InputError, match=r"elevations in \[-90°, 90°\], got 90\.5 \(degrees\)"):
        fn([0.0, 90.5, 10.0], degrees=True)
    np.testing.assert_array_equal(batch, keep)
    assert np.isfinite(fn([[0.0, 90.0, 0.0], [359.0, -90.0, 5.0]], degrees=True)).all()


def test_radians_elevation_hint_and_limits():
    with pytest.raises(InputError, match=r"got 45\.0 \(radians\).*pass degrees=True"):
        enu_from_aer([0.0, 45.0, 1.0])
    assert np.isfinite(enu_from_aer([[0.0, np.pi / 2, 1.0], [0.0, -np.pi / 2, 1.0]])).all()
    np.testing.assert_allclose(enu_from_aer([1.0, np.pi / 2, 2.0]), [0, 0, 2], atol=1e-15)


def test_non_finite_components_give_a_nan_point():
    aer = np.array([[10.0, 20.0, np.inf], [np.nan, 20.0, 5.0], [10.0, np.inf, 5.0], [1, 2, 3]])
    for fn in AER_FUNCTIONS.values():
        out = fn(aer, degrees=True)
        assert np.isnan(out[:3]).all() and np.isfinite(out[3]).all()


def test_ecef_aer_pair_against_pymap3d():
    rng = np.random.default_rng(4)
    aer = np.stack([rng.uniform(0, 360, 50), rng.uniform(-90, 90, 50), rng.uniform(0, 2e6, 50)], -1)
    got = ecef_from_aer(aer, LLH0, degrees=True)
    want = np.stack(pymap3d.aer2ecef(*aer.T, *LLH0), -1)
    np.testing.assert_allclose(got, want, atol=1e-6)
    back = aer_from_ecef(got, LLH0, degrees=True)
    np.testing.assert_allclose(back, np.stack(pymap3d.ecef2aer(*got.T, *LLH0), -1), atol=1e-7)
    np.testing.assert_allclose(back, aer, atol=1e-7)
    p0 = ecef_from_geodetic(LLH0, degrees=True)
    np.testing.assert_allclose(ecef_from_aer([0.0, 0.0, 0.0], LLH0, degrees=True), p0)


def test_aer_refusals_carry_quantity_value_and_index_as_fields():
    """Structured like latitudes (posekit.errors.OutOfRangeError): a program reads the field."""
    from posekit.errors import LatitudeError, OutOfRangeError

    with pytest.raises(OutOfRangeError) as one:
        enu_from_aer([0.1, 0.2, -5.0])
    e = one.value
    assert (e.quantity, e.value, e.allowed, e.index) == ("slant range", -5.0, "≥ 0", None)
    assert not e.is_angle and "at index" not in str(e)
    with pytest.raises(OutOfRangeError) as batch:
        ned_from_aer([[10.0, 20.0, 5.0], [10.0, 95.0, 5.0]], degrees=True)
    e = batch.value
    assert (e.quantity, e.value, e.degrees, e.index) == ("elevation", 95.0, True, (1,))
    assert e.is_angle and "at index 1" in str(e)
    with pytest.raises(LatitudeError) as origin:  # the local frame's origin, too
        enu_frame([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    assert origin.value.index == (1,) and origin.value.quantity == "latitude"
