"""The group-level Lie calculus against the peers, conventions converted explicitly: scipy
(RigidTransform exp coords, Rotation.mean), pytransform3d (exponential coordinates, ScLERP,
uncertainty), spatialmath (Twist3, SE3.log, SE3.Ad). Twists: posekit, scipy and pytransform3d
order (ω, v); spatialmath (v, ω)."""

import numpy as np
import pytransform3d.transformations as pt
import pytransform3d.uncertainty as pu
import spatialmath as sm
from scipy.spatial.transform import RigidTransform, Rotation

from lie_groups import BY_NAME
from posekit import SE3, SO3

VW = [3, 4, 5, 0, 1, 2]  # (ω, v) <-> (v, ω): the same permutation both ways


def tangent(cls, rng, shape):
    return BY_NAME[cls.__name__].sample(rng, shape)


def test_se3_exp_log_match_scipy_exp_coords(rng):
    xi = tangent(SE3, rng, (200,))
    X = SE3.exp(xi)
    np.testing.assert_allclose(X.as_matrix(), RigidTransform.from_exp_coords(xi).as_matrix(),
                               atol=1e-14)  # fmt: skip
    T = RigidTransform.from_matrix(X.as_matrix())
    np.testing.assert_allclose(X.log(), T.as_exp_coords(), atol=1e-13)


def test_so3_exp_log_and_mean_match_scipy(rng):
    w = tangent(SO3, rng, (200,))
    R = SO3.exp(w)
    np.testing.assert_allclose(R.as_matrix(), Rotation.from_rotvec(w).as_matrix(), atol=1e-15)
    np.testing.assert_allclose(R.log(), Rotation.from_matrix(R.as_matrix()).as_rotvec(),
                               atol=1e-14)  # fmt: skip
    # a tight cluster: the geodesic and the chordal (scipy) means agree to second order
    near = SO3.exp(w[0]) @ SO3.exp(0.01 * rng.standard_normal((50, 3)))
    g = near.geodesic_mean()
    chordal = Rotation.from_matrix(near.as_matrix()).mean().as_matrix()
    np.testing.assert_allclose(g.mean.as_matrix(), chordal, atol=1e-6)


def test_se3_exp_log_match_pytransform3d(rng):
    for xi in tangent(SE3, rng, (20,)):
        X = SE3.exp(xi)
        np.testing.assert_allclose(X.as_matrix(), pt.transform_from_exponential_coordinates(xi),
                                   atol=1e-14)  # fmt: skip
        np.testing.assert_allclose(X.log(), pt.exponential_coordinates_from_transform(
            X.as_matrix()), atol=1e-12)  # fmt: skip
        np.testing.assert_allclose(X.adjoint(), pt.adjoint_from_transform(X.as_matrix()),
                                   atol=1e-15)  # fmt: skip
        np.testing.assert_allclose(SE3.jac_left(xi), pt.left_jacobian_SE3(xi), atol=1e-12)


def test_se3_twist_log_and_adjoint_match_spatialmath(rng):
    P = np.eye(6)[VW]  # (ω, v) -> (v, ω)
    for xi in tangent(SE3, rng, (20,)):
        X = SE3.exp(xi)
        S = sm.SE3(X.as_matrix(), check=False)
        np.testing.assert_allclose(sm.Twist3(xi[VW]).exp().A, X.as_matrix(), atol=1e-13)
        np.testing.assert_allclose(S.log(twist=True), X.log()[VW], atol=1e-12)
        np.testing.assert_allclose(S.Ad(), P @ X.adjoint() @ P.T, atol=1e-14)


def test_screw_interpolation_is_pytransform3d_sclerp_and_rotation_is_slerp(rng):
    X0, X1 = SE3.random(rng=rng), SE3.random(rng=rng)
    t = np.linspace(0, 1, 11)
    S = X0.interpolate(X1, t, method="screw")
    want = [pt.transform_sclerp(X0.as_matrix(), X1.as_matrix(), ti) for ti in t]
    np.testing.assert_allclose(S.as_matrix(), np.array(want), atol=1e-12)
    dq0, dq1 = (pt.dual_quaternion_from_transform(X.as_matrix()) for X in (X0, X1))
    for ti, Si in zip(t, S, strict=True):  # the dual-quaternion ScLERP: the same motion
        dq = pt.dual_quaternion_sclerp(dq0, dq1, ti)
        np.testing.assert_allclose(Si.as_matrix(), pt.transform_from_dual_quaternion(dq),
                                   atol=1e-12)  # fmt: skip
    D = X0.interpolate(X1, t, method="decoupled")  # same rotations, different (straight) path
    np.testing.assert_allclose(S.rotation.as_matrix(), D.rotation.as_matrix(), atol=1e-14)
    assert S[0].allclose(X0, atol=1e-15) and S[-1].allclose(X1, atol=1e-14)
    # one constant twist in the body frame: successive steps are all the same
    steps = S[:-1].inv() @ S[1:]
    np.testing.assert_allclose(steps.log(), np.broadcast_to(steps[0].log(), (10, 6)), atol=1e-13)


