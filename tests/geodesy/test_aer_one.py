"""One AER point to ENU (and NED, ECEF) runs in Python floats: the batch's formulas with the
same exact degree reduction, within 4 ulp of the slant range of the batch row, exact at
multiples of 90°; refusals and non-finite points go through the batch path unchanged."""

import math

import numpy as np
import pytest

from posekit.errors import OutOfRangeError
from posekit.geodesy import ecef_from_aer, enu_from_aer, ned_from_aer

EPS = np.finfo(float).eps


def samples(degrees):
    rng = np.random.default_rng(9)
    a = np.column_stack(
        [
            rng.uniform(-720, 720, 3000),
            rng.uniform(-90, 90, 3000),
            10.0 ** rng.uniform(-300, 300, 3000),
        ]
    )
    a[:6] = [[0, 90, 1], [90, 0, 1], [180, -90, 5], [270, 45, 0], [360, 0, 2], [-90, -0.0, 1e300]]
    if not degrees:
        a[:, :2] = np.deg2rad(a[:, :2])
    return a


@pytest.mark.parametrize("degrees", [True, False])
def test_one_point_within_4_ulp_of_the_batch_row(degrees):
    a = samples(degrees)
    batch = enu_from_aer(a, degrees=degrees)
    one = np.array([enu_from_aer(row, degrees=degrees) for row in a])
    assert one.shape == batch.shape
    bound = 4 * EPS * np.maximum(a[:, 2:], np.finfo(float).tiny)
    assert np.all(np.abs(one - batch) <= bound)
    ned = np.array([ned_from_aer(row, degrees=degrees) for row in a[:50]])
    np.testing.assert_array_equal(ned, one[:50] @ np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1.0]]))


def test_multiples_of_90_degrees_are_exact():
    cases = {(0, 0, 2): (0, 2, 0), (90, 0, 2): (2, 0, 0), (180, 0, 2): (0, -2, 0),
             (270, 0, 2): (-2, 0, 0), (-90, 0, 2): (-2, 0, 0), (0, 90, 3): (0, 0, 3),
             (0, -90, 3): (0, 0, -3), (450, 0, 1): (1, 0, 0)}  # fmt: skip
    for aer, enu in cases.items():
        assert enu_from_aer(np.array(aer, float), degrees=True).tolist() == list(enu), aer


@pytest.mark.parametrize("bad", [[0.0, 91.0, 1.0], [0.0, 0.0, -1.0]])
def test_one_point_refusals_as_the_batch(bad):
    with pytest.raises(OutOfRangeError) as one:
        enu_from_aer(bad, degrees=True)
    with pytest.raises(OutOfRangeError) as batch:
        enu_from_aer([bad], degrees=True)
    assert one.value.quantity == batch.value.quantity and one.value.index is None


@pytest.mark.parametrize("p", [[math.nan, 0, 1], [0, math.inf, 1], [0, 0, math.inf]])
def test_one_non_finite_point_is_nan(p):
    assert np.isnan(enu_from_aer(p)).all()


def test_ecef_from_aer_one_point_matches_its_batch():
    o = np.array([35.0, 139.0, 40.0])
    a = samples(True)[6:40]
    a[:, 2] = np.minimum(a[:, 2], 4e7)
    batch = ecef_from_aer(a, o, degrees=True)
    one = np.array([ecef_from_aer(row, o, degrees=True) for row in a])
    np.testing.assert_allclose(one, batch, rtol=0, atol=1e-8)
