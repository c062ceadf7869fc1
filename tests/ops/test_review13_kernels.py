"""Review 13 (groups): the ops kernels at their edges (non-finite input, broadcasting)."""

from __future__ import annotations

import numpy as np
import pytest

from posekit.ops import se2_lie, se3_lie, so2_lie


def _transform(entry: tuple[int, int], value: float) -> np.ndarray:
    X = np.eye(4)
    X[:3, 3] = (1.0, 2.0, 3.0)
    X[entry] = value
    return X


@pytest.mark.parametrize("value", (np.inf, -np.inf, np.nan))
@pytest.mark.parametrize("entry", ((0, 3), (1, 3), (2, 3), (0, 0), (1, 2)))
def test_se3_adjoint_of_a_non_finite_transform_is_all_nan(entry, value):
    # an inf translation gave Ad with ±inf beside the NaN of inf · 0 (one policy: whole NaN),
    # on the one-matrix path and on the batch path alike
    X = _transform(entry, value)
    assert np.isnan(se3_lie.adjoint(X)).all()
    batch = np.stack([np.eye(4), X, np.eye(4)])
    A = se3_lie.adjoint(batch)
    assert np.isnan(A[1]).all()
    assert np.array_equal(A[0], np.eye(6)) and np.array_equal(A[2], np.eye(6))


def test_se3_adjoint_of_finite_transforms_is_unchanged():
    rng = np.random.default_rng(13)
    w = rng.normal(size=(8, 3))
    X = se3_lie.exp(np.concatenate([w, 1e3 * rng.normal(size=(8, 3))], axis=-1))
    one = np.stack([se3_lie.adjoint(x) for x in X])
    A = se3_lie.adjoint(X)
    assert np.isfinite(A).all()
    np.testing.assert_allclose(one, A, rtol=0, atol=1e-12 * 1e3)
    # the defining identity Ad(X) ξ = vee(X hat(ξ) X⁻¹)
    xi = rng.normal(size=(8, 6))
    lhs = np.einsum("nij,nj->ni", A, xi)
    rhs = se3_lie.vee(X @ se3_lie.hat(xi) @ np.linalg.inv(X))
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-9)


@pytest.mark.parametrize("value", (np.inf, -np.inf, np.nan))
def test_se2_and_so2_adjoints_of_non_finite_input_are_all_nan(value):
    X = np.eye(3)
    X[0, 2] = value  # an SE2 translation: Ad carried the inf as is
    assert np.isnan(se2_lie.adjoint(X)).all()
    assert np.isnan(se2_lie.adjoint(X[None])[0]).all()
    R = np.eye(2)
    R[0, 0] = value
    assert np.isnan(so2_lie.adjoint(R)).all()
    assert so2_lie.adjoint(np.eye(2)).tolist() == [[1.0]]


def test_se3_object_adjoint_of_an_infinite_translation():
    from posekit import SE3

    X = SE3(np.eye(3), [np.inf, 0.0, 0.0])
    assert np.isnan(X.adjoint()).all()
    assert np.isnan(SE3.stack([X, SE3()]).adjoint()[0]).all()
