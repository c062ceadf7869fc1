"""The array kernels at their edges (session 16): the composition and apply kernels take lists
and any real dtype as float64 and refuse text, bools, complex numbers and None by name (a list
was an AttributeError, a bool mask was composed as logical and/or, a complex array computed);
a batch vee and quat.rotate of inf are NaN without numpy's RuntimeWarning; quat.rotate's
numbers are np.cross's (written out by components); the caller's arrays are never written."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from posekit import SE3, SO3
from posekit.errors import InputError
from posekit.ops import quat, se2, se2_lie, se3, se3_lie, so2, so2_lie, so3, so3_lie, vec

R = SO3.random(rng=3).as_matrix()
X = SE3.random(rng=4).as_matrix()
R2 = so2.matrix_from_angle(0.3)
X2 = se2.from_rt(R2, np.array([1.0, -2.0]))
P = np.array([0.5, -1.0, 2.0])
P2 = np.array([0.5, -1.0])

#: (name, kernel, its valid arguments, the parameter names its refusals must say)
PAIRS = [
    ("so3.compose", so3.compose, (R, R), ("R_AB", "R_BC")),
    ("so3.apply", so3.apply, (R, P), ("R_AB", "p_B")),
    ("se3.compose", se3.compose, (X, X), ("X_AB", "X_BC")),
    ("se3.apply", se3.apply, (X, P), ("X_AB", "p_B")),
    ("se3.apply_vectors", se3.apply_vectors, (X, P), ("X_AB", "v_B")),
    ("se3.from_rt", se3.from_rt, (R, P), ("R", "t")),
    ("so2.compose", so2.compose, (R2, R2), ("R_AB", "R_BC")),
    ("so2.apply", so2.apply, (R2, P2), ("R_AB", "p_B")),
    ("se2.compose", se2.compose, (X2, X2), ("X_AB", "X_BC")),
    ("se2.apply", se2.apply, (X2, P2), ("X_AB", "p_B")),
    ("se2.apply_vectors", se2.apply_vectors, (X2, P2), ("X_AB", "v_B")),
    ("se2.from_rt", se2.from_rt, (R2, P2), ("R", "t")),
    ("so3.inverse", so3.inverse, (R,), ("R_AB",)),
    ("se3.translation", se3.translation, (P,), ("t",)),
    ("se3.Tl", se3.Tl, (P,), ("t",)),
    ("se3.to_homogeneous", se3.to_homogeneous, (P,), ("p",)),
    ("se3.from_homogeneous", se3.from_homogeneous, (np.append(P, 2.0),), ("ph",)),
]
IDS = [k[0] for k in PAIRS]


def _batch(a: np.ndarray) -> np.ndarray:
    return np.stack([a, a, a])


def _wrong(a: np.ndarray):
    yield "None", None
    yield "text", "abc"
    yield "bool", True
    yield "bools", np.ones(a.shape, bool)  # a mask: was composed as logical and/or
    yield "complex", a.astype(complex)  # was computed in complex numbers
    yield "objects", np.full(a.shape, "x", dtype=object)


@pytest.mark.parametrize(("name", "f", "args", "names"), PAIRS, ids=IDS)
@pytest.mark.parametrize("batched", [False, True], ids=["one", "batch"])
def test_wrong_operands_are_refused_by_name(name, f, args, names, batched):
    args = tuple(_batch(a) if batched else a for a in args)
    for k, arg in enumerate(names):
        for what, bad in _wrong(args[k]):
            call = list(args)
            call[k] = bad
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                with pytest.raises((TypeError, InputError)) as info:
                    f(*call)
            assert arg in str(info.value), (what, str(info.value))
            assert "attribute" not in str(info.value), (what, str(info.value))


def _odd(a: np.ndarray):
    yield "list", a.tolist()  # was "'list' object has no attribute 'ndim'"
    yield "tuple", tuple(a.tolist())
    yield "int", np.round(a * 4).astype(np.int64)  # was int64 out of compose
    yield "float32", a.astype(np.float32)  # was float32 out of compose
    yield "big-endian", a.astype(">f8")
    yield "objects", a.astype(object)
    yield "fortran", np.asfortranarray(a)
    ro = a.copy()
    ro.setflags(write=False)
    yield "read-only", ro


@pytest.mark.parametrize(("name", "f", "args", "names"), PAIRS, ids=IDS)
@pytest.mark.parametrize("batched", [False, True], ids=["one", "batch"])
def test_lists_and_odd_dtypes_give_the_float64_answer(name, f, args, names, batched):
    args = tuple(_batch(a) if batched else a for a in args)
    for k in range(len(args)):
        for what, odd in _odd(args[k]):
            keep = np.array(odd, copy=True)
            call = list(args)
            call[k] = odd
            ref = list(args)
            ref[k] = np.array(keep, dtype=np.float64)
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                got = np.asarray(f(*call))
            assert got.dtype == np.float64, (what, got.dtype)
            np.testing.assert_array_equal(got, f(*ref), err_msg=what)
            if isinstance(odd, np.ndarray):
                np.testing.assert_array_equal(odd, keep)  # the caller's array untouched


def test_the_fuzz_case_and_the_mask_that_was_composed():
    with pytest.raises(TypeError, match="p_B"):
        se3.apply(X, None)  # was AttributeError: 'NoneType' object has no attribute 'shape'
    mask = np.array([[1, 1, 0], [0, 1, 0], [0, 0, 1]], dtype=bool)
    with pytest.raises(TypeError, match="R_AB as real numbers"):
        so3.compose(mask, mask)  # was [[T, T, T], ...]: 1 + 1 = True, a logical product
    np.testing.assert_array_equal(
        so3.compose(mask.astype(float).tolist(), mask.astype(int)),
        mask.astype(float) @ mask.astype(float),  # the numbers, as numbers: a 2 in row 0
    )


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from([2, 3, 4]))
def test_one_pair_product_is_matmuls_bits(seed, n):
    """One pair is ``np.dot`` now (0.2 µs less than ``np.matmul``): the same BLAS product (the
    same bits here; compared to a few ulp, as BLAS builds may differ), contiguous or strided."""
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n)) * 10.0 ** rng.integers(-3, 4)
    B = rng.standard_normal((2 * n, 2 * n))[::2, ::2]  # a strided view
    f = {2: so2.compose, 3: so3.compose, 4: se3.compose}[n]
    for got, ref in ((f(A, B), A @ B), (f(B, A), B @ A), (f(A, B), f(A[None], B[None])[0])):
        scale = np.abs(A).max() * np.abs(B).max() * n
        np.testing.assert_allclose(got, ref, rtol=0, atol=8 * np.finfo(float).eps * scale)


@pytest.mark.parametrize(
    ("f", "args", "match"),
    [
        (so3.apply, (R, np.ones(2)), r"points of shape \(\.\.\., 3\)"),
        (se3.apply, (X, np.ones(4)), r"points of shape \(\.\.\., 3\)"),
        (se3.apply_vectors, (X, np.ones(2)), r"vectors of shape \(\.\.\., 3\)"),
        (se3.apply, (np.eye(5), P), r"transforms of shape \(\.\.\., 4, 4\)"),
    ],
)
def test_one_element_shape_errors_still_say_what_was_expected(f, args, match):
    with pytest.raises(InputError, match=match):
        f(*args)


def test_one_element_apply_equals_the_batch():
    for f, M, p in [(so3.apply, R, P), (se3.apply, X, P), (se3.apply_vectors, X, P)]:
        np.testing.assert_array_equal(f(M, p), f(M[None], p[None])[0])
    np.testing.assert_array_equal(se3.apply_vectors(X, P), so3.apply(X[:3, :3], P))
    np.testing.assert_array_equal(se3.apply_vectors(X[:3, :3], P), so3.apply(X[:3, :3], P))


# -- vee of a batch: no RuntimeWarning, the one-element numbers -----------------------------


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    special=st.sampled_from([np.inf, -np.inf, np.nan, 1e308]),
)
def test_batch_vee_of_special_entries_equals_one_by_one_without_a_warning(seed, special):
    rng = np.random.default_rng(seed)
    W = rng.standard_normal((6, 4, 4))
    W.reshape(6, 16)[np.arange(6), rng.integers(0, 16, 6)] = special
    W[0] = special  # every entry special: inf − inf in each component
    keep = W.copy()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's "invalid value encountered in subtract"
        got3 = so3_lie.vee(W[:, :3, :3])
        got6 = se3_lie.vee(W)
        one3 = np.stack([so3_lie.vee(w[:3, :3]) for w in W])
        one6 = np.stack([se3_lie.vee(w) for w in W])
    np.testing.assert_array_equal(got3, one3)
    np.testing.assert_array_equal(got6, one6)
    np.testing.assert_array_equal(got6[:, :3], got3)
    np.testing.assert_array_equal(W, keep)
    assert np.isnan(got3[0]).all() or special == 1e308


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-1e6, 1e6), min_size=6, max_size=6))
def test_batch_vee_is_the_skew_part(xi):
    xi = np.array(xi)
    Xh = se3_lie.hat(np.stack([xi, -xi]))
    Xh[..., :3, :3] += np.diag([1.0, 2.0, 3.0])  # a symmetric part vee ignores
    np.testing.assert_allclose(se3_lie.vee(Xh), np.stack([xi, -xi]), rtol=1e-15, atol=0)
    assert se3_lie.vee(np.zeros((0, 4, 4))).shape == (0, 6)
    assert so3_lie.vee(np.zeros((2, 0, 3, 3))).shape == (2, 0, 3)


# -- quat.rotate: inf without a warning, np.cross's numbers, one = batch ---------------------


def _rotate_by_np_cross(q: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The formula as it was written before (the reference for the numbers)."""
    with np.errstate(invalid="ignore", over="ignore"):
        w, v = q[..., :1], q[..., 1:]
        t = 2.0 * np.cross(v, p)
        return p + w * t + np.cross(v, t)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_rotate_is_the_cross_product_formula_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    q = quat.normalize(rng.standard_normal((7, 4)))
    p = rng.standard_normal((7, 3)) * 10.0 ** rng.integers(-5, 6)
    np.testing.assert_array_equal(quat.rotate(q, p), _rotate_by_np_cross(q, p))
    np.testing.assert_array_equal(quat.rotate(q[3], p[3]), _rotate_by_np_cross(q[3], p[3]))
    np.testing.assert_array_equal(quat.rotate(q[3], p), _rotate_by_np_cross(q[3], p))
    np.testing.assert_array_equal(quat.rotate(q, p[3]), _rotate_by_np_cross(q, p[3]))
    np.testing.assert_allclose(
        quat.rotate(q, p), quat.rotate_sandwich(q, p), atol=1e-14 * abs(p).max()
    )


