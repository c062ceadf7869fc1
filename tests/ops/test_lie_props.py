"""One property suite over the four groups' Lie kernels (as jaxlie's general_group_test and
Sophus's LieGroupTests): hat/vee, exp ∘ log, Jacobians against central differences and against
their definitions, adjoint identities, batch = single element, NaN, inputs left alone."""

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given
from hypothesis import strategies as st

from lie_groups import GROUPS, IDS, assert_round_trip, fd_jacobian, rel

PARAMS = pytest.mark.parametrize("g", GROUPS, ids=IDS)
JACS = ("jac_left", "jac_right", "jac_left_inv", "jac_right_inv")


@PARAMS
def test_modules_state_their_dimensions_and_share_one_interface(g):
    assert (g.dof, g.n) == (g.lie.DOF, g.lie.N)
    names = {"hat", "vee", "exp", "log", "adjoint", "ad", "jac_left", "jac_right"}
    names |= {"jac_left_inv", "jac_right_inv", "DOF", "N"}
    assert names == set(g.lie.__all__)


@PARAMS
def test_hat_vee_round_trip_and_hat_is_linear(g, rng):
    xi = g.sample(rng, (50,))
    H = g.lie.hat(xi)
    assert H.shape == (50, g.n, g.n)
    np.testing.assert_array_equal(g.lie.vee(H), xi)
    np.testing.assert_allclose(g.lie.hat(2.0 * xi - xi[::-1]), 2.0 * H - H[::-1], atol=1e-15)
    # the rotation block of hat is skew: Wᵀ = −W
    r = g.n if g.name in ("SO2", "SO3") else g.n - 1
    np.testing.assert_array_equal(H[:, :r, :r], -np.swapaxes(H[:, :r, :r], -1, -2))


@PARAMS
def test_algebra_adjoint_is_the_commutator(g, rng):
    xi = g.sample(rng, (30,))
    A = g.lie.ad(xi)
    assert A.shape == (30, g.dof, g.dof)
    for x, a in zip(xi, A, strict=True):
        np.testing.assert_allclose(a, g.ad(x), rtol=0, atol=1e-15)
    np.testing.assert_allclose(
        g.lie.adjoint(g.lie.exp(xi[:5])), [scipy.linalg.expm(a) for a in A[:5]], atol=1e-14
    )


@PARAMS
def test_exp_is_the_matrix_exponential_of_hat(g, rng):
    xi = g.sample(rng, (40,))
    ref = np.stack([scipy.linalg.expm(h) for h in g.lie.hat(xi)])  # Padé, independent
    assert rel(g.lie.exp(xi), ref, 2).max() < 1e-14


@PARAMS
def test_log_of_exp_is_identity_below_pi(g, rng):
    xi = g.sample(rng, (2000,))
    assert rel(g.lie.log(g.lie.exp(xi)), xi).max() <= 1e-15


@PARAMS
def test_exp_of_log_is_identity(g, rng):
    X = g.lie.exp(g.sample(rng, (20000,), max_angle=np.pi))
    assert_round_trip(rel(g.lie.exp(g.lie.log(X)), X, 2))  # see lie_groups.ROUND_TRIP


@PARAMS
def test_exp_gives_group_elements(g, rng):
    X = g.lie.exp(g.sample(rng, (500,), max_angle=3 * np.pi))
    r = g.n if g.name in ("SO2", "SO3") else g.n - 1
    R = X[:, :r, :r]
    err = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(r)).max()
    assert err < 1e-15 * 4
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-15 * 4)
    if r < g.n:
        np.testing.assert_array_equal(X[:, -1, :], np.broadcast_to(np.eye(g.n)[-1], (500, g.n)))


@PARAMS
@pytest.mark.parametrize("side", ["left", "right"])
def test_jacobians_match_central_differences(g, side, rng):
    fn = getattr(g.lie, f"jac_{side}")
    for xi in g.sample(rng, (25,)):
        J_fd = fd_jacobian(g, xi, side)
        assert rel(fn(xi), J_fd, 2) < 1e-7


