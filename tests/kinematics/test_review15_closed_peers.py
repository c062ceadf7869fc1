"""Session 15 review, closed forms against peers: the UR family's eight branches against
roboticstoolbox's own UR models (their FK, their DH tables) and against an independent
numeric solve (posekit's LM from random starts: the solution it finds is one of the eight).

roboticstoolbox's ``models.DH.UR5`` has d1 = 0.089459 m; Universal Robots' published table
(and posekit's ``ur5()``) has 0.089159 m: the two differ by exactly a 0.3 mm lift of the base,
checked as such below. Its UR3 and UR10 tables equal the published ones."""

from __future__ import annotations

import math

import numpy as np
import pytest

from posekit.kinematics import robots
from posekit.kinematics.dh import DHLink
from posekit.kinematics.ur import UR

rtb = pytest.importorskip("roboticstoolbox")


def from_rtb(model):
    """posekit's UR built from an RTB DH model's own table (+-2 pi limits)."""
    rows = [(L.alpha, L.a, L.d) for L in model.links]
    return UR([DHLink(al, a, d, qlim=(-2 * math.pi, 2 * math.pi)) for al, a, d in rows])


def rtb_fk(model, q):
    return np.stack([model.fkine(qi).A for qi in q])


@pytest.mark.parametrize("name", ["UR3", "UR5", "UR10"])
def test_every_branch_reaches_the_target_in_roboticstoolbox_fk(name):
    model = getattr(rtb.models.DH, name)()
    robot = from_rtb(model)
    q = np.random.default_rng(15).uniform(-math.pi, math.pi, (40, 6))
    X = rtb_fk(model, q)  # the targets from the peer's FK
    res = robot.ik(X)
    for i in range(len(q)):
        slots = np.flatnonzero(res.valid[i])
        assert len(slots) >= 2  # a generic pose: both wrists of at least one arm
        F = rtb_fk(model, res.q[i, slots])  # the peer's FK of every branch
        assert np.abs(F - X[i]).max() <= 1e-12
        d = np.abs(np.angle(np.exp(1j * (res.q[i, slots] - q[i])))).max(axis=-1)
        assert d.min() <= 1e-9  # the original among them


def test_ur10_is_roboticstoolbox_ur10_and_ur5_differs_by_rtbs_d1():
    q = np.random.default_rng(3).uniform(-math.pi, math.pi, (30, 6))
    ur10 = robots.ur10()
    assert np.abs(ur10.fk(q).as_matrix() - rtb_fk(rtb.models.DH.UR10(), q)).max() <= 1e-14
    lift = np.eye(4)
    lift[2, 3] = 0.089459 - 0.089159  # RTB's d1 against the published one
    ours = lift @ robots.ur5().fk(q).as_matrix()
    assert np.abs(ours - rtb_fk(rtb.models.DH.UR5(), q)).max() <= 1e-14


@pytest.mark.parametrize("make", [robots.ur5, robots.ur10, robots.puma560])
def test_a_numeric_solution_from_a_random_start_is_one_of_the_eight(make):
    robot = make()
    rng = np.random.default_rng(21)
    q = robot.random_q(rng=rng, size=40)
    X = robot.fk(q).as_matrix()
    num = robot.ik_numeric(X, q0=robot.random_q(rng=rng, size=40), restarts=5)
    res = robot.ik(X)
    assert num.success.mean() >= 0.9
    d = np.abs(np.angle(np.exp(1j * (res.q - num.q[:, None])))).max(axis=-1)
    best = np.nanmin(np.where(res.valid, d, np.inf), axis=-1)
    assert best[num.success].max() <= 1e-7  # numeric tol 1e-10 m / rad, amplified by J^-1
