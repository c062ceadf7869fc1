"""Joint-space trajectories: boundary conditions, limits, minimal durations, peers."""

import numpy as np
import pytest
import roboticstoolbox as rtb
from hypothesis import given
from hypothesis import strategies as st

from posekit.errors import InputError
from posekit.trajectory import jtraj, mstraj, trapezoidal

finite = st.floats(-3.0, 3.0, allow_nan=False)
joints = st.lists(finite, min_size=1, max_size=6)


@given(joints, st.data())
def test_jtraj_hits_its_boundary_conditions(q0, data):
    n = len(q0)
    q1 = data.draw(st.lists(finite, min_size=n, max_size=n))
    v0 = data.draw(st.lists(finite, min_size=n, max_size=n))
    v1 = data.draw(st.lists(finite, min_size=n, max_size=n))
    T = data.draw(st.floats(0.1, 10.0))
    tr = jtraj(q0, q1, np.linspace(0.0, T, 51), v0, v1)
    assert tr.q.shape == tr.qd.shape == tr.qdd.shape == (51, n)
    np.testing.assert_allclose(tr.q[[0, -1]], [q0, q1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(tr.qd[[0, -1]], [v0, v1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(tr.qdd[[0, -1]], 0.0, rtol=0, atol=1e-12 * (1 + 1 / T**2) * 100)


def test_jtraj_derivatives_are_those_of_q(rng):
    t = np.linspace(0.0, 2.0, 20001)
    tr = jtraj(rng.normal(size=3), rng.normal(size=3), t, rng.normal(size=3), rng.normal(size=3))
    np.testing.assert_allclose(np.gradient(tr.q, t, axis=0)[1:-1], tr.qd[1:-1], atol=1e-7)
    np.testing.assert_allclose(np.gradient(tr.qd, t, axis=0)[1:-1], tr.qdd[1:-1], atol=1e-6)


def test_jtraj_matches_roboticstoolbox(rng):
    for _ in range(20):
        q0, q1, v0, v1 = rng.normal(size=(4, 6))
        t = np.linspace(0.0, rng.uniform(0.5, 5.0), 37)
        ours, theirs = jtraj(q0, q1, t, v0, v1), rtb.jtraj(q0, q1, t, v0, v1)
        for a, b in ((ours.q, theirs.q), (ours.qd, theirs.qd), (ours.qdd, theirs.qdd)):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)
    ours, theirs = jtraj([0, 1], [2, -1], 10), rtb.jtraj(np.array([0, 1]), np.array([2, -1]), 10)
    np.testing.assert_allclose(ours.q, theirs.q, atol=1e-14)


def test_trapezoidal_matches_roboticstoolbox_default_and_given_speed(rng):
    for _ in range(20):
        q0, q1 = rng.normal(size=2) * 2
        t = np.linspace(0.0, rng.uniform(0.5, 4.0), 41)
        ours, theirs = trapezoidal(q0, q1, t), rtb.trapezoidal(q0, q1, t)
        np.testing.assert_allclose(ours.q[:, 0], theirs.q, atol=1e-12)
        np.testing.assert_allclose(ours.qd[:, 0], theirs.qd, atol=1e-12)
        V = abs(q1 - q0) / t[-1] * rng.uniform(1.05, 1.45)  # slower than the default 1.5
        ours = trapezoidal(q0, q1, t, vmax=V)
        theirs = rtb.trapezoidal(q0, q1, t, V=np.sign(q1 - q0) * V)
        np.testing.assert_allclose(ours.q[:, 0], theirs.q, atol=1e-12)


@given(joints, st.data())
def test_trapezoidal_time_optimal_honours_limits_and_is_minimal(q0, data):
    n = len(q0)
    q1 = np.array(data.draw(st.lists(finite, min_size=n, max_size=n)))
    vmax = np.array(data.draw(st.lists(st.floats(0.1, 3.0), min_size=n, max_size=n)))
    amax = np.array(data.draw(st.lists(st.floats(0.1, 5.0), min_size=n, max_size=n)))
    D = np.abs(q1 - np.array(q0))
    if not np.any(D > 1e-6):
        return
    tr = trapezoidal(q0, q1, 201, vmax=vmax, amax=amax)
    assert np.all(np.abs(tr.qd) <= vmax + 1e-12)
    assert np.all(np.abs(tr.qdd) <= amax + 1e-12)
    np.testing.assert_allclose(tr.q[[0, -1]], [q0, q1], atol=1e-12)
    # minimal: the slowest joint's own bang-coast-bang time, written out
    Tj = np.where(vmax**2 / amax >= D, 2 * np.sqrt(D / amax), D / vmax + vmax / amax)
    assert tr.duration == pytest.approx(Tj.max(), rel=1e-14)
    with pytest.raises(InputError, match="too short"):
        trapezoidal(q0, q1, np.linspace(0, Tj.max() * (1 - 1e-6), 5), vmax=vmax, amax=amax)


def test_trapezoidal_fixed_duration_with_limits_and_refusals():
    t = np.linspace(0.0, 2.0, 401)
    tr = trapezoidal([0.0, 0.0, 1.0], [1.0, -2.0, 1.0], t, vmax=[1.0, 1.5, 1.0], amax=3.0)
    assert np.all(np.abs(tr.qd) <= [1.0, 1.5, 1.0]) and np.all(np.abs(tr.qdd) <= 3.0 + 1e-12)
    np.testing.assert_array_equal(tr.q[:, 2], 1.0)  # a joint that does not move stays put
    np.testing.assert_allclose(np.gradient(tr.q, t, axis=0)[1:-1], tr.qd[1:-1], atol=2e-2)
    with pytest.raises(InputError, match=r"more than 2 s at vmax = 0.5"):
        trapezoidal(0.0, 1.0, t, vmax=0.5)
    with pytest.raises(InputError, match=r"at least 2.82843 s at amax = 0.5"):
        trapezoidal(0.0, 1.0, t, amax=0.5)
    with pytest.raises(InputError, match="non-decreasing"):
        trapezoidal(0.0, 1.0, [0.0, 2.0, 1.0])
    with pytest.raises(InputError, match=r"vmax > 0"):
        trapezoidal(0.0, 1.0, t, vmax=0.0)
    with pytest.raises(InputError, match=r"q1 of shape \(\) or \(2,\)"):
        trapezoidal([0.0, 0.0], [1.0, 2.0, 3.0], t)
    with pytest.raises(InputError, match="finite"):
        jtraj([0.0, np.nan], [1.0, 2.0], t)


def test_mstraj_through_via_points_with_speed_limits():
    via = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [3.0, 0.0]])
    qdmax = np.array([1.0, 2.0])
    tr = mstraj(via, 0.01, 0.2, qdmax=qdmax)
    assert np.all(np.abs(tr.qd) <= qdmax + 1e-12)
    np.testing.assert_allclose(tr.q[[0, -1]], via[[0, -1]], atol=1e-12)
    np.testing.assert_allclose(tr.qd[[0, -1]], 0.0, atol=1e-12)
    np.testing.assert_allclose(np.diff(tr.t), 0.01, atol=1e-12)
    # continuity of q and qd (blends are tangent), derivatives consistent
    kink = np.max(np.abs(tr.qdd)) * 0.01 / 2  # a central difference across a blend edge
    np.testing.assert_allclose(np.gradient(tr.q, tr.t, axis=0)[1:-1], tr.qd[1:-1], atol=kink)
    assert np.max(np.abs(np.diff(tr.qd, axis=0))) <= np.max(np.abs(tr.qdd)) * 0.01 + 1e-12
    # the path passes within the corner cut |Δv| tacc / 8 of each interior via point
    for k, p in enumerate(via[1:-1], start=1):
        gap = np.min(np.max(np.abs(tr.q - p), axis=1))
        v_in, v_out = (via[k] - via[k - 1]), (via[k + 1] - via[k])
        assert gap <= 0.2 / 8 * np.max(np.abs(v_out - v_in)) + 0.02


def test_mstraj_segment_times_and_refusals():
    tr = mstraj([[0.0], [1.0], [0.0]], 0.1, 0.2, tsegment=[1.0, 2.0])
    assert tr.duration == pytest.approx(1.0 + 2.0 + 0.2, abs=1e-12)
    assert np.max(tr.qd) == pytest.approx(1.0) and np.min(tr.qd) == pytest.approx(-0.5)
    with pytest.raises(InputError, match="exactly one of"):
        mstraj([[0.0], [1.0]], 0.1, 0.2)
    with pytest.raises(InputError, match="≥ tacc"):
        mstraj([[0.0], [1.0]], 0.1, 0.5, tsegment=[0.2])
