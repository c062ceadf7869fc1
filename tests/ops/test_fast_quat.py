"""The fused quaternion kernels (issue #16): quaternions of any norm -> matrix in one pass
(``2/|q|²`` in place of normalising), ``SO3.as_quat`` in one pass, the unrolled compose.

Compiled (numba) against the numpy reference path to ≤ 2 ulp of each element's magnitude, on
seeded random samples and the edge cases: q vs −q, norms 1e-300 … 1e200 and subnormal, NaN,
inf, zero (refused by name); against the textbook matrix written out in numpy and scipy.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from fast_helpers import both, compiled_kernels
from posekit import SO3, InputError, _fast
from posekit.ops import quat, so3
from posekit.ops._scalar import quat_scale

EPS = np.finfo(np.float64).eps


compiled = compiled_kernels()


def assert_ulp(ref, got, n=2.0):
    """Same NaN pattern; elsewhere ``|got − ref| ≤ n`` ulp of the largest entry's magnitude
    (the entries of a rotation matrix or a unit quaternion are ≤ 1)."""
    ref, got = np.asarray(ref), np.asarray(got)
    assert ref.shape == got.shape
    assert np.array_equal(np.isnan(ref), np.isnan(got))
    fin = ~np.isnan(ref)
    assert np.all(np.abs(got - ref)[fin] <= n * EPS)


def textbook(q):
    """The rotation matrix of the normalised quaternion, the expansion written out in numpy."""
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def any_norm_quats(rng):
    """Random quaternions of norms 10^-300 … 10^200 (and subnormal), q and −q, exact axes."""
    q = rng.standard_normal((3000, 4))
    scales = 10.0 ** rng.integers(-300, 200, (3000, 1))
    scales[:300] = 1.0
    scales[300:320] = 5e-324 * 2.0 ** rng.integers(0, 40, (20, 1))  # subnormal
    special = [[1, 0, 0, 0], [-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 0], [0.0, -0.0, 0, 1],
               [1, 1e-300, 0, 0], [1e-300, 1, 0, 0], [1e200, 1e200, 0, 0], [1e154, 1e154, 1, 1],
               [1e-160, 0, 0, 1e-160], [2.0, 0, 0, 0], [0.5, 0.5, 0.5, 0.5]]  # fmt: skip
    qs = q * scales
    return np.concatenate([qs, -qs[:200], np.array(special, dtype=float)])


def test_any_norm_quat_matrix_compiled_equals_numpy_and_textbook(rng):
    q = any_norm_quats(rng)
    (R_ref, z_ref), (R_got, z_got) = both(quat.matrix_from_any_quat, q)
    assert z_ref == z_got == 0
    assert_ulp(R_ref, R_got)
    big = np.max(np.abs(q), axis=-1, keepdims=True)  # textbook on the rescaled quaternion
    assert np.allclose(R_got, textbook(q / big), rtol=0, atol=8 * EPS)
    RtR = np.swapaxes(R_got, -1, -2) @ R_got
    assert np.abs(RtR - np.eye(3)).max() < 8 * EPS
    assert np.allclose(np.linalg.det(R_got), 1.0, rtol=0, atol=8 * EPS)
    ref_sp = Rotation.from_quat((q / big)[:, [1, 2, 3, 0]]).as_matrix()  # peer cross-check
    assert np.allclose(R_got, ref_sp, rtol=0, atol=8 * EPS)


def test_q_and_minus_q_give_the_same_matrix_on_both_paths(rng):
    q = any_norm_quats(rng)
    for path in both(lambda a: quat.matrix_from_any_quat(a)[0], np.concatenate([q, -q])):
        assert np.array_equal(path[: len(q)], path[len(q) :])  # (−x)(−y) = xy exactly


def test_nan_inf_zero_policy_and_the_zero_count(rng):
    q = rng.standard_normal((5000, 4))
    q[[3, 10, 20, 30, 40]] = [[np.nan, 0, 0, 0], [1, np.inf, 0, 0], [0, 0, 0, 0],
                              [-0.0, 0, -0.0, 0], [-np.inf, np.nan, 1, 1]]  # fmt: skip
    (R_ref, z_ref), (R_got, z_got) = both(quat.matrix_from_any_quat, q)
    assert z_ref == z_got == 2
    assert_ulp(R_ref, R_got)
    bad = np.isnan(R_got).any(axis=(-1, -2))
    assert np.flatnonzero(bad).tolist() == [3, 10, 20, 30, 40]
    assert np.isnan(R_got[bad]).all()  # a NaN rotation, never a finite one


def test_single_element_is_the_batch_formula(rng):
    q = any_norm_quats(rng)[::37]
    batch = quat.matrix_from_any_quat(q)[0]
    for k in range(len(q)):
        one, zeros = quat.matrix_from_any_quat(q[k])
        assert zeros == 0
        assert_ulp(batch[k], one)
    assert quat.matrix_from_any_quat(np.zeros(4))[1] == 1
    assert np.isnan(quat.matrix_from_any_quat(np.array([np.nan, 0, 0, 1]))[0]).all()
    assert quat_scale(0.0, 0.0, 0.0, 0.0)[4] != quat_scale(0.0, 0.0, 0.0, 0.0)[4]  # NaN


@pytest.mark.parametrize("compiled_path", [True, False])
def test_so3_from_quat_refuses_zero_and_keeps_the_input(rng, compiled_path):
    if not compiled_path:
        _fast.disable()
    try:
        q = rng.standard_normal((3000, 4)) * 1e-200
        before = q.copy()
        S = SO3.from_quat(q)
        assert np.array_equal(q, before) and not np.shares_memory(S.as_matrix(), q)
        assert np.allclose(S.as_matrix(), textbook(q * 1e200), rtol=0, atol=8 * EPS)
        q[17] = 0.0
        with pytest.raises(InputError, match="non-zero quaternions"):
            SO3.from_quat(q)
        with pytest.raises(InputError, match="non-zero quaternions"):
            SO3.from_quat(q[17])
        assert np.isnan(SO3.from_quat(np.array([[1.0, np.inf, 0, 0]] * 3000)).as_matrix()).all()
    finally:
        _fast.enable()


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(-1, 1, allow_nan=False), min_size=4, max_size=4),
    st.integers(-300, 300),
)
def test_property_any_norm_gives_the_rotation_of_the_direction(c, e):
    q = np.array(c) * 10.0**e
    if not np.any(np.array(c)):
        with pytest.raises(InputError):
            SO3.from_quat(q)
        return
    R = SO3.from_quat(np.tile(q, (3000, 1))).as_matrix()  # the compiled batch
    big = np.max(np.abs(q))
    assert np.allclose(R, textbook(q / big), rtol=0, atol=8 * EPS)
    assert_ulp(SO3.from_quat(q).as_matrix(), R[0])  # single element: the same formula


def test_as_quat_in_one_pass_equals_canonical_of_quat_from_matrix(rng):
    half = [
        np.diag([1.0, -1, -1]),
        np.diag([-1.0, 1, -1]),
        np.diag([-1.0, -1, 1]),
        [[0, -1, 0], [-1, 0, 0], [0, 0, -1]],
        [[0, 1, 0], [1, 0, 0], [0, 0, -1]],
        [[-0.28, -0.96, 0], [-0.96, 0.28, 0], [0, 0, -1]],
    ]  # w = 0 exactly; the last:
    # quat_from_matrix gives (0, -0.6, 0.8, 0), largest component positive: canonical flips it
    R = np.concatenate([quat.matrix_from_quat(quat.normalize(rng.standard_normal((4000, 4)))),
                        np.repeat(np.array(half), 10, axis=0)])  # fmt: skip
    R[100, 0, 0] = np.nan
    ref, got = both(lambda M: SO3._unchecked(M).as_quat(), R)
    assert_ulp(ref, got, n=0)  # a sign flip of the same quaternion: exact
    assert_ulp(quat.canonical(quat.quat_from_matrix(R)), got, n=0)
    assert np.isnan(got[100]).all()
    fine = ~np.isnan(got).any(-1)
    assert (got[fine, 0] >= 0).all()
    tail = got[4000:]
    assert (tail[:, 0] == 0).all()
    assert all(next(c for c in row[1:] if c != 0) > 0 for row in tail)
    assert np.allclose(tail[-1], [0, 0.6, -0.8, 0], rtol=0, atol=4 * EPS)
    back = quat.matrix_from_quat(got[:4000][fine[:4000]])
    assert np.allclose(back, R[:4000][fine[:4000]], rtol=0, atol=8 * EPS)


def test_unrolled_compose_is_matmul(rng):
    R = quat.matrix_from_quat(quat.normalize(rng.standard_normal((3000, 4))))
    X = np.tile(np.eye(4), (3000, 1, 1))
    X[:, :3, :3], X[:, :3, 3] = R, rng.standard_normal((3000, 3))
    for A in (R, X):
        ref, got = both(so3.compose if A is R else np.matmul, A, A[::-1])
        assert_ulp(np.matmul(A, A[::-1]), got, n=4 if A is X else 2)
        assert_ulp(ref, got, n=4 if A is X else 2)
        assert_ulp(np.matmul(A[:1], A), so3.compose(A[:1], A), n=4)  # one broadcasting


def test_multiply_fast_path_and_the_others_agree(rng):
    q1, q2 = quat.normalize(rng.standard_normal((2, 3000, 4)))
    ref, got = both(quat.multiply, q1, q2)
    assert_ulp(ref, got)
    assert_ulp(got, quat.multiply(np.asfortranarray(q1), q2[::1]))  # non-contiguous: general
    assert_ulp(got, quat.multiply(q1.tolist(), q2))  # a list: converted
    assert_ulp(
        got[:5], np.array([quat.multiply(a, b) for a, b in zip(q1[:5], q2[:5], strict=True)])
    )
    w1, x1, y1, z1 = q1.T
    w2, x2, y2, z2 = q2.T  # the Hamilton product written out
    hamilton = np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                         w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], -1)  # fmt: skip
    assert_ulp(hamilton, got)


def test_as_matrix_is_always_the_caller_s_own_copy(rng):
    q = rng.standard_normal((3000, 4))
    S = SO3.from_quat(q)
    m = S.as_matrix()
    m[0] = 7.0  # a named object's state is never the caller's array
    assert not np.shares_memory(m, S._m) and np.isfinite(S._m).all() and S._m[0, 0, 0] != 7.0
    views = (S.inv().as_matrix(), SO3._unchecked(S._m).as_matrix(), [S][0].as_matrix())
    assert not any(np.shares_memory(v, S._m) for v in views)  # views and shared arrays: copies
    assert not np.shares_memory(next(map(SO3.as_matrix, [S])), S._m)
    fresh = SO3.from_quat(q).as_matrix()  # a temporary too (no reference-count tricks)
    assert np.array_equal(fresh, quat.matrix_from_any_quat(q)[0])
    assert fresh.flags.writeable
