"""Numeric IK on a 7-joint arm (the Panda): verified success, no false success, masks."""

from __future__ import annotations

import numpy as np
import pytest

from posekit.errors import InputError
from posekit.kinematics import robots
from posekit.kinematics.numeric import mask_weights
from posekit.ops import so3


@pytest.fixture(scope="module")
def panda():
    return robots.panda()


def _errors(robot, q, X):
    F = robot.fk_matrix(q)
    pos = np.linalg.norm(F[..., :3, 3] - X[..., :3, 3], axis=-1)
    ang = np.linalg.norm(
        so3.rotvec_from_matrix(X[..., :3, :3] @ np.swapaxes(F[..., :3, :3], -1, -2)), axis=-1
    )
    return pos, ang


def test_1000_reachable_in_limit_targets_from_qz(panda):
    q = panda.random_q(np.random.default_rng(20261217), 1000)
    X = panda.fk_matrix(q)
    res = panda.ik_numeric(X, q0=panda.qz, tol=1e-9, rng=1)
    assert res.success.mean() >= 0.995, res.success.mean()
    pos, ang = _errors(panda, res.q, X)  # verified here again, independently of the solver
    assert (pos[res.success] <= 1e-9).all() and (ang[res.success] <= 1e-9).all()
    assert panda.within_limits(res.q[res.success]).all()
    assert (res.reason[res.success] == "").all() and (res.reason[~res.success] != "").all()


def test_no_false_success_on_unreachable_targets(panda):
    """Targets farther than 0.87 m from the shoulder (joint 2 at z = 0.333 m): the links from
    there reach at most hypot(0.316, 0.0825) + hypot(0.384, 0.0825) + hypot(0.088, 0.107) =
    0.858 m. Within the base-origin reach bound, so the solver iterates and must fail."""
    rng = np.random.default_rng(7)
    n = 1000
    u = rng.standard_normal((n, 3))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    X = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    X[:, :3, :3] = so3.matrix_from_rotvec(rng.uniform(-1, 1, (n, 3)))
    X[:, :3, 3] = [0, 0, 0.333] + u * rng.uniform(0.87, 1.0, (n, 1))
    far = np.linalg.norm(X[:, :3, 3], axis=-1) > panda.reach()
    res = panda.ik_numeric(X, q0=panda.qz, tol=1e-9, restarts=3, rng=2)
    assert not res.success.any()
    assert set(res.reason[far]) <= {"beyond_reach"} and set(res.reason[~far]) == {"not_converged"}
    assert (~far).sum() > 500 and (res.pos_error[~far] > 0.01).all()  # how far: reported
    one = panda.ik_numeric(X[~far][0], q0=panda.qz, tol=1e-9, restarts=3, rng=2)
    assert not one.success and one.reason == "not_converged" and one.pos_error > 0.01


def test_position_only_mask(panda):
    q = panda.random_q(np.random.default_rng(11), 200)
    X = panda.fk_matrix(q)
    X[:, :3, :3] = so3.matrix_from_rotvec(np.random.default_rng(12).uniform(-3, 3, (200, 3)))
    res = panda.ik_numeric(X, q0=panda.qz, mask="position", tol=1e-9, rng=3)
    assert res.success.mean() >= 0.99
    pos, ang = _errors(panda, res.q, X)
    assert (pos[res.success] <= 1e-9).all() and np.median(ang) > 0.1  # orientation left free
    assert (res.rot_error == 0.0).all()  # masked out: not part of the error
    full = panda.ik_numeric(X[:20], q0=panda.qz, tol=1e-9, restarts=2, rng=3)
    assert full.success.mean() < 1.0  # the same poses with orientation are mostly unreachable


def test_redundancy_stays_near_q0(panda):
    """A damped step is the least joint motion: small target moves give small joint moves."""
    q0 = panda.qr
    X = panda.fk_matrix(q0).copy()
    X[:3, 3] += [0.01, -0.01, 0.01]
    res = panda.ik_numeric(X, q0=q0, tol=1e-10, rng=0)
    assert res.success and res.restarts == 0 and np.abs(res.q - q0).max() < 0.1


def test_mask_forms_and_errors():
    np.testing.assert_array_equal(mask_weights("position"), [0, 0, 0, 1, 1, 1])
    np.testing.assert_array_equal(mask_weights("orientation"), [1, 1, 1, 0, 0, 0])
    np.testing.assert_array_equal(mask_weights(None), np.ones(6))
    for bad in ("xyz", [1, 1, 1], [0] * 6, [1, 1, 1, 1, 1, -1], [np.nan] * 6, "abc"[0:0]):
        with pytest.raises(InputError, match="mask"):
            mask_weights(bad)


def test_one_target_path_same_rules_as_the_batch(panda):
    """One target runs restarts one at a time on the plain-float kernel; same verification."""
    q = panda.random_q(np.random.default_rng(31), 30)
    X = panda.fk_matrix(q)
    batch = panda.ik_numeric(X, q0=panda.qz, tol=1e-9, rng=5)
    for k in range(30):
        one = panda.ik_numeric(X[k], q0=panda.qz, tol=1e-9, rng=5)
        assert one.q.shape == (7,) and type(one.success) is np.bool_
        assert one.success == batch.success[k] or one.success  # never worse than the batch
        pos, _ = _errors(panda, one.q, X[k])
        assert one.pos_error == pytest.approx(pos, abs=1e-13) and (pos <= 1e-9) == one.success
        if one.restarts == 0:  # the same LM steps from q0: the same answer
            np.testing.assert_allclose(one.q, batch.q[k], atol=1e-8)
    masked = panda.ik_numeric(X[0], q0=panda.qz, mask="position", tol=1e-9, rng=5)
    assert masked.success and masked.rot_error == 0.0


def test_redundancy_toward_q_ref(panda):
    """With q_ref the solved 7-joint configuration moves in the null space toward it and
    stays verified and within the limits; a 6-joint arm has no null space to move in."""
    rng = np.random.default_rng(41)
    q = panda.random_q(rng, 100)
    X = panda.fk_matrix(q)
    q_ref = panda.qr
    plain = panda.ik_numeric(X, q0=panda.qz, tol=1e-9, rng=1)
    toward = panda.ik_numeric(X, q0=panda.qz, q_ref=q_ref, tol=1e-9, rng=1)
    assert toward.success.mean() >= plain.success.mean()
    both = plain.success & toward.success
    d_plain = np.linalg.norm(plain.q - q_ref, axis=-1)[both]
    d_toward = np.linalg.norm(toward.q - q_ref, axis=-1)[both]
    assert (d_toward <= d_plain + 1e-12).all() and np.median(d_plain - d_toward) > 0.05
    pos, ang = _errors(panda, toward.q, X)
    assert (pos[toward.success] <= 1e-9).all() and (ang[toward.success] <= 1e-9).all()
    assert panda.within_limits(toward.q[toward.success]).all()
    one = panda.ik_numeric(X[0], q0=panda.qz, q_ref=q_ref, tol=1e-9, rng=1)
    assert (
        one.success and np.linalg.norm(one.q - q_ref) <= np.linalg.norm(plain.q[0] - q_ref) + 1e-12
    )
