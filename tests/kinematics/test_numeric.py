"""Numeric IK (damped Newton / LM): verified success, limits, restarts, bounded failure."""

from __future__ import annotations

import numpy as np
import pytest

from posekit.groups import SE3
from posekit.kinematics import DHLink, DHRobot, puma560
from posekit.ops.so3 import rotvec_from_matrix

from .conftest import TABLE, naive_fk


def verified_errors(robot, q, X):
    """Position (m) and rotation angle (rad) of FK(q) against X, computed independently."""
    Y = robot.fk_matrix(q)
    pos = np.linalg.norm(Y[..., :3, 3] - X[..., :3, 3], axis=-1)
    ang = np.linalg.norm(
        rotvec_from_matrix(X[..., :3, :3] @ np.swapaxes(Y[..., :3, :3], -1, -2)), axis=-1
    )
    return pos, ang


def test_10000_targets_from_zero(robot, q_random):
    X = robot.fk_matrix(q_random)
    res = robot.ik_numeric(X, tol=1e-9, rng=0)  # q0 = 0, itself wrist-singular
    assert res.success.mean() >= 0.999, res.success.mean()
    pos, ang = verified_errors(robot, res.q, X)
    assert (pos[res.success] <= 1e-9).all() and (ang[res.success] <= 1e-9).all()
    np.testing.assert_allclose(res.pos_error, pos, atol=1e-12)
    assert robot.within_limits(res.q).all()
    assert res.iterations.max() <= 30 * 51 and (res.reason[res.success] == "").all()


def test_one_target_path(robot, q_random):
    q = q_random[:40]
    X = robot.fk_matrix(q)
    for i in range(40):
        r = robot.ik_numeric(X[i], tol=1e-10, rng=i)
        assert r.q.shape == (6,) and r.success.shape == ()
        assert r.success, (i, r)
        pos, ang = verified_errors(robot, r.q, X[i])
        assert pos <= 1e-10 and ang <= 1e-10 and robot.within_limits(r.q)
        assert r.pos_error == pytest.approx(pos, abs=1e-13)


def test_se3_target_and_q0_broadcast(robot, q_random):
    X = robot.fk(q_random[:35].reshape(5, 7, 6))
    q0 = q_random[:35].reshape(5, 7, 6) + 0.05  # warm start near the answer
    res = robot.ik_numeric(X, q0=q0, rng=1)
    assert res.q.shape == (5, 7, 6) and res.success.all()
    assert (res.restarts == 0).all() and res.iterations.max() < 15


def test_unreachable_ends_with_reason(robot):
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.0]
    X = np.stack([far, robot.fk_matrix(robot.qd)])
    res = robot.ik_numeric(X, max_iter=20, restarts=3, rng=2)
    assert res.success.tolist() == [False, True]
    assert res.reason.tolist() == ["beyond_reach", ""]  # farther than the links reach
    assert res.iterations[0] == 0 and res.restarts[0] == 0  # not iterated at all
    assert res.pos_error[0] > 2.0 and robot.within_limits(res.q).all()
    one = robot.ik_numeric(far, max_iter=20, restarts=3, rng=2)
    assert not one.success and one.reason == "beyond_reach" and one.iterations == 0
    assert robot.within_limits(one.q)
    # inside the shoulder cylinder: within the links' reach, so the general chain iterates
    # and ends "not_converged"; the Puma names the closed form's reason
    axis = np.eye(4)
    axis[:3, 3] = [0.05, 0.0, 0.3]
    chain = DHRobot.from_table(TABLE, degrees=True)
    for r, why in ((chain, "not_converged"), (robot, "inside_shoulder_cylinder")):
        res = r.ik_numeric(np.stack([axis, axis]), max_iter=10, restarts=2, rng=3)
        assert res.reason.tolist() == [why, why] and res.iterations.max() <= 30
        one = r.ik_numeric(axis, max_iter=10, restarts=2, rng=3)
        assert one.reason == why and not one.success


