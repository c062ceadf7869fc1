"""Closed-form Puma 560 IK: all eight branches, singularities, unreachable targets, limits."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from posekit.errors import FrameError
from posekit.groups import SE3
from posekit.kinematics import BRANCHES, puma560

A2 = D4 = 0.43
D2, D6 = 0.15, 0.06


def angle_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs((a - b + np.pi) % (2 * np.pi) - np.pi)


def predicted_branch(q: np.ndarray) -> np.ndarray:
    """b = 4 S + 2 E + W from the configuration itself (reference notes, section 2.7)."""
    r = A2 * np.cos(q[..., 1]) + D4 * np.sin(q[..., 1] + q[..., 2])
    S = (r < 0).astype(int)
    E = (np.sign(r) * np.cos(q[..., 2]) >= 0).astype(int)  # 0: elbow up
    W = (q[..., 4] < 0).astype(int)
    return 4 * S + 2 * E + W


def fk_error(robot, q: np.ndarray, X: np.ndarray) -> np.ndarray:
    return np.abs(robot.fk_matrix(q) - X).max(axis=(-2, -1))


def test_branch_labels():
    assert len(BRANCHES) == 8 and BRANCHES[0] == "r+ up noflip" and BRANCHES[7] == "r- down flip"


def test_10000_random_all_branches_exact(robot, q_random):
    X = robot.fk_matrix(q_random)
    res = robot.ik(X)
    assert res.q.shape == (10_000, 8, 6)
    assert res.valid.all() and res.reachable.all() and (res.reason == "").all()
    err = fk_error(robot, res.q, X[:, None])
    assert err.max() <= 1e-12, err.max()
    b = predicted_branch(q_random)
    q_b = np.take_along_axis(res.q, b[:, None, None], axis=1)[:, 0]
    assert angle_diff(q_b, q_random).max() < 1e-9  # the original, in its predicted branch
    assert res.within_limits[np.arange(10_000), b].all()
    # 8 distinct solutions per generic pose
    d = angle_diff(res.q[:, :, None], res.q[:, None]).max(-1) + np.eye(8) * 10
    assert (d.min(axis=(-2, -1)) > 1e-6).mean() > 0.999
    counts = res.within_limits.sum(-1)
    assert 4.6 < counts.mean() < 4.85 and counts.min() >= 1  # reference notes: 4.74
    assert not res.singular_wrist.any() and not res.singular_elbow.any()


def test_nearest_returns_the_original(robot, q_random):
    q = q_random[:2000]
    q_near, found = robot.ik(robot.fk_matrix(q)).nearest(q)
    assert found.all()
    np.testing.assert_allclose(q_near, q, atol=1e-9)


def test_theta6_two_representatives(robot):
    q = np.radians([10, -40, 60, 20, 30, 200])  # 200 deg and -160 deg are both legal
    res = robot.ik(robot.fk_matrix(q))
    b = predicted_branch(q)
    assert res.q[b, 5] == pytest.approx(np.radians(-160))  # principal value by default
    q_near, found = res.nearest(q)
    assert found and q_near[5] == pytest.approx(np.radians(200))
    res_ref = robot.ik(robot.fk_matrix(q), q_ref=q)
    np.testing.assert_allclose(res_ref.q[b], q, atol=1e-9)


def test_one_pose_path_equals_batch(robot, q_random):
    q = q_random[:100].copy()
    q[:30, 4] = 0.0
    q[30:40, 2] = np.pi / 2
    X = robot.fk_matrix(q)
    B = robot.ik(X)
    for i in range(0, 100, 7):
        one = robot.ik(X[i])
        assert angle_diff(one.q, B.q[i]).max() < 1e-12
        np.testing.assert_array_equal(one.within_limits, B.within_limits[i])
        np.testing.assert_array_equal(one.singular_wrist, B.singular_wrist[i])
        assert one.singular_elbow == B.singular_elbow[i] and one.reason == B.reason[i]
        assert one.distance == pytest.approx(B.distance[i], abs=1e-15)


def test_wrist_singular_theta5_zero(robot, q_random):
    q = q_random[:500].copy()
    q[:, 4] = 0.0
    X = robot.fk_matrix(q)
    res = robot.ik(X, q_ref=q)
    assert fk_error(robot, res.q, X[:, None]).max() <= 1e-12
    b = predicted_branch(q)
    rows = np.arange(500)
    assert res.singular_wrist[rows, b].all()
    assert (res.cond_wrist[rows, b] < 1e-12).all()
    np.testing.assert_allclose(res.q[rows, b], q, atol=1e-9)  # theta4 from the reference
    res0 = robot.ik(X)  # no reference: theta4 = 0 and still exact
    assert fk_error(robot, res0.q, X[:, None]).max() <= 1e-12
    np.testing.assert_allclose(res0.q[rows, b, 3], 0.0, atol=1e-15)


def test_elbow_stretched(robot, q_random):
    q = q_random[:300].copy()
    q[:, 2] = np.pi / 2
    X = robot.fk_matrix(q)
    res = robot.ik(X)
    assert res.singular_elbow.all() and res.reachable.all()
    assert res.distance == pytest.approx(0.0, abs=1e-12)
    assert fk_error(robot, res.q, X[:, None]).max() <= 1e-12
    np.testing.assert_array_equal(res.q[:, 0:2], res.q[:, 2:4])  # E branches merge


def test_shoulder_singular_cylinder(robot):
    # r = a2 c2 + d4 s23 = 0 at theta2 = -45 deg, theta3 = 0 (a2 = d4): wrist centre at rho = d2.
    q = np.radians([[30, -45, 0, 20, 40, 60], [-100, -45, 0, -30, -50, 10]])
    X = robot.fk_matrix(q)
    res = robot.ik(X)
    assert res.singular_shoulder.all() and (res.cond_shoulder < 1e-6).all()
    assert fk_error(robot, res.q, X[:, None]).max() <= 1e-12
    # the S branches merge; "elbow up" is defined relative to sign(r), so E swaps with S
    assert angle_diff(res.q[:, :4], res.q[:, [6, 7, 4, 5]]).max() < 1e-12
    assert not np.isnan(res.q).any()


def test_drawn_pose_elbow_and_wrist_singular(robot):
    X = robot.fk(robot.qd)
    res = robot.ik(X)
    assert res.singular_elbow and not res.singular_shoulder
    assert res.singular_wrist[:4].all() and not res.singular_wrist[4:].any()  # r- has s5 != 0
    assert fk_error(robot, res.q, X.as_matrix()).max() <= 1e-12
    distinct = np.unique(np.round(np.mod(res.q, 2 * np.pi), 9), axis=0)
    assert len(distinct) == 4
    assert res.within_limits[0] and np.allclose(res.q[0], robot.qd, atol=1e-12)
    assert robot.ik(robot.fk(robot.qz)).singular_wrist[predicted_branch(robot.qz)]  # q = 0 too


def test_unreachable_reasons_and_distance(robot):
    far = np.eye(4)
    far[:3, :3] = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]  # approach a = +x0
    far[:3, 3] = [2.0, 0.0, 0.0]  # wrist centre at (1.94, 0, 0)
    axis = np.eye(4)
    axis[:3, 3] = [0.05, 0.0, 0.3]  # approach +z: wrist centre (0.05, 0, 0.24), rho = 0.05
    X = np.stack([far, axis])
    res = robot.ik(X)
    assert list(res.reason) == ["beyond_reach", "inside_shoulder_cylinder"]
    assert not res.reachable.any() and not res.valid.any() and not res.within_limits.any()
    reach = np.sqrt(D2**2 + (A2 + D4) ** 2)
    np.testing.assert_allclose(res.distance, [1.94 - reach, D2 - 0.05], atol=1e-15)
    assert np.isnan(res.q).all()


def test_reachable_but_outside_limits(robot):
    rng = np.random.default_rng(7)
    q = rng.uniform(-np.pi, np.pi, (2000, 6))
    res = robot.ik(robot.fk_matrix(q))
    none = res.reason == "no_branch_within_limits"
    assert none.any() and res.reachable[none].all() and not res.within_limits[none].any()
    q_near, found = res.nearest(np.zeros(6))
    assert not found[none].any() and np.isnan(q_near[none]).all()


def test_nan_and_shapes(robot, q_random):
    X = robot.fk_matrix(q_random[:35]).reshape(5, 7, 4, 4).copy()
    X0 = X.copy()
    X[1, 2] = np.nan
    res = robot.ik(X)
    assert res.q.shape == (5, 7, 8, 6) and res.valid.shape == (5, 7, 8)
    assert res.reason[1, 2] == "not_finite" and np.isnan(res.distance[1, 2])
    assert res.reachable.sum() == 34
    X0[1, 2] = np.nan
    np.testing.assert_array_equal(X, X0)  # not modified
    one = robot.ik(np.full((4, 4), np.nan))
    assert one.reason == "not_finite" and not one.valid.any()
    with pytest.raises(ValueError, match=r"\(\.\.\., 4, 4\)"):
        robot.ik(np.eye(3))
    with pytest.raises(ValueError, match="q_ref"):
        robot.ik(np.eye(4), q_ref=np.zeros(5))


def test_se3_input_and_frames(robot):
    q = np.radians([10, -40, 60, 20, 30, 50])
    X = robot.fk(q)
    res = robot.ik(X)
    assert res.valid.all()
    with pytest.raises(FrameError):
        robot.ik(X.with_frames("S0", "S5"))
    assert robot.ik(SE3.from_matrix(X.as_matrix())).valid.all()  # unlabelled accepted


def test_base_and_tool():
    base = np.eye(4)
    base[:3, 3] = [0.1, -0.2, 0.5]
    tool = np.eye(4)
    tool[:3, 3] = [0.0, 0.0, 0.12]
    r = puma560(base=base, tool=tool)
    q = np.radians([10, -40, 60, 20, 30, 50])
    X = r.fk_matrix(q)
    res = r.ik(X)
    assert fk_error(r, res.q, X).max() <= 1e-12
    assert angle_diff(res.q[predicted_branch(q)], q).max() < 1e-9


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.lists(st.floats(0.0, 1.0), min_size=6, max_size=6))
def test_property_every_branch_reproduces_pose(u):
    robot = puma560()
    q = robot.qlim[0] + np.array(u) * (robot.qlim[1] - robot.qlim[0])
    X = robot.fk_matrix(q)
    res = robot.ik(X)
    assert res.valid.all() and not np.isnan(res.q).any()
    assert fk_error(robot, res.q, X).max() <= 1e-12
    assert res.within_limits.any()


def test_inf_pose_is_not_finite(robot):
    X = np.eye(4)
    X[0, 0] = np.inf
    one, batch = robot.ik(X), robot.ik(X[None])
    assert one.reason == "not_finite" and batch.reason[0] == "not_finite"
    assert not one.valid.any() and np.isnan(one.q).all()
    assert robot.ik_numeric(X).reason == "not_finite"


# --- review findings (H2, M2, M3, H3) ------------------------------------------------------

WRIST_S5 = [0.0, 1e-14, 1e-12, 1e-11, 1e-10, 1e-9]


@pytest.mark.parametrize("s5", WRIST_S5)
def test_near_wrist_singularity_every_branch_exact(robot, s5):
    """H2: FK(IK(X)) = X for every valid branch however small sin(theta5) is."""
    q = np.array([0.3, -0.7, 1.1, 0.4, s5, 0.9])
    X = robot.fk_matrix(q)
    for ref in (None, np.zeros(6), q, np.array([0.0, 0.0, 0.0, -1.5, 0.0, 0.0])):
        batch, one = robot.ik(X[None], q_ref=ref), robot.ik(X, q_ref=ref)
        for res, Xi in ((batch, X[None, None]), (one, X)):
            assert res.valid.all()
            assert fk_error(robot, res.q, Xi).max() <= 1e-14, (s5, ref)
        assert angle_diff(one.q, batch.q[0]).max() < 1e-12
        np.testing.assert_array_equal(one.singular_wrist, batch.singular_wrist[0])
    res = robot.ik(X, q_ref=q)
    qb = res.q[predicted_branch(q)]
    # theta4 and theta6 alone are ill-determined for tiny s5 (~eps / s5); their sum is not
    assert angle_diff(qb[[0, 1, 2, 4]], q[[0, 1, 2, 4]]).max() < 1e-9
    assert angle_diff(qb[3] + qb[5], q[3] + q[5]) < 1e-9
    if s5 == 0.0:
        assert angle_diff(qb, q).max() < 1e-12  # theta4 from the reference


def test_nearest_moves_along_the_wrist_self_motion(robot):
    """M2: at theta5 = 0 the reference itself is exact and is what nearest returns."""
    qs = np.array([0.3, -0.7, 1.1, 1.0, 0.0, 0.9])
    X = robot.fk_matrix(qs)
    for res in (robot.ik(X), robot.ik(X[None])):
        q, found = res.nearest(qs)
        assert found.all()
        np.testing.assert_allclose(q.reshape(6), qs, atol=1e-12)
        assert fk_error(robot, q, X).max() <= 1e-14
    # a batch: random wrist-singular poses, references elsewhere on the self-motion
    rng = np.random.default_rng(11)
    q = rng.uniform(robot.qlim[0], robot.qlim[1], (300, 6))
    q[:, 4] = 0.0
    X = robot.fk_matrix(q)
    q_near, found = robot.ik(X).nearest(q)  # ik without reference: theta4 = 0 in the slots
    free = robot.ik(X).singular_wrist[np.arange(300), predicted_branch(q)]
    assert free.mean() > 0.99 and found[free].all()
    np.testing.assert_allclose(q_near[free], q[free], atol=1e-9)
    assert fk_error(robot, q_near[found], X[found]).max() <= 1e-12
    # cos theta5 < 0 (theta5 = pi, outside the limits, but a valid slot): theta4 - theta6 fixed
    qpi = np.array([0.3, -0.7, 1.1, 1.0, np.pi, 0.9])
    res = robot.ik(robot.fk_matrix(qpi))
    moved = dataclasses_replace(res, qlim=np.array([[-9.0] * 6, [9.0] * 6]))
    q, found = moved.nearest(qpi)
    assert found and fk_error(robot, q, robot.fk_matrix(qpi)).max() <= 1e-14
    assert angle_diff(q, qpi).max() < 1e-9


def dataclasses_replace(res, **kw):
    import dataclasses

    return dataclasses.replace(res, **kw)


def test_reference_theta4_outside_limits_uses_a_legal_one(robot):
    """M2: q_ref's theta4 beyond its limit: the limit, on the same self-motion (legal)."""
    qs = np.array([0.3, -0.7, 1.1, 1.0, 0.0, 0.9])
    X = robot.fk_matrix(qs)
    ref = qs.copy()
    ref[3] = np.radians(200.0)  # theta4 limits: -110 .. 170 deg
    b = predicted_branch(qs)
    for res, Xi in ((robot.ik(X, q_ref=ref), X), (robot.ik(X[None], q_ref=ref), X[None])):
        qb = res.q.reshape(8, 6)[b]
        assert res.within_limits.reshape(8)[b]
        assert qb[3] == pytest.approx(np.radians(170.0))
        assert fk_error(robot, res.q, Xi[..., None, :, :]).max() <= 1e-14
        q, found = res.nearest(ref)
        assert found.all() and q.reshape(6)[3] == pytest.approx(np.radians(170.0))
        assert fk_error(robot, q, Xi).max() <= 1e-14