def test_rotate_matches_scipy():
    Rotation = pytest.importorskip("scipy.spatial.transform").Rotation
    q = quat.normalize(np.random.default_rng(8).standard_normal((50, 4)))
    p = np.random.default_rng(9).standard_normal((50, 3))
    ref = Rotation.from_quat(q[:, [1, 2, 3, 0]]).apply(p)
    np.testing.assert_allclose(quat.rotate(q, p), ref, rtol=0, atol=1e-14)
    np.testing.assert_allclose(quat.rotate(q[0], p[0]), ref[0], rtol=0, atol=1e-14)


@pytest.mark.parametrize("batch", [(), (2,), (2, 3)])
@pytest.mark.parametrize("special", [np.inf, -np.inf, np.nan])
def test_rotate_of_a_special_input_is_not_finite_without_a_warning(batch, special):
    q = np.broadcast_to(np.array([special, 0.5, 0.5, 0.5]), batch + (4,))
    p = np.broadcast_to(np.array([1.0, special, 2.0]), batch + (3,))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's warning from np.cross before
        for got in (quat.rotate(q, P), quat.rotate(quat.normalize(np.ones(4)), p)):
            assert got.shape == batch + (3,)
            assert (~np.isfinite(got)).any(axis=-1).all()  # (w = inf, v finite: ±inf)


