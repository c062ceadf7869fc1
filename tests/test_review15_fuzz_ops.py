"""Wrong input to the array kernels of posekit.ops: text, None, a dict, bools, complex numbers,
ragged lists are refused with a posekit TypeError/InputError naming the argument (they were
True → 1 rad, a mask → 0s and 1s, a dropped imaginary part with a ComplexWarning, None → NaN
or numpy's bare "could not convert" / "inhomogeneous" ValueError); big-endian, float16, int8,
Fortran-ordered, negative-stride and read-only arrays give the float64 answer, and the
caller's array is never written (session 15, lens: every public function against wrong input)."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from posekit import SO3
from posekit._array import floats
from posekit.errors import InputError
from posekit.ops import quat, se2_lie, se3, se3_lie, so2_lie, so3, so3_lie

R = SO3.random(rng=1).as_matrix()
V3 = np.array([0.1, -0.2, 0.3])
V6 = np.array([0.1, -0.2, 0.3, 1.0, 2.0, -3.0])
Q = np.array([0.5, 0.5, 0.5, 0.5])
X = np.eye(4)
X[:3, :3], X[:3, 3] = R, [1.0, 2.0, 3.0]

#: (name, kernel, its valid argument, the parameter name its refusal must say)
KERNELS = [
    ("so3.exp", so3.exp, V3, "v"),
    ("so3.log", so3.log, R, "R"),
    ("so3.matrix_from_rotvec", so3.matrix_from_rotvec, V3, "v"),
    ("so3.rotvec_from_matrix", so3.rotvec_from_matrix, R, "R"),
    ("so3.project", so3.project, R, "M"),
    ("so3.orthonormality_error", so3.orthonormality_error, R, "R"),
    ("so3.rx", so3.rx, np.array([0.3, 0.4]), "angle"),
    ("so3_lie.hat", so3_lie.hat, V3, "w"),
    ("so3_lie.vee", so3_lie.vee, so3_lie.hat(V3), "W"),
    ("so3_lie.jac_left", so3_lie.jac_left, V3, "w"),
    ("so3_lie.jac_right_inv", so3_lie.jac_right_inv, V3, "w"),
    ("se3.inverse", se3.inverse, X, "X_AB"),
    ("se3_lie.exp", se3_lie.exp, V6, "xi"),
    ("se3_lie.log", se3_lie.log, X, "X"),
    ("se3_lie.hat", se3_lie.hat, V6, "xi"),
    ("se3_lie.adjoint", se3_lie.adjoint, X, "X"),
    ("se3_lie.jac_left", se3_lie.jac_left, V6, "xi"),
    ("se2_lie.exp", se2_lie.exp, V3, "xi"),
    ("se2_lie.jac_left_inv", se2_lie.jac_left_inv, V3, "xi"),
    ("so2_lie.exp", so2_lie.exp, np.array([0.3]), "theta"),
    ("so2_lie.log", so2_lie.log, so2_lie.exp(np.array([0.3])), "R"),
    ("quat.matrix_from_quat", quat.matrix_from_quat, Q, "q"),
    ("quat.quat_from_matrix", quat.quat_from_matrix, R, "R"),
    ("quat.canonical", quat.canonical, Q, "q"),
    ("quat.rotvec_from_quat", quat.rotvec_from_quat, Q, "quaternions"),
]
IDS = [k[0] for k in KERNELS]


def _wrong(a):
    yield "text", "abc"
    yield "None", None
    yield "dict", {"a": 1}
    yield "bool", True
    yield "bools", np.ones(a.shape, bool)  # a mask: was computed as 0s and 1s
    yield "complex", a.astype(complex)  # was a ComplexWarning, the imaginary part dropped
    yield "objects", np.full(a.shape, "x", dtype=object)
    if a.ndim:
        yield "ragged", [a.tolist(), a.tolist()[:-1]]  # numpy's "inhomogeneous shape"


@pytest.mark.parametrize(("name", "f", "a", "arg"), KERNELS, ids=IDS)
def test_wrong_input_is_refused_by_name(name, f, a, arg):
    for what, bad in _wrong(a):
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a ComplexWarning is a failure too
            with pytest.raises((TypeError, InputError)) as info:
                f(bad)
        msg = str(info.value)
        assert arg in msg, (what, msg)
        assert "inhomogeneous" not in msg or "expected" in msg, (what, msg)
        assert "could not convert" not in msg, (what, msg)


def _odd_views(a):
    yield "big-endian", a.astype(">f8")
    yield "float16", a.astype(np.float16).astype(np.float64).astype(np.float16)
    yield "object floats", a.astype(object)
    yield "list", a.tolist()
    two = np.stack([a, a])
    yield "fortran", np.asfortranarray(two)
    yield "negative stride", two[::-1]
    ro = a.copy()
    ro.setflags(write=False)
    yield "read-only", ro


@pytest.mark.parametrize(("name", "f", "a", "arg"), KERNELS, ids=IDS)
def test_odd_but_valid_arrays_give_the_float64_answer(name, f, a, arg):
    for what, odd in _odd_views(a):
        keep = np.array(odd, copy=True)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            got = np.asarray(f(odd))
        ref = np.asarray(f(np.array(keep, dtype=np.float64)))
        assert got.dtype == np.float64, (what, got.dtype)  # '>f8' came back big-endian
        np.testing.assert_allclose(got, ref, rtol=1e-15, atol=1e-15, err_msg=what)
        if isinstance(odd, np.ndarray) and odd.dtype != object:
            np.testing.assert_array_equal(odd, keep)


@pytest.mark.parametrize(("name", "f", "a", "arg"), KERNELS, ids=IDS)
def test_empty_batch_keeps_its_shape(name, f, a, arg):
    out = np.asarray(f(np.zeros((0,) + a.shape)))
    assert out.shape[0] == 0 and out.dtype == np.float64


def test_floats_is_the_array_itself_on_the_hot_path():
    a = np.zeros(3)
    assert floats(a, "a") is a
    assert floats(np.zeros(3, ">f8"), "a").dtype.isnative
    with pytest.raises(TypeError, match="a bool"):
        floats(True, "flag")


@settings(max_examples=30, deadline=None)
@given(angle=st.floats(-10, 10, allow_nan=False), axis=st.sampled_from([0, 1, 2]))
def test_elementary_of_ints_and_lists_equals_the_float_rotation(angle, axis):
    f = (so3.rx, so3.ry, so3.rz)[axis]
    np.testing.assert_allclose(f([angle, angle])[1], f(angle), rtol=0, atol=1e-15)
    assert f(np.int8(2)).dtype == np.float64
    np.testing.assert_allclose(f(np.int8(2)), f(2.0), atol=0)
    with pytest.raises(TypeError, match="angle"):
        f(True)  # was a rotation by 1 rad
    with pytest.raises(TypeError, match="angle"):
        f(None)  # was numpy's "no callable cos method"


def test_axis_angle_angle_is_checked():
    with pytest.raises(TypeError, match="angle"):
        so3.matrix_from_axis_angle(V3, None)  # was "unsupported operand ... NoneType"
    with pytest.raises(TypeError, match="angle"):
        so3.matrix_from_axis_angle(V3, np.array(True))


def test_slerp_t_none_is_refused_not_nan():
    with pytest.raises(InputError, match="t"):
        quat.slerp(Q, np.array([1.0, 0, 0, 0]), None)  # was a NaN quaternion


def test_shortest_rotation_refuses_a_batch_by_name():
    from posekit.ops.align import shortest_rotation

    np.testing.assert_allclose(
        shortest_rotation([1, 0, 0], [0, 2, 0]), so3.rz(np.pi / 2), atol=1e-15
    )
    with pytest.raises(InputError, match=r"one vector u and one v of shape \(3,\)"):
        shortest_rotation(np.ones((2, 3)), [1.0, 0, 0])  # "truth value ... is ambiguous"
    with pytest.raises(TypeError, match="u as real numbers"):
        shortest_rotation(None, [1.0, 0, 0])


def test_composition_kernels_refuse_a_list_by_name():
    with pytest.raises((TypeError, InputError), match="p_B"):
        se3.apply(X, None)


@pytest.mark.parametrize("batch", [(), (2,)])
def test_vee_of_an_infinite_matrix_is_nan_without_a_warning(batch):
    W = np.full(batch + (3, 3), np.inf)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # inf − inf: numpy's RuntimeWarning before
        assert np.isnan(so3_lie.vee(W)).all()
        assert np.isnan(se3_lie.vee(np.full(batch + (4, 4), np.inf))[..., :3]).all()


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=9, max_size=9))
def test_vee_of_one_equals_the_batch_and_the_skew_part(entries):
    W = np.array(entries).reshape(3, 3)
    S = 0.5 * (W - W.T)
    ref = np.array([S[2, 1], S[0, 2], S[1, 0]])
    np.testing.assert_allclose(so3_lie.vee(W), ref, rtol=1e-15, atol=1e-13)
    np.testing.assert_array_equal(so3_lie.vee(W), so3_lie.vee(W[None])[0])


@pytest.mark.parametrize("f", [so3.orthonormality_error, so3.is_rotation])
@pytest.mark.parametrize("shape", [(3, 2), (3, 4), (3, 9), (2, 3, 4), (5, 3, 2), (3,)])
def test_orthonormality_checks_refuse_other_than_3x3(f, shape):
    with pytest.raises(InputError, match=r"R of shape \(\.\.\., 3, 3\)"):
        f(np.zeros(shape))  # was "too many values to unpack (expected 3)" or an IndexError


@pytest.mark.parametrize("bad", [np.array(True), np.array("x"), np.array(1 + 1j)])
def test_elementary_refuses_a_zero_dim_array_that_is_no_real_number(bad):
    with pytest.raises(TypeError, match="angle as real numbers"):
        so3.rx(bad)  # a 0-d True was 1 rad, a 0-d "x" float()'s ValueError


def test_so3_adjoint_refuses_complex_and_copies():
    with pytest.raises(TypeError, match="R as real numbers"):
        so3_lie.adjoint(R.astype(complex))
    out = so3_lie.adjoint(R)
    assert out is not R and np.array_equal(out, R)


SO2_MATRIX_KERNELS = [
    "angle_from_matrix",
    "project",
    "renormalize",
    "orthonormality_error",
    "is_rotation",
]


@pytest.mark.parametrize("name", SO2_MATRIX_KERNELS)
def test_so2_matrix_kernels_refuse_other_shapes_and_non_numbers(name):
    from posekit.ops import so2

    f = getattr(so2, name)
    for bad in (np.zeros((2, 4)), np.zeros((3, 3)), np.zeros(2)):
        with pytest.raises(InputError, match=r"of shape \(\.\.\., 2, 2\)"):
            f(bad)  # a (2, 4) was read as its first 2 × 2 block, silently
    for bad in (None, {"R": 1}, np.eye(2, dtype=bool), np.eye(2) * 1j):
        with pytest.raises(TypeError, match="as real numbers"):
            f(bad)  # None "not subscriptable", a dict a KeyError, bools and complex computed


@settings(max_examples=30, deadline=None)
@given(theta=st.floats(-3.0, 3.0, allow_nan=False))
def test_so2_kernels_of_lists_and_odd_dtypes_equal_the_float64_answer(theta):
    from posekit.ops import so2

    R2 = so2.matrix_from_angle(theta)
    np.testing.assert_allclose(so2.angle_from_matrix(R2.tolist()), theta, atol=1e-15)
    np.testing.assert_allclose(so2.angle_from_matrix(R2.astype(">f8")), theta, atol=1e-15)
    np.testing.assert_allclose(so2.matrix_from_angle([theta]), R2[None], atol=0)
    with pytest.raises(TypeError, match="theta"):
        so2.matrix_from_angle(np.array(True))  # was a rotation by 1 rad
    with pytest.raises(TypeError, match="theta"):
        so2.matrix_from_angle(None)
    np.testing.assert_allclose(
        so2.slerp(np.eye(2).tolist(), R2.tolist(), 0.5),
        so2.matrix_from_angle(theta / 2),
        atol=1e-15,
    )


def test_se2_inverse_checks_its_argument():
    from posekit.ops import se2

    X2 = se2.from_xytheta(np.array(1.0), np.array(2.0), np.array(0.3))
    np.testing.assert_allclose(se2.inverse(X2.tolist()) @ X2, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(se2.inverse(X2.astype(">f8")), se2.inverse(X2), atol=0)
    with pytest.raises(InputError, match=r"X_AB of shape \(\.\.\., 3, 3\)"):
        se2.inverse(np.zeros((3, 4)))  # came back as a (3, 3), silently
    with pytest.raises(TypeError, match="X_AB as real numbers"):
        se2.inverse(np.eye(3, dtype=bool))
