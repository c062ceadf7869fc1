"""SE(3) Lie kernels, (ω, v) twists: curated rotation angles (0 … π, both representatives at π),
the 6×6 Jacobians against 50-digit series, and the peers -- scipy's RigidTransform exponential
coordinates, pytransform3d's exponential coordinates and Jacobians, spatialmath's Twist3 / log /
Ad -- with their conventions converted explicitly."""

import numpy as np
import pytest

from lie_groups import BY_NAME, assert_round_trip, rel
from lie_mp import expm, jacobians
from posekit.ops import se3, se3_lie, so3_lie

G = BY_NAME["SE3"]
ANGLES = [0.0, 1e-300, 1e-12, 1e-6, np.pi - 1e-9, np.pi]
BRANCHES = [0.999e-3, 1.001e-3, 0.999, 1.001]  # either side of the kernels' series thresholds
VW = [3, 4, 5, 0, 1, 2]  # (ω, v) <-> (v, ω): the same permutation both ways


@pytest.mark.parametrize("theta", ANGLES + BRANCHES)
def test_round_trips_at_curated_angles(theta, rng):
    xi = G.with_angle(rng, 300, theta)
    X = se3_lie.exp(xi)
    back = se3_lie.log(X)
    assert_round_trip(rel(se3_lie.exp(back), X, 2))  # exp(log X) = X, every X
    assert np.isfinite(back).all()
    if theta == np.pi:  # log picks one of ±ω; the other representative maps to the same X
        w, wb = xi[:, :3], back[:, :3]
        same = np.sum(w * wb, axis=-1) > 0
        assert rel(np.where(same[:, None], wb, -wb), w).max() <= 1e-15
        assert rel(back[same], xi[same]).max() <= 1e-15
        flipped = np.concatenate([-w, xi[:, 3:]], axis=-1)  # (−ω, v): another twist, same R
        Xf = se3_lie.exp(flipped)
        assert_round_trip(rel(se3_lie.exp(se3_lie.log(Xf)), Xf, 2))
    else:
        assert rel(back, xi).max() <= 1e-15
    for one, X1 in zip(
        xi[:5], X[:5], strict=True
    ):  # one element (Python floats) agrees with the batch
        assert rel(se3_lie.exp(one), X1, 2) <= 2e-15  # other formulas: equal up to rounding
        assert rel(se3_lie.exp(se3_lie.log(X1)), X1, 2) <= 2e-15


def test_log_of_a_pure_translation_and_of_the_identity():
    X = se3.translation(np.array([1.0, -2.0, 3.0]))
    np.testing.assert_array_equal(se3_lie.log(X), [0, 0, 0, 1, -2, 3])
    np.testing.assert_array_equal(se3_lie.log(X[None]), [[0, 0, 0, 1, -2, 3]])
    np.testing.assert_array_equal(se3_lie.exp(np.zeros(6)), np.eye(4))
    np.testing.assert_array_equal(
        se3_lie.exp(np.zeros((2, 6))), np.broadcast_to(np.eye(4), (2, 4, 4))
    )


def test_exp_written_out(rng):
    # the SE(3) exponential of Barfoot (ch. 7) and Modern Robotics (ch. 3) literally: t = J_l(ω) v
    for xi in G.sample(rng, (20,)):
        X = se3_lie.exp(xi)
        np.testing.assert_allclose(X[:3, :3], so3_lie.exp(xi[:3]), atol=1e-15)
        np.testing.assert_allclose(X[:3, 3], so3_lie.jac_left(xi[:3]) @ xi[3:], atol=1e-14)


