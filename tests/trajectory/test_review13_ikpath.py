"""Review 13 (IK along a path): a jump does not carry turns into the next piece of the path.

``ik_path`` unwrapped every joint along the whole path and shifted the whole path by one
turn per joint (to start nearest ``q_start``). Across a jump (a step over ``max_step``:
the path left a branch) unwrapping carried the turns of the piece before it, so reachable
samples came out of their limits and failed as ``"joint_limit"``: the Puma from
(3.8, 31.6, −6.1, 155.6, −37.6, −40.8)° to a pose of (104.9, −114.5, 103.4, −102.3, 50.7,
20.3)° answered joint 4 = 269° (limit 170°) for −91°; 124 of 300 random Puma jumps and 120
of 300 UR ones failed so, and 2 of 12 numeric ones. Now every piece after a jump takes, per
joint, the turn of its solved angles that fits the limits, of equals the one nearest the
unwrapped path (so a joint that did not jump stays continuous).
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit.kinematics import DHRobot, puma560
from posekit.kinematics.robots import ur5

PUMA = puma560()
UR5 = ur5()


def _hold(robot, qs, n=3):
    """A path that holds each configuration's pose for ``n`` samples (jumps in between)."""
    return np.concatenate([np.broadcast_to(robot.fk_matrix(q), (n, 4, 4)) for q in qs])


def test_the_puma_after_a_jump_stays_in_its_limits():
    qa = np.radians([3.8, 31.6, -6.1, 155.6, -37.6, -40.8])
    qb = np.radians([104.9, -114.5, 103.4, -102.3, 50.7, 20.3])
    X = _hold(PUMA, [qa, qb])
    for q_start in (qa, None):
        res = PUMA.ik_path(X, q_start)
        assert res.success.all(), res.reason
        assert np.array_equal(res.jumps, [3])
        assert np.all(PUMA.within_limits(res.q))
        np.testing.assert_allclose(PUMA.fk_matrix(res.q), X, rtol=0, atol=1e-12)
    assert res.q[3, 3] == pytest.approx(np.radians(77.7), abs=1e-3)  # no start: its own fit
    np.testing.assert_allclose(PUMA.ik_path(X, qa).q[3, 3], np.radians(-91.0), atol=1e-3)


@pytest.mark.parametrize("robot", [PUMA, UR5], ids=["puma560", "ur5"])
def test_random_jumps_keep_every_reachable_sample(robot):
    rng = np.random.default_rng(1)
    lo, hi = robot.qlim
    for _ in range(40):
        qa, qb, qc = rng.uniform(lo, hi, (3, 6))
        X = _hold(robot, [qa, qb, qc])
        X[4] = np.nan  # a gap inside the second piece
        for q_start in (qa, None):
            res = robot.ik_path(X, q_start)
            found = ~np.isnan(res.q).any(axis=1)
            assert np.array_equal(found, np.arange(9) != 4)
            assert res.success[found].all(), res.reason
            np.testing.assert_allclose(robot.fk_matrix(res.q[found]), X[found], atol=1e-9)
            if q_start is not None:
                np.testing.assert_allclose(res.q[0], qa, rtol=0, atol=1e-9)


def test_a_joint_that_does_not_jump_stays_continuous_across_the_jump():
    # joint 0 steps 2° across ±180° while the arm jumps: 179° → 181°, not → −179°
    qa = np.radians([179.0, -60, 80, -100, -90, 30])
    qb = np.radians([181.0, -120, 20, -30, -90, 30])
    res = UR5.ik_path(_hold(UR5, [qa, qb]), qa)
    assert res.success.all() and np.array_equal(res.jumps, [3])
    np.testing.assert_allclose(res.q[3, 0], np.radians(181.0), atol=1e-9)


def test_numeric_ik_after_a_jump_stays_in_the_limits():
    chain = DHRobot(PUMA.links)  # no closed form: ik_numeric, warm started, then restarts
    rng = np.random.default_rng(4)
    lo, hi = PUMA.qlim
    for _ in range(10):
        qa, qb = rng.uniform(lo, hi, (2, 6))
        X = _hold(chain, [qa, qb], 2)
        res = chain.ik_path(X, qa)
        assert res.success.all(), res.reason
        assert np.all(chain.within_limits(res.q))
