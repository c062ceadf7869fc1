"""Review 13 (trajectory, motion over time): a trajectory's or spline's times are its own.

Splines kept the caller's ``times`` array as their knots (``as_array`` shares memory), so
writing to that array afterwards moved the knots under the fitted coefficients: a
``RotationSpline`` answered 0.11 rad off at the same time, a ``Slerp`` 0.46. A
``JointTrajectory``'s ``t`` was the caller's array, so shifting ``tr.t`` shifted the caller's.
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit import SE3, SO3
from posekit.trajectory import RotationSpline, SE3Spline, Slerp, jtraj, trapezoidal

R = SO3.from_rotvec([[0.0, 0, 0], [0, 0, 1], [0, 1, 1], [1, 1, 1]])
X = SE3(R, [[0.0, 0, 0], [1, 0, 0], [1, 2, 0], [0, 1, 3]])


@pytest.mark.parametrize(
    "make",
    [
        lambda t: RotationSpline(t, R),
        lambda t: RotationSpline(t, R, boundary="chord"),
        lambda t: Slerp(t, R),
        lambda t: SE3Spline(t, X),
    ],
)
def test_a_spline_keeps_its_knots_when_the_callers_times_change(make):
    t = np.array([0.0, 1.0, 2.0, 3.0])
    sp = make(t)
    tq = np.linspace(0.0, 3.0, 13)
    before = sp(tq).as_matrix()
    t[:] = [0.0, 10.0, 20.0, 30.0]
    assert np.array_equal(sp(tq).as_matrix(), before)
    assert np.array_equal(sp.times, [0.0, 1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="read-only"):
        sp.times[1] = 5.0  # the knots under the fitted coefficients cannot be moved either
    assert np.array_equal(sp(tq).as_matrix(), before)


@pytest.mark.parametrize(
    "make",
    [
        lambda t: jtraj([0.0, 1.0], [1.0, -1.0], t),
        lambda t: trapezoidal([0.0, 1.0], [1.0, -1.0], t),
        lambda t: trapezoidal([0.0, 1.0], [1.0, -1.0], t, vmax=2.0, amax=8.0),
    ],
)
def test_a_joint_trajectorys_times_are_not_the_callers_array(make):
    t = np.linspace(0.0, 2.0, 9)
    keep = t.copy()
    tr = make(t)
    assert not np.shares_memory(tr.t, t)
    tr.t[:] += 100.0  # shifting the trajectory's clock
    assert np.array_equal(t, keep)
    t[:] = 0.0  # and reusing the caller's array
    assert np.array_equal(tr.t, keep + 100.0)
