"""The round-off-zero rule (docs/conventions.md, issue #10 §1): LAPACK-derived results clean
components below a few ulp to an exact +0; posekit's own formulas keep tiny values; the tour
never prints ``-0.0000``."""

from __future__ import annotations

import re

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import posekit as pk
from posekit.cli.tour import axis_quaternion
from posekit.cli.tour._show import fmt, show
from posekit.ops.so3 import ROUNDOFF_ZERO

EPS = np.finfo(float).eps


def _no_roundoff(x: np.ndarray) -> bool:
    """Every entry is an exact +0 or clearly above the round-off level."""
    zero = x == 0
    return not np.any(zero & np.signbit(x)) and not np.any(~zero & (np.abs(x) <= ROUNDOFF_ZERO))


def test_lecture_example_axis_has_an_exact_positive_zero():
    n = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
    axis, angle = pk.SO3.from_axis_angle(n, 120, degrees=True).as_axis_angle(method="eig")
    assert axis[2] == 0.0 and not np.signbit(axis[2])
    np.testing.assert_allclose(axis, n, atol=4 * EPS)
    np.testing.assert_allclose(angle, 2 * np.pi / 3, rtol=4 * EPS)
    assert ROUNDOFF_ZERO == 4 * EPS


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    zeros=st.lists(st.booleans(), min_size=3, max_size=3),
    angle=st.floats(0.2, np.pi - 0.2),
)
def test_eig_axis_has_no_roundoff_and_agrees_with_the_logarithm(seed, zeros, angle):
    n = np.random.default_rng(seed).normal(size=3)
    n[np.array(zeros)] = 0.0  # axes in coordinate planes: exact zeros expected
    if np.linalg.norm(n) < 1e-3:
        n = np.array([0.0, 0.0, 1.0])
    R = pk.SO3.from_axis_angle(n, angle)
    axis, theta = R.as_axis_angle(method="eig")
    assert _no_roundoff(axis) and _no_roundoff(np.asarray(theta))
    ref_axis, ref_theta = R.as_axis_angle()
    np.testing.assert_allclose(axis, ref_axis, atol=1e-12)
    np.testing.assert_allclose(theta, ref_theta, atol=1e-12)


def test_batch_eig_and_identity():
    R = pk.SO3.from_axis_angle([[1.0, 1.0, 0.0], [0.0, 1.0, 0.0]], [2.0, 1.0])
    axis, _ = R.as_axis_angle(method="eig")
    assert _no_roundoff(axis)
    axis0, angle0 = pk.SO3.identity().as_axis_angle(method="eig")
    assert angle0 == 0.0 and not np.signbit(angle0) and _no_roundoff(axis0)


def test_own_formulas_keep_tiny_values():
    v = np.array([1e-20, 0.0, 0.0])
    np.testing.assert_allclose(pk.SO3.from_rotvec(v).as_rotvec(), v, rtol=4 * EPS, atol=0)
    axis, _ = pk.SO3.from_rotvec([1.0, 1e-14, 0.0]).as_axis_angle()  # log method
    assert axis[1] > 0  # a real 1e-14 component is no round-off


def test_tour_prints_no_negative_zero(capsys):
    for values in ([-1e-17, 0.5], [-0.0, -4e-5], [5e-5 - 1e-20, -1e-300]):
        assert not re.search(r"-0\.0*(?![0-9])", fmt(values, 4))
    assert fmt([-0.00006], 4) == "(-0.0001)"  # what does not round to 0 keeps its sign
    show("x", np.array([-1e-17, 1.0, -0.0]))
    show("z", np.array([1.0 - 1e-17j, -1e-18 + 1j]))
    axis_quaternion._axis()
    out = capsys.readouterr().out
    assert not re.search(r"-0\.0*(?![0-9])", out), out  # a minus zero at any precision
    assert "(0.7071, 0.7071, 0.0000), 120.0000" in out
