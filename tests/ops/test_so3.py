"""SO(3) kernels: the lecture's elementary matrices and properties, Rodrigues at 0 and π,
the eigenvector method against the logarithm, projection of drifted matrices."""

import mpmath
import numpy as np
import pytest
from hypothesis import given

from posekit.ops import so3
from strategies import angles, vec3


@given(angles)
def test_elementary_rotations_as_printed_in_the_lecture(t):
    c, s = np.cos(t), np.sin(t)
    np.testing.assert_array_equal(so3.rx(t), [[1, 0, 0], [0, c, -s], [0, s, c]])
    np.testing.assert_array_equal(so3.ry(t), [[c, 0, s], [0, 1, 0], [-s, 0, c]])
    np.testing.assert_array_equal(so3.rz(t), [[c, -s, 0], [s, c, 0], [0, 0, 1]])


def test_group_properties(rng):
    R = so3.matrix_from_rotvec(rng.uniform(-4, 4, (200, 3)))
    I = np.eye(3)
    RtR = np.swapaxes(R, -1, -2) @ R
    np.testing.assert_allclose(RtR, np.broadcast_to(I, RtR.shape), atol=1e-15)  # RᵀR = I
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-15)  # det R = 1
    np.testing.assert_allclose(
        so3.inverse(R) @ R, np.broadcast_to(I, R.shape), atol=1e-15
    )  # R⁻¹ = Rᵀ
    A, B = R[:100], R[100:]
    assert np.abs(so3.compose(A, B) - so3.compose(B, A)).max() > 0.1  # not commutative
    assert so3.is_rotation(R).all()


