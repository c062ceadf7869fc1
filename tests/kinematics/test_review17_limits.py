"""Review 17 (numeric IK that finds the solution inside the joint limits).

A target whose every attempt failed, some of them converged just beyond a joint limit (a
redundant arm's self-motion, a twin of a near-singular solution, a solution at the corner of
the limit box), restarted until ``restarts`` ran out: the polish that holds the clipped joints
stops unless each step halves the error. Now such a target (only such a target: the rare
branch) tries those restarts again, in restart order, with a projected LM in the limit box
(``_numeric_lm._projected``, compiled ``_chain._projected``: a joint at a limit whose gradient
points out of the box is held, each step clipped, Nielsen's damping, at most ``max_iter``
steps each, in the steps the attempts left of ``max_iter (restarts + 1)``), before the last
resort.

Measured: iCub root_link to l_hand (10 joints) 1 -> 0 failures of 2,000 reachable targets, the
Panda 1 -> 0 of 2,000, Panda targets at the limit box's corners 16 -> 10 of 300, iCub's
shoulder chain in its old weighting 3 -> 0 twins (``test_review17_ik.py``); the Puma, Panda
and UR5 on 1,000 typical targets take the same steps, bit for bit, on both paths.
"""

from __future__ import annotations

import numpy as np
import pytest

import posekit as pk
from fast_helpers import on_path
from posekit.kinematics import Robot
from posekit.kinematics import _numeric_lm as lm
from posekit.kinematics import _numeric_restarts as restarts_mod
from posekit.ops import so3

from .peers import ERD

ICUB = ERD / "icub_description/robots/icub_reduced.urdf"
UR5 = ERD / "ur_description/urdf/ur5_robot.urdf"
PANDA_BEYOND = 734  # of FK(random_q(default_rng(1), 2000)), rng=2: every attempt beyond


def _numpy(fn):
    return on_path("numpy", fn)  # (the compiled path on again afterwards)


def _both(run):
    return {"compiled": run(), "numpy": _numpy(run)}


def _verified(robot, res, X, tol=1e-10):
    """FK (numpy) of the solutions meets ``tol`` where ``success``; all within the limits."""
    F = _numpy(lambda: robot.fk_matrix(res.q))
    pos = np.linalg.norm(F[..., :3, 3] - X[..., :3, 3], axis=-1)
    R = X[..., :3, :3] @ np.swapaxes(F[..., :3, :3], -1, -2)
    ang = np.linalg.norm(so3.rotvec_from_matrix(R), axis=-1)
    s = res.success
    assert (pos[s] <= tol).all() and (ang[s] <= tol).all()
    assert robot.within_limits(res.q[s]).all()


def _same(got):
    c, n = got["compiled"], got["numpy"]
    assert np.array_equal(c.success, n.success)
    s = c.success
    assert np.array_equal(c.iterations[s], n.iterations[s])
    assert np.array_equal(c.restarts[s], n.restarts[s])


@pytest.fixture(scope="module")
def icub_arm():
    arm = Robot.from_urdf(ICUB, base="root_link", tip="l_hand")
    X = arm.fk_matrix(arm.random_q(np.random.default_rng(1), 2000))
    return arm, X, _both(lambda: arm.ik_numeric(X, rng=2))


def test_icub_torso_and_arm_solve_every_reachable_target(icub_arm):
    arm, X, got = icub_arm
    for res in got.values():
        assert res.success.all(), np.flatnonzero(~res.success)  # 1 of 2,000 failed before
        _verified(arm, res, X)
        assert (res.iterations <= 2 * 30 * 51).all()
    _same(got)


@pytest.fixture(scope="module")
def panda_beyond():
    panda = pk.robots.panda()
    X = panda.fk_matrix(panda.random_q(np.random.default_rng(1), 2000))[PANDA_BEYOND]
    return panda, X


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_panda_target_whose_attempts_all_end_beyond_a_limit(panda_beyond, path):
    """Every one of its 51 attempts converges beyond a limit (the nearest 0.007 rad past it);
    from 6 of them the projected LM reaches the in-limit solution. A batch row and the one
    target (its batch index as first_index) agree."""
    panda, X = panda_beyond
    batch = lambda: panda.ik_numeric(np.stack([X, X]), rng=2, first_index=[PANDA_BEYOND] * 2)  # noqa: E731
    one = lambda: panda.ik_numeric(X, rng=2, first_index=PANDA_BEYOND)  # noqa: E731
    b, o = (_numpy(batch), _numpy(one)) if path == "numpy" else (batch(), one())
    assert b.success.all() and o.success
    assert (b.restarts == 50).all() and o.restarts == 50  # all failed: the box pass
    _verified(panda, b, np.stack([X, X]))
    assert panda.within_limits(o.q)
    assert (b.iterations <= 2 * 30 * 51).all() and o.iterations <= 2 * 30 * 51
    if path == "compiled":
        assert o.iterations == b.iterations[0]