def _monte_carlo(X1, S1, X2, S2, rng, n):
    e1 = rng.multivariate_normal(np.zeros(6), S1, n)
    e2 = rng.multivariate_normal(np.zeros(6), S2, n)
    X = SE3.exp(e1) @ X1 @ SE3.exp(e2) @ X2
    e = (X @ (X1 @ X2).inv()).log()  # left perturbation of the samples around the mean
    return e.T @ e / n


def test_uncertain_composition_matches_pytransform3d_and_monte_carlo(rng):
    X_AB, X_BC = SE3.exp([0.3, -0.5, 0.2, 1.0, 0.5, -0.3]), SE3.exp([-0.2, 0.4, 0.9, 0.2, -1, 2])
    L1, L2 = 0.1 * rng.standard_normal((6, 6)), 0.1 * rng.standard_normal((6, 6))
    S_AB, S_BC = L1 @ L1.T, L2 @ L2.T
    X_AC, S2 = X_AB.compose_uncertain(S_AB, X_BC, S_BC)
    _, S1 = X_AB.compose_uncertain(S_AB, X_BC, S_BC, second_order=False)
    # pytransform3d: concat(A2B, B2C) = B2C · A2B; posekit's left factor X_AB is its "B2C"
    M, S_pt = pu.concat_globally_uncertain_transforms(X_BC.as_matrix(), S_BC, X_AB.as_matrix(),
                                                      S_AB)  # fmt: skip
    np.testing.assert_allclose(X_AC.as_matrix(), M, atol=1e-15)
    np.testing.assert_allclose(S2, S_pt, rtol=1e-12, atol=1e-15)
    Ad = X_AB.adjoint()
    np.testing.assert_allclose(S1, S_AB + Ad @ S_BC @ Ad.T, atol=1e-15)
    # Monte Carlo: the second-order covariance is closer to the sampled one than the first
    S_mc = _monte_carlo(X_AB, S_AB, X_BC, S_BC, np.random.default_rng(7), 200_000)
    e1, e2 = (np.linalg.norm(S - S_mc) / np.linalg.norm(S_mc) for S in (S1, S2))
    assert e2 < e1 and e2 < 0.02, (e1, e2)


def test_uncertain_inversion_matches_pytransform3d_and_is_exact(rng):
    X = SE3.exp([0.3, -0.5, 0.2, 1.0, 0.5, -0.3], frames=("A", "B"))
    L = 0.1 * rng.standard_normal((6, 6))
    S = L @ L.T
    Xi, Si = X.inv_uncertain(S)
    assert Xi.frames == ("B", "A")
    M, S_pt = pu.invert_uncertain_transform(X.as_matrix(), S)
    np.testing.assert_allclose(Xi.as_matrix(), M, atol=1e-15)
    np.testing.assert_allclose(Si, S_pt, rtol=1e-12, atol=1e-15)
    # exact for left perturbations: (exp(ε) X)⁻¹ = exp(−Ad(X⁻¹) ε) X⁻¹ sample by sample
    eps = rng.multivariate_normal(np.zeros(6), S, 5)
    got = (SE3.exp(eps) @ X.with_frames(None)).inv() @ Xi.inv().with_frames(None)
    np.testing.assert_allclose(got.log(), -(Xi.adjoint() @ eps.T).T, atol=1e-13)
    X2, S2 = Xi.inv_uncertain(Si)  # and back
    assert X2.allclose(X, atol=1e-15)
    np.testing.assert_allclose(S2, S, atol=1e-15)


def test_geodesic_means_match_pytransform3d_frechet_mean(rng):
    """pytransform3d's Fréchet mean with its own (SE3) and scipy's (SO3) exp/log, differences
    ``log(M⁻¹ Xᵢ)`` on the right as posekit's, run to convergence from the same start."""
    import pytransform3d.trajectories as ptt

    def one_to_many(a, B):
        return a @ B

    def one_to_one(a, b):
        return a @ b

    R = SO3.exp([0.2, 0.1, -0.3]) @ SO3.exp(0.4 * rng.standard_normal((30, 3)))
    M, _ = pu.frechet_mean(R.as_matrix(), R.mean().as_matrix(),
                           lambda v: Rotation.from_rotvec(v).as_matrix(),
                           lambda m: Rotation.from_matrix(m).as_rotvec(),
                           lambda m: m.T, one_to_one, one_to_many, n_iter=60)  # fmt: skip
    np.testing.assert_allclose(R.geodesic_mean().mean.as_matrix(), M, atol=1e-13)
    X = SE3.exp([0.2, 0.1, -0.3, 1, 2, 3]) @ SE3.exp(0.4 * rng.standard_normal((30, 6)))
    M, _ = pu.frechet_mean(X.as_matrix(), X[0].as_matrix(),
                           ptt.transforms_from_exponential_coordinates,
                           ptt.exponential_coordinates_from_transforms,
                           np.linalg.inv, one_to_one, one_to_many, n_iter=60)  # fmt: skip
    np.testing.assert_allclose(X.geodesic_mean().mean.as_matrix(), M, atol=1e-12)