@pytest.mark.parametrize(
    "theta", [1e-300, 1e-12, 1e-6, 1e-3, 0.3, 0.999, 1.001, 2.0, np.pi - 1e-3, np.pi - 1e-9, np.pi]
)
def test_jacobians_against_50_digit_series(theta, rng):
    for xi in G.with_angle(rng, 3, theta):
        ref = jacobians(G.ad(xi))  # ad(ω, v) = [[hat ω, 0], [hat v, hat ω]]
        for name, J in ref.items():
            err = rel(getattr(se3_lie, name)(xi), J, 2)
            assert err <= 1e-14, (name, xi, err)
        assert rel(se3_lie.exp(xi), expm(se3_lie.hat(xi)), 2) <= 1e-15


def test_algebra_adjoint_block_structure(rng):
    xi = G.sample(rng, ())
    ad = G.ad(xi)
    np.testing.assert_array_equal(ad[:3, :3], so3_lie.hat(xi[:3]))
    np.testing.assert_array_equal(ad[3:, 3:], so3_lie.hat(xi[:3]))
    np.testing.assert_array_equal(ad[3:, :3], so3_lie.hat(xi[3:]))
    np.testing.assert_array_equal(ad[:3, 3:], 0.0)


def test_against_scipy_exponential_coordinates(rng):
    import scipy.spatial.transform as sp

    xi = G.sample(rng, (500,))
    # scipy >= 1.16: exp_coords are (rotation vector, translation part) = posekit's (ω, v)
    T = sp.RigidTransform.from_exp_coords(xi)
    assert rel(se3_lie.exp(xi), T.as_matrix(), 2).max() < 1e-14
    X = se3_lie.exp(xi)
    assert rel(se3_lie.log(X), sp.RigidTransform.from_matrix(X).as_exp_coords()).max() < 1e-14


def test_against_pytransform3d(rng):
    import pytransform3d.trajectories as ptt
    import pytransform3d.transformations as pt

    xi = G.sample(rng, (200,))
    X = se3_lie.exp(xi)
    # pytransform3d's exponential coordinates S θ = (ω θ, v θ): the same order as posekit
    assert rel(X, ptt.transforms_from_exponential_coordinates(xi), 2).max() < 1e-14
    assert rel(se3_lie.log(X), ptt.exponential_coordinates_from_transforms(X)).max() < 1e-13
    for x, Xi in zip(xi[:20], X[:20], strict=True):
        assert rel(se3_lie.exp(x), pt.transform_from_exponential_coordinates(x), 2) < 1e-14
        assert rel(se3_lie.log(Xi), pt.exponential_coordinates_from_transform(Xi)) < 1e-13
        assert rel(se3_lie.jac_left(x), pt.left_jacobian_SE3(x), 2) < 1e-13
        assert rel(se3_lie.jac_left_inv(x), pt.left_jacobian_SE3_inv(x), 2) < 1e-13
        assert rel(se3_lie.adjoint(Xi), pt.adjoint_from_transform(Xi), 2) < 1e-15


def test_against_spatialmath(rng):
    import spatialmath as sm

    for x in G.sample(rng, (20,)):
        X = se3_lie.exp(x)
        # spatialmath twists are (v, ω), its adjoint [[R, hat(t) R], [0, R]] in that order
        assert rel(X, sm.Twist3(x[VW]).exp().A, 2) < 1e-14
        assert rel(se3_lie.log(X), sm.SE3(X, check=False).log(twist=True)[VW]) < 1e-13
        Ad_sm = sm.SE3(X, check=False).Ad()
        assert rel(se3_lie.adjoint(X), Ad_sm[np.ix_(VW, VW)], 2) < 1e-15


def test_overflowing_rotation_vector_gives_a_whole_nan_element():
    # |ω| = 1e200: θ² overflows; R alone would be computable, t is not -- never half a transform
    xi = np.array([1e200, 0.0, 0.0, 1.0, 2.0, 3.0])
    assert np.isnan(se3_lie.exp(xi)).all()
    batch = se3_lie.exp(np.stack([xi, np.zeros(6)]))
    assert np.isnan(batch[0]).all()
    np.testing.assert_array_equal(batch[1], np.eye(4))
