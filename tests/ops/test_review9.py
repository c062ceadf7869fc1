"""Alignment at the ends of the float range (review 9, item 1).

Before: vectors of 1e200 or 1e300 raised numpy's ``LinAlgError`` (the moment ``Σ aᵢ bᵢᵀ``
overflowed to inf), points of 1e200 gave NaN, and data of 1e-200 or weights of 1e308 gave the
identity (the moments underflowed or the normalised weights were 0): silently wrong. Now the
data are scaled by powers of two (exact) where the moments would leave the float range.

Evidence: scipy's ``Rotation.align_vectors`` on the moderate problem, and the moderate problem
itself: ``R`` is invariant under positive scales of ``a``, ``b`` and the weights; the RSSD,
``t`` and ``s`` scale as the formulas say (``a ≈ s R b + t``: ``a·α``, ``b·β`` give ``s·α/β``
and ``t·α``).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import posekit as pk
from posekit.ops import align

SO3, SE3 = pk.SO3, pk.SE3


def _data(seed: int, n: int = 12):
    rng = np.random.default_rng(seed)
    R = Rotation.random(random_state=seed).as_matrix()
    b = rng.normal(size=(n, 3))
    a = b @ R.T + 1e-2 * rng.normal(size=(n, 3)) + rng.normal(size=3)
    return rng, a, b


SCALES = [1e300, 1e200, 1e155, 1e-155, 1e-200, 1e-300, 2.0**900, 2.0**-900]


@pytest.mark.parametrize("scale", SCALES)
@pytest.mark.parametrize("weighted", [False, True])
def test_align_vectors_of_huge_or_tiny_data_is_the_moderate_problem(scale, weighted):
    rng, a, b = _data(3)
    w = rng.uniform(0.1, 3.0, len(a)) if weighted else None
    ref, ref_rssd = Rotation.align_vectors(a, b, w)
    R, rssd = SO3.align_vectors(a * scale, b * scale, w)
    np.testing.assert_allclose(R.as_matrix(), ref.as_matrix(), atol=1e-12)
    np.testing.assert_allclose(rssd / scale, ref_rssd, rtol=1e-9)  # scipy's rssd cancels
    R1, rssd1 = align.align_vectors(a, b, w)
    np.testing.assert_allclose(R.as_matrix(), R1, rtol=0, atol=2e-15)
    np.testing.assert_allclose(rssd / scale, rssd1, rtol=1e-14)


def test_align_vectors_with_a_and_b_far_apart_in_scale_and_huge_weights():
    _, a, b = _data(4)
    R1, rssd1 = align.align_vectors(a, b)
    R, _ = align.align_vectors(a * 1e300, b * 1e-300)  # R does not see positive scales
    np.testing.assert_allclose(R, R1, atol=2e-15)
    for w in (1e300, 1e-300):  # a common weight scales the RSSD by its square root
        R, rssd = align.align_vectors(a, b, np.full(len(a), w))
        np.testing.assert_allclose(R, R1, atol=2e-15)
        np.testing.assert_allclose(rssd, rssd1 * np.sqrt(w), rtol=1e-14)
    # at 2^1023 (exact): the RSSD scales with the data; beyond the float range it is inf
    rng = np.random.default_rng(9)
    for n in (2, 12):  # unrelated sets: a misfit of about sqrt(n)
        a_n, b_n = rng.uniform(-1, 1, (n, 3)), rng.uniform(-1, 1, (n, 3))
        R1, rssd1 = align.align_vectors(a_n, b_n)
        R, rssd = align.align_vectors(a_n * 2.0**1023, b_n * 2.0**1023)
        np.testing.assert_allclose(R, R1, atol=2e-15)
        with np.errstate(over="ignore"):
            want = np.ldexp(rssd1, 1023)
        assert (rssd == want == np.inf) or rssd == pytest.approx(want, rel=1e-14), (n, rssd1)


def test_align_vectors_special_paths_at_large_scale():
    rng, a, b = _data(5, 6)
    w = rng.uniform(0.5, 2.0, 6)
    w[2] = np.inf  # the primary pair
    ref, ref_rssd = Rotation.align_vectors(a, b, w)
    R, rssd = align.align_vectors(a * 1e250, b * 1e250, w)
    np.testing.assert_allclose(R, ref.as_matrix(), atol=1e-12)
    np.testing.assert_allclose(rssd / 1e250, ref_rssd, rtol=1e-9)
    R, rssd = align.align_vectors(a[0] * 1e300, b[0] * 1e-300)  # one pair: the shortest turn
    np.testing.assert_allclose(R, Rotation.align_vectors(a[0], b[0])[0].as_matrix(), atol=1e-14)
    w = np.ones(6)
    w[1] = 0.0  # a weight-0 pair is still ignored (its NaN too) at large scale
    bad = b.copy()
    bad[1] = np.nan
    R, _ = align.align_vectors(a * 1e300, bad * 1e300, w)
    np.testing.assert_allclose(R, Rotation.align_vectors(a[w > 0], b[w > 0])[0].as_matrix(),
                               atol=1e-12)  # fmt: skip


def _umeyama(a, b, w, with_scale):
    """Umeyama (1991) written out in numpy: weighted centroids, H, the SVD, s = tr(ΣD)/σ²."""
    w = np.ones(len(a)) if w is None else w
    w = w / w.sum()
    ma, mb = w @ a, w @ b
    A0, B0 = a - ma, b - mb
    H = (A0 * w[:, None]).T @ B0
    U, S, Vt = np.linalg.svd(H)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    R = U @ D @ Vt
    s = np.trace(np.diag(S) @ D) / (w @ np.sum(B0 * B0, axis=1)) if with_scale else 1.0
    return R, ma - s * R @ mb, s


@pytest.mark.parametrize("scale", SCALES)
@pytest.mark.parametrize("with_scale", [False, True])
@pytest.mark.parametrize("weighted", [False, True])
def test_align_points_of_huge_or_tiny_data_is_the_moderate_problem(scale, with_scale, weighted):
    rng, a, b = _data(6, 20)
    w = rng.uniform(0.1, 3.0, len(a)) if weighted else None
    R0, t0, s0 = _umeyama(a, b, w, with_scale)
    X, s = SE3.align_points(a * scale, b * scale, w, with_scale=True)
    if not with_scale:
        X, s = SE3.align_points(a * scale, b * scale, w), None
    np.testing.assert_allclose(X.rotation.as_matrix(), R0, atol=1e-12)
    np.testing.assert_allclose(X.translation / scale, t0, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(s if with_scale else 1.0, s0, rtol=1e-12)
    R1, t1, s1 = align.align_points(a, b, w, with_scale)
    np.testing.assert_allclose(X.rotation.as_matrix(), R1, atol=2e-15)
    np.testing.assert_allclose(X.translation / scale, t1, rtol=1e-13)
    np.testing.assert_allclose(s if with_scale else 1.0, s1, rtol=1e-14)


def test_align_points_with_a_and_b_in_different_scales_and_huge_weights():
    _, a, b = _data(7, 15)
    R1, t1, s1 = align.align_points(a, b, with_scale=True)
    # a·2^500, b·2^-500: s·2^1000 (representable), t·2^500, R unchanged
    R, t, s = align.align_points(a * 2.0**500, b * 2.0**-500, with_scale=True)
    np.testing.assert_allclose(R, R1, atol=2e-15)
    np.testing.assert_allclose(s, s1 * 2.0**1000, rtol=1e-14)
    np.testing.assert_allclose(t, t1 * 2.0**500, rtol=1e-13)
    for w in (1e308, 1e-300):  # before: weights of 1e308 gave Σw = inf, w/Σw = 0: identity
        R, t, s = align.align_points(a, b, np.full(len(a), w), with_scale=True)
        np.testing.assert_allclose(R, R1, atol=2e-15)
        np.testing.assert_allclose([*t, s], [*t1, s1], rtol=1e-13)
    # before: b of spread 1e-200 was "one point" (its variance underflowed to 0)
    R, t, s = align.align_points(a, b * 1e-200, with_scale=True)
    np.testing.assert_allclose([s * 1e-200], [s1], rtol=1e-13)
    np.testing.assert_allclose(R, R1, atol=2e-15)


def test_align_points_nan_and_one_point_at_large_scale_keep_their_rules():
    _, a, b = _data(8, 5)
    bad = a.copy()
    bad[0, 1] = np.nan
    R, t, s = align.align_points(bad * 1e300, b * 1e300)
    assert np.isnan(R).all() and np.isnan(t).all() and np.isnan(s)
    w = np.array([0.0, 1.0, 1.0, 1.0, 1.0])  # NaN where the weight is 0: ignored
    R, t, _ = align.align_points(bad * 1e300, b * 1e300, w)
    R0, t0, _ = _umeyama(a[1:], b[1:], None, False)
    np.testing.assert_allclose(R, R0, atol=1e-12)
    np.testing.assert_allclose(t / 1e300, t0, rtol=1e-9, atol=1e-12)
    R, t, _ = align.align_points(a[:1] * 1e300, b[:1] * 1e300)  # one point: identity, t = a - b
    np.testing.assert_array_equal(R, np.eye(3))
    np.testing.assert_allclose(t, (a[0] - b[0]) * 1e300, rtol=1e-15)
    with pytest.raises(pk.InputError, match="spread to fit a scale"):
        align.align_points(a[:1] * 1e-300, b[:1] * 1e-300, with_scale=True)
    big_a, big_b = a * 1e300, b * 1e-300
    keep = big_a.copy(), big_b.copy()
    align.align_points(big_a, big_b, with_scale=True)
    align.align_vectors(big_a, big_b)
    np.testing.assert_array_equal(big_a, keep[0])  # the callers' arrays are not scaled in place
    np.testing.assert_array_equal(big_b, keep[1])
