"""Session 15 review, the Python protocols of the public classes: truth value, array
conversion, subclasses of the groups (each test failed before its fix)."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import posekit as pk
from posekit.errors import FrameError, InputError

RNG = np.random.default_rng(15)
S3 = pk.SO3.from_rotvec(RNG.normal(size=(3, 3)))
X3 = pk.SE3(S3, RNG.normal(size=(3, 3))).with_frames("A", "B")
SINGLES = [
    pk.SO2(0.3),
    pk.SE2(0.3, [1.0, 2.0]),
    S3[0],
    X3[0],
    pk.Points([1.0, 2.0, 3.0], "A"),
    pk.Vectors([1.0, 2.0], "A"),
    pk.Twist(np.ones(6), "A"),
]
BATCHES = [
    pk.SO2([0.1, 0.2]),
    S3,
    X3,
    pk.Points(np.ones((2, 3)), "A"),
    pk.Twist(np.ones((2, 6))),
]


@pytest.mark.parametrize("x", SINGLES, ids=lambda x: type(x).__name__)
def test_a_single_element_is_true(x: object) -> None:
    # bool() fell back on len(), which raised "len() of a single SO3": `x or default` and
    # `if x:` crashed on every single element
    assert bool(x) is True
    assert (x or None) is x


@pytest.mark.parametrize("x", BATCHES, ids=lambda x: type(x).__name__)
def test_a_batch_is_true_unless_empty(x: object) -> None:
    assert bool(x) is True
    assert bool(x[:0]) is False  # type: ignore[index]


@pytest.mark.parametrize("x", SINGLES + BATCHES, ids=lambda x: type(x).__name__)
def test_asarray_is_an_object_array_of_the_single_elements(x: object) -> None:
    """Decided at the merge (session 15): numpy's object array of the elements stays (each
    keeps its labels), so poses can be kept in object arrays and tables; refusing it broke
    ``np.array([X, Y], dtype=object)``. The entry points still refuse such arrays by name."""
    a = np.asarray(x)
    assert a.dtype == object and a.shape == x.shape  # type: ignore[attr-defined]
    b = np.array([x, x], dtype=object)
    assert b.dtype == object and b.shape[0] == 2
    if a.shape == ():
        assert a[()] is x


def test_the_entry_points_name_a_posekit_object_given_for_numbers() -> None:
    with pytest.raises(TypeError, match=r"expected rotation vectors as real numbers.*got an SO3"):
        pk.SO3.from_rotvec(S3)
    with pytest.raises(TypeError, match=r"got a list of posekit objects"):
        pk.Points([S3[0], S3[1]])
    with pytest.raises(TypeError, match=r"got a Twist \(use its \.xi"):
        X3[0] @ pk.Twist(np.zeros(6))  # it was "unsupported operand type(s) for @"
    with pytest.raises(TypeError, match=r"expected angles as real numbers.*got Points"):
        pk.SO2(pk.Points([1.0, 2.0]))


class MyPose(pk.SE3):
    """A user's subclass: a few methods of their own, the group's behaviour."""

    def position(self) -> np.ndarray:
        return self.translation


class MyRot(pk.SO3):
    pass


def test_a_subclass_composes_and_compares_with_its_group() -> None:
    M = MyPose(X3)
    assert type(M) is MyPose and type(M[0]) is MyPose and type(M.inv()) is MyPose
    # `MyPose @ SE3` raised "unsupported operand type(s) for @", and `==` was silently False
    Y = M @ X3.inv()
    assert type(Y) is MyPose and Y.frames == ("A", "A")
    assert np.allclose(Y.as_matrix(), np.eye(4), atol=1e-14)
    assert type(X3 @ M.inv()) is pk.SE3
    assert np.all(M == X3) and np.all(X3 == M) and not np.any(M != X3)
    assert M.allclose(X3) and X3.allclose(M)
    assert np.allclose(M.angle_to(X3), 0.0, atol=1e-12)
    assert np.allclose(M.interpolate(X3, 0.5).as_matrix(), X3.as_matrix(), atol=1e-12)
    assert pk.SE3.stack([M[0], X3[1]]).shape == (2,)
    with pytest.raises(FrameError):
        M @ X3  # labels are still checked: (A, B) @ (A, B)
    R = MyRot(S3)
    assert np.all(R == S3) and type(R @ S3) is MyRot
    assert (M == S3) is False or not np.any(M == S3)  # another group: never equal
    with pytest.raises(TypeError):
        M @ R  # type: ignore[operator]


@pytest.mark.parametrize("protocol", range(pickle.HIGHEST_PROTOCOL + 1))
def test_a_subclass_pickles_and_copies(protocol: int) -> None:
    M = MyPose(X3)
    back = pickle.loads(pickle.dumps(M, protocol))
    assert type(back) is MyPose and back.frames == M.frames and np.all(back == M)
    deep = copy.deepcopy(M)
    assert type(deep) is MyPose and np.all(deep == M)


def test_a_subclass_keeps_its_type_through_its_own_methods() -> None:
    R = MyRot(S3)
    assert type(R.mean()) is MyRot  # it was SO3, where inv, [i], @, interpolate gave MyRot
    assert type(R[:1].mean()) is MyRot
    assert np.allclose(R.mean().as_matrix(), S3.mean().as_matrix(), atol=1e-15)
    assert type(MyRot.from_quat([1.0, 0.0, 0.0, 0.0])) is MyRot
    assert type(MyPose.rz(0.3)) is MyPose and type(MyPose.exp(np.zeros(6))) is MyPose


class StampedPose(pk.SE3):
    """A subclass with attributes of its own (it has a __dict__: no __slots__)."""


@pytest.mark.parametrize("protocol", range(pickle.HIGHEST_PROTOCOL + 1))
def test_a_subclass_keeps_its_own_attributes_through_pickle_and_copies(protocol: int) -> None:
    # __reduce__ rebuilt the element from its matrices and labels only: the user's
    # attributes were dropped by pickle, copy and deepcopy
    M = StampedPose(X3)
    M.stamp = 12.5  # type: ignore[attr-defined]
    for other in (pickle.loads(pickle.dumps(M, protocol)), copy.deepcopy(M), copy.copy(M)):
        assert type(other) is StampedPose and other.stamp == 12.5  # type: ignore[attr-defined]
        assert other.frames == ("A", "B") and np.all(other == M)
    plain = pickle.loads(pickle.dumps(X3, protocol))
    assert not hasattr(plain, "__dict__") and np.all(plain == X3)


def test_vectors_divide_by_a_scalar_or_one_per_vector() -> None:
    # `(p1 - p0) / dt` raised "unsupported operand type(s) for /: 'Vectors' and 'float'"
    p0 = pk.Points(np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]), "W")
    p1 = pk.Points(np.array([[0.3, 0.6, 0.9], [1.0, 4.0, 1.0]]), "W")
    v = (p1 - p0) / 0.1
    assert type(v) is pk.Vectors and v.frame == "W"
    np.testing.assert_array_equal(v.xyz, (p1.xyz - p0.xyz) / 0.1)  # true division, not * 10
    w = (p1 - p0) / np.array([0.1, 3.0])
    np.testing.assert_array_equal(w.xyz, (p1.xyz - p0.xyz) / np.array([[0.1], [3.0]]))
    z = pk.Vectors([1.0, 0.0, -1.0]) / 0.0  # numpy's rule, no RuntimeWarning
    assert np.isinf(z.xyz[0]) and np.isnan(z.xyz[1]) and np.isinf(z.xyz[2])
    with pytest.raises(InputError, match="cannot divide vectors of batch shape"):
        v / np.ones(3)
    with pytest.raises(TypeError):
        p1 / 2.0  # type: ignore[operator]  # a point is not scaled
    with pytest.raises(TypeError):
        2.0 / v  # type: ignore[operator]


def test_twists_scale_and_add_in_one_frame() -> None:
    # `X.plus(twist * dt)` raised "unsupported operand type(s) for *: 'Twist' and 'float'"
    # (spatialmath's Twist3 scales); now a vector space with the frame checks of a twist
    xi = RNG.normal(size=(4, 6))
    tw = pk.Twist(xi, "B")
    X_AB = X3[0]
    step = X_AB.plus(tw[0] * 0.01)
    assert step.frames == ("A", "B")
    assert step.allclose(X_AB.plus(pk.Twist(xi[0] * 0.01, "B")), atol=0.0)
    np.testing.assert_array_equal((0.5 * tw).xi, xi * 0.5)
    np.testing.assert_array_equal((tw / 4.0).xi, xi / 4.0)
    np.testing.assert_array_equal((tw * np.arange(4.0)).xi, xi * np.arange(4.0)[:, None])
    np.testing.assert_array_equal((tw + tw[0]).xi, xi + xi[0])
    np.testing.assert_array_equal((tw - tw).xi, np.zeros((4, 6)))
    assert (-tw).frame == "B" and (tw + pk.Twist(xi)).frame is None  # never invented
    with pytest.raises(FrameError, match="cannot add a twist in 'A' and one in 'B'"):
        tw + pk.Twist(xi, "A")
    with pytest.raises(InputError, match="one tangent size"):
        tw - pk.Twist(np.zeros(3), "B")
    with pytest.raises(InputError, match="cannot scale twists of batch shape"):
        tw * np.ones(3)
    with pytest.raises(TypeError):
        tw * tw  # type: ignore[operator]
    with pytest.raises(TypeError):
        tw + xi  # type: ignore[operator]  # an array has no frame to check
    z = pk.Twist(np.ones(6)) / 0.0
    assert np.all(np.isinf(z.xi))
