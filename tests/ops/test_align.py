"""Alignment (Wahba / Kabsch, Umeyama) and the chordal mean, against scipy and by their definitions.

Evidence: scipy's ``Rotation.align_vectors`` (its special cases: one pair, an infinite weight,
collinear sets) and ``Rotation.mean`` (with weights and axes); noiseless recovery of a known
random rotation / transform (hypothesis); the least-squares optimality conditions written out
in numpy; edge cases and bad input.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import posekit as pk
from posekit import InputError, Points, Vectors
from posekit.ops import align

SO3, SE3 = pk.SO3, pk.SE3


def _data(seed: int, n: int, noise: float = 1e-2):
    rng = np.random.default_rng(seed)
    R = SO3.random(rng=rng)
    b = rng.normal(size=(n, 3))
    a = R.apply(b) + noise * rng.normal(size=(n, 3))
    return rng, R, a, b


def _rssd(a, b, R, w=None):
    r = a - b @ R.T
    w = np.ones(len(a)) if w is None else w
    return np.sqrt(np.sum(w * np.sum(r * r, axis=1)))


# --- align_vectors against scipy ------------------------------------------------------------
@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("weighted", [False, True])
def test_kabsch_matches_scipy(seed, weighted):
    rng, _, a, b = _data(seed, 12)
    w = rng.uniform(0.1, 3.0, 12) if weighted else None
    R, rssd = SO3.align_vectors(a, b, w)
    ref, ref_rssd = Rotation.align_vectors(a, b, w)
    np.testing.assert_allclose(R.as_matrix(), ref.as_matrix(), atol=1e-12)
    np.testing.assert_allclose(rssd, ref_rssd, rtol=1e-9)  # scipy's rssd has a cancellation
    np.testing.assert_allclose(rssd, _rssd(a, b, R.as_matrix(), w), rtol=1e-12)
    M = R.as_matrix()  # a valid rotation to ~1e-15
    assert np.abs(M.T @ M - np.eye(3)).max() <= 1e-14 and abs(np.linalg.det(M) - 1) <= 1e-14


@pytest.mark.parametrize("seed", range(4))
def test_one_pair_is_the_shortest_rotation_as_scipy(seed):
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=3), 3.0 * rng.normal(size=3)
    R, rssd = SO3.align_vectors(a, b)
    ref, ref_rssd = Rotation.align_vectors(a, b)
    np.testing.assert_allclose(R.as_matrix(), ref.as_matrix(), atol=1e-14)
    np.testing.assert_allclose(rssd, ref_rssd, rtol=1e-12)
    # shortest: the axis is b × a and the angle the one between them
    axis = np.cross(b, a) / np.linalg.norm(np.cross(b, a))
    angle = np.arccos(a @ b / np.linalg.norm(a) / np.linalg.norm(b))
    np.testing.assert_allclose(R.as_rotvec(), axis * angle, atol=1e-12)


@pytest.mark.parametrize(
    "a, b",
    [([1, 0, 0], [-1, 0, 0]), ([0, 0, 1], [0, 0, -1]), ([0, 2, 0], [0, -1, 0])],
)
def test_opposite_pair_is_a_half_turn(a, b):
    R, _ = SO3.align_vectors(a, b)
    ref, _ = Rotation.align_vectors(a, b)
    np.testing.assert_allclose(R.as_matrix(), ref.as_matrix(), atol=1e-15)
    np.testing.assert_allclose(R.apply(b) / np.linalg.norm(b), np.array(a) / np.linalg.norm(a))
    np.testing.assert_allclose(np.linalg.norm(R.as_rotvec()), np.pi, rtol=1e-15)


@pytest.mark.parametrize("seed", range(4))
def test_infinite_weight_matches_scipy(seed):
    rng, _, a, b = _data(seed, 6, noise=0.1)
    w = rng.uniform(0.5, 2.0, 6)
    w[seed % 6] = np.inf
    R, rssd = SO3.align_vectors(a, b, w)
    ref, ref_rssd = Rotation.align_vectors(a, b, w)
    np.testing.assert_allclose(R.as_matrix(), ref.as_matrix(), atol=1e-12)
    np.testing.assert_allclose(rssd, ref_rssd, rtol=1e-9)
    k = seed % 6  # the primary pair is aligned exactly in direction
    u = R.apply(b[k])
    np.testing.assert_allclose(u / np.linalg.norm(u), a[k] / np.linalg.norm(a[k]), atol=1e-14)


def test_infinite_weight_alone_and_with_one_secondary():
    for a, b, w in (
        ([[1.0, 2.0, 3.0]], [[3.0, -1.0, 0.5]], [np.inf]),
        ([[1.0, 0, 0], [0, 1.0, 0]], [[0, 1.0, 0], [0.3, 0.2, 0.9]], [np.inf, 1.0]),
    ):
        R, rssd = SO3.align_vectors(a, b, w)
        ref, ref_rssd = Rotation.align_vectors(a, b, w)
        np.testing.assert_allclose(R.as_matrix(), ref.as_matrix(), atol=1e-14)
        np.testing.assert_allclose(rssd, ref_rssd, rtol=1e-9, atol=1e-15)


def test_collinear_sets_give_the_shortest_rotation_between_the_lines():
    u, v = np.array([1.0, 2.0, -2.0]) / 3, np.array([0.0, 0.6, 0.8])
    k = np.array([[1.0], [-2.0], [0.5], [3.0]])
    a, b = k * u, 0.25 * k * v
    R, rssd = SO3.align_vectors(a, b)
    np.testing.assert_allclose(R.as_matrix(), align.shortest_rotation(v, u), atol=1e-14)
    np.testing.assert_allclose(R.apply(v), u, atol=1e-14)
    with warnings.catch_warnings():  # scipy: "not uniquely or poorly defined"
        warnings.simplefilter("ignore", UserWarning)
        ref, ref_rssd = Rotation.align_vectors(a, b)
    # scipy's turn about the line is arbitrary; the loss is the same for every such rotation
    np.testing.assert_allclose(rssd, ref_rssd, rtol=1e-9)
    np.testing.assert_allclose(rssd, _rssd(a, b, ref.as_matrix()), rtol=1e-9)


# --- properties ----------------------------------------------------------------------------
@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 30))
def test_noiseless_vectors_recover_the_rotation(seed, n):
    rng, R_AB, a, b = _data(seed, n, noise=0.0)
    if n == 2 and np.linalg.norm(np.cross(b[0], b[1])) < 1e-3 * np.prod(np.linalg.norm(b, axis=1)):
        return  # (nearly) collinear pair: the rotation about it is not determined
    R, rssd = SO3.align_vectors(a, b, rng.uniform(0.1, 1.0, n))
    assert R.allclose(R_AB, atol=1e-12)
    assert rssd <= 1e-13 * np.sqrt(np.sum(a * a))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 30), scale=st.floats(0.01, 100.0))
def test_noiseless_points_recover_the_transform_and_scale(seed, n, scale):
    rng = np.random.default_rng(seed)
    X = SE3.random(rng=rng)
    b = rng.normal(size=(n, 3)) * 5.0
    a = X.apply(scale * b)
    assert SE3.align_points(X.apply(b), b).allclose(X, atol=1e-11)
    Z, s = SE3.align_points(a, b, with_scale=True)
    assert Z.allclose(X, atol=1e-9 * max(1.0, scale))
    np.testing.assert_allclose(s, scale, rtol=1e-12)


# --- align_points by definition ------------------------------------------------------------
@pytest.mark.parametrize("seed", range(4))
def test_points_rotation_is_kabsch_on_centred_points_and_scale_is_least_squares(seed):
    rng = np.random.default_rng(seed)
    b = rng.normal(size=(20, 3))
    a = 1.7 * SO3.random(rng=rng).apply(b) + rng.normal(size=3) + 0.05 * rng.normal(size=(20, 3))
    w = rng.uniform(0.1, 2.0, 20)
    X, s = SE3.align_points(a, b, w, with_scale=True)
    wn = w / w.sum()
    ma, mb = wn @ a, wn @ b
    ref, _ = Rotation.align_vectors(a - ma, b - mb, w)
    R = X.rotation.as_matrix()
    np.testing.assert_allclose(R, ref.as_matrix(), atol=1e-12)
    rb = (b - mb) @ R.T  # d/ds Σ w |a0 − s R b0|² = 0
    s_ref = np.sum(w * np.sum((a - ma) * rb, axis=1)) / np.sum(w * np.sum(rb * rb, axis=1))
    np.testing.assert_allclose(s, s_ref, rtol=1e-12)
    np.testing.assert_allclose(X.translation, ma - s * R @ mb, atol=1e-12)  # centroids map
    rigid = SE3.align_points(a, b, w)
    np.testing.assert_allclose(rigid.rotation.as_matrix(), R, atol=1e-12)  # R is scale-free
    np.testing.assert_allclose(rigid.translation, ma - R @ mb, atol=1e-12)


def test_one_point_and_collinear_points():
    X = SE3.align_points([[1.0, 2.0, 3.0]], [[0.0, 0.0, 1.0]])
    assert X.rotation == SO3.identity()
    np.testing.assert_array_equal(X.translation, [1.0, 2.0, 2.0])
    with pytest.raises(InputError, match="spread"):
        SE3.align_points([[1.0, 2.0, 3.0]], [[0.0, 0.0, 1.0]], with_scale=True)
    k = np.array([[0.0], [1.0], [2.0]])
    a, b = k * [0.0, 0.0, 1.0] + 5.0, k * [1.0, 0.0, 0.0]  # two lines: the turn about them is free
    Y = SE3.align_points(a, b)
    np.testing.assert_allclose(Y.apply(b), a, atol=1e-14)
    np.testing.assert_allclose(Y.rotation.as_matrix(), align.shortest_rotation(b[1], a[1] - 5.0))


# --- frames --------------------------------------------------------------------------------
def test_frame_labels_give_X_AB():
    _, R_AB, a, b = _data(1, 5, noise=0.0)
    R, _ = SO3.align_vectors(Vectors(a, "A"), Vectors(b, "B"))
    assert R.frames == ("A", "B") and R.allclose(R_AB.with_frames("A", "B"), atol=1e-12)
    assert R.apply(Vectors(b, "B")).frame == "A"
    assert SO3.align_vectors(Vectors(a, "A"), b)[0].frames is None  # labels never invented
    X = SE3.align_points(Points(a, "world"), Points(b, "cam"))
    assert X.frames == ("world", "cam")
    np.testing.assert_allclose(X.apply(Points(b, "cam")).xyz, a, atol=1e-13)


# --- bad input -----------------------------------------------------------------------------
def test_bad_input_is_refused_clearly_and_inputs_are_kept():
    a, b = np.ones((3, 3)) + np.eye(3), np.eye(3)
    keep_a, keep_b = a.copy(), b.copy()
    cases = [
        ((a, b[:2]), "one shape"),
        ((a[None], b[None]), "one shape"),
        ((a, b, [1.0, -1.0, 1.0]), r"non-negative.*-1\.0 at index 1"),
        ((a, b, [1.0, 1.0]), r"shape \(3,\)"),
        ((a, b, [np.inf, np.inf, 1.0]), "at most one infinite"),
        ((a, b, [0.0, 0.0, 0.0]), "positive"),
        (([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]), "non-zero"),
        ((np.zeros((0, 3)), np.zeros((0, 3))), "at least one"),
    ]
    for args, msg in cases:
        with pytest.raises(InputError, match=msg):
            SO3.align_vectors(*args)
    with pytest.raises(InputError, match="finite weights"):
        SE3.align_points(a, b, [1.0, np.inf, 1.0])
    np.testing.assert_array_equal(a, keep_a)
    np.testing.assert_array_equal(b, keep_b)


def test_nan_in_nan_out_and_zero_weights_ignored():
    _, _, a, b = _data(2, 6)
    bad = a.copy()
    bad[2, 1] = np.nan
    R, rssd = SO3.align_vectors(bad, b)
    assert np.isnan(R.as_matrix()).all() and np.isnan(rssd)
    w = np.ones(6)
    w[2] = 0.0  # a NaN pair of weight 0 takes no part
    R0, rssd0 = SO3.align_vectors(bad, b, w)
    R1, rssd1 = SO3.align_vectors(np.delete(a, 2, 0), np.delete(b, 2, 0))
    np.testing.assert_allclose(R0.as_matrix(), R1.as_matrix(), atol=1e-15)
    np.testing.assert_allclose(rssd0, rssd1, rtol=1e-14)
    X = SE3.align_points(bad, b)
    assert np.isnan(X.as_matrix()[:3]).all()


# --- the chordal mean ----------------------------------------------------------------------
def _cluster(seed: int, shape, spread: float = 0.3) -> SO3:
    rng = np.random.default_rng(seed)
    return SO3.from_rotvec(spread * rng.normal(size=(*shape, 3))) @ SO3.random(rng=rng)


@pytest.mark.parametrize("seed", range(4))
def test_mean_matches_scipy(seed):
    R = _cluster(seed, (50,))
    w = np.random.default_rng(seed).uniform(0.0, 2.0, 50)
    np.testing.assert_allclose(R.mean().as_matrix(), R.as_scipy().mean().as_matrix(), atol=1e-13)
    np.testing.assert_allclose(R.mean(w).as_matrix(), R.as_scipy().mean(w).as_matrix(), atol=1e-13)


def test_mean_is_the_chordal_minimiser():
    R = _cluster(7, (30,), spread=0.8)
    M = R.mean().as_matrix()

    def loss(C):
        return np.sum((R.as_matrix() - C) ** 2)

    rng = np.random.default_rng(0)
    for d in 1e-4 * rng.normal(size=(20, 3)):
        assert loss(SO3.from_rotvec(d).as_matrix() @ M) >= loss(M) - 1e-12


@pytest.mark.parametrize("axis", [None, 0, 1, -1, (0, 1), (1, 0)])
def test_mean_over_batch_axes(axis):
    R = _cluster(3, (4, 5))
    w = np.random.default_rng(3).uniform(0.5, 1.0, (4, 5))
    got = R.mean(w, axis=axis)
    ref = R.as_scipy().mean(w, axis=axis)
    assert got.shape == ref.as_matrix().shape[:-2]
    np.testing.assert_allclose(got.as_matrix(), ref.as_matrix(), atol=1e-13)
    row = R.mean(w[:, :1], axis=1)  # weights broadcast to the batch shape
    np.testing.assert_allclose(row.as_matrix(), R.mean(axis=1).as_matrix(), atol=1e-14)


def test_mean_is_exact_for_one_element_and_keeps_labels():
    R = SO3.random((1,), rng=5, frames=("A", "B"))
    assert R.mean() == R[0]
    assert R.mean().frames == ("A", "B")
    one = SO3.random(rng=6)
    assert one.mean() == one
    assert np.all(SO3.random((3, 1), rng=1).mean(axis=1) == SO3.random((3, 1), rng=1)[:, 0])


def test_mean_weights_and_axes_are_checked():
    R = _cluster(1, (3,))
    for w, msg in (
        ([1.0, -1.0, 1.0], r"-1\.0 at index \(1,\)"),
        ([1.0, np.inf, 1.0], "finite"),
        ([1.0, 1.0], "broadcast"),
        ([0.0, 0.0, 0.0], "positive sum"),
    ):
        with pytest.raises(InputError, match=msg):
            R.mean(w)
    with pytest.raises(InputError, match="axis"):
        R.mean(axis=1)
    with pytest.raises(InputError, match="at least one rotation"):
        SO3.identity((0,)).mean()
    nan = SO3.from_matrix(np.full((2, 3, 3), np.nan))
    assert np.isnan(nan.mean().as_matrix()).all()
