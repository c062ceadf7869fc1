"""Review 11 (trajectory): out-of-range and unsorted times are named in the digits that tell
them apart (``:g`` printed 2.0000001 as 2 and epoch seconds as 1.7e+09)."""

from __future__ import annotations

import numpy as np
import pytest

from posekit import SO3, InputError
from posekit.trajectory import RotationSpline, Slerp, jtraj, mstraj, trapezoidal

R = SO3.from_rotvec([[0.0, 0, 0], [0, 0, 1], [0, 1, 1]])


@pytest.mark.parametrize("kind", [RotationSpline, Slerp])
def test_a_time_just_past_the_last_keyframe_is_named_exactly(kind):
    sp = kind([0.0, 1.0, 2.0], R)
    with pytest.raises(InputError, match=r"within \[0, 2\], got 2.0000001$"):
        sp(2.0000001)
    with pytest.raises(InputError, match=r"within \[0, 2\], got -1e-09$"):
        sp(np.array([1.0, -1e-9]))


def test_epoch_keyframe_times_are_named_to_the_fraction():
    t0 = 1_700_000_000.0
    sp = RotationSpline(t0 + np.array([0.0, 1.0, 2.5]), R)
    with pytest.raises(InputError, match=r"within \[1700000000, 1700000002.5\], got 1700000002.75"):
        sp(t0 + 2.75)


def test_unsorted_epoch_times_are_named_to_the_fraction():
    t = 1_700_000_000.0 + np.array([0.0, 0.5, 0.25, 1.0])
    with pytest.raises(InputError, match=r"t\[2\] = 1700000000.25 < t\[1\] = 1700000000.5"):
        jtraj([0.0], [1.0], t)


def test_zero_joints_give_empty_trajectories_everywhere():
    """jtraj, trapezoidal with times and mstraj with tsegment took n = 0 (an empty (T, 0)
    motion, as numpy's empty batches); the time-optimal trapezoidal and mstraj with qdmax
    crashed in numpy's max of an empty array instead."""
    e = np.zeros(0)
    assert jtraj(e, e, 5).q.shape == (5, 0)
    with pytest.raises(InputError, match="no time-optimal duration"):
        trapezoidal(e, e, 5, vmax=1.0, amax=1.0)
    ms = mstraj(np.zeros((3, 0)), 0.1, 0.2, qdmax=1.0)
    want = mstraj(np.zeros((3, 0)), 0.1, 0.2, tsegment=[0.2, 0.2])
    assert ms.q.shape == want.q.shape == (len(want.t), 0)
    np.testing.assert_array_equal(ms.t, want.t)


@pytest.mark.parametrize(("dt", "tacc"), [(None, 0.2), (0.1, "fast"), ([0.1], 0.2)])
def test_mstraj_names_dt_and_tacc_that_are_not_numbers(dt, tacc):
    with pytest.raises(InputError, match="expected dt and tacc as seconds"):
        mstraj([[0.0], [1.0]], dt, tacc, qdmax=1.0)


@pytest.mark.parametrize("kind", [RotationSpline, Slerp])
def test_bad_keyframe_times_name_the_first_bad_one(kind):
    """The refusal said only "expected finite, strictly increasing keyframe times"."""
    with pytest.raises(InputError, match=r"got times\[2\] = 1 after times\[1\] = 1$"):
        kind([0.0, 1.0, 1.0], R)
    with pytest.raises(InputError, match=r"got times\[1\] = 0.5 after times\[0\] = 2$"):
        kind([2.0, 0.5, 3.0], R)
    with pytest.raises(InputError, match=r"expected finite keyframe times, got times\[1\] = nan"):
        kind([0.0, np.nan, 3.0], R)


def test_keyframes_of_the_wrong_kind_or_shape_are_named():
    from posekit import SE3
    from posekit.trajectory import SE3Spline

    with pytest.raises(InputError, match=r"rotations as an SO3 batch of shape \(K,\), got ndarray"):
        RotationSpline([0, 1], R.as_matrix()[:2])
    with pytest.raises(InputError, match=r"rotations as an SO3 batch .*, got shape \(\)"):
        Slerp([0, 1], R[0])
    with pytest.raises(
        InputError, match=r"poses as an SE3 batch of shape \(K,\), got shape \(1, 3\)"
    ):
        SE3Spline([0, 1, 2], SE3.from_rotation(R).reshape((1, 3)))


@pytest.mark.parametrize("T", [1e-160, 1e-200, 1e-300])
def test_jtraj_accelerations_of_a_tiny_duration_are_not_nan(T):
    # T * T underflowed to 0 below ~1e-154 s, so a joint at rest (0 / 0) got NaN accelerations
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the moving joint's overflow is real
        tr = jtraj([0.0, 0.5], [1.0, 0.5], np.linspace(0.0, T, 5))
    assert not np.isnan(tr.qdd).any()
    np.testing.assert_array_equal(tr.qdd[:, 1], 0.0)  # the joint at rest
    assert tr.qdd[1, 0] == np.inf and tr.qdd[3, 0] == -np.inf  # 60 Δ / T² · (…) overflows
    np.testing.assert_array_equal(tr.qdd[[0, 4], 0], 0.0)  # zero at the ends, as for any T
