"""Quaternion kernels: the lecture's operations table, robustness, slerp edge cases."""

import numpy as np
import pytest
from hypothesis import given

from posekit.ops import quat, so3
from strategies import unit_quat, vec3


def rand_quats(rng, n):
    q = rng.standard_normal((n, 4))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def test_hamilton_units():
    one, i, j, k = np.eye(4)
    assert np.array_equal(quat.multiply(i, i), -one)
    assert np.array_equal(quat.multiply(j, j), -one)
    assert np.array_equal(quat.multiply(k, k), -one)
    assert np.array_equal(quat.multiply(quat.multiply(i, j), k), -one)  # ijk = -1
    assert np.array_equal(quat.multiply(i, j), k)


def test_lecture_table_inverse_change_of_frame_composition(rng):
    q1, q2 = rand_quats(rng, 50), rand_quats(rng, 50)
    x = rng.standard_normal((50, 3))
    R1, R2 = quat.matrix_from_quat(q1), quat.matrix_from_quat(q2)
    # inverse: s - v  <->  R^T
    np.testing.assert_allclose(
        quat.matrix_from_quat(quat.conjugate(q1)), np.swapaxes(R1, -1, -2), atol=1e-15
    )
    # change of frame: 0 + x' = q (0 + x) q^-1  <->  x' = R x
    np.testing.assert_allclose(quat.rotate_sandwich(q1, x), so3.apply(R1, x), atol=1e-14)
    np.testing.assert_allclose(quat.rotate(q1, x), so3.apply(R1, x), atol=1e-14)
    # composition: q1 q2  <->  R1 R2
    np.testing.assert_allclose(quat.matrix_from_quat(quat.multiply(q1, q2)), R1 @ R2, atol=1e-15)


def test_axis_angle_is_the_lecture_formula():
    q = quat.quat_from_axis_angle(np.array([0.0, 0.0, 2.0]), np.pi / 3)
    # tolerances: a few ulp of the magnitude (one ulp of 0.87 is 1.1e-16), never under one
    np.testing.assert_allclose(q, [np.cos(np.pi / 6), 0, 0, np.sin(np.pi / 6)], atol=4e-16)


@given(unit_quat)
def test_matrix_round_trip_up_to_sign(q):
    back = quat.quat_from_matrix(quat.matrix_from_quat(q))
    assert back[0] >= 0
    assert min(np.abs(back - q).max(), np.abs(back + q).max()) < 1e-14


def test_quat_from_matrix_robust_for_every_branch():
    # angle pi about each axis and the diagonal: w = 0, each of x, y, z largest in turn
    for axis in (
        np.array([1.0, 0, 0]),
        np.array([0, 1.0, 0]),
        np.array([0, 0, 1.0]),
        np.ones(3) / np.sqrt(3),
    ):
        for angle in (0.0, 1e-12, np.pi - 1e-9, np.pi):
            q = quat.quat_from_axis_angle(axis, angle)
            back = quat.quat_from_matrix(quat.matrix_from_quat(q))
            assert min(np.abs(back - q).max(), np.abs(back + q).max()) < 2e-16 * 8


def test_canonical_sign_is_deterministic():
    q = np.array([[-0.5, 0.5, 0.5, 0.5], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, -0.6, 0.8]])
    c = quat.canonical(q)
    np.testing.assert_array_equal(
        c, [[0.5, -0.5, -0.5, -0.5], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.6, -0.8]]
    )
    np.testing.assert_array_equal(quat.canonical(-c), c)


@given(vec3)
def test_rotvec_round_trip(v):
    v = v / 1e3 * 3.0  # angles up to ~5.2 rad
    q = quat.quat_from_rotvec(v)
    assert abs(np.linalg.norm(q) - 1) < 1e-15
    back = quat.rotvec_from_quat(q)
    theta = np.linalg.norm(v)
    if theta < np.pi - 1e-6:
        np.testing.assert_allclose(back, v, atol=1e-14)
    np.testing.assert_allclose(
        quat.matrix_from_quat(quat.quat_from_rotvec(back)), quat.matrix_from_quat(q), atol=1e-14
    )


@pytest.mark.parametrize("theta", [0.0, 1e-12, 1e-7, 0.5, np.pi - 1e-9, np.pi])
def test_angle_between_accurate_at_0_and_pi(theta):
    q = quat.quat_from_axis_angle(np.array([0.3, -0.4, 0.5]), theta)
    e = np.array([1.0, 0, 0, 0])
    assert abs(quat.angle_between(e, q) - theta) <= 4e-16 * max(theta, 1)
    assert abs(quat.angle_between(e, -q) - theta) <= 4e-16 * max(
        theta, 1
    )  # q and -q: same rotation


