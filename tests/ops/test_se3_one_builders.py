"""``ops.se3.from_rt`` and ``ops.se3.translation`` of one element (Python floats) against
their batch rows: bit for bit (signed zeros, NaN, inf, huge values), the NaN rule of a rotation
with a non-finite entry, and finite entries whose sum overflows kept as they are."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from posekit import SE3, SO3
from posekit.ops import se3

floats = st.floats(allow_nan=True, allow_infinity=True, width=64)


def bits(a):
    return np.asarray(a, dtype=np.float64).view(np.int64)


@settings(max_examples=200, deadline=None)
@given(r=st.lists(floats, min_size=9, max_size=9), t=st.lists(floats, min_size=3, max_size=3))
def test_one_is_its_batch_row(r, t):
    R, p = np.array(r).reshape(3, 3), np.array(t)
    with np.errstate(all="ignore"):
        one, row = se3.from_rt(R, p), se3.from_rt(R[None], p[None])[0]
    assert one.shape == (4, 4) and one.flags.c_contiguous
    assert np.array_equal(np.isnan(one), np.isnan(row))
    assert np.array_equal(bits(one)[~np.isnan(one)], bits(row)[~np.isnan(row)])
    assert np.array_equal(bits(se3.translation(p)), bits(se3.translation(p[None])[0]))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_non_finite_rotation_entry_makes_the_element_nan(bad):
    R = SO3.rz(0.4).as_matrix()
    R[2, 1] = bad
    assert np.isnan(se3.from_rt(R, np.ones(3))).all()
    nan_R = np.full((3, 3), np.nan)  # the object layer's NaN rotation, checked=True
    assert np.isnan(se3.from_rt(nan_R, np.ones(3), checked=True)).all()


def test_huge_finite_entries_and_translations_are_kept():
    R = np.full((3, 3), 1.5e308)
    X = se3.from_rt(R, np.array([1e308, -1e308, 1e308]))
    assert np.array_equal(X[:3, :3], R) and np.array_equal(X[3], [0, 0, 0, 1])
    assert np.array_equal(se3.from_rt(R, np.zeros(3)), se3.from_rt(R[None], np.zeros((1, 3)))[0])


def test_the_objects_built_from_one_element(rng):
    S = SO3.random(rng=rng)
    t = rng.standard_normal(3)
    X = SE3(S, t)
    assert np.array_equal(X.rotation.as_matrix(), S.as_matrix())
    assert np.array_equal(X.translation, t)
    assert np.array_equal(SE3.from_translation(t).as_matrix()[:3, 3], t)
    assert np.array_equal(SE3.from_rotation(S).as_matrix()[:3, :3], S.as_matrix())
    assert np.array_equal(SE3.from_rotation(S).as_matrix()[:3, 3], [0, 0, 0])
