"""The group-level Lie calculus (issue #11) over SO2, SE2, SO3, SE3 × batch shapes: exp/log,
hat/vee, Ad ξ = vee(X hat(ξ) X⁻¹), the Jacobians of exp, ⊕ and ⊖ against central finite
differences, round trips, one element = the matching batch row, labels, bad input."""

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given
from hypothesis import strategies as st

from lie_groups import BY_NAME, rel
from posekit import SE2, SE3, SO2, SO3, FrameError, InputError, Twist

CLASSES = [SO2, SE2, SO3, SE3]
IDS = [c.__name__ for c in CLASSES]
SHAPES = [(), (5,), (2, 3)]


def tangent(cls, rng, shape, max_angle=0.999 * np.pi):
    return BY_NAME[cls.__name__].sample(rng, shape, max_angle)


def expm(cls, xi):
    """The reference exp: scipy's matrix exponential of hat(ξ), element by element."""
    H = cls.hat(xi).reshape(-1, cls._n, cls._n)
    return np.stack([scipy.linalg.expm(h) for h in H]).reshape(cls.hat(xi).shape)


def fd(f, x0, k, h=1e-6):
    """Central differences of the tangent-valued ``f`` at ``x0`` along the k unit vectors."""
    return np.stack([(f(e) - f(-e)) / (2 * h) for e in np.eye(k) * h], axis=-1)


@pytest.mark.parametrize("shape", SHAPES, ids=str)
@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_exp_is_the_matrix_exponential_and_log_inverts_it(cls, shape, rng):
    xi = tangent(cls, rng, shape)
    X = cls.exp(xi)
    assert type(X) is cls and X.shape == shape
    np.testing.assert_allclose(X.as_matrix(), expm(cls, xi), atol=1e-13)
    np.testing.assert_allclose(X.log(), xi, atol=1e-13)
    assert np.all(rel(X.log(), xi) < 1e-14)
    Y = cls.exp(X.log())
    assert np.all(rel(Y.as_matrix(), X.as_matrix(), axes=2) <= 1e-15)
    np.testing.assert_array_equal(cls.vee(cls.hat(xi)), xi)
    if shape:  # one element = the matching batch row
        i = (0,) * len(shape)
        assert rel(cls.exp(xi[i]).as_matrix(), X.as_matrix()[i], axes=2) <= 1e-15
        assert rel(X[i].log(), X.log()[i]) <= 1e-15  # the one-element path: a few ulp


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_exp_log_at_0_tiny_and_pi(cls, rng):
    g = BY_NAME[cls.__name__]
    for theta in (0.0, 1e-300, 1e-12, 1e-6, np.pi - 1e-9):
        xi = g.with_angle(rng, 50, theta)
        X = cls.exp(xi)
        assert np.all(rel(X.log(), xi) <= 2e-15), theta
    for sign in (1.0, -1.0):  # at π both representatives give a valid log that round-trips
        xi = sign * g.with_angle(rng, 50, np.pi)
        X = cls.exp(xi)
        Y = cls.exp(X.log())
        np.testing.assert_allclose(Y.as_matrix(), X.as_matrix(), atol=2e-15)
        w = X.log()[..., g.rot]
        np.testing.assert_allclose(np.linalg.norm(w, axis=-1), np.pi, rtol=1e-15)


@pytest.mark.parametrize("shape", SHAPES, ids=str)
@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_adjoint_moves_the_algebra(cls, shape, rng):
    X = cls.exp(tangent(cls, rng, shape))
    xi = tangent(cls, rng, shape)
    M = X.as_matrix()
    want = cls.vee(M @ cls.hat(xi) @ np.linalg.inv(M))
    np.testing.assert_allclose(X.adjoint(xi), want, atol=1e-13)
    np.testing.assert_allclose(np.einsum("...ij,...j->...i", X.adjoint(), xi), want, atol=1e-13)
    # Ad(exp ξ) = J_l(ξ) J_r(ξ)⁻¹, Ad of a product = product of Ads, Ad(X⁻¹) = Ad(X)⁻¹
    Y = cls.exp(xi)
    np.testing.assert_allclose(Y.adjoint(), cls.jac_left(xi) @ cls.jac_right_inv(xi), atol=1e-12)
    np.testing.assert_allclose((X @ Y).adjoint(), X.adjoint() @ Y.adjoint(), atol=1e-12)
    np.testing.assert_allclose(X.inv().adjoint() @ X.adjoint(), np.broadcast_to(
        np.eye(cls._dof), shape + (cls._dof,) * 2), atol=1e-12)  # fmt: skip


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_jacobians_of_exp_against_finite_differences(cls, rng):
    for xi in tangent(cls, rng, (6,), max_angle=3.0):
        E = cls.exp(xi)
        Jr = fd(lambda d, xi=xi, E=E: E.inv().__matmul__(cls.exp(xi + d)).log(), xi, cls._dof)
        Jl = fd(lambda d, xi=xi, E=E: (cls.exp(xi + d) @ E.inv()).log(), xi, cls._dof)
        assert rel(cls.jac_right(xi), Jr, axes=2) < 1e-7
        assert rel(cls.jac_left(xi), Jl, axes=2) < 1e-7
        eye = np.eye(cls._dof)
        np.testing.assert_allclose(cls.jac_right(xi) @ cls.jac_right_inv(xi), eye, atol=1e-13)
        np.testing.assert_allclose(cls.jac_left(xi) @ cls.jac_left_inv(xi), eye, atol=1e-13)
        np.testing.assert_allclose(cls.jac_left(xi), cls.jac_right(-xi), atol=1e-15)


