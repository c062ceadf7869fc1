"""Review 11 (motion): ``ik_path`` follows the wrist's self-motion at a wrist singularity.

At ``|sin theta5| <= WRIST_TOL`` the closed forms leave one angle free (the Puma's theta4 with
theta4 + theta6 fixed; the UR's theta6) and, without a reference, set it to 0. ``ik_path``
solved every sample without one, so a path with a straight wrist started away from
``q_start`` (an instant, unreported move of the free joints), and a path through the
singularity spiked there, or left its elbow branch with a reported "jump" where a continuous
path exists. Now the free angle is taken from the previous sample's solution (``q_start``
before the first), so the walk follows the joint path that produced the poses.
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit.kinematics import puma560
from posekit.kinematics.robots import panda, ur5

PUMA_Q = [0.3, -0.5, 1.0, 1.2, 0.3, 0.2]
UR_Q = [0.3, -1.0, 1.0, 0.4, 0.3, 0.2]


def _wrapped(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs(np.remainder(a - b + np.pi, 2 * np.pi) - np.pi)


@pytest.mark.parametrize(("make", "q"), [(puma560, PUMA_Q), (ur5, UR_Q)], ids=["puma", "ur5"])
def test_a_straight_wrist_path_starts_at_q_start_and_follows_the_joint_path(make, q):
    robot = make()
    Q = np.tile(q, (11, 1))
    Q[:, 4] = 0.0  # theta5 = 0 along the whole path: every sample wrist-singular
    Q[:, 0] = np.linspace(0.3, 0.8, 11)  # the base turns
    X = robot.fk(Q)
    res = robot.ik_path(X, Q[0])
    assert res.success.all() and res.singular.all()
    assert res.jumps.size == 0
    # the poses were made from Q: holding the free angle reproduces Q itself
    assert _wrapped(res.q, Q).max() < 1e-9, res.q[0]
    assert np.abs(robot.fk_matrix(res.q) - X.as_matrix()).max() < 1e-12


@pytest.mark.parametrize(("make", "q"), [(puma560, PUMA_Q), (ur5, UR_Q)], ids=["puma", "ur5"])
def test_a_path_through_the_wrist_singularity_stays_continuous(make, q):
    robot = make()
    Q = np.tile(q, (11, 1))
    Q[:, 4] = np.linspace(0.3, -0.3, 11)  # theta5 through 0 at sample 5
    Q[5, 4] = 0.0
    X = robot.fk(Q)
    res = robot.ik_path(X, Q[0])
    assert res.success.all() and res.jumps.size == 0
    assert bool(res.singular[5])
    assert _wrapped(res.q, Q).max() < 1e-9, res.q[4:7]
    steps = _wrapped(res.q[1:], res.q[:-1]).max(axis=1)
    assert steps.max() < 0.07  # the joint path's own step: 0.06 rad of theta5


def _smooth_paths(robot, seed, count):
    """Seeded smooth joint paths (quintic, 60 samples) inside the limits (0.1 rad margin)."""
    from posekit.trajectory import jtraj

    rng = np.random.default_rng(seed)
    lo, hi = np.maximum(robot.qlim[0], -3.0), np.minimum(robot.qlim[1], 3.0)
    for _ in range(count):
        qa = rng.uniform(lo + 0.3, hi - 0.3)
        qb = np.clip(qa + rng.normal(0.0, 0.5, 6), lo + 0.1, hi - 0.1)
        yield jtraj(qa, qb, 60).q


@pytest.mark.parametrize("make", [puma560, ur5], ids=["puma", "ur5"])
def test_smooth_joint_paths_through_shoulder_and_elbow_crossings_come_back(make):
    """Where a joint path crosses a shoulder or elbow singularity the closed form's branch
    labels swap. The walk kept the label, so it turned back there (a kink) and, on many
    paths, later had to jump back, reporting an avoidable jump (15 of 150 such Puma paths,
    7 of 150 UR paths). It now leaves a slot that turns back where another slot goes
    straight on: every path is continuous and follows the joint path that made the poses
    (to the one sample beside a crossing where both slots nearly coincide)."""
    robot = make()
    worst = 0.0
    for Q in _smooth_paths(robot, 11, 40):
        res = robot.ik_path(robot.fk_matrix(Q), Q[0])
        assert res.success.all() and res.jumps.size == 0, res.jumps
        worst = max(worst, float(_wrapped(res.q, Q).max()))
    assert worst < 0.02, worst


@pytest.mark.parametrize("make", [puma560, ur5, panda], ids=["puma", "ur5", "panda-numeric"])
def test_an_empty_path_gives_an_empty_result(make):
    """A path of no poses, ``(0, 4, 4)``, was refused as "expected a path of poses (T, 4, 4)
    ..., got (0, 4, 4)", a shape that matches what it asked for; an empty batch in, an
    empty result out, as the batched closed forms and numeric IK do."""
    robot = make()
    for X in (np.zeros((0, 4, 4)), robot.fk(np.zeros((0, robot.n)))):
        res = robot.ik_path(X, robot.configurations["qz"])
        assert res.q.shape == (0, robot.n) and res.success.shape == res.branch.shape == (0,)
        assert res.reason.shape == res.singular.shape == (0,)
        assert res.jumps.size == res.crossings.size == res.unavoidable.size == 0
