"""``R.apply(points)`` with one rotation (or transform) for all points: the compiled loop
specialised for one matrix (``_fast._apply._rotate_one``), the numpy path (BLAS ``p Rᵀ`` in
blocks of ``so3.APPLY_BLOCK`` rows) and the single-element Python path, against the formula
written out in numpy, against scipy, and against each other.

Bounds: a three-term dot product in float64 is within ``γ₃ Σ|rᵢ pᵢ|`` (γ₃ = 3u/(1 − 3u), u =
eps/2; Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed., eq. 3.5) of the exact
value whatever the summation order or FMA use, so two correct evaluations differ by at most
``2 γ₃ Σ|rᵢ pᵢ| < 4 eps Σ|rᵢ pᵢ|`` (plus ``|t|`` with a translation: γ₄). Loops that do the same
operations in the same order (compiled one-matrix loop, compiled generic loop, Python floats)
agree bit for bit.
"""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from apply_helpers import assert_close, points, reference, rotations, transform
from fast_helpers import both, compiled_kernels
from posekit import SE3, SO3, Points, Vectors, _fast
from posekit.ops import quat, se3, so3

EPS = np.finfo(np.float64).eps

compiled = compiled_kernels("rotate")


def _kernels():
    from posekit._fast import _apply

    return _apply


@pytest.mark.parametrize("n", [1, 2, 7, 1000, so3.APPLY_BLOCK - 1, so3.APPLY_BLOCK + 5])
def test_one_rotation_both_paths_match_the_formula_and_each_other(rng, n):
    p = points(rng, max(n, 6))[:n]
    for R in rotations(rng, 8):
        ref, scale = reference(R, p)
        numpy_path, fast = both(so3.apply, R, p)
        assert_close(numpy_path, ref, scale)
        assert_close(fast, ref, scale)
        assert_close(fast, numpy_path, scale)


def test_one_transform_points_and_vectors(rng):
    p = points(rng)
    for R in rotations(rng, 6):
        X = transform(R, rng.standard_normal(3) * 100)
        ref, scale = reference(X, p, translate=True)
        for got in both(se3.apply, X, p):
            assert_close(got, ref, scale)
        ref, scale = reference(X, p)
        for got in both(se3.apply_vectors, X, p):
            assert_close(got, ref, scale)


def test_compiled_one_matrix_loop_gives_the_generic_loops_bits(rng):
    """Same products, same order, no FMA contraction (no fastmath): identical results."""
    K, p = _kernels(), points(rng)
    for R in rotations(rng, 10):
        for M, add in ((R, False), (transform(R, rng.standard_normal(3)), True)):
            generic = np.empty(p.shape)
            K._rotate(np.ascontiguousarray(M).reshape(1, *M.shape), p, add, generic)
            assert np.array_equal(K.rotate(M, p, add), generic, equal_nan=True)


def test_single_element_equals_its_batch_row(rng):
    """The Python-float path of one point and the compiled batch: the same sums, the same bits."""
    p = points(rng, 200)
    R = rotations(rng, 1)[0]
    X = transform(R, [1.5, -2.0, 3.25])
    batch, batch_x = so3.apply(R, p), se3.apply(X, p)
    for i in range(len(p)):
        assert np.array_equal(so3.apply(R, p[i]), batch[i], equal_nan=True)
        assert np.array_equal(se3.apply(X, p[i]), batch_x[i], equal_nan=True)


def test_scipy_agrees(rng):
    R, p = rotations(rng, 1)[0], rng.standard_normal((3000, 3))
    expected = Rotation.from_matrix(R).apply(p)
    _, scale = reference(R, p)
    for got in both(so3.apply, R, p):
        assert_close(got, expected, 2 * scale)  # scipy's own evaluation: also within γ₃


@pytest.mark.parametrize(
    "shape", [(3,), (0, 3), (1, 3), (4, 3), (5, 7, 3), (2, 3, 4, 3), (4096, 3), (3, 2048, 3)]
)
def test_shapes_are_kept(rng, shape):
    R = rotations(rng, 1)[0]
    p = rng.standard_normal(shape)
    ref, scale = reference(R, p)
    for got in both(so3.apply, R, p):
        assert_close(got, ref, scale)
    X = transform(R, [1.0, 2.0, 3.0])
    ref, scale = reference(X, p, translate=True)
    for got in both(se3.apply, X, p):
        assert_close(got, ref, scale)