def _fd_plus(X, d, side):
    """Finite-difference Jacobians of ``X ⊕ d`` w.r.t. X and d (right perturbations, manif)."""
    k = type(X)._dof
    Y = X.plus(d, side)
    J_X = fd(lambda e: X.plus(e).plus(d, side).minus(Y), d, k)
    J_d = fd(lambda e: X.plus(d + e, side).minus(Y), d, k)
    return J_X, J_d


def _fd_minus(Y, X, side, at):
    """Finite-difference Jacobians of ``Y ⊖ X`` w.r.t. Y and X (right perturbations)."""
    k = type(X)._dof
    return fd(lambda e: Y.plus(e).minus(X, side), at, k), fd(
        lambda e: Y.minus(X.plus(e), side), at, k
    )


@pytest.mark.parametrize("side", ["right", "left"])
@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_plus_minus_and_their_jacobians(cls, side, rng):
    for _ in range(4):
        X = cls.exp(tangent(cls, rng, ()))
        d = tangent(cls, rng, (), max_angle=2.5)
        Y, J_X, J_d = X.plus(d, side, jacobians=True)
        assert Y.allclose(X @ cls.exp(d) if side == "right" else cls.exp(d) @ X, atol=1e-15)
        want_X, want_d = _fd_plus(X, d, side)
        assert rel(J_X, want_X, axes=2) < 1e-7 and rel(J_d, want_d, axes=2) < 1e-7
        # ⊖ inverts ⊕ (|rotation of d| < π) and its Jacobians match finite differences
        tau, K_Y, K_X = Y.minus(X, side, jacobians=True)
        np.testing.assert_allclose(tau, d, atol=1e-13)
        assert X.plus(Y.minus(X, side), side).allclose(Y, atol=1e-14)
        want_Y, want_X = _fd_minus(Y, X, side, d)
        assert rel(K_Y, want_Y, axes=2) < 1e-7 and rel(K_X, want_X, axes=2) < 1e-7


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_plus_minus_batched_equal_rows_and_broadcast(cls, rng):
    X = cls.exp(tangent(cls, rng, (4, 3)))
    d = tangent(cls, rng, (3,))
    Y, J_X, J_d = X.plus(d, jacobians=True)
    assert Y.shape == (4, 3) and J_X.shape == J_d.shape == (4, 3, cls._dof, cls._dof)
    y, j_x, j_d = X[2, 1].plus(d[1], jacobians=True)
    np.testing.assert_allclose(y.as_matrix(), Y[2, 1].as_matrix(), atol=1e-15)
    np.testing.assert_allclose(j_x, J_X[2, 1], atol=1e-15)
    np.testing.assert_allclose(j_d, J_d[2, 1], atol=1e-15)
    tau, J1, J2 = Y.minus(X[0], "left", jacobians=True)
    assert tau.shape == (4, 3, cls._dof) and J1.shape == J2.shape == (4, 3, cls._dof, cls._dof)


@given(seed=st.integers(0, 2**32 - 1), which=st.sampled_from(CLASSES))
def test_group_axioms_through_exp(seed, which):
    rng = np.random.default_rng(seed)
    a, b, c = (which.exp(tangent(which, rng, (3,))) for _ in range(3))
    assert ((a @ b) @ c).allclose(a @ (b @ c), atol=1e-13)
    assert (a @ a.inv()).allclose(which.identity(3), atol=1e-14)
    np.testing.assert_allclose(a.inv().log(), -a.log(), atol=1e-12)
    xi = tangent(which, rng, (3,))
    s = rng.uniform(-1, 1)  # one-parameter subgroup: exp(sξ) exp(tξ) = exp((s + t)ξ)
    assert (which.exp(s * xi) @ which.exp(0.5 * xi)).allclose(which.exp((s + 0.5) * xi), 1e-13)


