"""SO(2) and SE(2) Lie kernels: the angle as a 1-vector, (ω, vx, vy) twists, curated angles
(both signs at π), the 3×3 Jacobians against 50-digit series, spatialmath's Twist2 / SE2.log."""

import numpy as np
import pytest
import spatialmath as sm

from lie_groups import BY_NAME, assert_round_trip, rel
from lie_mp import jacobians
from posekit.ops import se2, se2_lie, so2, so2_lie

G = BY_NAME["SE2"]
ANGLES = [0.0, 1e-300, 1e-12, 1e-6, np.pi - 1e-9, np.pi]


def test_so2_tangent_is_a_one_vector_and_everything_else_is_one():
    theta = np.array([[0.0], [1.0], [-3.0], [np.pi]])
    R = so2_lie.exp(theta)
    np.testing.assert_array_equal(R, so2.matrix_from_angle(theta[:, 0]))
    np.testing.assert_allclose(so2_lie.log(R), [[0.0], [1.0], [-3.0], [np.pi]], rtol=1e-15)
    # float π is below π, so R(±π_float) are two rotations and each keeps its sign; the value
    # to 2 ulp, not bit for bit: numpy's arctan2 is SVML's on AVX-512 (within 1 ulp, not libm's)
    back = so2_lie.log(so2_lie.exp(-theta[3]))
    assert back[0] < 0 and abs(back[0] + np.pi) <= 2 * np.spacing(np.pi)
    for fn in ("adjoint", "jac_left", "jac_right", "jac_left_inv", "jac_right_inv"):
        arg = R if fn == "adjoint" else theta
        np.testing.assert_array_equal(getattr(so2_lie, fn)(arg), np.ones((4, 1, 1)))
    np.testing.assert_allclose(so2_lie.log(so2_lie.exp(np.array([2.5]))), [2.5], rtol=0, atol=1e-15)


@pytest.mark.parametrize("theta", ANGLES)
def test_se2_round_trips_at_curated_angles(theta, rng):
    xi = G.with_angle(rng, 300, theta)
    X = se2_lie.exp(xi)
    back = se2_lie.log(X)
    assert_round_trip(rel(se2_lie.exp(back), X, 2))
    # at ±π_float both signs round-trip: |π_float| < π, inside (−π, π]
    assert rel(back, xi).max() <= 1e-15


def test_se2_exp_written_out(rng):
    for w, vx, vy in G.sample(rng, (20,)):
        V = np.array([[np.sin(w), -(1 - np.cos(w))], [1 - np.cos(w), np.sin(w)]]) / w
        X = se2_lie.exp(np.array([w, vx, vy]))
        np.testing.assert_allclose(X[:2, :2], so2.matrix_from_angle(w), atol=1e-15)
        np.testing.assert_allclose(X[:2, 2], V @ [vx, vy], atol=1e-14)


@pytest.mark.parametrize(
    "theta", [1e-300, 1e-12, 1e-6, 1e-3, 0.999, 1.001, 2.0, np.pi - 1e-9, np.pi]
)
def test_se2_jacobians_against_50_digit_series(theta, rng):
    for xi in G.with_angle(rng, 4, theta):
        for name, J in jacobians(G.ad(xi)).items():
            err = rel(getattr(se2_lie, name)(xi), J, 2)
            assert err <= 1e-14, (name, xi, err)


def test_se2_against_spatialmath(rng):
    # spatialmath's SE(2) twists are (vx, vy, ω)
    for w, vx, vy in G.sample(rng, (20,)):
        X = se2_lie.exp(np.array([w, vx, vy]))
        assert rel(X, sm.Twist2([vx, vy, w]).exp().A, 2) < 1e-14
        tw = sm.SE2(X, check=False).log(twist=True)
        assert rel(se2_lie.log(X), np.array([tw[2], tw[0], tw[1]])) < 1e-13


def test_se2_adjoint_against_inverse_formula(rng):
    X = se2_lie.exp(G.sample(rng, (50,)))
    A = se2_lie.adjoint(X)
    np.testing.assert_allclose(
        A @ se2_lie.adjoint(se2.inverse(X)), np.broadcast_to(np.eye(3), A.shape), atol=1e-14
    )
