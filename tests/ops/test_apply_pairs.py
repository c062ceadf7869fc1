"""The numpy path of one rotation / transform for all points, two points a row
(``so3._rotate_pairs``: ``(n/2, 6) @ kron(I₂, Rᵀ)``): the zero padding changes no finite result
(the formula's bound against the three-wide product, block edges and an odd last point), a NaN
or inf point never reaches its partner row (the block is redone three wide: the same NaN and
infinity pattern as the three-wide product), nor does a sum of squares that overflows; strided
points keep the three-wide blocks; the input is never written."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from apply_helpers import EPS, assert_close, reference, rotations, transform
from posekit import _fast
from posekit.ops import se3, so3

B, A = so3.PAIR_BLOCK, so3.PAIRS_AT


@pytest.fixture(autouse=True)
def numpy_path():
    _fast.disable()
    yield
    _fast.enable()


def three_wide(R, p, t=None):
    with np.errstate(invalid="ignore", over="ignore"):
        out = np.matmul(p, R.T)
        return out if t is None else out + t


def close_to(got, want, p):
    """Two correct three-term sums: within ``4 eps Σ|rᵢ pᵢ| ≤ 4 eps √3 |p|``, NaN and infinity
    where the other has them."""
    assert got.shape == want.shape
    for test in (np.isnan, np.isposinf, np.isneginf):
        np.testing.assert_array_equal(test(got), test(want))
    ok = np.isfinite(want)
    with np.errstate(over="ignore"):
        bound = 8 * EPS * np.broadcast_to(np.abs(p).sum(-1, keepdims=True), want.shape)
    assert np.all(np.abs(got[ok] - want[ok]) <= bound[ok])


@pytest.mark.parametrize("n", [A - 1, A, A + 1, 2 * B - 1, 2 * B, 2 * B + 1, 6 * B + 5])
def test_finite_points_at_block_edges_and_odd_counts(rng, n):
    p = rng.standard_normal((n, 3)) * 10.0 ** rng.integers(-150, 150, (n, 1))
    R = rotations(rng, 1)[0]
    keep = p.copy()
    for M, translate in ((R, False), (transform(R, [1e3, -2.0, 0.5]), True)):
        ref, scale = reference(M, p, translate)
        got = se3.apply(M, p) if translate else so3.apply(R, p)
        assert_close(got, ref, scale)
        assert got.flags.c_contiguous and got.shape == (n, 3)
    np.testing.assert_array_equal(p, keep)


@pytest.mark.parametrize("at", [0, 1, 2 * B - 2, 2 * B - 1, 2 * B, 2 * B + 1, 4 * B + 2, 4 * B + 4])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_non_finite_point_never_reaches_its_partner(rng, at, bad):
    n = 4 * B + 5  # the last point alone
    p = rng.standard_normal((n, 3))
    p[at, at % 3] = bad
    R = rotations(rng, 1)[0]
    got, want = so3.apply(R, p), three_wide(R, p)
    close_to(got, want, np.where(np.isfinite(p), p, 0.0))
    assert np.isfinite(np.delete(got, at, axis=0)).all()  # its partner's row too
    t = np.array([0.5, -1.0, 2.0])
    close_to(
        se3.apply(transform(R, t), p),
        three_wide(R, p, t),
        np.abs(np.where(np.isfinite(p), p, 0)) + 1,
    )


def test_a_block_whose_sum_of_squares_overflows_is_the_three_wide_product(rng):
    n = 2 * B + 7
    p = rng.standard_normal((n, 3))
    p[B + 3] = [1e300, -1e300, 3e299]  # finite; |p|² overflows
    p[-1] = [1e308, 1e308, 0.0]  # the sum itself may overflow to inf
    for R in rotations(rng, 5):
        close_to(so3.apply(R, p), three_wide(R, p), p)


def test_strided_points_keep_the_three_wide_blocks(rng, monkeypatch):
    wide = rng.standard_normal((2 * B + 9, 5))
    R = rotations(rng, 1)[0]
    called = []
    real = so3._rotate_pairs
    monkeypatch.setattr(so3, "_rotate_pairs", lambda *a: called.append(1) or real(*a))
    p = wide[:, 1:4]
    close_to(so3.apply(R, p), three_wide(R, p), p)
    assert not called
    so3.apply(R, np.ascontiguousarray(p))
    assert called


def test_half_turns_and_permutations_are_exact(rng):
    """Entries 0 and ±1: every product and sum exact, the padding included."""
    p = rng.standard_normal((2 * B + 1, 3)) * 10.0 ** rng.integers(-300, 300, (2 * B + 1, 1))
    for R in rotations(rng, 0):  # the three half turns and the identity
        np.testing.assert_array_equal(so3.apply(R, p), p * np.diag(R))


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1), n=st.integers(A - 2, 3 * B), exponent=st.integers(-150, 150)
)
def test_property_pairs_equal_the_formula(seed, n, exponent):
    rng = np.random.default_rng(seed)
    p = rng.standard_normal((n, 3)) * 10.0**exponent
    R = rotations(rng, 1)[0]
    ref, scale = reference(R, p)
    assert_close(so3.apply(R, p), ref, scale)