def test_so2_takes_an_angle_and_vectors_of_one():
    np.testing.assert_allclose(SO2.exp(0.3).as_matrix(), SO2.from_angle(0.3).as_matrix())
    assert SO2.exp([[0.1], [0.2]]).shape == (2,)
    np.testing.assert_allclose(SO2(0.4).log(), [0.4])
    with pytest.raises(InputError, match=r"\(\.\.\., 1\)"):
        SO2.exp([0.1, 0.2])


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_bad_input_nan_and_no_mutation(cls, rng):
    xi = tangent(cls, rng, (4,))
    keep = xi.copy()
    cls.exp(xi).plus(xi, jacobians=True)
    cls.jac_right_inv(xi)
    np.testing.assert_array_equal(xi, keep)
    with pytest.raises(InputError, match=f"shape \\(\\.\\.\\., {cls._dof}\\)"):
        cls.exp(np.zeros((2, cls._dof + 1)))
    with pytest.raises(InputError, match="side"):
        cls.identity().plus(np.zeros(cls._dof), side="up")
    with pytest.raises(InputError, match="broadcast"):
        cls.identity(4).plus(np.zeros((3, cls._dof)))
    with pytest.raises(TypeError):
        cls.exp(["a"] * cls._dof)
    bad = xi.copy()
    bad[1, 0] = np.nan
    X = cls.exp(bad)
    assert np.isnan(X.as_matrix()[1]).all() and np.isfinite(X.as_matrix()[[0, 2, 3]]).all()
    assert np.isnan(X.log()[1]).all() and np.isnan(cls.jac_left(bad)[1]).all()
    assert np.isnan(X.adjoint()[1]).all()


def test_twists_move_between_frames_with_labels_checked(rng):
    X_AB = SE3.exp(tangent(SE3, rng, ()), frames=("A", "B"))
    xi_B = tangent(SE3, rng, ())
    V_A = X_AB.adjoint(Twist(xi_B, "B"))
    assert isinstance(V_A, Twist) and V_A.frame == "A"
    np.testing.assert_allclose(V_A.xi, X_AB.adjoint() @ xi_B, atol=1e-15)
    assert X_AB.inv().adjoint(V_A) == Twist(xi_B, "B")
    with pytest.raises(FrameError, match="'A'"):
        X_AB.adjoint(Twist(xi_B, "A"))
    # the same velocity of the body, two ways: the body twist moved to A equals the spatial one
    # read off Ẋ X⁻¹ (X(t) = X_AB exp(t ξ_B), so Ẋ X⁻¹ = X hat(ξ_B) X⁻¹ at t = 0)
    h = 1e-6
    dX = (X_AB.plus(h * xi_B).as_matrix() - X_AB.plus(-h * xi_B).as_matrix()) / (2 * h)
    np.testing.assert_allclose(SE3.vee(dX @ X_AB.inv().as_matrix()), V_A.xi, atol=1e-8)
    # ⊕ with a labelled twist: right = body frame, left = reference frame
    assert X_AB.plus(Twist(xi_B, "B")).frames == ("A", "B")
    X_AB.plus(Twist(xi_B, "A"), side="left")
    with pytest.raises(FrameError):
        X_AB.plus(Twist(xi_B, "A"))
    with pytest.raises(FrameError):
        X_AB.minus(SE3.identity(frames=("C", "B")))  # another reference frame


def test_gauss_newton_pose_fit_with_plus_minus_jacobians(rng):
    """Fit X to noisy measurements Zᵢ of it: minimise Σ |Zᵢ ⊖ X|² by Gauss–Newton with the
    Jacobians of ⊖ and the update X ← X ⊕ δ."""
    X_true = SE3.exp([0.4, -1.0, 2.5, 1.0, -2.0, 0.5])
    Z = X_true.plus(0.05 * rng.standard_normal((30, 6)))
    X = SE3.identity()
    for _ in range(30):
        r, _, J = Z.minus(X, jacobians=True)  # r (30, 6), J = d r / d X (30, 6, 6)
        H = np.einsum("nki,nkj->ij", J, J)
        g = np.einsum("nki,nk->i", J, r)
        delta = -np.linalg.solve(H, g)
        X = X.plus(delta)
        if np.linalg.norm(delta) < 1e-13:
            break
    assert np.linalg.norm(delta) < 1e-12
    r, _, J = Z.minus(X, jacobians=True)  # optimality: the gradient Σ Jᵢᵀ rᵢ vanishes
    np.testing.assert_allclose(np.einsum("nki,nk->i", J, r), 0.0, atol=1e-12)
    cost = np.sum(r**2)
    for e in 1e-4 * rng.standard_normal((20, 6)):  # and every nearby pose costs more
        assert np.sum(Z.minus(X.plus(e)) ** 2) > cost
    # near the Karcher mean (Σ rᵢ = 0 rather than Σ Jᵢᵀ rᵢ = 0: for SE3 the two differ at
    # second order in the noise, σ² = 2.5e-3, measured 5e-4 here)
    assert X.allclose(Z.geodesic_mean().mean, atol=2.5e-3)
    assert X.allclose(X_true, atol=0.05)