def test_rotate_shapes_dtypes_and_input_untouched():
    q = quat.normalize(np.random.default_rng(2).standard_normal((4, 5, 4)))
    p = np.random.default_rng(3).standard_normal((5, 3))
    q_keep, p_keep = q.copy(), p.copy()
    q.setflags(write=False)
    got = quat.rotate(q, p)
    assert got.shape == (4, 5, 3) and got.dtype == np.float64 and got.flags.c_contiguous
    np.testing.assert_array_equal(q, q_keep)
    np.testing.assert_array_equal(p, p_keep)
    p32 = p.astype(np.float32)
    np.testing.assert_array_equal(quat.rotate(q.tolist(), p32), quat.rotate(q, p32.astype(float)))
    assert quat.rotate(np.zeros((0, 4)), np.zeros((0, 3))).shape == (0, 3)
    with pytest.raises(InputError, match="do not broadcast"):
        quat.rotate(q, np.ones((4, 3)))
    with pytest.raises(InputError, match="points"):
        quat.rotate(q[0, 0], [True, False, True])


@pytest.mark.xfail(
    strict=True,
    reason="one pair's product (np.dot, as np.matmul before) of an inf operand draws numpy's "
    "RuntimeWarning (inf * 0); an np.errstate costs ~0.9 us, +140 % of the 0.65 us call, and "
    "np.einsum (which does not warn) is 0.3 us slower and not matmul's bits. ops.so2.compose "
    "of a batch the same (its errstate cost ~2 us, 8 %, at 10^3)",
)
@pytest.mark.parametrize("f", [so3.compose, se3.compose, so2.compose, se2.compose])
def test_one_pair_compose_of_inf_is_quiet(f):
    n = {so3.compose: 3, se3.compose: 4, so2.compose: 2, se2.compose: 3}[f]
    A = np.full((n, n), np.inf)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isnan(f(A, np.eye(n))).any()
        if f is so2.compose:
            assert np.isnan(f(A[None], np.eye(n))).any()


