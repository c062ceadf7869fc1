"""One elementary rotation ``R(axis, θ)`` (Python floats, libm's cos and sin) against its
batch row (numpy's): within 1 ulp of 1 for any float angle (numpy calls the same libm here);
a NaN or inf angle gives the NaN matrix on both; the objects agree (SO3/SE3 rx, ry, rz,
degrees)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from posekit import SE3, SO3
from posekit.ops import so3


@settings(max_examples=300, deadline=None)
@given(axis=st.integers(0, 2), angle=st.floats(allow_nan=True, allow_infinity=True, width=64))
def test_one_equals_its_batch_row(axis, angle):
    one = so3.elementary(axis, np.asarray(angle))
    row = so3.elementary(axis, np.array([angle]))[0]
    assert one.shape == (3, 3) and one.flags.c_contiguous
    assert np.array_equal(np.isnan(one), np.isnan(row))
    if np.isfinite(angle):
        # libm's cos and sin on both paths here; 1 ulp of 1 where a numpy build has its own
        assert np.allclose(one, row, rtol=0, atol=2.3e-16)
    else:
        assert np.isnan(one).all()


@pytest.mark.parametrize("name", ["rx", "ry", "rz"])
@pytest.mark.parametrize("angle", [0.0, -0.0, 0.3, -2.5, np.pi, 1e6, np.float64(0.7)])
def test_objects_one_and_batch(name, angle):
    for cls in (SO3, SE3):
        make = getattr(cls, name)
        one, row = make(angle).as_matrix(), make([angle]).as_matrix()[0]
        assert np.allclose(one, row, rtol=0, atol=2.3e-16)
        deg = make(np.degrees(angle), degrees=True).as_matrix()
        assert np.allclose(
            deg, make([np.degrees(angle)], degrees=True).as_matrix()[0], atol=2.3e-16
        )


def test_non_finite_angles_give_nan_elements():
    for cls in (SO3, SE3):
        for bad in (np.nan, np.inf, -np.inf):
            assert np.isnan(cls.rz(bad).as_matrix()).all()
            assert np.isnan(cls.rx(bad, degrees=True).as_matrix()).all()
