"""The two-pass (SIMD) compiled rotation-vector loop (``posekit._fast._rotvec._matrix_from_rotvec``)
against the per-element formula it vectorises, evaluated row by row in Python floats
(``half_angle_poly`` -> ``quat_from_half_angle`` -> ``exp_matrix9`` where θ² ≤ 22, else the
one-element path's libm chain): the same IEEE operations in the same order (no fastmath, no
FMA contraction), so equal to 1 ulp of each matrix's norm (measured: equal), at every block
boundary, with far rows (θ² > 22, NaN, inf) anywhere in a block, on non-contiguous and
batched inputs; against the numpy path to the documented 3 ulp (tests/ops/test_fast.py)."""

import math

import numpy as np
import pytest

from fast_helpers import both, compiled_kernels
from posekit._fast import _rotvec
from posekit.ops import _scalar, so3

compiled = compiled_kernels("matrix_from_rotvec")

BLOCK = _rotvec._ROTVEC_BLOCK


def formula_rows(v):
    """Each row through the scalar formulas, as the loop's two passes and its libm fix-up."""
    out = []
    for x, y, z in np.asarray(v, dtype=float).reshape(-1, 3).tolist():
        t2 = x * x + y * y + z * z
        if t2 <= _scalar.HALF_ANGLE_POLY_MAX:
            c, k = _scalar.half_angle_poly(t2)
            q = _scalar.quat_from_half_angle(c, k, x, y, z, math.sqrt(t2))
        else:
            q = _scalar.quat_from_rotvec_scaled(x, y, z)
        out.append(_scalar.exp_matrix9(*q))
    return np.array(out).reshape(np.shape(v)[:-1] + (3, 3))


def assert_within_1_ulp(ref, got):
    assert ref.shape == got.shape
    assert np.array_equal(np.isnan(ref), np.isnan(got))
    fin = np.isfinite(ref)
    assert np.array_equal(fin, np.isfinite(got))
    tol = np.spacing(1.0)  # every entry of a rotation is ≤ 1 in magnitude
    assert np.all(np.abs(got - ref)[fin] <= tol)


def samples(rng, n):
    """Random vectors within and beyond θ² = 22, tiny ones, exact π, and far rows."""
    v = rng.uniform(-3.5, 3.5, (n, 3))
    v[rng.random(n) < 0.1] *= 1e-6
    v[rng.random(n) < 0.05] *= 5.0  # θ² > 22: the libm fix-up inside a block
    return v


@pytest.mark.parametrize("n", [1, 2, 5, BLOCK - 1, BLOCK, BLOCK + 1, 2 * BLOCK + 3, 3000])
def test_every_block_size_matches_the_formula_row_by_row(n, rng):
    v = samples(rng, n)
    assert_within_1_ulp(formula_rows(v), _rotvec.matrix_from_rotvec(v))


def test_far_rows_at_block_edges_and_alone():
    """NaN, inf, overflowing and large-angle rows at the first, last and middle row of
    blocks; the rows beside them keep their polynomial values."""
    v = np.tile([[0.3, -0.2, 0.1]], (3 * BLOCK, 1))
    bad = [[np.nan, 0, 0], [0, np.inf, 0], [-np.inf, 1, 2], [1e155, 1e155, 0], [0, 0, 2 * np.pi],
           [1e200, 0, 0], [5.0, 0, 0], [np.nan, np.nan, np.nan]]  # fmt: skip
    at = [0, BLOCK - 1, BLOCK, BLOCK + 7, 2 * BLOCK - 1, 2 * BLOCK, 3 * BLOCK - 2, 3 * BLOCK - 1]
    v[at] = bad
    got = _rotvec.matrix_from_rotvec(v)
    assert_within_1_ulp(formula_rows(v), got)
    assert np.isnan(got[[0, BLOCK - 1, BLOCK, 3 * BLOCK - 1]]).all()
    one = so3.matrix_from_rotvec(np.array([0.3, -0.2, 0.1]))
    keep = np.setdiff1d(np.arange(3 * BLOCK), at)
    assert np.allclose(got[keep], one, rtol=0, atol=4 * np.spacing(1.0))


def test_edge_angles_match_the_one_element_path():
    """0, 1e-300, 1e-12, π − 1e-9, π exactly, the θ² = 22 edge: each batch row against the
    single-element call (Python floats, libm) to the documented 3 ulp."""
    axes = np.concatenate([np.eye(3), -np.eye(3), [[1, 1, 1] / np.sqrt(3)]])
    t22 = math.sqrt(_scalar.HALF_ANGLE_POLY_MAX)
    angles = [0.0, 5e-324, 1e-300, 1e-12, 1e-7, np.pi - 1e-9, np.pi, np.nextafter(t22, 0), t22,
              np.nextafter(t22, 9), 2 * np.pi]  # fmt: skip
    v = (axes[:, None, :] * np.array(angles)[None, :, None]).reshape(-1, 3)
    got = so3.matrix_from_rotvec(v)
    for row, R in zip(v, got, strict=True):
        one = so3.matrix_from_rotvec(row)
        assert np.all(np.abs(R - one) <= 3 * np.spacing(1.0)), row
    assert np.array_equal(got[0], np.eye(3))  # θ = 0: the identity exactly
    assert_within_1_ulp(formula_rows(v), got)


def test_layouts_and_batch_shapes_match_the_numpy_path(rng):
    v = samples(rng, 4 * 3 * 401)
    strided = v.reshape(-1, 6)[:, 1:4]  # rows of a wider array: not contiguous
    fortran = np.asfortranarray(v)
    for x in (strided, fortran, v.reshape(4, 3, 401, 1, 3), v[::-1]):
        ref, got = both(so3.matrix_from_rotvec, x)
        assert got.shape == x.shape[:-1] + (3, 3)
        assert np.all(np.abs(got - ref)[np.isfinite(ref)] <= 3 * np.spacing(1.0))
        assert_within_1_ulp(formula_rows(x), got)


def test_empty_batches_and_inputs_left_alone(rng):
    assert so3.matrix_from_rotvec(np.empty((0, 3))).shape == (0, 3, 3)
    assert _rotvec.matrix_from_rotvec(np.empty((2, 0, 3))).shape == (2, 0, 3, 3)
    v = samples(rng, 5000)
    keep = v.copy()
    so3.matrix_from_rotvec(v)
    assert np.array_equal(v, keep)
