"""Review 12 (revlie): Twist's documented lengths and SO2's one-angle tangent."""

from __future__ import annotations

import numpy as np
import pytest

import posekit as pk
from posekit import SO2, SO3, Twist


@pytest.mark.parametrize("k", (0, 2, 4, 5, 7))
def test_twist_refuses_a_length_no_group_has(k):
    # Twist's docstring: k = 6 (SE3), 3 (SE2 / SO3) or 1 (SO2); any other length was kept
    # (Twist(np.zeros(2)), even Twist([]) of shape ()), to fail later or never
    with pytest.raises(pk.InputError, match=rf"1, 3 or 6.*got shape \(4, {k}\)"):
        Twist(np.zeros((4, k)))


@pytest.mark.parametrize("k", (1, 3, 6))
def test_twist_takes_the_three_lengths(k):
    V = Twist(np.arange(2.0 * k).reshape(2, k), "B")
    assert V.shape == (2,) and V.frame == "B" and V.xi.shape == (2, k)


def test_twist_of_a_ragged_list_is_an_input_error():
    # numpy's bare ValueError ('setting an array element with a sequence') came through
    with pytest.raises(pk.InputError, match=r"twists of shape \(\.\.\., k\)"):
        Twist([[1.0, 2.0, 3.0], [1.0, 2.0]])


def test_twist_of_text_names_the_lengths_not_the_inputs():
    # the message said 'of shape (..., 2)' for Twist(["a", "b"]): the length that came
    with pytest.raises(TypeError, match=r"\(\.\.\., k\) \(k = 1, 3 or 6\)"):
        Twist(["a", "b"])


@pytest.mark.parametrize(
    "angle", (np.float64(0.7), np.float32(0.7), np.int64(1), np.array(0.7), np.array(1))
)
def test_so2_takes_one_angle_as_any_real_number(angle):
    # _lie.py: "SO2 also takes one angle as a number"; a Python float or int passed, numpy's
    # scalars and 0-d arrays were refused ('expected ... of shape (..., 1), got ()')
    want = float(angle)
    assert SO2.exp(angle).allclose(SO2.exp(want), atol=0.0)
    assert np.array_equal(SO2.jac_left(angle), [[1.0]])
    assert np.array_equal(SO2().plus(angle).log(), SO2.exp([want]).log())


def test_so2_one_angle_checks_and_so3_refuses_a_scalar():
    with pytest.raises(TypeError, match="real numbers"):
        SO2.exp(np.array("0.7"))
    with pytest.raises(pk.InputError, match=r"\(\.\.\., 3\)"):
        SO3.exp(np.float64(0.7))