def test_not_finite_and_no_mutation(robot):
    X = np.stack([np.full((4, 4), np.nan), robot.fk_matrix(robot.qz)])
    X0 = X.copy()
    res = robot.ik_numeric(X, rng=0)
    np.testing.assert_array_equal(X, X0)
    assert res.reason.tolist() == ["not_finite", ""] and np.isnan(res.q[0]).all()
    one = robot.ik_numeric(X[0])
    assert one.reason == "not_finite" and not one.success
    with pytest.raises(ValueError, match=r"\(\.\.\., 4, 4\)"):
        robot.ik_numeric(np.eye(3))


def test_any_chain_redundant_7dof_with_base_and_tool():
    rng = np.random.default_rng(3)
    links = [
        DHLink(al, a, d, qlim=(-170, 170), degrees=True)
        for al, a, d in zip(
            [-90, 90, -90, 90, -90, 90, 0], [0, 0, 0.05, -0.05, 0, 0.09, 0],
            [0.33, 0, 0.32, 0, 0.38, 0, 0.1], strict=True,
        )
    ]  # fmt: skip
    base = np.eye(4)
    base[:3, 3] = [0.2, 0.1, 0.0]
    r = DHRobot(links, base=base, tool=np.diag([1.0, -1.0, -1.0, 1.0]))
    q = rng.uniform(np.radians(-150), np.radians(150), (200, 7))
    X = r.fk_matrix(q)
    res = r.ik_numeric(X, tol=1e-9, rng=4)
    assert res.success.mean() >= 0.99
    pos, ang = verified_errors(r, res.q, X)
    assert (pos[res.success] <= 1e-9).all() and (ang[res.success] <= 1e-9).all()
    assert r.ik_numeric(X[0], tol=1e-9, rng=4).success


def test_agrees_with_naive_fk(robot, q_random):
    X = robot.fk_matrix(q_random[:20])
    res = robot.ik_numeric(X, rng=5)
    Y = np.stack([naive_fk(qi) for qi in res.q])
    assert np.abs(Y - X).max() < 1e-9


def test_closed_form_and_numeric_agree_on_reachability():
    robot = puma560()
    q = np.radians([20, -60, 100, 30, -40, 70])
    X = robot.fk_matrix(q)
    res = robot.ik_numeric(X, q0=np.zeros(6), rng=6)
    cf = robot.ik(X)
    near, found = cf.nearest(res.q)
    assert found and np.allclose(near, res.q, atol=1e-8)


def test_frame_labels_checked(robot):
    from posekit.errors import FrameError

    X = robot.fk(robot.qd)
    assert robot.ik_numeric(X, rng=0).success
    with pytest.raises(FrameError):
        robot.ik_numeric(X.with_frames("S0", "S3"))


# --- review findings (M1, M3, L3, H3) ----------------------------------------------------


def test_converged_answer_stays_near_q0(robot):
    """M1: the legal 2 pi representative nearest q0 (theta6 = 100 deg, not -260 deg)."""
    q0 = np.radians([10, -40, 60, 20, 30, 100])
    X = robot.fk_matrix(q0)
    one = robot.ik_numeric(X, q0=q0, rng=0)
    batch = robot.ik_numeric(X[None], q0=q0, rng=0)
    for r in (one.q, batch.q[0]):
        np.testing.assert_allclose(r, q0, atol=1e-9)
    # q0 with theta6 = -260 deg: the same pose, now -260 deg is the nearest representative
    q1 = np.radians([10, -40, 60, 20, 30, -260])
    for r in (robot.ik_numeric(X, q0=q1, rng=0), robot.ik_numeric(X[None], q0=q1, rng=0)):
        np.testing.assert_allclose(r.q.reshape(6), q1, atol=1e-9)
    res = robot.ik_numeric(X, rng=0)  # from q0 = 0: theta6 nearest its unshifted value
    assert res.success and abs(res.q[5]) < np.pi + 1e-9


