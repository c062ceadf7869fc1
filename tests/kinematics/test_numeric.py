"""Numeric IK (damped Newton / LM): verified success, limits, restarts, bounded failure."""

from __future__ import annotations

import numpy as np
import pytest

from posekit.kinematics import DHLink, DHRobot, puma560
from posekit.ops.so3 import rotvec_from_matrix

from .conftest import naive_fk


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
    assert res.reason.tolist() == ["not_converged", ""]
    assert res.iterations[0] <= 20 * 4 and res.restarts[0] == 3
    assert res.pos_error[0] > 2.0 and robot.within_limits(res.q).all()
    one = robot.ik_numeric(far, max_iter=20, restarts=3, rng=2)
    assert not one.success and one.reason == "not_converged" and one.iterations <= 80
    assert robot.within_limits(one.q)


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
