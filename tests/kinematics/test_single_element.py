"""The plain-float one-configuration paths agree with the batched array paths.

Evidence: the same chain formulas run on Python floats (one element) and on arrays (a batch);
every output of one configuration must equal the matching row of a batch (to round-off of
math vs numpy cos/sin), for coordinate-axis, negative-axis, general-axis and prismatic joints.
"""

from __future__ import annotations

import numpy as np
import pytest

import posekit as pk

from .conftest import mixed_chain

ATOL = 1e-13


ROBOTS = {
    "puma560": pk.puma560,
    "panda": pk.robots.panda,
    "ur5": pk.robots.ur5,
    "mixed": mixed_chain,
}


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_one_configuration_equals_batch_row(name: str) -> None:
    robot = ROBOTS[name]()
    Q = robot.random_q(np.random.default_rng(7), 20)
    X_batch = robot.fk(Q).as_matrix()
    links_batch = [L.as_matrix() for L in robot.fk_all(Q)]
    for i, q in enumerate(Q):
        np.testing.assert_allclose(robot.fk(q).as_matrix(), X_batch[i], rtol=0, atol=ATOL)
        for L_one, L_batch in zip(robot.fk_all(q), links_batch, strict=True):
            np.testing.assert_allclose(L_one.as_matrix(), L_batch[i], rtol=0, atol=ATOL)
    for frame in pk.kinematics.chain.JACOBIAN_FRAMES:
        J_batch = robot.jacobian(Q, frame=frame)
        X_pj, J_pj = robot.pose_and_jacobian(Q, frame=frame)
        np.testing.assert_allclose(X_pj, X_batch, rtol=0, atol=ATOL)
        np.testing.assert_allclose(J_pj, J_batch, rtol=0, atol=ATOL)
        for i, q in enumerate(Q):
            J_one = robot.jacobian(q, frame=frame)
            assert J_one.shape == (6, robot.n)
            np.testing.assert_allclose(J_one, J_batch[i], rtol=0, atol=ATOL)
            X1, J1 = robot.pose_and_jacobian(q[None], frame=frame)  # (1, n): float path too
            assert X1.shape == (1, 4, 4) and J1.shape == (1, 6, robot.n)
            np.testing.assert_allclose(J1[0], J_batch[i], rtol=0, atol=ATOL)
            np.testing.assert_allclose(X1[0], X_batch[i], rtol=0, atol=ATOL)


def test_one_configuration_jacobian_matches_finite_differences() -> None:
    """Independent reference: the base_aligned linear rows are d p_T / d q (central differences)."""
    robot = mixed_chain()
    q = robot.random_q(np.random.default_rng(3))
    J = robot.jacobian(q, frame="base_aligned")
    h = 1e-6
    for i in range(robot.n):
        dq = np.zeros(robot.n)
        dq[i] = h
        dp = (robot.fk_matrix(q + dq)[:3, 3] - robot.fk_matrix(q - dq)[:3, 3]) / (2 * h)
        np.testing.assert_allclose(J[3:, i], dp, rtol=0, atol=1e-8)


def test_one_configuration_nan_and_inf_fall_back_to_arrays() -> None:
    robot = pk.puma560()
    for bad in (np.nan, np.inf):
        q = robot.qz.copy()
        q[2] = bad
        assert np.all(np.isnan(robot.fk_matrix(q)[:3, :]))
        assert np.isnan(robot.jacobian(q)).any()
    assert np.all(np.isfinite(robot.fk_matrix(np.full(6, 1e300))))  # huge but finite


def test_numeric_ik_one_target_seeded_restarts_reproducible() -> None:
    robot = pk.puma560()
    X = robot.fk(robot.random_q(np.random.default_rng(11)))
    runs = [robot.ik_numeric(X, q0=robot.qz, max_iter=2, restarts=5, rng=5) for _ in range(2)]
    assert runs[0].restarts > 0  # the lazily made generator was used
    np.testing.assert_array_equal(runs[0].q, runs[1].q)
    assert runs[0].iterations == runs[1].iterations


def test_numeric_ik_bad_seed_rejected_without_restarts() -> None:
    robot = pk.puma560()
    q = robot.qd + 0.1
    with pytest.raises(ValueError):
        robot.ik_numeric(robot.fk(q), q0=q, rng=-1)  # converges at once: seed checked anyway
