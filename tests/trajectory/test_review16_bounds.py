"""Review 16 (bounded work): a trajectory call refuses, before allocating, to build more than
``posekit.trajectory.MAX_BYTES`` of samples (one helper, ``_time.sample_count``).

Before: ``mstraj(via, dt=1e-9, tacc=0.2)`` began building 3.2e9 samples (167 GiB, minutes of
work); ``jtraj(q0, q1, 10**9)`` allocated 8 GB of times and then a (1e9, 6) power matrix;
``dt`` = 5e-324 or a ``qdmax`` of 1e-320 ended in a RuntimeWarning (overflow in divide), a
count past int64 in "ValueError: Maximum allowed size exceeded", a huge int ``t`` in a
MemoryError. A ``tacc`` under 1e-9 ``dt`` rounded to zero blends (divide by zero), and times
spanning more than float range (-1e308 .. 1e308) overflowed in ``np.diff``.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import posekit.trajectory._time as time_mod
from posekit import SE3, SO3
from posekit.errors import InputError
from posekit.trajectory import MAX_BYTES, ctraj, jtraj, mstraj, time_scaling, trapezoidal

VIA = [[0.0, 0.0], [1.0, 2.0], [3.0, 2.0]]
X1 = SE3(SO3.rz(1.0), [0.5, 0.2, 0.1])


def test_the_known_case_mstraj_dt_1e_9_is_refused_naming_dt_count_and_fix():
    with pytest.raises(InputError) as err:
        mstraj(VIA, dt=1e-9, tacc=0.2, qdmax=[1.0, 2.0])
    msg = str(err.value)
    assert "mstraj(dt=1e-09, tacc=0.2)" in msg and "3,200,000,001 samples" in msg
    assert "MAX_BYTES" in msg and "larger dt" in msg
    # the dt it proposes works, and just below it does not
    least = 3.2 / (MAX_BYTES // (8 * 7) - 1)
    assert f"{least:.3g}" in msg


@pytest.mark.parametrize(
    "kw",
    [
        dict(dt=5e-324, tacc=0.2, qdmax=1.0),  # tacc / dt overflows: was a RuntimeWarning
        dict(dt=1e-300, tacc=0.2, qdmax=1.0),  # 2e300 samples: was "Maximum allowed size"
        dict(dt=0.1, tacc=0.2, qdmax=1e-320),  # |Δ| / qdmax overflows
        dict(dt=0.1, tacc=0.2, qdmax=1e-300),
        dict(dt=1.0, tacc=0.2, tsegment=[1e308, 1e308]),  # their sum overflows
        dict(dt=1.0, tacc=0.2, tsegment=[1e20, 1.0]),
        dict(dt=1.0, tacc=1e300, qdmax=1.0),
    ],
)
def test_mstraj_refuses_every_count_past_the_limit_with_an_input_error(kw):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match="MAX_BYTES"):
            mstraj(VIA, **kw)


@pytest.mark.parametrize(
    "call",
    [
        lambda t: jtraj(np.zeros(6), np.ones(6), t),
        lambda t: trapezoidal(np.zeros(6), np.ones(6), t),
        lambda t: trapezoidal(np.zeros(6), np.ones(6), t, vmax=1.0, amax=2.0),
        lambda t: ctraj(np.eye(4), X1, t),
        lambda t: ctraj(np.eye(4), X1, t, scaling="trapezoidal"),
        lambda t: time_scaling(t),
        lambda t: time_scaling(t, "trapezoidal"),
    ],
)
@pytest.mark.parametrize("t", [10**9, np.int64(10**18), np.uint64(2**64 - 1), 10**30, 10**400])
def test_a_sample_count_past_the_limit_is_refused_before_allocating(call, t):
    with pytest.raises(InputError, match=r"samples × \d+ float64 .* pass fewer samples"):
        call(t)


def _limited(monkeypatch, samples, numbers):
    monkeypatch.setattr(time_mod, "MAX_BYTES", 8 * numbers * samples)


@pytest.mark.parametrize(
    ("call", "numbers"),
    [
        (lambda t: jtraj(np.zeros(6), np.ones(6), t), 19),
        (lambda t: trapezoidal(np.zeros(3), np.ones(3), t), 10),
        (lambda t: ctraj(np.eye(4), X1, t), 16),
        (lambda t: ctraj(np.eye(4), X1, t, method="decoupled", scaling="trapezoidal"), 16),
        (lambda t: time_scaling(t)[0], 3),
    ],
)
def test_the_limit_is_the_bytes_of_the_output_exactly(monkeypatch, call, numbers):
    """At most MAX_BYTES // (8 numbers) samples: that many pass (as an int and as times), one
    more is refused (the same check for an array of times: its product with the joints)."""
    _limited(monkeypatch, 50, numbers)
    assert len(call(50)) == 50
    assert len(call(np.linspace(0.0, 2.0, 50))) == 50
    with pytest.raises(InputError, match="51 samples"):
        call(51)
    with pytest.raises(InputError, match=r"51 times t.*pass fewer times"):
        call(np.linspace(0.0, 2.0, 51))


def test_mstraj_at_the_limit_passes_and_one_sample_more_is_refused(monkeypatch):
    full = mstraj(VIA, dt=0.05, tacc=0.2, qdmax=[1.0, 2.0])  # 3.2 s: 65 samples
    assert len(full) == 65
    _limited(monkeypatch, 65, 7)
    assert np.array_equal(mstraj(VIA, dt=0.05, tacc=0.2, qdmax=[1.0, 2.0]).q, full.q)
    _limited(monkeypatch, 64, 7)
    with pytest.raises(InputError, match="65 samples"):
        mstraj(VIA, dt=0.05, tacc=0.2, qdmax=[1.0, 2.0])


def test_a_many_joint_trajectory_counts_its_joints():
    """1000 samples of 10⁵ joints would be 2.24 GiB: more than 2 GiB, refused by the product."""
    q0 = np.zeros(100_000)
    with pytest.raises(InputError, match="300,001 float64"):
        jtraj(q0, q0 + 1.0, 1000)


def test_a_million_sample_trajectory_still_works():
    tr = jtraj(np.zeros(6), np.ones(6), 10**6)
    assert tr.q.shape == (10**6, 6) and tr.q[-1].tolist() == [1.0] * 6
    ms = mstraj([[0.0] * 6, [1.0] * 6], dt=1e-6, tacc=0.1, qdmax=1.0)  # 1.1 s
    assert len(ms) == 1_100_001 and np.allclose(ms.q[-1], 1.0)


def test_a_tiny_tacc_rounds_up_to_one_step_not_to_zero():
    """tacc = 1e-10 with dt = 1 rounded to 0 blends: divide by zero in the accelerations."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ms = mstraj([[0.0, 0.0], [1.0, 2.0]], dt=1.0, tacc=1e-10, qdmax=1.0)
    ref = mstraj([[0.0, 0.0], [1.0, 2.0]], dt=1.0, tacc=1.0, qdmax=1.0)
    assert np.array_equal(ms.q, ref.q) and np.array_equal(ms.qdd, ref.qdd)
    assert np.all(np.isfinite(ms.qdd)) and ms.q[-1].tolist() == [1.0, 2.0]
    assert np.abs(ms.qd).max() <= 1.0 + 1e-12  # qdmax honoured


