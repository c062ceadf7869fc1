"""Quaternion -> matrix, compiled loops on flat rows (``4 i + k`` in, ``9 i + j`` out: vectorised
by LLVM) against the numpy reference path bit for bit (the same operations in the same order),
at every vector tail (n mod 4) and on the edge cases: q vs −q, norms 1e-300 … 1e200 and
subnormal, ±0, NaN, inf, zero quaternions (counted); against the textbook expansion in numpy.
"""

import numpy as np
import pytest

from fast_helpers import both, compiled_kernels
from posekit import SO3
from posekit._array import BLOCK
from posekit.ops import quat
from posekit.ops._scalar import matrix_from_quat9, quat_scale

compiled = compiled_kernels("matrix_from_quat", "matrix_from_any_quat")

EPS = np.finfo(np.float64).eps
B = BLOCK
SPECIAL = [np.nan, np.inf, -np.inf, 0.0, -0.0, 1e200, 1e-300, 5e-324, 1e154, 1.0, -1.0]


def textbook(q):
    """``R = (w² − v·v) I + 2 v vᵀ + 2 w [v]×`` of the normalised quaternion, in numpy."""
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, v = q[..., 0], q[..., 1:]
    skew = np.zeros(q.shape[:-1] + (3, 3))
    skew[..., 0, 1], skew[..., 0, 2], skew[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    skew = skew - np.swapaxes(skew, -1, -2)
    dot = np.sum(v * v, axis=-1)
    return ((w * w - dot)[..., None, None] * np.eye(3) + 2 * v[..., :, None] * v[..., None, :]
            + 2 * w[..., None, None] * skew)  # fmt: skip


def any_norm(rng, n):
    q = rng.standard_normal((n, 4)) * 10.0 ** rng.integers(-300, 200, (n, 1))
    k = min(n // 2, 60)
    q[:k] = rng.choice(SPECIAL, (k, 4))
    return q


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 7, 9, 1000, 4097])
def test_any_norm_compiled_equals_numpy_bit_for_bit(rng, n):
    q = any_norm(rng, n)
    (R_ref, z_ref), (R_got, z_got) = both(quat.matrix_from_any_quat, q)
    np.testing.assert_array_equal(R_got, R_ref)  # NaN rows where NaN, the same bits elsewhere
    assert z_got == z_ref == int(np.sum(~np.any(q, axis=-1)))
    nan_rows = np.isnan(R_got).any(axis=(-1, -2))
    assert np.isnan(R_got[nan_rows]).all()  # a bad quaternion gives a whole NaN matrix
    bad = np.isnan(q).any(-1) | np.isinf(q).any(-1) | ~np.any(q, axis=-1)
    np.testing.assert_array_equal(nan_rows, bad)


@pytest.mark.parametrize("n", [1, 3, 4, 6, 1000, 4097])
def test_unit_compiled_equals_numpy_bit_for_bit_and_the_textbook(rng, n):
    q = quat.normalize(rng.standard_normal((n, 4)))
    q[: min(n, 3)] = [[1.0, 0, 0, 0], [0, -1.0, 0, 0], [0.5, -0.5, 0.5, -0.5]][: min(n, 3)]
    ref, got = both(quat.matrix_from_quat, q)
    np.testing.assert_array_equal(got, ref)
    np.testing.assert_allclose(got, textbook(q), rtol=0, atol=8 * EPS)
    np.testing.assert_array_equal(quat.matrix_from_quat(-q), got)  # (−x)(−y) = xy exactly
    np.testing.assert_array_equal(SO3.from_quat(q).as_matrix(), quat.matrix_from_any_quat(q)[0])


def test_batch_shapes_and_strided_input(rng):
    q = any_norm(rng, 60).reshape(3, 5, 4, 4)[:, ::2]  # not contiguous, batch (3, 3, 4)
    (R_ref, _), (R_got, _) = both(quat.matrix_from_any_quat, q)
    assert R_got.shape == (3, 3, 4, 3, 3)
    np.testing.assert_array_equal(R_got, R_ref)
    np.testing.assert_array_equal(R_got, quat.matrix_from_any_quat(q.copy())[0])


def scalar_reference(q):
    """Each quaternion through the plain-float formula (``quat_scale``, ``matrix_from_quat9``)."""
    rows = [matrix_from_quat9(*quat_scale(*map(float, r))) for r in q.reshape(-1, 4)]
    return np.array(rows).reshape(q.shape[:-1] + (3, 3))


@pytest.mark.parametrize("n", [1, B - 1, B, B + 1, 2 * B + 3])
def test_numpy_blocks_equal_the_scalar_formula_and_the_compiled_loop(rng, n):
    """At the block edges of the numpy path: every row the plain-float formula, bit for bit;
    the unit path the same with scale 2; the caller's (strided) array untouched."""
    base = any_norm(rng, 2 * n).reshape(n, 2, 4)[::-1]  # the special rows last
    q = base[:, 1]  # not contiguous
    q[n // 2] = [0.0, 0.0, 0.0, 0.0]
    q[min(B, n - 1)] = [1e200, -1e200, 0.0, 3e199]  # a block's first row: rescaled
    keep = q.copy()
    (R_ref, z_ref), (R_got, z_got) = both(quat.matrix_from_any_quat, q)
    np.testing.assert_array_equal(R_ref, scalar_reference(q))
    np.testing.assert_array_equal(R_got, R_ref)
    assert z_ref == z_got == int(np.sum(~np.any(q, axis=-1)))
    np.testing.assert_array_equal(q, keep)
    u = quat.normalize(rng.standard_normal((n, 4)))
    U_ref, U_got = both(quat.matrix_from_quat, u)
    unit = [matrix_from_quat9(*map(float, r), 2.0) for r in u]
    np.testing.assert_array_equal(U_ref, np.array(unit).reshape(n, 3, 3))
    np.testing.assert_array_equal(U_got, U_ref)