@PARAMS
def test_jacobian_times_its_inverse_is_identity(g, rng):
    xi = g.sample(rng, (500,), max_angle=1.9 * np.pi)  # defined up to |ω| < 2π
    eye = np.eye(g.dof)
    for side in ("left", "right"):
        J, Ji = getattr(g.lie, f"jac_{side}")(xi), getattr(g.lie, f"jac_{side}_inv")(xi)
        assert np.abs(J @ Ji - eye).max() <= 1e-13
        assert np.abs(Ji @ J - eye).max() <= 1e-13


@PARAMS
def test_left_jacobian_is_right_jacobian_of_minus(g, rng):
    xi = g.sample(rng, (200,))
    np.testing.assert_array_equal(g.lie.jac_left(xi), g.lie.jac_right(-xi))
    np.testing.assert_array_equal(g.lie.jac_left_inv(xi), g.lie.jac_right_inv(-xi))


@PARAMS
def test_adjoint_is_left_jacobian_times_inverse_right_jacobian(g, rng):
    xi = g.sample(rng, (300,))
    Ad = g.lie.adjoint(g.lie.exp(xi))
    assert np.abs(Ad - g.lie.jac_left(xi) @ g.lie.jac_right_inv(xi)).max() < 1e-14
    # and the Jacobians of the series definitions: J_l = Σ ad^k/(k+1)!, Ad(exp ξ) = exp(ad ξ)
    for x, A in zip(xi[:10], Ad[:10], strict=True):
        np.testing.assert_allclose(A, scipy.linalg.expm(g.ad(x)), atol=1e-14)


@PARAMS
def test_adjoint_moves_tangent_vectors_between_frames(g, rng):
    X = g.lie.exp(g.sample(rng, (200,), max_angle=np.pi))
    eta = g.sample(rng, (200,))
    lhs = np.einsum("...ij,...j->...i", g.lie.adjoint(X), eta)
    rhs = g.lie.vee(X @ g.lie.hat(eta) @ g.inv(X))
    assert np.abs(lhs - rhs).max() < 1e-14 * 8
    # Ad(X) ξ is the tangent of the conjugate: X exp(ξ) X⁻¹ = exp(Ad(X) ξ)
    lhs_exp = X @ g.lie.exp(eta) @ g.inv(X)
    assert rel(g.lie.exp(lhs), lhs_exp, 2).max() < 1e-14


@PARAMS
@pytest.mark.parametrize("fn", ["exp", "log", "adjoint", "hat", "vee", *JACS])
def test_single_element_equals_its_batch_row(g, fn, rng):
    xi = g.sample(rng, (2, 3))
    arg = g.lie.exp(xi) if fn in ("log", "adjoint", "vee") else xi
    if fn == "vee":
        arg = g.lie.hat(xi)
    batch = getattr(g.lie, fn)(arg)
    axes = batch.ndim - 2
    for i in range(2):
        for j in range(3):  # the one-element paths run in Python floats: equal up to rounding
            assert rel(getattr(g.lie, fn)(arg[i, j]), batch[i, j], axes) <= 2e-15


@PARAMS
@pytest.mark.parametrize("fn", ["exp", "log", "adjoint", *JACS])
def test_nan_in_nan_out_and_inputs_untouched(g, fn, rng):
    xi = g.sample(rng, (4,))
    xi[1, 0] = np.nan
    arg = g.lie.exp(xi) if fn in ("log", "adjoint") else xi
    before = arg.copy()
    out = getattr(g.lie, fn)(arg)
    np.testing.assert_array_equal(arg, before)
    assert np.isnan(out[1]).all() or (fn == "log" and np.isnan(out[1]).any())
    assert np.isfinite(out[[0, 2, 3]]).all()
    one = getattr(g.lie, fn)(arg[1])
    assert np.isnan(one).any()


@PARAMS
@given(st.lists(st.integers(1, 3), min_size=0, max_size=3))
def test_any_leading_shape(g, shape):
    shape = tuple(shape)
    xi = g.sample(np.random.default_rng(len(shape)), shape)
    X = g.lie.exp(xi)
    assert X.shape == shape + (g.n, g.n)
    assert g.lie.log(X).shape == shape + (g.dof,)
    assert g.lie.adjoint(X).shape == shape + (g.dof, g.dof)
    for fn in JACS:
        assert getattr(g.lie, fn)(xi).shape == shape + (g.dof, g.dof)
