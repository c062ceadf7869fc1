"""Regressions found by the session-8 review of trajectory (each failed before its fix)."""

import numpy as np
import pytest

from posekit import SE3, SO3
from posekit.errors import InputError
from posekit.trajectory import RotationSpline, SE3Spline, Slerp


@pytest.mark.parametrize("t", ["soon", ["0.5"], [0.5, None]])
@pytest.mark.parametrize("kind", ["rotation", "se3", "slerp"])
def test_spline_times_that_are_not_numbers_are_refused_clearly(kind, t):
    times = [0.0, 1.0, 2.0]
    s = {
        "rotation": lambda: RotationSpline(times, SO3.random(3, rng=0)),
        "se3": lambda: SE3Spline(times, SE3.random(3, rng=0)),
        "slerp": lambda: Slerp(times, SO3.random(3, rng=0)),
    }[kind]()
    with pytest.raises((InputError, TypeError), match="times t"):
        s(t)


def test_spline_times_as_ints_and_lists_still_work():
    R = SO3.random(3, rng=0)
    s = RotationSpline([0, 1, 2], R)
    assert s([0, 1, 2]).allclose(R, atol=1e-12)
    assert s(np.int64(1)).allclose(R[1], atol=1e-12)
    assert s.angular_velocity([0.5, 1.5]).shape == (2, 3)