@pytest.mark.parametrize("t", [[-1e308, 1e308], [-1e308, 0.0, 1e308]])
def test_times_spanning_more_than_float_range_are_refused(t):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match="within float range"):
            jtraj([0.0], [1.0], t)


def test_decreasing_times_are_still_named_without_a_subtraction():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match=r"t\[2\] = -1e\+308 < t\[1\] = 1e\+308"):
            jtraj([0.0], [1.0], [0.0, 1e308, -1e308])


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        (dict(vmax=1e-310, amax=1.0), "time-optimal duration overflows: joint 0"),
        (dict(vmax=1.0, amax=1e-310), "time-optimal duration overflows: joint 0"),
    ],
)
def test_a_time_optimal_duration_past_float_range_is_refused(kw, match):
    """|Δ| / vmax overflowed (a RuntimeWarning), then the times were inf · linspace: NaN."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match=match):
            trapezoidal([0.0], [1e10], 11, **kw)


@pytest.mark.parametrize(
    "kw",
    [
        dict(vmax=1e-310),
        dict(amax=1e-310),
        dict(vmax=1.0, amax=1e-310),
        dict(vmax=1e-310, amax=1.0),
    ],
)
def test_limits_too_small_for_any_duration_are_refused_without_a_warning(kw):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match=r"too short .* needs (at least|more than) inf s"):
            trapezoidal([0.0], [1e10], [0.0, 1e200], **kw)


@pytest.mark.parametrize(
    "t", [[0.0, 1e-160, 2e-160], [0.0, 1e300, 1.5e300], [0.0, 1.01e-50, 1.0, 2.0]]
)
def test_spline_knots_far_from_unit_scale_give_no_warning(t):
    from posekit.trajectory import RotationSpline

    rng = np.random.default_rng(0)
    R = SO3.from_rotvec(rng.normal(size=(len(t), 3)) * 2.0)
    tq = np.linspace(t[0], t[-1], 7)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            sp = RotationSpline(t, R)
        except InputError:
            return  # a refusal by name would do too
        # (not the acceleration: ~φ/h² = 1e320 rad/s² at h = 1e-160 s is past float range)
        assert np.isfinite(sp(tq).as_matrix()).all()
        assert np.isfinite(sp.angular_velocity(tq)).all()
