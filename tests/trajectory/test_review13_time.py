"""Review 13 (trajectory, motion over time): a trajectory's or spline's times are its own;
the trapezoidal blend where amax binds (below).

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


# --- trapezoidal: the blend time where amax binds ------------------------------------------
#
# The blend time was ``T − D/V`` alone. Where amax binds, ``V/amax`` is the same value
# without the cancellation: with vmax = 1, amax = 1e12 the time-optimal move of 1 rad
# (T = 1 + 1e-12 s) was refused as "duration 1 s is too short for vmax: ... needs more than
# 1 s" (its own duration, by the vmax-only check's 1e-12 margin), amax = 1e300 overflowed
# amax² into NaN samples, and on random limits the acceleration came out up to 250 ulp over
# amax.

EPS = np.finfo(float).eps


@pytest.mark.parametrize("amax", [1e9, 1e12, 1e13, 1e17, 1e300])
def test_time_optimal_with_a_large_amax_is_the_vmax_move(amax):
    tr = trapezoidal(0.0, 1.0, 11, vmax=1.0, amax=amax)
    assert tr.duration == pytest.approx(1.0 + 1.0 / amax, rel=4 * EPS)
    assert np.all(np.isfinite(tr.q)) and np.all(np.isfinite(tr.qdd))
    assert tr.q[0, 0] == 0.0 and tr.q[-1, 0] == 1.0
    assert np.max(np.abs(tr.qd)) <= 1.0 * (1 + 4 * EPS)
    assert np.max(np.abs(tr.qdd)) <= amax * (1 + 8 * EPS)
    # the same move with its duration given: feasible, the same samples
    again = trapezoidal(0.0, 1.0, tr.t, vmax=1.0, amax=amax)
    np.testing.assert_allclose(again.q, tr.q, rtol=0, atol=1e-15)


def test_the_acceleration_never_passes_amax():
    rng = np.random.default_rng(3)
    for _ in range(400):
        q0 = rng.normal(size=3)
        q1 = q0 + rng.normal(size=3) * rng.choice([1e-8, 1.0, 10.0], size=3)
        vmax, amax = rng.uniform(0.1, 3, 3), rng.uniform(0.1, 3, 3)
        tr = trapezoidal(q0, q1, 201, vmax=vmax, amax=amax)
        assert np.all(np.max(np.abs(tr.qdd), axis=0) <= amax * (1 + 8 * EPS))
        assert np.all(np.max(np.abs(tr.qd), axis=0) <= vmax * (1 + 8 * EPS))
        np.testing.assert_allclose(tr.q[-1], q1, rtol=0, atol=1e-12)
