"""The quaternion kernels take lists and arrays alike, and refuse other shapes and non-numbers
with an ``InputError`` that says what was expected and what came (not numpy's broadcast or
cross-product errors, nor Python's list errors); the caller's array is never modified."""

import numpy as np
import pytest

from posekit.errors import InputError
from posekit.ops import quat

Q = [0.5, 0.5, -0.5, 0.5]
P = [1.0, -2.0, 3.0]


def test_lists_are_taken_as_arrays():
    np.testing.assert_array_equal(quat.conjugate(Q), [0.5, -0.5, 0.5, -0.5])
    np.testing.assert_allclose(quat.inverse([2.0, 0.0, 0.0, 0.0]), [0.5, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(quat.rotate(Q, P), quat.rotate_sandwich(Q, P), atol=1e-15)
    R = quat.matrix_from_quat(np.array(Q))
    np.testing.assert_allclose(quat.rotate(Q, P), R @ P, atol=1e-15)


@pytest.mark.parametrize("f", [quat.conjugate, quat.inverse])
@pytest.mark.parametrize("bad", [np.ones(3), np.ones((2, 5)), 1.0])
def test_one_argument_refusals_name_the_shape(f, bad):
    with pytest.raises(InputError, match=r"quaternions of shape \(\.\.\., 4\), got shape"):
        f(bad)


@pytest.mark.parametrize("f", [quat.conjugate, quat.inverse])
def test_non_numbers_refused(f):
    with pytest.raises(InputError, match="got str"):
        f("abcd")
    with pytest.raises(InputError, match="got list"):
        f([[1, 2], [3]])


@pytest.mark.parametrize("f", [quat.rotate, quat.rotate_sandwich])
def test_rotations_check_both_arguments(f):
    with pytest.raises(InputError, match=r"points of shape \(\.\.\., 3\), got shape \(4,\)"):
        f(np.ones(4), np.ones(4))
    with pytest.raises(InputError, match=r"quaternions of shape \(\.\.\., 4\), got shape \(3,\)"):
        f(np.ones(3), np.ones(3))


def test_callers_arrays_unchanged():
    q = np.array([Q, [1.0, 0.0, 0.0, 0.0]])
    p = np.array([P, P])
    q0, p0 = q.copy(), p.copy()
    for out in (quat.conjugate(q), quat.inverse(q), quat.rotate(q, p), quat.rotate_sandwich(q, p)):
        assert not np.shares_memory(out, q) and not np.shares_memory(out, p)
    np.testing.assert_array_equal(q, q0)
    np.testing.assert_array_equal(p, p0)
