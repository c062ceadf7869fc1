"""SE(3) kernels: homogeneous coordinates, Tl(t), R̃, composition and the closed-form inverse."""

import numpy as np
from hypothesis import given

from posekit.ops import se2, se3, so3
from strategies import vec3


def test_homogeneous_coordinates_round_trip():
    p = np.array([[1.0, 2.0, 3.0], [-4.0, 0.5, 0.0]])
    ph = se3.to_homogeneous(p)
    np.testing.assert_array_equal(ph, [[1, 2, 3, 1], [-4, 0.5, 0, 1]])
    np.testing.assert_array_equal(se3.from_homogeneous(ph), p)
    np.testing.assert_array_equal(se3.from_homogeneous(2 * ph), p)  # scale-free
    assert np.isinf(
        se3.from_homogeneous(np.array([1.0, 0, 0, 0]))[0]
    )  # a direction: no finite point


@given(vec3, vec3)
def test_lecture_homogeneous_products(t, p):
    # p^A = p^B + t  <->  p̃^A = Tl(t) p̃^B
    np.testing.assert_allclose(
        se3.Tl(t) @ se3.to_homogeneous(p), se3.to_homogeneous(p + t), atol=1e-12
    )
    R = so3.matrix_from_rotvec(t / 1e3)
    # p̃^A = R̃ p̃^B = (R p^B, 1)
    np.testing.assert_allclose(
        se3.homogeneous_rotation(R) @ se3.to_homogeneous(p), se3.to_homogeneous(R @ p), atol=1e-12
    )
    # T = Tl(t) R̃ = [[R, t], [0, 1]]
    T = se3.Tl(t) @ se3.homogeneous_rotation(R)
    np.testing.assert_array_equal(T, se3.from_rt(R, t))
    np.testing.assert_allclose(se3.apply(T, p), (T @ se3.to_homogeneous(p))[:3], atol=1e-12)
    np.testing.assert_allclose(se3.apply_vectors(T, p), R @ p, atol=1e-12)


def test_closed_form_inverse_and_non_commutativity(rng):
    R = so3.matrix_from_rotvec(rng.uniform(-3, 3, (100, 3)))
    T = se3.from_rt(R, rng.normal(0, 10, (100, 3)))
    I = np.broadcast_to(np.eye(4), T.shape)
    np.testing.assert_allclose(se3.compose(T, se3.inverse(T)), I, atol=1e-13)
    np.testing.assert_allclose(se3.inverse(T)[:, :3, :3], np.swapaxes(R, -1, -2), atol=0)
    np.testing.assert_allclose(se3.inverse(T[0]), np.linalg.inv(T[0]), atol=1e-13)
    assert np.abs(se3.compose(T[:50], T[50:]) - se3.compose(T[50:], T[:50])).max() > 0.1


def test_se2_kernels(rng):
    X = se2.from_xytheta(rng.normal(size=20), rng.normal(size=20), rng.uniform(-3, 3, 20))
    np.testing.assert_allclose(
        se2.compose(X, se2.inverse(X)), np.broadcast_to(np.eye(3), X.shape), atol=1e-14
    )
    p = rng.normal(size=(20, 2))
    np.testing.assert_allclose(
        se2.apply(X, p), np.einsum("nij,nj->ni", X, np.c_[p, np.ones(20)])[:, :2], atol=1e-14
    )
