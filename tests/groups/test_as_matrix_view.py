"""``as_matrix(copy=False)``: the stored matrices as a read-only view (no allocation), for every
group, one element and batches; the default stays a writable copy; ``copy`` is a flag."""

import gc

import numpy as np
import pytest

import posekit as pk


def _elements(rng):
    rv = rng.normal(size=(7, 3))
    return [
        pk.SO3.from_rotvec(rv[0]),
        pk.SO3.from_rotvec(rv),
        pk.SE3(pk.SO3.from_rotvec(rv), rng.normal(size=(7, 3))),
        pk.SO2.from_angle(rng.normal(size=4)),
        pk.SE2.from_xytheta(1.0, -2.0, 0.3),
    ]


@pytest.mark.parametrize("k", range(5))
def test_view_shares_the_stored_matrices_and_is_read_only(rng, k):
    X = _elements(rng)[k]
    view, copy = X.as_matrix(copy=False), X.as_matrix()
    np.testing.assert_array_equal(view, copy)
    assert view.shape == copy.shape and view.dtype == np.float64
    assert not view.flags.writeable and copy.flags.writeable
    assert not np.shares_memory(copy, view) and X.as_matrix(copy=False) is not view
    with pytest.raises(ValueError, match="read-only"):
        view[..., 0, 0] = 5.0
    copy[..., 0, 0] = 5.0  # the copy is the caller's: the element is unchanged
    np.testing.assert_array_equal(X.as_matrix(copy=False), view)
    assert view[..., 0, 0].flat[0] != 5.0


def test_view_outlives_its_element(rng):
    X = pk.SO3.from_rotvec(rng.normal(size=(100, 3)))
    ref = X.as_matrix()
    view = X.as_matrix(copy=False)
    del X
    gc.collect()
    np.testing.assert_array_equal(view, ref)


@pytest.mark.parametrize("bad", ["false", "no", 0, 1, None, np.array(False)], ids=repr)
def test_copy_is_a_flag(bad):
    with pytest.raises(pk.InputError, match="expected copy=True or False"):
        pk.SO3.identity().as_matrix(copy=bad)
    assert pk.SO3.identity().as_matrix(copy=np.False_).flags.writeable is False
    assert pk.SO3.identity().as_matrix(copy=np.True_).flags.writeable is True