def test_reference_shapes_broadcast_or_raise(robot):
    """M3: pose and reference batch shapes broadcast (numpy rules) or raise naming both."""
    q = np.radians([10, -40, 60, 20, 30, 50])
    X = robot.fk_matrix(q)
    res = robot.ik(X, q_ref=np.zeros((3, 6)))
    assert res.q.shape == (3, 8, 6) and res.reason.shape == (3,)
    np.testing.assert_allclose(res.q, np.broadcast_to(robot.ik(X).q, (3, 8, 6)), atol=1e-12)
    res = robot.ik(np.stack([X] * 3), q_ref=np.zeros((2, 1, 6)))
    assert res.q.shape == (2, 3, 8, 6) and res.valid.shape == (2, 3, 8)
    q_near, found = robot.ik(X).nearest(np.zeros((3, 6)))
    assert q_near.shape == (3, 6) and found.shape == (3,) and found.all()
    q_near, found = robot.ik(np.stack([X] * 3)).nearest(np.zeros((2, 1, 6)))
    assert q_near.shape == (2, 3, 6)
    with pytest.raises(ValueError, match=r"\(3,\).*\(2,\)"):
        robot.ik(np.stack([X] * 3), q_ref=np.zeros((2, 6)))
    with pytest.raises(ValueError, match=r"\(3,\).*\(2,\)"):
        robot.ik(np.stack([X] * 3)).nearest(np.zeros((2, 6)))


