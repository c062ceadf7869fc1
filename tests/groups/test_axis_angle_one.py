"""``SO3.from_axis_angle`` of one axis and a Python number takes Python floats (session 15:
9.2 -> ~5 µs); it must give the bits of the one-element array path it replaced (``vec.unit``,
``n * θ``, ``so3.matrix_from_rotvec``), the batch row within 8 ulp of θ, keep every refusal, and
leave the inputs that are not plain numbers (numpy scalars, bools, huge ints, non-finite
values, zero axes) to the array path's rules."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import posekit as pk
from posekit import InputError
from posekit.ops import so3, vec

finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


def _array_path(axis, angle, degrees=False):
    """The one-element array path as it was: numpy's unit vector, angle and product."""
    n, _ = vec.unit(np.asarray(axis, dtype=float))
    theta = np.deg2rad(np.float64(angle)) if degrees else np.float64(angle)
    return so3.matrix_from_rotvec(n * float(theta))


def _batch_row(axis, angle, degrees=False):
    """The same rotation computed as row 1 of a batch of two (the array path)."""
    axes = np.array([[1.0, 0.0, 0.0], axis], dtype=float)
    return pk.SO3.from_axis_angle(axes, np.array([0.0, angle]), degrees=degrees).as_matrix()[1]


@settings(max_examples=300, deadline=None)
@given(st.tuples(finite, finite, finite).filter(lambda v: any(v)), finite, st.booleans())
def test_one_axis_and_a_float_give_the_batch_rows_bits(axis, angle, degrees):
    got = pk.SO3.from_axis_angle(list(axis), angle, degrees=degrees).as_matrix()
    np.testing.assert_array_equal(got, _array_path(axis, angle, degrees))
    th = abs(math.radians(angle) if degrees else angle)  # the batch takes θ = |n θ| again:
    atol = 8 * np.spacing(max(1.0, th))  # its rounding, ~ulp(θ), moves every entry
    np.testing.assert_allclose(got, _batch_row(axis, angle, degrees), rtol=0, atol=atol)


@pytest.mark.parametrize(
    ("axis", "angle"),
    [([0, 0, 1], 0), ([0, 0, 2.0], math.pi), ([1e-300, 0, 0], 1.0), ([1e300, 1e300, 0], 2.0),
     ([1, 1, 1], -3 * math.pi), ([0, 1, 0], 10**20), ([3, 4, 0], 0.5)],
)  # fmt: skip
def test_curated_one_element_cases(axis, angle):
    got = pk.SO3.from_axis_angle(axis, angle).as_matrix()
    np.testing.assert_array_equal(got, _array_path(axis, float(angle)))
    n = np.array(axis, float) / np.linalg.norm(np.array(axis, float) / max(map(abs, axis)))
    n /= max(map(abs, axis))  # the unit axis
    K = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    th = float(angle)
    rodrigues = np.eye(3) + math.sin(th) * K + (1 - math.cos(th)) * K @ K
    np.testing.assert_allclose(got, rodrigues, rtol=0, atol=1e-15 * max(1.0, abs(th)))


def test_degrees_and_ints_match_floats():
    a = pk.SO3.from_axis_angle([0, 0, 1], 90, degrees=True).as_matrix()
    b = pk.SO3.from_axis_angle([0, 0, 1], math.pi / 2).as_matrix()
    np.testing.assert_array_equal(a, b)  # math.radians(90) is np.deg2rad(90)'s product


def test_the_refusals_and_the_array_path_rules_stay():
    with pytest.raises(InputError, match="non-zero rotation axis"):
        pk.SO3.from_axis_angle([0, 0, 0], 1.0)
    with pytest.raises(InputError):
        pk.SO3.from_axis_angle([0, 0, 1], 10**400)  # beyond float64: the array path's error
    assert np.isnan(pk.SO3.from_axis_angle([0, 0, 1], math.inf).as_matrix()).all()
    assert np.isnan(pk.SO3.from_axis_angle([0, math.nan, 1], 1.0).as_matrix()).all()
    np.testing.assert_array_equal(  # numpy scalars and bools: the array path, the same numbers
        pk.SO3.from_axis_angle([0, 0, 1], np.float64(0.3)).as_matrix(),
        pk.SO3.from_axis_angle([0, 0, 1], 0.3).as_matrix(),
    )
    S = pk.SO3.from_axis_angle([0, 0, 1], 0.3, frames=("A", "B"))
    assert S.frames == ("A", "B")
