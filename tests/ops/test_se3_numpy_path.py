"""The numpy path (``POSEKIT_NO_COMPILE``) of apply / apply_vectors / the SE(3) inverse: the
blocked ``einsum`` kernels against the formulas written out entry by entry, across block
boundaries, batch shapes, strided inputs, a single transform, NaN/inf rows and empty batches."""

import numpy as np
import pytest

from posekit import _fast
from posekit._array import BLOCK
from posekit.ops import quat, se3, so3


@pytest.fixture(autouse=True)
def numpy_path():
    _fast.disable()
    yield
    _fast.enable()


def rotations(rng, n):
    return quat.matrix_from_quat(quat.normalize(rng.standard_normal((n, 4))))


def written_out(M, p, translate):
    """``R p (+ t)`` entry by entry, left to right (the single-element formula)."""
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    rows = [M[..., r, 0] * x + M[..., r, 1] * y + M[..., r, 2] * z for r in range(3)]
    if translate:
        rows = [row + M[..., r, 3] for r, row in enumerate(rows)]
    return np.stack(rows, axis=-1)


def inverse_written_out(X):
    R, t = X[..., :3, :3], X[..., :3, 3]
    out = np.zeros(X.shape)
    out[..., :3, :3] = np.swapaxes(R, -1, -2)
    for r in range(3):
        out[..., r, 3] = -(
            R[..., 0, r] * t[..., 0] + R[..., 1, r] * t[..., 1] + R[..., 2, r] * t[..., 2]
        )
    out[..., 3, 3] = 1.0
    return out


@pytest.mark.parametrize("n", [1, 5, BLOCK - 1, BLOCK, 2 * BLOCK + 3])
def test_per_point_kernels_equal_the_written_out_formulas(rng, n):
    R = rotations(rng, n)
    p = rng.standard_normal((n, 3)) * 10.0
    X = se3.from_rt(R, rng.standard_normal((n, 3)))
    np.testing.assert_allclose(so3.apply(R, p), written_out(R, p, False), rtol=0, atol=1e-13)
    np.testing.assert_allclose(se3.apply(X, p), written_out(X, p, True), rtol=0, atol=1e-13)
    np.testing.assert_allclose(
        se3.apply_vectors(X, p), written_out(X, p, False), rtol=0, atol=1e-13
    )
    np.testing.assert_allclose(se3.inverse(X), inverse_written_out(X), rtol=0, atol=1e-14)
    np.testing.assert_allclose(
        se3.compose(X, se3.inverse(X)), np.broadcast_to(np.eye(4), X.shape), atol=1e-14
    )


def test_one_transform_for_many_points_and_batch_shapes(rng):
    R = rotations(rng, 6).reshape(2, 3, 3, 3)
    p = rng.standard_normal((2, 3, 3))
    X = se3.from_rt(R, rng.standard_normal((2, 3, 3)))
    assert so3.apply(R, p).shape == (2, 3, 3)
    np.testing.assert_allclose(so3.apply(R, p), written_out(R, p, False), atol=1e-14)
    np.testing.assert_allclose(se3.inverse(X), inverse_written_out(X), atol=1e-14)
    many = rng.standard_normal((BLOCK + 7, 3))
    for M, translate in ((R[0, 0], False), (X[1, 2], True)):
        act = se3.apply if translate else so3.apply
        np.testing.assert_allclose(act(M, many), written_out(M, many, translate), atol=1e-14)
    np.testing.assert_allclose(
        se3.apply_vectors(X[0, 0], many), written_out(X[0, 0], many, False), atol=1e-14
    )
    # broadcasting of unequal batch shapes still works (matmul's rules)
    np.testing.assert_allclose(so3.apply(R[:, :1], p), written_out(R[:, :1], p, False), atol=1e-14)


def test_strided_inputs_are_read_and_never_modified(rng):
    X = se3.from_rt(rotations(rng, 2 * BLOCK + 2), rng.standard_normal((2 * BLOCK + 2, 3)))
    p = rng.standard_normal((3, 2 * BLOCK + 2)).T  # a transposed view: not C-contiguous
    Xs = X[::2]
    keep_X, keep_p = X.copy(), p.copy()
    np.testing.assert_allclose(se3.apply(Xs, p[::2]), written_out(Xs, p[::2], True), atol=1e-13)
    np.testing.assert_allclose(
        so3.apply(Xs[:, :3, :3], p[::2]), written_out(Xs, p[::2], False), atol=1e-13
    )
    np.testing.assert_allclose(se3.inverse(Xs), inverse_written_out(Xs), atol=1e-14)
    np.testing.assert_array_equal(X, keep_X)
    np.testing.assert_array_equal(p, keep_p)


def test_nan_and_inf_rows_give_nan_there_only_and_no_warning(rng):
    n = BLOCK + 10
    X = se3.from_rt(rotations(rng, n), rng.standard_normal((n, 3)))
    p = rng.standard_normal((n, 3))
    p[3, 1], p[BLOCK + 2, 0] = np.nan, np.inf
    X[5, 0, 0], X[7, 2, 3] = np.nan, np.inf
    with np.errstate(all="raise"):  # any RuntimeWarning would raise here
        out, vec = se3.apply(X, p), so3.apply(X[:, :3, :3], p)
        inv = se3.inverse(X)
    assert np.isnan(out[3]).any() and np.isnan(vec[3]).any() and np.isnan(out[5, 0])
    assert np.isinf(out[7, 2]) and not np.isfinite(inv[7, :3, 3]).all()
    assert not np.isnan(out[BLOCK + 2]).all()  # inf · R: ±inf or NaN, never a finite number
    assert not np.isfinite(out[BLOCK + 2]).all()
    bad = np.zeros(n, bool)
    bad[[3, 5, 7, BLOCK + 2]] = True
    assert np.isfinite(out[~bad]).all() and np.isfinite(inv[~bad]).all()
    keep = np.ones(n, bool)
    keep[5] = False  # a NaN in R: the whole inverse NaN (review 13), the others exact rows
    assert np.isnan(inv[5]).all()
    np.testing.assert_array_equal(inv[keep, 3], np.broadcast_to([0.0, 0.0, 0.0, 1.0], (n - 1, 4)))


def test_empty_batches():
    assert so3.apply(np.zeros((0, 3, 3)), np.zeros((0, 3))).shape == (0, 3)
    assert se3.apply(np.zeros((0, 4, 4)), np.zeros((0, 3))).shape == (0, 3)
    assert se3.inverse(np.zeros((0, 4, 4))).shape == (0, 4, 4)
    assert so3.apply(np.eye(3), np.zeros((0, 3))).shape == (0, 3)
