"""The UR closed form: 8 branches verified by FK, the original among them, singular poses exact."""

from __future__ import annotations

import numpy as np
import pytest

import posekit as pk
from posekit.kinematics import ClosedFormIKResult, robots

from .peers import URDF, Pin


def _angle(d: np.ndarray) -> np.ndarray:
    return np.abs(np.angle(np.exp(1j * d)))


@pytest.mark.parametrize("make", [robots.ur5, robots.ur10])
def test_10000_configurations_every_branch_exact_and_the_original_found(make):
    r = make()
    q = r.random_q(np.random.default_rng(17), 10_000)
    X = r.fk_matrix(q)
    res = r.ik(X)
    assert isinstance(res, ClosedFormIKResult) and res.q.shape == (10_000, 8, 6)
    assert res.reachable.all() and (res.reason == "").all()
    F = r.fk_matrix(np.where(res.valid[..., None], res.q, 0.0))
    err = np.abs(F - X[:, None]).max(axis=(-2, -1))
    assert err[res.valid].max() <= 1e-12
    assert np.isnan(res.q[~res.valid]).all()
    found = np.nanmin(_angle(res.q - q[:, None, :]).max(axis=-1), axis=-1)
    assert (found <= 1e-9).all(), found.max()
    assert res.valid.sum(axis=-1).min() >= 2  # the original's branch and its wrist flip
    # the branch labels: W by the sign of theta5, E by the sign of theta3
    v = res.valid
    assert (res.q[:, 0::2, 4][v[:, 0::2]] >= 0).all() and (res.q[:, 1::2, 4][v[:, 1::2]] <= 0).all()
    assert (np.sin(res.q[:, [0, 1, 4, 5], 2])[v[:, [0, 1, 4, 5]]] >= -1e-15).all()


def test_against_pinocchio_on_the_urdf():
    """Every branch of ur5().ik also reaches the pose in example-robot-data's URDF (pinocchio)."""
    r, peer = robots.ur5(), Pin(URDF["ur5"])
    q = r.random_q(3, 20)
    res = r.ik(r.fk_matrix(q))
    for k in range(20):
        target = peer.fk(q[k], "tool0", "base")
        for b in np.flatnonzero(res.valid[k]):
            assert np.abs(peer.fk(res.q[k, b], "tool0", "base") - target).max() <= 5e-11


@pytest.mark.parametrize(
    ("q", "flag"),
    [
        ([0.3, -1.0, 1.2, 0.4, 0.0, 0.2], "wrist"),  # theta5 = 0: axes 4 and 6 parallel
        ([0.3, -np.pi / 2, 0.0, np.pi / 2, 0.7, 0.2], "shoulder"),  # o5 on the d4 cylinder
        ([0.3, -0.8, 0.0, 0.5, 0.7, 0.2], "elbow"),  # theta3 = 0: stretched
    ],
)
def test_singular_poses_keep_finite_exact_branches(q, flag):
    r = robots.ur5()
    X = r.fk_matrix(q)
    res = r.ik(X, q_ref=q)
    assert res.reachable and np.isfinite(res.q[res.valid]).all()
    F = r.fk_matrix(res.q[res.valid])
    assert np.abs(F - X).max() <= 1e-12
    assert bool(getattr(res, f"singular_{flag}") if flag != "wrist" else res.singular_wrist.any())
    best, found = res.nearest(q)
    assert found and np.abs(r.fk_matrix(best) - X).max() <= 1e-12


def test_unreachable_and_not_finite():
    r = robots.ur5()
    X = np.eye(4)
    X[:3, 3] = [3.0, 0.0, 0.5]
    assert r.ik(X).reason == "beyond_reach" and not r.ik(X).reachable and r.ik(X).distance > 1.0
    X[:3, 3] = [0.0, 0.0, 0.3]  # o5 on the base axis: inside the d4 cylinder
    X[:3, :3] = np.diag([1.0, -1.0, -1.0])
    assert r.ik(X).reason == "inside_shoulder_cylinder"
    bad = np.full((4, 4), np.nan)
    assert r.ik(bad).reason == "not_finite"
    batch = r.ik(np.stack([r.fk_matrix(r.qr), bad]))
    assert batch.reason.tolist() == ["", "not_finite"]
    assert isinstance(pk.robots.ur10(), pk.robots.UR)
