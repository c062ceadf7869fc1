"""SO(2) / SE(2) of one element in Python floats (``so2.matrix_from_angle``, ``se2.from_rt``)
against the batch row: within 1 ulp of 1 (libm's cos and sin on both paths here), the NaN rule
(a non-finite angle or rotation entry: the whole element NaN, a non-finite translation stays),
finite entries whose sum overflows kept; the objects built from one element."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from posekit import SE2, SO2
from posekit.ops import se2, so2

floats = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=200, deadline=None)
@given(angle=floats)
def test_one_angle_is_its_batch_row(angle):
    one, row = so2.matrix_from_angle(np.asarray(angle)), so2.matrix_from_angle(np.array([angle]))[0]
    assert one.shape == (2, 2) and np.array_equal(np.isnan(one), np.isnan(row))
    assert np.allclose(one, row, rtol=0, atol=2.3e-16, equal_nan=True)
    assert np.array_equal(so2.matrix_from_angle(np.float64(angle)), one, equal_nan=True)


@settings(max_examples=200, deadline=None)
@given(r=st.lists(floats, min_size=4, max_size=4), t=st.lists(floats, min_size=2, max_size=2))
def test_one_from_rt_is_its_batch_row_bit_for_bit(r, t):
    R, p = np.array(r).reshape(2, 2), np.array(t)
    with np.errstate(all="ignore"):
        one, row = se2.from_rt(R, p), se2.from_rt(R[None], p[None])[0]
    assert np.array_equal(np.isnan(one), np.isnan(row))
    ok = ~np.isnan(one)
    assert np.array_equal(one.view(np.int64)[ok], row.view(np.int64)[ok])


def test_objects_from_one_element():
    X = SE2(0.3, [1.0, 2.0])
    assert np.allclose(X.as_matrix(), SE2([0.3], [[1.0, 2.0]]).as_matrix()[0], rtol=0, atol=2.3e-16)
    assert np.array_equal(X.translation, [1.0, 2.0])
    assert np.allclose(
        SO2(0.3).as_matrix(), [[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]]
    )
    for bad in (np.nan, np.inf):
        assert (
            np.isnan(SO2(bad).as_matrix()).all()
            and np.isnan(SE2(bad, [1.0, 2.0]).as_matrix()).all()
        )
    Y = SE2(0.3, [np.nan, 1e308])
    assert np.isnan(Y.translation[0]) and Y.translation[1] == 1e308
    assert np.isfinite(Y.rotation.as_matrix()).all()
    big = np.full((2, 2), 1.5e308)
    assert np.array_equal(se2.from_rt(big, np.zeros(2))[:2, :2], big)


@pytest.mark.parametrize("deg", [30.0, -0.0, 180.0])
def test_degrees(deg):
    assert np.allclose(
        SO2(deg, degrees=True).as_matrix(), SO2([deg], degrees=True).as_matrix()[0], atol=2.3e-16
    )
