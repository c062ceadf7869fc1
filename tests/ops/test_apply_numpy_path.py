"""The numpy path of one rotation / one transform for all points (``so3.rotate_rows``, one
matrix): BLAS products ``p Rᵀ`` in blocks of ``so3.APPLY_BLOCK`` rows, the translation added
on each block's transpose in C order. Across block edges, multi-dimensional and strided
batches, NaN/inf and overflow, against the formula written out in numpy (bound ``4 eps Σ|rᵢ pᵢ|
(+ |t|)``, see test_apply_one.py), and the rule that keeps BLAS on one thread: no product over
OpenBLAS's threading threshold (M·N·K > 4·65536), whose spinning threads cost 5-20x on a
loaded machine.
"""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from apply_helpers import assert_close, points, reference, rotations, transform
from posekit import SE3, SO3, _fast
from posekit.ops import quat, se3, so3

B = so3.APPLY_BLOCK


@pytest.fixture(autouse=True)
def numpy_path():
    _fast.disable()
    yield
    _fast.enable()


@pytest.mark.parametrize("n", [B - 1, B, B + 1, 2 * B + 3, 3 * B])
def test_block_edges_rotation_and_transform(rng, n):
    p = points(rng, n)
    R = rotations(rng, 1)[0]
    X = transform(R, rng.standard_normal(3) * 1e3)
    ref, scale = reference(R, p)
    assert_close(so3.apply(R, p), ref, scale)
    assert_close(se3.apply_vectors(X, p), ref, scale)
    ref, scale = reference(X, p, translate=True)
    assert_close(se3.apply(X, p), ref, scale)


@pytest.mark.parametrize("shape", [(0, 3), (0, 4, 3), (2, 0, 3), (3, B // 2 + 7, 3), (5, 7, 11, 3)])
def test_batch_shapes_across_blocks(rng, shape):
    p = rng.standard_normal(shape) * 100.0
    X = transform(rotations(rng, 1)[0], [3.0, -4.0, 5.0])
    ref, scale = reference(X, p, translate=True)
    got = se3.apply(X, p)
    assert got.shape == shape and got.dtype == np.float64 and got.flags.c_contiguous
    assert_close(got, ref, scale)


def test_transform_layouts_are_read_not_copied_wrong(rng):
    """F-order, sliced and transposed transforms; strided and F-order points."""
    X = transform(rotations(rng, 1)[0], [0.25, -8.0, 1e5])
    wide = np.zeros((4, 9))
    wide[:, ::2][:, :4] = X  # a transform whose rows are strided (stride 16 bytes)
    big = rng.standard_normal((2 * B + 5, 7))
    for M in (X, np.asfortranarray(X), wide[:, ::2][:, :4]):
        for p in (big[:, :3], big[::3, 4:], np.asfortranarray(big[:, 1:4])):
            ref, scale = reference(np.array(M), np.array(p), translate=True)
            assert_close(se3.apply(M, p), ref, scale)


def test_nan_inf_and_overflow_in_the_translation_without_warnings(rng):
    p = rng.standard_normal((B + 10, 3))
    p[3] = [np.inf, 0.0, 0.0]
    p[B + 4] = [np.nan, 1.0, 2.0]
    p[5] = [1e308, 1e308, 1e308]
    R = rotations(rng, 1)[0]
    for t in ([-np.inf, 1.0, 1e308], [np.nan, 0.0, 0.0], [np.inf, -np.inf, 0.0]):
        X = transform(R, t)
        keep = (X.copy(), p.copy())
        ref, scale = reference(X, p, translate=True)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            got = se3.apply(X, p)
        assert_close(got, ref, scale)
        assert np.array_equal(keep[0], X, equal_nan=True)
        assert np.array_equal(keep[1], p, equal_nan=True)


@pytest.mark.parametrize("n", [1, 5, B + 3])
def test_translation_is_one_rounded_addition_per_entry(rng, n):
    """With a signed permutation for R every product and sum of the rotation is exact
    (entries 0 and ±1; finite points: inf · 0 would be NaN), so the result must be
    ``(±p[perm]) + t`` exactly, the same IEEE addition numpy does elementwise, in any loop order."""
    p = points(rng, n + 6)[6:] * 1e-200  # finite, tiny and huge magnitudes beside t
    p[-1] = [1e300, -1e300, 3.0]
    perm, sign = np.array([2, 0, 1]), np.array([1.0, -1.0, -1.0])
    R = np.zeros((3, 3))
    R[np.arange(3), perm] = sign
    t = np.array([0.1, -1e-310, 7e15])  # subnormal, non-representable sums: rounding matters
    expected = sign * p[:, perm] + t
    got = se3.apply(transform(R, t), p)
    assert np.array_equal(got, expected, equal_nan=True)


def test_object_api_numpy_path_matches(rng):
    p = rng.standard_normal((B + 3, 3))
    S = SO3.from_matrix(rotations(rng, 1)[0])
    T = SE3(S, [1.0, 2.0, -3.0])
    ref, scale = reference(T.as_matrix(), p, translate=True)
    assert_close(T.apply(p), ref, scale)
    assert_close(T.inv().apply(T.apply(p)), p, 8 * (np.abs(p).sum(-1, keepdims=True) + 6.0))


def test_no_blas_product_over_the_threading_threshold(rng, monkeypatch):
    """Unless every core is idle, every product of the one-matrix path stays under OpenBLAS's
    threading threshold, at any batch size (one unblocked 10⁶-row product spun threads at 14x
    the blocked time here, with the other core busy); on idle cores one rotation for all
    points is one product (OpenBLAS's threads, as scipy's)."""
    monkeypatch.setattr(so3, "all_idle", lambda: False)
    shapes = []
    real = np.matmul

    def spy(a, b, *args, **kw):
        shapes.append((np.shape(a), np.shape(b)))
        return real(a, b, *args, **kw)

    monkeypatch.setattr(np, "matmul", spy)
    R = rotations(rng, 1)[0]
    X = transform(R, [1.0, 2.0, 3.0])
    p = rng.standard_normal((4 * B + 17, 3))
    so3.apply(R, p)
    se3.apply(X, p)
    se3.apply_vectors(X, p)
    assert len(shapes) >= 15  # five blocks each
    for (m, k), (k2, n) in shapes:
        assert k == k2 == n == 3 and m * k * n <= 4 * 65536
    monkeypatch.setattr(so3, "all_idle", lambda: True)
    shapes.clear()
    so3.apply(R, p)
    assert shapes == [(p.shape, (3, 3))]


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    rows=st.integers(0, 3 * B),
    exponent=st.integers(-100, 100),
)
def test_property_transform_any_row_count(seed, rows, exponent):
    rng = np.random.default_rng(seed)
    R = quat.matrix_from_quat(quat.normalize(rng.standard_normal(4)))
    p = rng.standard_normal((rows, 3)) * 10.0**exponent
    X = transform(R, rng.standard_normal(3) * 10.0**exponent)
    ref, scale = reference(X, p, translate=True)
    assert_close(se3.apply(X, p), ref, scale)
