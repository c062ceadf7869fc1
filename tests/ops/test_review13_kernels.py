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


def _homogeneous(R: np.ndarray, t) -> np.ndarray:
    n = R.shape[-1] + 1
    X = np.zeros(R.shape[:-2] + (n, n))
    X[..., :-1, :-1] = R
    X[..., :-1, -1] = t
    X[..., -1, -1] = 1.0
    return X


def _blocks(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """[[R_A R_B, R_A p_B + p_A], [0, 1]] by blocks (the reference)."""
    k = A.shape[-1] - 1
    with np.errstate(invalid="ignore"):
        t = np.einsum("...ij,...j->...i", A[..., :k, :k], B[..., :k, k]) + A[..., :k, k]
    return _homogeneous(A[..., :k, :k] @ B[..., :k, :k], t)


@pytest.mark.parametrize("compiled", (False, True))
@pytest.mark.parametrize("bad", (np.nan, np.inf))
def test_se3_compose_keeps_a_non_finite_translation_out_of_the_rotation(compiled, bad):
    # the 4x4 product met NaN · 0: X(p = (nan, 0, 0)) @ Y had a NaN rotation row (an SE3 whose
    # rotation was neither a rotation nor whole NaN; apply_vectors gave a NaN component), and
    # Y @ X a NaN bottom row. The numpy batch path and the compiled one alike (one pair is the
    # plain product: test_one_pair_is_the_plain_product below).
    from posekit import _fast
    from posekit.ops import se3

    rng = np.random.default_rng(1301)
    n = 300  # past the compiled kernels' size threshold
    R = se3_lie.exp(np.concatenate([rng.normal(size=(n, 3)), np.zeros((n, 3))], -1))[..., :3, :3]
    A = _homogeneous(R, rng.normal(size=(n, 3)))
    B = _homogeneous(R[::-1], rng.normal(size=(n, 3)))
    A[5, 0, 3] = bad
    B[7, 2, 3] = bad
    A[9] = np.nan  # a whole-NaN element stays whole NaN
    try:
        if compiled:
            assert _fast.load()
            _fast.enable()
        else:
            _fast.disable()
        for X, Y in ((A, B), (B, A)):
            C = se3.compose(X, Y)
            ref = _blocks(X, Y)
            ref[9] = np.nan
            np.testing.assert_allclose(C, ref, rtol=1e-14, atol=1e-14)
            assert np.isnan(C[9]).all()
            for i in (5, 7):  # one element against a batch
                np.testing.assert_allclose(se3.compose(X[i], Y)[i], ref[i], rtol=1e-14, atol=1e-14)
    finally:
        _fast.enable()


def test_se3_objects_with_a_nan_translation_compose_to_a_rotation():
    from posekit import SE3, SO3

    X = SE3.stack([SE3(np.eye(3), [np.nan, 0.0, 0.0])] * 2)
    Y = SE3.rx(0.1)
    for Z in (X @ Y, Y @ X, X @ SE3.stack([Y, Y]), X.plus(np.ones(6) * 0.1)):
        assert np.isfinite(Z.rotation.as_matrix()).all()
        M = Z.as_matrix()
        assert np.array_equal(M[..., 3, :], np.broadcast_to([0.0, 0.0, 0.0, 1.0], M.shape[:-1]))
    assert (X @ Y)[0].rotation == SO3.rx(0.1)
    np.testing.assert_allclose(
        (X @ Y)[0].apply_vectors([0.0, 1.0, 0.0]), [0.0, np.cos(0.1), np.sin(0.1)]
    )


@pytest.mark.parametrize("group", ("SE3", "SE2"))
def test_one_pair_is_the_plain_product(group):
    """One pair of elements is numpy's 4x4 (3x3) product: any check of it cost 0.3-0.5 µs,
    +30-50 % on the most frequent call (measured, session 13), so there a NaN translation spreads
    NaN into the product's rotation rows, where a batch keeps it in the translation."""
    import posekit as pk

    cls = getattr(pk, group)
    if group == "SE3":
        X, Y = pk.SE3(np.eye(3), [np.nan, 0.0, 0.0]), pk.SE3.rx(0.1)
    else:
        X, Y = pk.SE2(0.3, [np.nan, 1.0]), pk.SE2(0.2, [1.0, 1.0])
    np.testing.assert_array_equal((X @ Y).as_matrix(), X.as_matrix() @ Y.as_matrix())
    assert np.isnan((X @ Y).as_matrix()[0, :-1]).all()
    batch = cls.stack([X, X]) @ Y
    assert np.isfinite(batch.rotation.as_matrix()).all()


def test_se2_compose_keeps_a_nan_translation_out_of_the_rotation():
    from posekit import SE2, SO2
    from posekit.ops import se2

    X = SE2.stack([SE2(0.3, [np.nan, 1.0])] * 2)
    Y = SE2(0.2, [1.0, 1.0])
    for Z in (X @ Y, Y @ X, SE2.stack([X[0], Y]) @ Y):
        assert np.isfinite(Z.rotation.as_matrix()).all()
        assert np.array_equal(Z.as_matrix()[..., 2, :2], np.zeros(Z.shape + (2,)))
        assert np.all(Z.as_matrix()[..., 2, 2] == 1.0)
    assert (X @ Y)[0].rotation == SO2(0.5)
    A = np.stack([X[0].as_matrix(), Y.as_matrix()])
    np.testing.assert_allclose(se2.compose(A, A[::-1]), _blocks(A, A[::-1]), rtol=1e-14)


@pytest.mark.parametrize("compiled", (False, True))
def test_se3_inverse_of_a_nan_element_is_whole_nan(compiled):
    # the inverse of an all-NaN element came back with a (0, 0, 0, 1) bottom row (one matrix,
    # numpy blocks and the compiled loop alike); SE2's inverse (through from_rt) is whole NaN
    from posekit import _fast
    from posekit.ops import se3

    X = se3_lie.exp(np.random.default_rng(4).normal(size=(300, 6)))
    X[3] = np.nan
    X[4, :3, :3] = np.nan  # a NaN rotation beside a finite translation
    X[5, 1, 3] = np.inf  # an infinite translation alone: stays in the translation
    try:
        _fast.enable() if compiled else _fast.disable()
        if compiled:
            assert _fast.load()
        Y = se3.inverse(X)
        assert np.isnan(Y[3]).all() and np.isnan(Y[4]).all()
        assert np.isfinite(Y[5, :3, :3]).all() and np.array_equal(Y[5, 3], [0.0, 0.0, 0.0, 1.0])
        assert not np.isfinite(Y[5, :3, 3]).all()
        fine = np.ones(300, bool)
        fine[3:6] = False
        np.testing.assert_allclose(
            Y[fine] @ X[fine], np.broadcast_to(np.eye(4), (297, 4, 4)), atol=1e-12
        )
        assert np.isnan(se3.inverse(X[3])).all() and np.isnan(se3.inverse(X[4])).all()
        assert np.array_equal(se3.inverse(X[7]), Y[7])
    finally:
        _fast.enable()


@pytest.mark.parametrize("compiled", (False, True))
@pytest.mark.parametrize("bad", (np.inf, -np.inf, np.nan))
def test_se3_and_se2_log_of_a_non_finite_translation_has_an_all_nan_v(compiled, bad):
    # log of X(R, p = (inf, 0, 0)) gave (ω, inf, nan, nan): ±inf beside NaN in v (one matrix,
    # numpy blocks, compiled loop), and SE2's log warned; ω stays (the rotation is finite, as a
    # NaN translation stays in the translation), v is all NaN
    import warnings

    from posekit import _fast

    X = se3_lie.exp(np.random.default_rng(9).normal(size=(300, 6)))
    X[2, 0, 3] = bad
    X[3, 0, 3] = bad
    X[3, :3, :3] = np.eye(3)
    try:
        _fast.enable() if compiled else _fast.disable()
        if compiled:
            assert _fast.load()
        out = se3_lie.log(X)
        assert np.isnan(out[2:4, 3:]).all() and np.isfinite(out[2:4, :3]).all()
        assert np.isfinite(np.delete(out, [2, 3], axis=0)).all()
        for i in (2, 3):
            one = se3_lie.log(X[i])
            assert np.isnan(one[3:]).all()
            np.testing.assert_allclose(one[:3], out[i, :3], rtol=0, atol=1e-15)
        assert np.array_equal(out[3, :3], [0.0, 0.0, 0.0])
    finally:
        _fast.enable()
    Y = np.eye(3)
    Y[:2, :2] = [[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]]
    Y[1, 2] = bad
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for got in (se2_lie.log(Y), se2_lie.log(np.stack([Y, np.eye(3)]))[0]):
            assert np.isnan(got[1:]).all() and abs(got[0] - 0.3) < 1e-15
        assert np.array_equal(se2_lie.log(np.stack([Y, np.eye(3)]))[1], np.zeros(3))


@pytest.mark.parametrize("bad", (np.inf, -np.inf))
def test_euler_previous_that_is_infinite_gives_nan_not_inf(bad):
    # as_ypr(previous=[inf, 0, 0]) returned yaw = inf (unwrapped to within π of inf); a NaN
    # previous gives NaN there, and an infinite angle is no angle either
    from posekit import SO3

    R = SO3.from_ypr(0.3, 0.2, 0.1)
    got = R.as_ypr(previous=[bad, 0.2, 0.1])
    assert np.isnan(got[0]) and np.allclose(got[1:], [0.2, 0.1], atol=1e-15)
    np.testing.assert_allclose(R.as_ypr(previous=[0.3, 0.2, 0.1]), [0.3, 0.2, 0.1], atol=1e-15)
    batch = SO3.stack([R, R]).as_ypr(previous=[[bad, 0.2, 0.1], [2 * np.pi + 0.3, 0.2, 0.1]])
    assert np.isnan(batch[0, 0]) and abs(batch[1, 0] - (2 * np.pi + 0.3)) < 1e-14