def test_panda_limit_corner_targets_both_paths():
    """FK of the limit box's corners: 284 of 300 solved before, 290 now, the same on both paths
    (the 10 left: strict xfail in test_review17_ik.py)."""
    panda = pk.robots.panda()
    lo, hi = panda.qlim
    q = np.where(np.random.default_rng(4).random((300, panda.n)) < 0.5, lo, hi)
    X = panda.fk_matrix(q)
    got = _both(lambda: panda.ik_numeric(X, rng=0))
    for res in got.values():
        assert res.success.sum() >= 290, res.success.sum()
        _verified(panda, res, X)
        assert (res.iterations <= 2 * 30 * 51).all()
    _same(got)


@pytest.mark.parametrize("max_iter, restarts", [(5, 3), (30, 2), (12, 0)])
def test_the_box_pass_keeps_the_iteration_bound(max_iter, restarts):
    """``2 max_iter (restarts + 1)`` steps per target at most (documented), with the box
    pass; where the box pass ran (all restarts used, not solved by the attempts) it stops
    within ``max_iter (restarts + 1)`` unless the attempts' polish had passed it."""
    panda = pk.robots.panda()
    lo, hi = panda.qlim
    q = np.where(np.random.default_rng(5).random((200, panda.n)) < 0.5, lo, hi)
    X = panda.fk_matrix(q)
    run = lambda: panda.ik_numeric(X, rng=0, max_iter=max_iter, restarts=restarts)  # noqa: E731
    got = _both(run)
    for res in got.values():
        assert (res.iterations <= 2 * max_iter * (restarts + 1)).all(), res.iterations.max()
        _verified(panda, res, X)
    _same(got)


def test_targets_reachable_only_beyond_the_limits_are_not_false_successes():
    """FK of configurations 0.05-0.3 rad past a Panda limit: what succeeds is verified and
    within the limits (another in-limit solution), the rest fails, within the bound."""
    panda = pk.robots.panda()
    rng = np.random.default_rng(6)
    q = panda.random_q(rng, 200)
    lo, hi = panda.qlim
    j = rng.integers(0, panda.n, 200)
    past = rng.uniform(0.05, 0.3, 200)
    up = rng.random(200) < 0.5
    q[np.arange(200), j] = np.where(up, hi[j] + past, lo[j] - past)
    X = panda.fk_matrix(q)
    got = _both(lambda: panda.ik_numeric(X, rng=1, restarts=10))
    for res in got.values():
        _verified(panda, res, X)
        assert (res.iterations <= 2 * 30 * 11).all()
        assert (res.reason[~res.success] == "not_converged").all()
    _same(got)


@pytest.mark.parametrize("which", ["puma", "ur5"])
def test_typical_targets_never_take_the_box_pass(which, monkeypatch):
    """The box pass runs only for targets whose attempts all failed: none of 1,000 random
    reachable Puma or UR5 targets (their steps are the steps of before, bit for bit)."""
    robot = pk.puma560() if which == "puma" else Robot.from_urdf(UR5, tip="tool0")
    X = robot.fk_matrix(robot.random_q(np.random.default_rng(11), 1000))
    calls = []

    def spy(*args):
        calls.append(len(args[1]))
        return lm._projected(*args)

    monkeypatch.setattr(restarts_mod, "_projected", spy)
    res = _numpy(lambda: robot.ik_numeric(X, rng=3))
    assert res.success.all() and not calls


def test_projected_lm_holds_outward_joints_and_stays_in_the_box():
    """``_projected`` from a clipped start: every iterate within the box, success verified."""
    panda = pk.robots.panda()
    lo, hi = panda.qlim
    q = np.where(np.random.default_rng(7).random((40, panda.n)) < 0.5, lo, hi)
    X = panda.fk_matrix(q)
    start = np.clip(q + np.random.default_rng(8).normal(0, 0.05, q.shape), lo, hi)
    W = np.ones(6)
    c, ok, steps = _numpy(lambda: lm._projected(panda, start, X, W, 1e-10, np.full(40, 60)))
    assert ((c >= lo) & (c <= hi)).all()
    assert ok.mean() >= 0.5 and (steps <= 60).all()
    _, _, ep, er = lm._residual(panda, c, X, W)
    assert ((ep <= 1e-10) & (er <= 1e-10) == ok).all()