def test_layouts_and_dtypes_of_the_inputs(rng):
    """Transposed (F-order) and sliced matrices, strided and F-order points, float32 and int."""
    R = rotations(rng, 1)[0]
    X = transform(R, [0.5, -1.0, 2.0])
    big = rng.standard_normal((6000, 6))
    cases = [
        (R.T, big[:, :3]),  # SO3.inv()'s view; every other row entry of a wider array
        (X[:3, :3], big[::2, 3:]),  # a slice of a transform; strided rows
        (R, np.asfortranarray(big[:, 2:5])),
        (R, big[:, :3].astype(np.float32)),
        (R, rng.integers(-5, 5, (3000, 3))),
    ]
    for M, p in cases:
        ref, scale = reference(M.astype(float), p.astype(float))
        for got in both(so3.apply, M, p):
            assert got.dtype == np.float64 and got.flags.c_contiguous
            assert_close(got, ref, scale)


def test_inputs_are_not_modified_and_no_warnings(rng):
    R, p = rotations(rng, 1)[0], points(rng)
    p[7] = [1e308, 1e308, 1e308]  # the sums may overflow: inf, no warning
    X = transform(R, [1e308, -1e308, 0.0])
    keep = (R.copy(), p.copy(), X.copy())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for fn, M in ((so3.apply, R), (se3.apply, X), (se3.apply_vectors, X)):
            ref, got = both(fn, M, p)
            assert np.array_equal(np.isnan(ref), np.isnan(got))
            assert np.array_equal(np.isinf(ref), np.isinf(got))
    for before, now in zip(keep, (R, p, X), strict=True):
        assert np.array_equal(before, now, equal_nan=True)


def test_nan_and_inf_in_the_matrix_propagate(rng):
    p = rng.standard_normal((500, 3))
    p[0] = [0.0, 0.0, 0.0]
    for bad in (np.nan, np.inf):
        R = np.eye(3)
        R[1, 2] = bad
        ref, scale = reference(R, p)
        for got in both(so3.apply, R, p):
            assert_close(got, ref, scale)
        assert np.isnan(so3.apply(R, p)[0, 1])  # inf · 0 = NaN, as the formula says
        assert np.isfinite(so3.apply(R, p)[:, [0, 2]]).all()


def test_object_api_one_rotation(rng):
    p = rng.standard_normal((2000, 3))
    S = SO3.from_matrix(rotations(rng, 1)[0])
    R = S.as_matrix()  # (re-orthonormalised by from_matrix)
    ref, scale = reference(R, p)
    for got in both(S.apply, p):
        assert_close(got, ref, scale)
    assert_close(S.inv().apply(S.apply(p)), p, 4 * np.abs(p).sum(-1, keepdims=True))
    assert_close((S @ p.tolist()), ref, scale)  # a list: converted, same answer
    T = SE3(S, [1.0, 2.0, 3.0])
    labelled = SE3(S, [1.0, 2.0, 3.0], frames=("A", "B"))
    moved = labelled @ Points(p, "B")
    ref_t, scale_t = reference(T.as_matrix(), p, translate=True)
    assert moved.frame == "A"
    assert_close(moved.xyz, ref_t, scale_t)
    assert_close((labelled @ Vectors(p, "B")).xyz, ref, scale)  # free vectors: rotated only
    for got in both(T.apply_vectors, p):
        assert_close(got, ref, scale)


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    batch=st.lists(st.integers(0, 9), min_size=1, max_size=3),
    translate=st.booleans(),
)
def test_property_random_batches(seed, batch, translate):
    rng = np.random.default_rng(seed)
    R = quat.matrix_from_quat(quat.normalize(rng.standard_normal(4)))
    p = rng.standard_normal((*batch, 3)) * 10.0 ** rng.integers(-50, 50)
    M = transform(R, rng.standard_normal(3)) if translate else R
    fn = se3.apply if translate else so3.apply
    ref, scale = reference(M, p, translate)
    numpy_path, fast = both(fn, M, p)
    assert_close(numpy_path, ref, scale)
    assert_close(fast, ref, scale)


def test_compiled_path_is_used_for_one_matrix(rng, monkeypatch):
    """With the extra, a batch with one matrix goes to the one-matrix loop (not the numpy path)."""
    K = _kernels()
    calls = []
    real = K._rotate_one
    monkeypatch.setattr(K, "_rotate_one", lambda *a: calls.append(1) or real(*a))
    assert _fast.kernel("rotate") is K.rotate
    so3.apply(rotations(rng, 1)[0], rng.standard_normal((3000, 3)))
    assert calls == [1]
