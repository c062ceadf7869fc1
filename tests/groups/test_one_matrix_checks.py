"""One matrix into SO3 / SE3 / SE2: the finiteness test by the sum of the entries (fast) and,
where that sum is not finite, entry by entry: finite entries whose sum overflows are checked
as any finite matrix (refused as not a rotation), never taken for a NaN rotation; NaN or inf
entries give the NaN element, as in a batch."""

import numpy as np
import pytest

from posekit import SE2, SE3, SO3, InputError


@pytest.mark.parametrize("big", [1e308, -1.7e308, np.finfo(float).max])
def test_finite_entries_whose_sum_overflows_are_not_a_nan_rotation(big):
    M = np.full((3, 3), big)
    with pytest.raises(InputError, match="rotation"):
        SO3.from_matrix(M)
    with pytest.raises(InputError, match="rotation"):
        SO3.from_matrix(M[None])  # the batch agrees
    X = np.eye(4)
    X[:3, :3] = big
    with pytest.raises(InputError, match="rotation"):
        SE3.from_matrix(X)
    X = np.eye(4)
    X[:3, 3] = big  # a huge but finite translation: a transform
    assert np.array_equal(SE3.from_matrix(X).translation, X[:3, 3])
    X[:3, 3] = [big, big, -big]
    assert np.array_equal(SE3.from_matrix(X).translation, X[:3, 3])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("at", [(0, 0), (1, 2), (2, 2)])
def test_a_non_finite_entry_is_the_nan_element(bad, at):
    M = SO3.rz(0.3).as_matrix()
    M[at] = bad
    assert np.isnan(SO3.from_matrix(M).as_matrix()).all()
    assert np.isnan(SO3.from_matrix(M[None]).as_matrix()).all()
    X = SE3(SO3.rz(0.3), [1.0, 2.0, 3.0]).as_matrix()
    X[at] = bad
    assert np.isnan(SE3.from_matrix(X).as_matrix()).all()
    Y = SE2(0.3, [1.0, 2.0]).as_matrix()
    Y[at[0] % 2, at[1] % 3] = bad
    assert np.isnan(SE2.from_matrix(Y).as_matrix()).all()


def test_the_stored_matrix_is_a_copy_with_the_callers_numbers(rng):
    M = SO3.random(rng=rng).as_matrix()
    M[0, 1] = -0.0 if M[0, 1] == 0 else M[0, 1]
    S = SO3.from_matrix(M)
    assert np.array_equal(S.as_matrix(), M) and S._m is not M and not np.shares_memory(S._m, M)
    F = np.asfortranarray(M)
    assert np.array_equal(SO3.from_matrix(F).as_matrix(), M)
    assert SO3.from_matrix(F)._m.flags.c_contiguous
    M[:] = 0.0  # the caller's array changes later: the object does not
    assert np.array_equal(S.as_matrix(), F)


@pytest.mark.parametrize("drift", [0.0, 1e-15, 1e-12, 1e-10])
def test_one_transform_is_its_batch_row(rng, drift):
    """SE3.from_matrix of one matrix (checked in Python floats) and of a batch (one pass of
    ops.checks) store the same transform: exactly, or projected the same way where it drifted."""
    X = SE3.random(5, rng=rng).as_matrix()
    X[:, :3, :3] += drift * rng.standard_normal((5, 3, 3))
    X[:, 3] = [1e-13, -1e-13, 0.0, 1.0 + 1e-13]  # within atol: stored exactly as (0, 0, 0, 1)
    batch = SE3.from_matrix(X, atol=1e-9).as_matrix()
    for k in range(5):
        one = SE3.from_matrix(X[k], atol=1e-9).as_matrix()
        assert np.array_equal(one[3], [0.0, 0.0, 0.0, 1.0])
        assert np.array_equal(one[:3, 3], X[k, :3, 3])
        assert np.allclose(one, batch[k], rtol=0, atol=4e-16)
        assert np.abs(one[:3, :3].T @ one[:3, :3] - np.eye(3)).max() < 1e-15
    with pytest.raises(InputError, match="rotation"):
        SE3.from_matrix(X[0] + np.diag([1e-3, 0, 0, 0]))


def test_from_ypr_of_three_numbers():
    """Three floats take the one-matrix path; ints, a huge int and NaN keep their rules."""
    for args in [(0.1, 0.2, 0.3), (1, 2, 3), (30.0, -20.0, 10.0)]:
        for degrees in (False, True):
            one = SO3.from_ypr(*args, degrees=degrees).as_matrix()
            row = SO3.from_ypr(*[[float(v)] for v in args], degrees=degrees).as_matrix()[0]
            assert np.allclose(one, row, rtol=0, atol=2.3e-16)
    assert np.isnan(SO3.from_ypr(np.nan, 0.0, 0.0).as_matrix()).all()
    with pytest.raises(InputError, match="beyond the float64 range"):
        SO3.from_ypr(10**400, 0, 0)