def test_joints_without_limits_are_not_shifted():
    """M1: an unlimited joint keeps the value the solver found (no wrap to [-pi, pi))."""
    chain = DHRobot([DHLink(0.0, 0.5, 0.0), DHLink(0.0, 0.4, 0.0)])  # planar, no limits
    q = np.array([0.3, 0.5])
    X = chain.fk_matrix(q)
    q0 = q + np.array([2 * np.pi, -2 * np.pi]) + 0.01  # start one turn away
    for r in (chain.ik_numeric(X, q0=q0, rng=0), chain.ik_numeric(X[None], q0=q0, rng=0)):
        np.testing.assert_allclose(r.q.reshape(2), q + [2 * np.pi, -2 * np.pi], atol=1e-8)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(restarts=-1),
        dict(max_iter=0),
        dict(tol=0.0),
        dict(tol=-1e-9),
        dict(tol=np.nan),
        dict(max_iter=2.5),
        dict(restarts=True),
        dict(tol="x"),
    ],
)
def test_parameters_validated(robot, kwargs):
    X = robot.fk_matrix(robot.qd)
    name = next(iter(kwargs))
    with pytest.raises(ValueError, match=name):
        robot.ik_numeric(X, **kwargs)
    with pytest.raises(ValueError, match=name):
        robot.ik_numeric(X[None], **kwargs)


def test_huge_finite_target_same_reason_single_and_batch(robot):
    """M3: translation (1e300, 1e300, 0) neither overflows nor disagrees between paths."""
    X = robot.fk_matrix(np.radians([10, -40, 60, 20, 30, 50]))
    X[:3, 3] = [1e300, 1e300, 0.0]
    chain = DHRobot.from_table(TABLE, degrees=True)
    for r in (robot, chain):
        one, batch = r.ik_numeric(X, rng=0), r.ik_numeric(X[None], rng=0)
        assert one.reason == "beyond_reach" and batch.reason[0] == "beyond_reach"
        assert not one.success and not batch.success[0] and one.iterations == 0
        assert np.isfinite(one.pos_error) and one.pos_error == pytest.approx(batch.pos_error[0])
        assert r.within_limits(one.q) and r.within_limits(batch.q[0])
    cf_one, cf_batch = robot.ik(X), robot.ik(X[None])
    assert cf_one.reason == "beyond_reach" == cf_batch.reason[0]
    assert cf_one.distance == pytest.approx(cf_batch.distance[0]) and cf_one.distance > 1e299


def test_q0_and_target_shapes_must_broadcast(robot):
    X = robot.fk_matrix(np.zeros((3, 6)))
    with pytest.raises(ValueError, match=r"\(3, 4, 4\).*\(2, 6\)"):
        robot.ik_numeric(X, q0=np.zeros((2, 6)))


def test_non_rigid_targets_refused(robot):
    """H3: raw arrays are checked like SE3.from_matrix (single and batch paths)."""
    X = robot.fk_matrix(np.radians([10, -40, 60, 20, 30, 50]))
    Xb = X.copy()
    Xb[3, :] = [1, 2, 3, 4]
    Xs = X.copy()
    Xs[:3, :3] *= 1.001
    for bad, msg in ((Xb, "bottom row"), (Xs, "rotation")):
        for arg in (bad, bad[None], np.stack([X, bad])):
            with pytest.raises(ValueError, match=msg):
                robot.ik_numeric(arg, rng=0)
            with pytest.raises(ValueError, match=msg):
                robot.ik(arg)
    # small drift (within SE3.from_matrix's tolerance) is projected, and solved exactly
    Xd = X.copy()
    Xd[:3, :3] *= 1 + 1e-9
    Xd0 = Xd.copy()
    proj = SE3.from_matrix(Xd).as_matrix()
    for arg in (Xd, Xd[None]):
        res = robot.ik_numeric(arg, rng=0)
        assert res.success.all()
        cf = robot.ik(arg)
        assert cf.valid.all()
        assert np.abs(robot.fk_matrix(cf.q) - proj).max() <= 1e-12
    np.testing.assert_array_equal(Xd, Xd0)  # not modified
    # an SE3 is already valid; NaN still means "not_finite", not an error
    assert robot.ik_numeric(SE3.from_matrix(X), rng=0).success
    assert robot.ik_numeric(np.full((4, 4), np.nan)).reason == "not_finite"
