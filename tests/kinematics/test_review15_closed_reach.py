"""Session 15 review, closed forms: what an unreachable UR-type pose reports.

A UR arm's planar elbow (links a2, a3) reaches the annulus ``||a2| - |a3|| <= |o4 - o1| <=
|a2| + |a3|``; a wrist too close to the shoulder for the folded elbow misses it on the inside.
Such poses were reported as ``"beyond_reach"`` with a NEGATIVE distance (-0.44 m: the sign of
a reachable pose, printed by the CLI as "lies -0.44 m outside the workspace"). Now: the reason
``"too_close_for_elbow"`` and the distance by which the best branch misses the annulus (> 0),
on all three paths; reachable poses keep distance <= 0 (the margin to the nearer boundary:
the annulus or the shoulder cylinder, as the Puma's)."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

import posekit as pk
from fast_helpers import both, compiled_on
from posekit.kinematics import robots
from posekit.kinematics.dh import DHLink
from posekit.kinematics.ur import UR

H = math.pi / 2
#: A UR-type table with a short forearm (|a3| = 0.2 m): an elbow hole of 0.225 m.
SHORT = [(H, 0.0, 0.089159), (0.0, -0.425, 0.0), (0.0, -0.2, 0.0), (H, 0.0, 0.10915),
         (-H, 0.0, 0.09465), (0.0, 0.0, 0.0823)]  # fmt: skip
#: A pose of that arm whose every branch folds short (found by sampling; before: beyond_reach,
#: distance -0.4417 m).
HOLE = [[0.1439137537124766, 0.23484107682987826, 0.9613212262952315, -0.08597535376456825],
        [-0.5593327262961387, -0.7820735006976802, 0.2747870826669342, -0.10061200553183938],
        [0.816355151136142, -0.5772440628883583, 0.018803166585116382, 0.04523725353415056],
        [0.0, 0.0, 0.0, 1.0]]  # fmt: skip


compiled = compiled_on()  # both paths compared, whatever POSEKIT_NO_COMPILE says


def short_arm():
    return UR([DHLink(al, a, d, qlim=(-2 * math.pi, 2 * math.pi)) for al, a, d in SHORT])


def three_paths(robot, X):
    """(numpy batch, compiled batch, one pose at a time) reasons and distances."""
    a, b = both(robot.ik, X)
    one = [robot.ik(x) for x in X]
    c_reason = np.array([r.reason for r in one])
    c_dist = np.array([float(r.distance) for r in one])
    return [(a.reason, a.distance, a.reachable), (b.reason, b.distance, b.reachable),
            (c_reason, c_dist, np.array([bool(r.reachable) for r in one]))]  # fmt: skip


def test_a_wrist_too_close_for_the_folded_elbow_says_so():
    robot = short_arm()
    X = np.array(HOLE)
    for reason, dist, reachable in three_paths(robot, X[None]):
        assert not reachable[0]
        assert reason[0] == "too_close_for_elbow"  # before: "beyond_reach"
        assert dist[0] > 0.0  # before: -0.4417
    # the planar arm misses its annulus on the inside, by the distance reported, in every branch
    res = robot.ik(X)
    assert not res.valid.any() and np.isnan(res.q).all()


def random_poses(n, seed, scale):
    rng = np.random.default_rng(seed)
    X = np.tile(np.eye(4), (n, 1, 1))
    X[:, :3, :3] = pk.SO3.random(n, rng=rng).as_matrix()
    X[:, :3, 3] = rng.uniform(-scale, scale, (n, 3)) * rng.uniform(0.0, 1.0, (n, 1)) ** 2
    return X


@pytest.mark.parametrize("make", [short_arm, robots.ur5, robots.ur10])
def test_distance_is_positive_exactly_where_unreachable(make):
    robot = make()
    X = random_poses(600, 15, 1.5)
    paths = three_paths(robot, X)
    reason0, dist0, _ = paths[0]
    for reason, dist, reachable in paths:
        np.testing.assert_array_equal(reason, reason0)
        np.testing.assert_allclose(dist, dist0, atol=1e-12)
        assert np.all(dist[~reachable] > 0.0)
        assert np.all(dist[reachable] <= 1e-12)
        assert set(reason[~reachable]) <= {
            "beyond_reach", "inside_shoulder_cylinder", "too_close_for_elbow"
        }  # fmt: skip
    if make is short_arm:  # the sample holds wrists in the elbow's hole
        assert np.sum(reason0 == "too_close_for_elbow") > 10


def test_beyond_reach_distance_is_the_planar_excess():
    """Stretched straight up by 1 m more than the arm: 1 m beyond (UR5, theta = 0 but theta2)."""
    robot = robots.ur5()
    q = np.array([0.0, -H, 0.0, -H, 0.0, 0.0])
    X = robot.fk(q).as_matrix()
    X[2, 3] += 1.0
    res = robot.ik(X)
    assert res.reason == "beyond_reach"
    assert res.distance == pytest.approx(1.0, abs=0.05)


@pytest.mark.parametrize("make", [robots.puma560, robots.ur5])
def test_a_drifted_rotation_refusal_names_a_way_ik_accepts(make):
    robot = make()
    X = robot.fk(np.full(6, 0.3)).as_matrix()
    X[:3, :3] *= 1.0 + 1e-4  # rounded data: 4 printed decimals
    with pytest.raises(ValueError) as err:
        robot.ik(X)
    message = str(err.value)  # (it told the caller to "pass atol=", which ik does not take)
    assert "pass atol=" not in message and "SE3.from_matrix(X, atol=...)" in message
    assert pickle.loads(pickle.dumps(err.value)).args == err.value.args


@pytest.mark.parametrize("seed", range(8))
def test_random_ur_tables_three_paths_exact_and_signed(seed):
    """Any UR-type table (links of either sign, offsets d of either sign): every valid branch
    reproduces its pose, the original is among them, the three paths agree on reasons and
    distances, and the distance is > 0 exactly where the pose is unreachable."""
    rng = np.random.default_rng(1500 + seed)
    a2, a3 = rng.choice([-1.0, 1.0], 2) * rng.uniform(0.05, 0.7, 2)
    d1, d4, d5, d6 = rng.uniform(-0.2, 0.2, 4)
    rows = [(H, 0.0, d1), (0.0, a2, 0.0), (0.0, a3, 0.0), (H, 0.0, d4), (-H, 0.0, d5),
            (0.0, 0.0, d6)]  # fmt: skip
    robot = UR([DHLink(al, a, d) for al, a, d in rows])
    q = rng.uniform(-math.pi, math.pi, (60, 6))
    X = np.concatenate([robot.fk(q).as_matrix(), random_poses(60, seed, 1.5)])
    res = robot.ik(X)
    F = robot.fk(np.where(res.valid[..., None], res.q, 0.0)).as_matrix()
    assert np.where(res.valid, np.abs(F - X[:, None]).max(axis=(-2, -1)), 0.0).max() <= 1e-12
    d = np.abs(np.angle(np.exp(1j * (res.q[:60] - q[:, None])))).max(axis=-1)
    assert np.nanmin(np.where(res.valid[:60], d, np.inf), axis=-1).max() <= 1e-8
    paths = three_paths(robot, X)
    for reason, dist, reachable in paths:
        np.testing.assert_array_equal(reason, paths[0][0])
        np.testing.assert_allclose(dist, paths[0][1], atol=1e-12)
        assert np.all(dist[~reachable] > 0.0) and np.all(dist[reachable] <= 1e-12)
