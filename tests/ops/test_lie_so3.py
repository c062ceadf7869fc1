"""SO(3) Lie kernels: curated angles (0, 1e-300, 1e-12, 1e-6, π − 1e-9, π), the Jacobians
against 50-digit series, scipy and pytransform3d, and the tiny-rotation-vector regression of
issue #10 through the SO3 object API."""

import numpy as np
import pytest

from lie_groups import BY_NAME, assert_round_trip, rel
from lie_mp import expm, jacobians
from posekit import SO3
from posekit.ops import so3, so3_lie

G = BY_NAME["SO3"]
ANGLES = [0.0, 1e-300, 1e-12, 1e-6, np.pi - 1e-9, np.pi]


def _axes(rng, m=200):
    u = rng.standard_normal((m, 3))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    return np.concatenate([np.eye(3), -np.eye(3), u])


def test_exp_and_log_are_the_rotation_vector_kernels():
    assert so3.exp is so3.matrix_from_rotvec and so3_lie.exp is so3.exp
    assert so3.log is so3.rotvec_from_matrix and so3_lie.log is so3.log


@pytest.mark.parametrize("theta", ANGLES)
def test_log_exp_round_trip_at_curated_angles(theta, rng):
    w = _axes(rng) * theta
    R = so3_lie.exp(w)
    back = so3_lie.log(R)
    assert_round_trip(rel(so3_lie.exp(back), R, 2))
    if theta == np.pi:  # both representatives are valid: log picks one, exp maps both to R
        flip = np.sum(back * w, axis=-1) < 0
        np.testing.assert_array_less(np.abs(np.linalg.norm(back, axis=-1) - np.pi), 1e-15)
        back = np.where(flip[:, None], -back, back)
        assert rel(so3_lie.exp(-w), R, 2).max() <= 2e-15  # two roundings of one rotation
    if theta == 0.0:
        np.testing.assert_array_equal(back, 0.0)
    else:
        assert rel(back, w).max() <= 1e-15
    for one, row in zip(w[:8], back[:8], strict=True):  # the one-element path agrees
        b1 = so3_lie.log(so3_lie.exp(one))
        assert rel(so3_lie.exp(b1), so3_lie.exp(one), 2) <= 2e-15
        if theta != np.pi:
            assert rel(b1, row) <= 1e-15


def test_tiny_rotation_vectors_survive_the_object_api():
    # issue #10: below ~1e-162 the squared norm underflowed and as_rotvec() returned 0
    for v in ([1e-300, 0.0, 0.0], [1e-300, -2e-300, 3e-300], [1e-200, 1e-200, 0]):
        v = np.array(v)
        np.testing.assert_array_equal(SO3.from_rotvec(v).as_rotvec(), v)
        np.testing.assert_array_equal(SO3.from_rotvec(v[None]).as_rotvec(), v[None])
        axis, angle = SO3.from_rotvec(v).as_axis_angle()
        np.testing.assert_allclose(angle, np.linalg.norm(v * 1e300) / 1e300, rtol=1e-15)
        np.testing.assert_allclose(
            axis, v / np.max(np.abs(v)) / np.linalg.norm(v / np.max(np.abs(v))), rtol=1e-15
        )
        batch_axis, batch_angle = SO3.from_rotvec(np.stack([v, v])).as_axis_angle()
        np.testing.assert_allclose(batch_angle, [angle, angle], rtol=1e-15)
        np.testing.assert_allclose(batch_axis, [axis, axis], rtol=1e-15)
    import scipy.spatial.transform as sp

    v = np.array([1e-300, 2e-300, -3e-300])
    np.testing.assert_array_equal(
        SO3.from_rotvec(v).as_rotvec(), sp.Rotation.from_rotvec(v).as_rotvec()
    )


@pytest.mark.parametrize(
    "theta", [1e-300, 1e-12, 1e-6, 1e-3, 0.3, 0.999, 1.001, 2.0, np.pi - 1e-3, np.pi - 1e-9, np.pi]
)
def test_jacobians_against_50_digit_series(theta, rng):
    for w in _axes(rng, 3)[[0, 4, 6, 7, 8]] * theta:
        ref = jacobians(so3_lie.hat(w))  # ad(ω) = hat(ω) on so(3)
        for name, J in ref.items():
            err = rel(getattr(so3_lie, name)(w), J, 2)
            assert err <= 1e-14, (name, w, err)
        assert rel(so3_lie.exp(w), expm(so3_lie.hat(w)), 2) <= 1e-15


def test_inverse_jacobians_blow_up_only_towards_two_pi(rng):
    u = _axes(rng, 1)[-1]
    growth = [np.abs(so3_lie.jac_left_inv(u * (2 * np.pi - d))).max() for d in (1e-2, 1e-4, 1e-6)]
    assert growth[0] < growth[1] < growth[2] and growth[2] > 1e5
    assert np.isfinite(so3_lie.jac_left_inv(u * np.pi)).all()


def test_jacobians_closed_forms_written_out(rng):
    # the SO(3) left Jacobian of Barfoot (ch. 7) literally in numpy, at random (not tiny) angles
    for w in rng.uniform(-2, 2, (20, 3)):
        t = np.linalg.norm(w)
        W = so3_lie.hat(w)
        Jl = np.eye(3) + (1 - np.cos(t)) / t**2 * W + (t - np.sin(t)) / t**3 * W @ W
        np.testing.assert_allclose(so3_lie.jac_left(w), Jl, atol=1e-14)
        np.testing.assert_allclose(so3_lie.jac_right(w), Jl.T, atol=1e-14)


def test_against_pytransform3d_and_scipy(rng):
    import pytransform3d.rotations as pr
    import scipy.spatial.transform as sp

    w = G.sample(rng, (50,))
    for x in w:
        np.testing.assert_allclose(so3_lie.jac_left(x), pr.left_jacobian_SO3(x), atol=1e-14)
        np.testing.assert_allclose(so3_lie.jac_left_inv(x), pr.left_jacobian_SO3_inv(x), atol=1e-13)
    assert rel(so3_lie.exp(w), sp.Rotation.from_rotvec(w).as_matrix(), 2).max() <= 2e-15
    np.testing.assert_allclose(
        so3_lie.log(so3_lie.exp(w)), sp.Rotation.from_rotvec(w).as_rotvec(), atol=1e-14
    )


def test_hat_is_the_cross_product(rng):
    w, p = rng.standard_normal((2, 30, 3))
    np.testing.assert_allclose(
        np.einsum("...ij,...j->...i", so3_lie.hat(w), p), np.cross(w, p), atol=1e-15
    )
    R = so3_lie.exp(w)
    np.testing.assert_array_equal(so3_lie.adjoint(R), R)