@pytest.mark.parametrize("bad", [np.inf, -np.inf, np.nan])
def test_reference_must_be_finite(robot, bad):
    X = robot.fk_matrix(np.zeros(6))
    for arg in (X, X[None]):
        with pytest.raises(ValueError, match="finite q_ref"):
            robot.ik(arg, q_ref=np.full(6, bad))
        with pytest.raises(ValueError, match="finite q_ref"):
            robot.ik(arg).nearest(np.full(6, bad))


def test_non_rigid_pose_refused_rigid_ones_unchanged(robot):
    """H3 (closed form): a scaled rotation is an error, not eight 'valid' branches."""
    X = robot.fk_matrix(np.radians([10, -40, 60, 20, 30, 50]))
    Xs = X.copy()
    Xs[:3, :3] *= 1.001
    with pytest.raises(ValueError, match="rotation"):
        robot.ik(Xs)
    Xr = X.copy()
    Xr[:3, 0] *= -1.0  # a reflection: orthonormal, det -1
    for arg in (Xr, Xr[None], np.stack([X, Xr])):
        with pytest.raises(ValueError, match="det"):
            robot.ik(arg)
    # the FK output passes through bit for bit (no projection below round-off)
    np.testing.assert_array_equal(robot._target(X), X)


def test_small_and_large_batches_wrap_alike(robot, q_random):
    """Small batches wrap all joints in one call, large ones joint by joint: the same answers."""
    X = robot.fk_matrix(q_random[:5000])  # 40,000 branches: the joint-by-joint path
    ref = q_random[5000:10000]
    for q_ref in (None, ref):
        big = robot.ik(X, q_ref=q_ref)
        for k in range(0, 5000, 1250):
            part = robot.ik(X[k : k + 1250], q_ref=None if q_ref is None else ref[k : k + 1250])
            np.testing.assert_array_equal(part.q, big.q[k : k + 1250])
            np.testing.assert_array_equal(part.within_limits, big.within_limits[k : k + 1250])