def _mp_matrix_from_rotvec(v):
    """Rodrigues in 50-digit arithmetic (an independent reference)."""
    mpmath.mp.dps = 50
    x, y, z = (mpmath.mpf(float(c)) for c in v)
    th = mpmath.sqrt(x * x + y * y + z * z)
    if th == 0:
        return np.eye(3)
    k = [x / th, y / th, z / th]
    c, s = mpmath.cos(th), mpmath.sin(th)
    K = mpmath.matrix([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    R = mpmath.eye(3) + s * K + (1 - c) * K * K
    return np.array([[float(R[i, j]) for j in range(3)] for i in range(3)])


@pytest.mark.parametrize("theta", [0.0, 1e-12, 1e-7, 1e-3, 1.0, np.pi - 1e-9, np.pi])
def test_rodrigues_both_ways_at_curated_angles(theta):
    axis = np.array([0.36, -0.48, 0.8])
    v = axis * theta
    R = so3.matrix_from_rotvec(v)
    np.testing.assert_allclose(R, _mp_matrix_from_rotvec(v), atol=3e-16)
    back = so3.rotvec_from_matrix(R)
    if theta == np.pi:  # v and -v are the same rotation at π
        assert min(np.abs(back - v).max(), np.abs(back + v).max()) < 1e-15
    else:
        assert np.abs(back - v).max() <= 1e-15 * max(theta, 1e-15) + 1e-300
    assert abs(np.linalg.norm(back) - theta) <= 4.5e-16 * max(theta, 1)


@given(vec3)
def test_rotvec_round_trip_properties(v):
    v = v * (3.1 / 1e3 / np.sqrt(3))  # |v| < π
    back = so3.rotvec_from_matrix(so3.matrix_from_rotvec(v))
    np.testing.assert_allclose(back, v, atol=2e-15)


def test_eigenvector_method_agrees_with_the_logarithm(rng):
    v = rng.standard_normal((300, 3))
    v *= rng.uniform(0.01, np.pi - 0.01, (300, 1)) / np.linalg.norm(v, axis=-1, keepdims=True)
    R = so3.matrix_from_rotvec(v)
    axis_eig, angle_eig = so3.axis_angle_from_matrix_eig(R)
    axis, angle = so3.axis_angle_from_matrix(R)
    np.testing.assert_allclose(angle_eig, angle, atol=1e-12)
    np.testing.assert_allclose(axis_eig, axis, atol=1e-10)
    # eigenvalue 1 really: R v1 = v1
    np.testing.assert_allclose(so3.apply(R, axis_eig), axis_eig, atol=1e-12)


def test_axis_rule_at_zero_angle():
    axis, angle = so3.axis_angle_from_matrix(np.eye(3))
    np.testing.assert_array_equal(axis, [1.0, 0.0, 0.0])
    assert angle == 0.0


def test_project_drifted_matrices(rng):
    R = so3.matrix_from_rotvec(rng.uniform(-3, 3, (50, 3)))
    drifted = R + rng.normal(0, 1e-7, R.shape)
    P = so3.project(drifted)
    assert so3.orthonormality_error(P).max() < 1e-15 * 4
    assert np.abs(P - R).max() < 1e-6
    # a matrix with a reflection gets det +1 anyway
    assert np.linalg.det(so3.project(np.diag([1.0, 1.0, -1.0]) + 0.01)) > 0


def test_is_rotation_rejects_reflections_and_scaled():
    assert not so3.is_rotation(np.diag([1.0, 1.0, -1.0]))
    assert not so3.is_rotation(2 * np.eye(3))
    assert not so3.is_rotation(np.full((3, 3), np.nan))
    assert so3.is_rotation(np.eye(3) + 1e-8)


def test_nan_elements_do_not_spoil_a_batch_in_svd_and_eig():
    M = np.stack([np.eye(3), np.full((3, 3), np.nan)])
    P = so3.project(M)
    np.testing.assert_array_equal(P[0], np.eye(3))
    assert np.isnan(P[1]).all()
    axis, angle = so3.axis_angle_from_matrix_eig(np.stack([so3.rz(0.5), np.full((3, 3), np.nan)]))
    np.testing.assert_allclose(axis[0], [0, 0, 1], atol=1e-12)
    assert np.isnan(axis[1]).all() and np.isnan(angle[1])


def test_huge_and_tiny_vectors():
    # |v| beyond 1e154: θ² overflows, θ does not
    R = so3.matrix_from_rotvec(np.array([1e160, 0.0, 0.0]))
    assert np.isfinite(R).all() and so3.is_rotation(R)
    np.testing.assert_allclose(
        so3.matrix_from_axis_angle(np.array([1e-200, 0, 0]), 0.3), so3.rx(0.3), atol=5e-16
    )
    np.testing.assert_allclose(
        so3.matrix_from_axis_angle(np.array([1e200, 0, 0]), 0.3), so3.rx(0.3), atol=5e-16
    )


def test_single_element_paths_agree_with_the_batch_kernels(rng):
    from posekit.ops import quat, vec

    v = np.concatenate([rng.uniform(-7, 7, (50, 3)), [[0, 0, 0], [1e-9, 0, 0], [np.pi, 0, 0]]])
    batch = so3.matrix_from_rotvec(v)
    single = np.stack([so3.matrix_from_rotvec(x) for x in v])
    np.testing.assert_allclose(single, batch, atol=4e-16)
    q = quat.quat_from_matrix(batch)
    np.testing.assert_allclose(
        np.stack([quat.matrix_from_quat(x) for x in q]), quat.matrix_from_quat(q), atol=4e-16
    )
    u, n = vec.unit(v[:-3])
    for x, uu, nn in zip(v[:-3], u, n, strict=True):
        u1, n1 = vec.unit(x)
        np.testing.assert_allclose(u1, uu, atol=3e-16)
        np.testing.assert_allclose(n1, nn, rtol=3e-16)
    p = rng.normal(size=3)
    np.testing.assert_allclose(so3.apply(batch[0], p), so3.apply(batch[:1], p[None])[0], atol=1e-15)
    assert np.isnan(so3.matrix_from_rotvec(np.array([np.nan, 0, 0]))).all()
    assert np.isnan(so3.matrix_from_rotvec(np.array([np.inf, 0, 0]))).all()