def test_slerp_endpoints_midpoint_and_shortest_arc(rng):
    q0, q1 = rand_quats(rng, 20), rand_quats(rng, 20)
    np.testing.assert_allclose(
        quat.matrix_from_quat(quat.slerp(q0, q1, 0.0)), quat.matrix_from_quat(q0), atol=1e-14
    )
    np.testing.assert_allclose(
        quat.matrix_from_quat(quat.slerp(q0, q1, 1.0)), quat.matrix_from_quat(q1), atol=1e-14
    )
    mid = quat.slerp(q0, q1, 0.5)
    total = quat.angle_between(q0, q1)
    np.testing.assert_allclose(quat.angle_between(q0, mid), total / 2, atol=1e-13)
    np.testing.assert_allclose(quat.angle_between(mid, q1), total / 2, atol=1e-13)
    assert np.all(total <= np.pi + 1e-15)  # shortest arc
    # the sign of q1 must not matter
    np.testing.assert_allclose(
        quat.matrix_from_quat(quat.slerp(q0, -q1, 0.3)),
        quat.matrix_from_quat(quat.slerp(q0, q1, 0.3)),
        atol=1e-14,
    )


def test_slerp_coincident_and_antipodal_endpoints():
    q = np.array([0.5, 0.5, -0.5, 0.5])
    for other in (q, -q):
        out = quat.slerp(q, other, np.linspace(0, 1, 5))
        assert np.all(np.isfinite(out))
        np.testing.assert_allclose(np.abs(out @ q), 1.0, atol=1e-15)


def test_slerp_is_constant_speed(rng):
    q0, q1 = rand_quats(rng, 2)
    t = np.linspace(0, 1, 11)
    path = quat.slerp(q0, q1, t)
    steps = quat.angle_between(path[:-1], path[1:])
    np.testing.assert_allclose(steps, steps[0], atol=1e-13)


def test_nan_propagates_without_warnings():
    q = np.array([np.nan, 0, 0, 1.0])
    assert np.isnan(quat.quat_from_matrix(quat.matrix_from_quat(q))).all()
    assert np.isnan(quat.rotvec_from_quat(q)).all()


def test_single_and_batch_paths_agree(rng):
    q1, q2 = rand_quats(rng, 30), rand_quats(rng, 30)
    batch = quat.multiply(q1, q2)
    single = np.stack([quat.multiply(a, b) for a, b in zip(q1, q2, strict=True)])
    np.testing.assert_array_equal(single, batch)
    R = quat.matrix_from_quat(q1)
    np.testing.assert_allclose(
        np.stack([quat.quat_from_matrix(m) for m in R]), quat.quat_from_matrix(R), atol=4e-16
    )
    np.testing.assert_allclose(
        np.stack([quat.rotvec_from_quat(q) for q in q1]), quat.rotvec_from_quat(q1), atol=4e-16
    )
    np.testing.assert_array_equal(np.stack([quat.canonical(q) for q in -q1]), quat.canonical(-q1))


def test_minus_q_at_pi_gives_the_same_rotation_vector():
    for q in (
        np.array([0.0, 1.0, 0.0, 0.0]),
        np.array([0.0, 0.6, 0.8, 0.0]),
        np.array([0.0, 0.0, -0.6, 0.8]),
    ):
        for batch in (False, True):
            a, b = (q[None], -q[None]) if batch else (q, -q)
            va, vb = quat.rotvec_from_quat(a), quat.rotvec_from_quat(b)
            assert np.isfinite(va).all() and np.isfinite(vb).all()
            np.testing.assert_array_equal(va, vb)
            assert abs(np.linalg.norm(va) - np.pi) < 1e-15
    # signed zeros in a matrix at π: single and batch paths agree (first non-zero component > 0)
    R = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, -0.0, -1.0]])
    np.testing.assert_array_equal(so3.rotvec_from_matrix(R), so3.rotvec_from_matrix(R[None])[0])
    assert so3.rotvec_from_matrix(R)[0] == np.pi


def test_kernels_accept_lists():
    np.testing.assert_array_equal(quat.multiply([1, 0, 0, 0], [0, 1, 0, 0]), [0, 1, 0, 0])
    np.testing.assert_allclose(quat.quat_from_matrix(np.eye(3).tolist()), [1, 0, 0, 0])
    np.testing.assert_allclose(quat.rotvec_from_quat([1, 0, 0, 0]), [0, 0, 0])