# -- the hunt: more warnings of special values, lists where an ndarray was assumed ----------


@pytest.mark.parametrize("special", [np.inf, -np.inf, np.nan, 1e308])
def test_slerps_of_special_input_are_quiet(special):
    Ra = so2.matrix_from_angle(np.array([0.3, -2.0]))
    q = quat.normalize(np.random.default_rng(1).standard_normal((3, 4)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # inf · 0 in matmul, t Ω overflowing, inf − inf
        so2.slerp(np.eye(2), np.full((2, 2), special), 0.5)
        got = so2.slerp(np.eye(2), Ra, np.array([special, 0.5]))
        assert np.isfinite(got[1]).all()
        got = quat.slerp(q, q[::-1], np.array([special, 0.5, 0.25]))
        assert np.isfinite(got[1:]).all()
        quat.slerp(q, q, np.array([special, 0.5, 0.25]))  # the linear branch (Ω < 1e-6)
        quat.slerp_unit(q, q[::-1], np.array([special, 0.5, 0.25]))


@pytest.mark.parametrize("special", [np.inf, np.nan, 1e308])
def test_planar_angle_of_huge_or_special_entries_is_quiet(special):
    R_big = np.full((2, 2, 2), special)
    X_big = np.zeros((2, 3, 3))
    X_big[:, :2, :2] = special
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # 1e308 + 1e308 overflowed in angle_from_matrix
        assert np.isnan(so2.angle_from_matrix(R_big)).all()
        assert np.isnan(so2_lie.log(R_big)).all()
        assert np.isnan(se2_lie.log(X_big)[..., 0]).all()


@pytest.mark.parametrize("special", [np.inf, -np.inf, np.nan])
def test_planar_vee_of_one_is_quiet_and_the_batch_numbers(special):
    W = np.array([[0.0, -0.25], [0.75, 0.0]])
    X = np.array([[0.0, -0.25, 1.0], [0.75, 0.0, 2.0], [0.0, 0.0, 0.0]])
    np.testing.assert_array_equal(so2_lie.vee(W), so2_lie.vee(W[None])[0])
    np.testing.assert_array_equal(se2_lie.vee(X), se2_lie.vee(X[None])[0])
    np.testing.assert_array_equal(se2_lie.vee(X), [0.5, 1.0, 2.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # one element was numpy's subtraction too
        assert np.isnan(so2_lie.vee(np.full((2, 2), special))).all()
        assert np.isnan(se2_lie.vee(np.full((3, 3), special))[0])


@pytest.mark.xfail(
    strict=True,
    reason="so2_lie.vee / se2_lie.vee of a batch with inf − inf draw numpy's RuntimeWarning: an "
    "np.errstate costs ~1.5 us, +80 % of so2_lie.vee at 10^3 (1.8 us); einsum forms 2.5x slower",
)
def test_planar_vee_of_a_batch_is_quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        so2_lie.vee(np.full((2, 2, 2), np.inf))
        se2_lie.vee(np.full((2, 3, 3), np.inf))


def test_lists_where_the_kernels_assumed_an_ndarray():
    v = [[3.0, 4.0, 12.0], [1.0, 0.0, 0.0]]
    np.testing.assert_array_equal(vec.norm(v), vec.norm(np.array(v)))  # was AttributeError
    np.testing.assert_array_equal(vec.norm(v[0]), 13.0)
    for got, ref in zip(vec.unit(v), vec.unit(np.array(v)), strict=True):
        np.testing.assert_array_equal(got, ref)
    M = (R * 1.0001).tolist()
    np.testing.assert_array_equal(so3.polar_step(M), so3.polar_step(np.array(M)))
    for got, ref in zip(
        so3.axis_angle_from_matrix_eig(R.tolist()), so3.axis_angle_from_matrix_eig(R), strict=True
    ):  # was "list indices must be integers or slices, not tuple"
        np.testing.assert_array_equal(got, ref)
    with pytest.raises(InputError, match=r"\(\.\.\., 3, 3\)"):
        so3.axis_angle_from_matrix_eig(np.eye(4))  # was LAPACK's 4 eigenvalues, silently


def test_covariance_kernels_check_their_covariances():
    from posekit.ops import uncertainty

    S = np.diag([1e-3, 2e-3, 3e-3, 0.1, 0.2, 0.3])
    for bad, err in [(S.astype(bool), TypeError), (S[:3, :3], InputError), (None, TypeError)]:
        with pytest.raises(err, match="S2"):
            uncertainty.compose(X, S, X, bad)  # a mask was propagated as 0s and 1s
        with pytest.raises(err, match=r"\bS\b"):
            uncertainty.inverse(X, bad)
    got = uncertainty.compose(X, S.tolist(), X.tolist(), S)
    ref = uncertainty.compose(X, S, X, S)
    for g, r in zip(got, ref, strict=True):
        np.testing.assert_array_equal(g, r)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # "invalid value encountered in matmul" before
        uncertainty.compose_second_order_terms(S * 1e308, S * 1e308)


@pytest.mark.parametrize("f", [so3.compose, se3.compose, so2.compose, se2.compose])
def test_one_pair_product_of_a_scalar_is_refused_not_a_scaling(f):
    """np.dot of a 0-d operand scales the other: the one-pair path leaves those to matmul,
    which refuses them, as before."""
    for scalar in (2.0, np.float64(2.0), np.array(2.0)):
        with pytest.raises(ValueError, match="dimensions"):
            f(scalar, np.eye(3))
        with pytest.raises(ValueError, match="dimensions"):
            f(np.eye(3), scalar)


def test_norms_of_zero_length_vectors_are_zero():
    np.testing.assert_array_equal(vec.norm(np.zeros((5, 0))), np.zeros(5))  # was a ValueError
    d, n = vec.unit(np.zeros((2, 0)))
    assert d.shape == (2, 0)
    np.testing.assert_array_equal(n, [0.0, 0.0])


def test_extreme_magnitudes_are_quiet_and_whole():
    """Entries of 1e308 or a subnormal norm: numpy's overflow warning before (eig's sign test,
    so2.renormalize's sums, quat.inverse's division), and renormalize gave a half-NaN matrix for
    a multiple of a rotation (whose rotation part is that rotation)."""
    R2s = so2.matrix_from_angle(np.array([0.3, -2.0]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        so3.axis_angle_from_matrix_eig(np.stack([R, R]) * 1e308)
        np.testing.assert_allclose(so2.renormalize(R2s * 1e308), R2s, rtol=0, atol=1e-15)
        assert np.isnan(so2.renormalize(np.full((2, 2, 2), np.inf))).all()
        assert np.isinf(quat.inverse(np.full(4, 1e-320))).all()  # 1/|q| beyond the range
        assert np.isinf(quat.inverse(np.full((2, 4), 1e-320))).all()
    np.testing.assert_allclose(so2.renormalize(R2s * 1.001), R2s, rtol=0, atol=1e-15)
