"""Review 15 (the Lie calculus): the stopping rule of ``geodesic_mean`` for SE3.

Found: the step was ``|δ| / (1 + |p_M|)`` with the rotation part divided too. Poses far from
the origin (ECEF: |p| ≈ 6.4e6 m) stopped after 7 iterations reporting ``converged`` with step
3e-13, the rotation 4.9e-8 rad from the rotations' own Karcher mean and the gradient
``Σ wᵢ (Xᵢ ⊖ M)`` still 3e-8 rad / 2e-7 m; the same poses near the origin ran 15 iterations to
1e-14. And ``np.linalg.norm`` squared the translations: a RuntimeWarning (overflow) for
translations past ~1e154 m.
"""

import warnings

import numpy as np
import pytest

from posekit import SE3, SO3

ECEF = np.array([4.2e6, 0.8e6, 4.7e6])


def _poses(seed, offset, spread=0.8):
    rng = np.random.default_rng(seed)
    w = rng.standard_normal((30, 3)) * spread
    p = offset + rng.standard_normal((30, 3)) * 10.0
    return SO3.exp(w), SE3(SO3.exp(w), p)


@pytest.mark.parametrize("seed", [4, 5, 6])
def test_far_from_the_origin_the_rotation_converges_as_the_rotations_own_mean(seed):
    R, X = _poses(seed, ECEF)
    r, rr = X.geodesic_mean(), R.geodesic_mean()
    assert r.converged and rr.converged
    M = r.mean.as_matrix()
    gap = SO3.vee(M[:3, :3].T @ rr.mean.as_matrix())  # ≈ log for a tiny rotation
    assert np.linalg.norm(gap) < 1e-12  # was 4.9e-8 (seed 4)
    grad = (r.mean.inv() @ X).log().mean(axis=0)
    assert np.linalg.norm(grad[:3]) < 1e-12
    assert np.linalg.norm(grad[3:]) < 1e-15 * np.linalg.norm(ECEF) * 30  # p_M's own rounding


@pytest.mark.parametrize("seed", [4, 5])
def test_the_mean_moves_with_the_poses(seed):
    """``mean(G X) = G mean(X)`` for a shift G of 6.4e6 m (left invariance), to what float64
    holds of ECEF positions; the rotation exactly as near the origin."""
    _, X0 = _poses(seed, np.zeros(3))
    G = SE3.from_translation(ECEF)
    near, far = X0.geodesic_mean().mean, (G @ X0).geodesic_mean().mean
    A, B = (G @ near).as_matrix(), far.as_matrix()
    np.testing.assert_allclose(B[:3, :3], A[:3, :3], rtol=0, atol=1e-12)
    np.testing.assert_allclose(B[:3, 3], A[:3, 3], rtol=0, atol=1e-8)


def test_huge_translations_give_no_overflow_warning():
    X = SE3.from_translation([[1e200, 0, 0], [-1e200, 0, 0], [3e200, 1, 0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = X.geodesic_mean()
    assert r.converged and np.isfinite(r.step)
    np.testing.assert_allclose(r.mean.as_matrix()[:3, 3], [1e200, 1 / 3, 0], rtol=1e-15)


def test_rotations_and_nan_keep_their_behaviour():
    _, X = _poses(7, np.zeros(3))
    r = X.geodesic_mean(max_iterations=1, tol=0.0)
    assert r.iterations == 1 and not r.converged and r.step > 0
    Y = X.as_matrix()
    Y[3] = np.nan
    m = SE3.from_matrix(Y).geodesic_mean()
    assert np.isnan(m.mean.as_matrix()).all()
