"""Validating constructors on the batch path (issue #10 §3): the elementwise checks agree with
the textbook ones (stacked ``RᵀR`` and LAPACK ``det``), for all four groups."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from posekit import SE2, SE3, SO2, SO3, InputError
from posekit.ops import checks

CASES = [(SO3, 3, 3), (SE3, 4, 3), (SO2, 2, 2), (SE2, 3, 2)]
IDS = [c[0].__name__ for c in CASES]


def near_rotations(n, k, noise, rng):
    """Random rotations (k × k) plus entrywise noise of size ``noise``."""
    rotations = SO3.random(n, rng=rng) if k == 3 else SO2(rng.uniform(-np.pi, np.pi, n))
    R = rotations.as_matrix()
    return R + noise * rng.standard_normal(R.shape)


def embed(R, n, rng):
    if n == R.shape[-1]:
        return R
    X = np.zeros(R.shape[:-2] + (n, n))
    X[..., :-1, :-1] = R
    X[..., :-1, -1] = rng.standard_normal(R.shape[:-2] + (n - 1,))
    X[..., -1, -1] = 1.0
    return X


@given(st.integers(0, 2**32 - 1), st.sampled_from([0.0, 1e-15, 1e-9, 1e-3, 0.3]))
def test_elementwise_errors_match_the_textbook_formulas(seed, noise):
    rng = np.random.default_rng(seed)
    for k in (2, 3):
        R = near_rotations(50, k, noise, rng)
        R[::7] *= -1.0 if k == 3 else 1.0  # some reflections (det -1)
        e = checks.matrix_errors(R, k)
        ref_err = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(k)).max(axis=(-2, -1))
        np.testing.assert_allclose(e[..., 0], ref_err, rtol=1e-12, atol=8e-16)
        np.testing.assert_allclose(e[..., 1], np.linalg.det(R), rtol=1e-12, atol=8e-16)
        assert (e[..., 2] == 0).all()


@pytest.mark.parametrize(("cls", "n", "k"), CASES, ids=IDS)
def test_accepts_projects_and_leaves_the_input_alone(cls, n, k, rng):
    M = embed(near_rotations(100, k, 1e-9, rng), n, rng)
    before = M.copy()
    X = cls.from_matrix(M)
    np.testing.assert_array_equal(M, before)  # the caller's array is untouched
    R = X.as_matrix()[..., :k, :k]
    assert np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(k)).max() < 3e-15
    np.testing.assert_allclose(X.as_matrix(), M, atol=1e-8)
    # one element = the matching batch row
    np.testing.assert_allclose(cls.from_matrix(M[3]).as_matrix(), X.as_matrix()[3], atol=1e-15)
    M[0, 0, 0] = 99.0  # the object does not alias the caller's array
    assert X.as_matrix()[0, 0, 0] != 99.0


@pytest.mark.parametrize(("cls", "n", "k"), CASES, ids=IDS)
def test_refusals_name_the_index(cls, n, k, rng):
    M = embed(near_rotations(6, k, 0.0, rng), n, rng)
    bad = M.copy()
    bad[4, 0, 0] += 0.1
    with pytest.raises(InputError, match=r"rotation.*at index 4,.*\|RᵀR − I\| = 0\.\d+"):
        cls.from_matrix(bad)
    refl = M.copy()
    refl[2, :k, 0] *= -1  # det -1: orthonormal but a reflection
    with pytest.raises(InputError, match=r"at index 2,.*det = -1"):
        cls.from_matrix(refl)
    huge = M.copy()
    huge[1, :k, :k] *= 1e200  # overflows RᵀR: refused, never NaN
    with pytest.raises(InputError, match="rotation"):
        cls.from_matrix(huge)
    if n > k:
        row = M.copy()
        row[5, -1, 0] = 0.5
        with pytest.raises(InputError, match=r"bottom row.*at index 5$"):
            cls.from_matrix(row)
    # a tolerance is checked before use
    with pytest.raises(InputError, match="atol"):
        cls.from_matrix(M, atol=np.nan)


@pytest.mark.parametrize(("cls", "n", "k"), CASES, ids=IDS)
def test_nan_or_inf_anywhere_makes_that_element_nan(cls, n, k, rng):
    M = embed(near_rotations(5, k, 0.0, rng), n, rng)
    M[1, 0, 1] = np.nan
    M[3, 1, 1] = np.inf
    if n > k:
        M[4, 0, -1] = -np.inf  # a translation entry
    X = cls.from_matrix(M).as_matrix()
    bad = [1, 3] + ([4] if n > k else [])
    assert np.isnan(X[bad]).all()
    good = [i for i in range(5) if i not in bad]
    np.testing.assert_allclose(X[good], M[good], atol=1e-15)
