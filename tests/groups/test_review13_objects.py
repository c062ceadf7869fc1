"""Review 13 (groups): the group objects at their edges -- NaN policy, bools, pickling,
broadcasting of uncertain poses, and the rest found in the hunt."""

from __future__ import annotations

import numpy as np
import pytest

from posekit import SE2, SE3, SO2, SO3


def _whole_nan(X) -> bool:
    return bool(np.isnan(X.as_matrix()).all())


@pytest.mark.parametrize("bad", (np.nan, np.inf, -np.inf))
def test_se3_of_a_non_finite_rotation_is_a_whole_nan_transform(bad):
    # conventions.md: a NaN or inf anywhere in a rotation makes the whole element NaN; SE3(R, t)
    # kept the finite translation and bottom row beside a NaN rotation block (from_matrix of
    # the same 4x4 gave an all-NaN element)
    R = np.eye(3)
    R[1, 2] = bad
    assert _whole_nan(SE3(R, [1.0, 2.0, 3.0]))
    assert _whole_nan(SE3.from_rotation(R))
    assert _whole_nan(SE3(SO3(R), [1.0, 2.0, 3.0]))
    M = np.eye(4)
    M[:3, :3], M[:3, 3] = R, (1.0, 2.0, 3.0)
    assert _whole_nan(SE3.from_matrix(M))


def test_se3_of_a_nan_rotation_in_a_batch_leaves_the_others():
    R = np.stack([np.eye(3), np.full((3, 3), np.nan), np.eye(3)])
    X = SE3(R, [[1.0, 2.0, 3.0]]).as_matrix()
    assert np.isnan(X[1]).all()
    ref = np.eye(4)
    ref[:3, 3] = (1.0, 2.0, 3.0)
    assert np.array_equal(X[0], ref) and np.array_equal(X[2], ref)
    # broadcast the other way: one NaN rotation, three translations: three NaN elements
    Y = SE3(np.full((3, 3), np.nan), np.ones((3, 3))).as_matrix()
    assert Y.shape == (3, 4, 4) and np.isnan(Y).all()


def test_se3_from_euler_with_a_nan_angle_is_a_whole_nan_transform():
    X = SE3.from_euler([[np.nan, 0.0, 0.0], [0.1, 0.2, 0.3]], "zy'x''", [1.0, 2.0, 3.0])
    assert np.isnan(X.as_matrix()[0]).all() and np.isfinite(X.as_matrix()[1]).all()


@pytest.mark.parametrize("bad", (np.nan, np.inf))
def test_se2_of_a_non_finite_angle_is_a_whole_nan_transform(bad):
    assert _whole_nan(SE2(bad, [1.0, 2.0]))
    assert _whole_nan(SE2(SO2(bad), [1.0, 2.0]))
    assert _whole_nan(SE2.from_rotation(SO2(bad)))
    # and the inverse of a NaN element stays whole NaN (it came out with a (0, 0, 1) row)
    assert _whole_nan(SE2.from_matrix(np.full((3, 3), np.nan)).inv())


def test_a_nan_translation_alone_stays_in_the_translation():
    # the other half of the documented policy: unchanged
    M = SE3(np.eye(3), [np.nan, 0.0, 0.0]).as_matrix()
    assert np.isnan(M[0, 3]) and np.array_equal(M[:3, :3], np.eye(3))
    assert np.array_equal(M[3], [0.0, 0.0, 0.0, 1.0]) and M[1, 3] == 0.0


@pytest.mark.parametrize(
    "build",
    (
        lambda: SO3.rx(True),
        lambda: SO3.rx(np.True_),
        lambda: SO3.from_rotvec(np.array([True, False, False])),
        lambda: SO3.from_quat([True, False, False, False]),
        lambda: SO3.from_euler(np.zeros(3, dtype=bool), "zy'x''"),
        lambda: SE3.from_translation(np.ones((2, 3), dtype=bool)),
        lambda: SE3(np.eye(3), [True, False, True]),
        lambda: SE3.identity().apply(np.ones(3, dtype=bool)),
        lambda: SO2(True),
        lambda: SE3.exp(np.zeros(6, dtype=bool)),
    ),
)
def test_booleans_are_refused_where_numbers_are_expected(build):
    # as_array took bool arrays as 0.0/1.0 (SO3.rx(True) was a 1 rad rotation, a mask a
    # translation of 0s and 1s), while batch shapes refuse a bool; now a TypeError saying why
    with pytest.raises(TypeError, match=r"(bool|booleans).*True would silently be 1"):
        build()


def test_twist_refuses_booleans():
    from posekit import Twist

    with pytest.raises(TypeError, match=r"booleans of shape \(6,\)"):
        Twist(np.ones(6, dtype=bool))


def test_integers_and_float32_still_convert():
    assert SO3.rx(np.int64(1)) == SO3.rx(1.0)
    assert SO3.from_rotvec(np.array([0.5, 0, 0], dtype=np.float32)) == SO3.rx(0.5)
    assert SE3.from_translation(np.array([1, 2, 3], dtype=np.uint8)).translation.tolist() == [
        1.0,
        2.0,
        3.0,
    ]


@pytest.mark.parametrize("protocol", range(6))
def test_twist_pickles_with_every_protocol(protocol):
    # protocols 0 and 1 raised 'a class that defines __slots__ without defining __getstate__
    # cannot be pickled' (the group objects and Points pickled with all six)
    import pickle

    from posekit import Twist

    for t in (Twist(np.arange(6.0), "A"), Twist(np.arange(6.0).reshape(2, 3)), Twist([0.5])):
        back = pickle.loads(pickle.dumps(t, protocol=protocol))
        assert type(back) is Twist and back.frame == t.frame
        assert np.array_equal(back.xi, t.xi) and back.xi.dtype == np.float64


def test_twist_copies_are_independent():
    import copy

    from posekit import Twist

    t = Twist(np.arange(6.0), "B")
    for c in (copy.copy(t), copy.deepcopy(t)):
        assert c == t and c.frame == "B"


def test_compose_uncertain_broadcasts_the_poses_against_the_covariances():
    # one pose with a batch of 5 covariances gave X_AC of shape () beside S of (5, 6, 6): the
    # pose did not broadcast, so X_AC[i] / S[i] could not be paired
    rng = np.random.default_rng(1313)
    X, Y = SE3.random(rng=rng), SE3.random(rng=rng)
    L = rng.normal(size=(5, 6, 6)) * 0.05
    S5 = L @ np.swapaxes(L, -1, -2)
    S = np.eye(6) * 1e-3
    for args in ((S, Y, S5), (S5, Y, S), (S5, Y, S5)):
        Z, C = X.compose_uncertain(*args)
        assert Z.shape == (5,) and C.shape == (5, 6, 6)
        for i in range(5):
            one = [a if not isinstance(a, np.ndarray) or a.ndim == 2 else a[i] for a in args]
            Zi, Ci = X.compose_uncertain(*one)
            assert Z[i] == Zi
            np.testing.assert_allclose(C[i], Ci, rtol=0, atol=1e-15)
    # poses (5,) with one covariance pair: one covariance per pose
    Xs = SE3.random(5, rng=rng)
    Z, C = Xs.compose_uncertain(S, Y, S)
    assert Z.shape == (5,) and C.shape == (5, 6, 6)
    # and the other operand's batch alone (the covariance does not depend on X_BC)
    Z, C = X.compose_uncertain(S, SE3.random(4, rng=rng), S)
    assert Z.shape == (4,) and C.shape == (4, 6, 6)
    assert np.array_equal(C[0], C[3])


def test_inv_uncertain_broadcasts_the_pose_against_the_covariances():
    rng = np.random.default_rng(7)
    X = SE3.random(rng=rng).with_frames("A", "B")
    S = np.stack([np.eye(6) * k for k in (1e-3, 2e-3, 3e-3)])
    Y, C = X.inv_uncertain(S)
    assert Y.shape == (3,) and C.shape == (3, 6, 6) and Y.frames == ("B", "A")
    for i in range(3):
        Yi, Ci = X.inv_uncertain(S[i])
        assert Y[i] == Yi
        np.testing.assert_allclose(C[i], Ci, rtol=0, atol=1e-15)
    Y, C = SE3.random(3, rng=rng).inv_uncertain(np.eye(6))
    assert Y.shape == (3,) and C.shape == (3, 6, 6)


def test_compose_uncertain_keeps_labels_and_matches_pytransform3d_per_element():
    pt = pytest.importorskip("pytransform3d.uncertainty")
    rng = np.random.default_rng(99)
    X = SE3.random(rng=rng, scale=2.0).with_frames("A", "B")
    Y = SE3.random(rng=rng, scale=2.0).with_frames("B", "C")
    L = rng.normal(size=(3, 6, 6)) * 0.02
    S1 = L @ np.swapaxes(L, -1, -2)
    S2 = np.eye(6) * 4e-4
    Z, C = X.compose_uncertain(S1, Y, S2)
    assert Z.frames == ("A", "C") and Z.shape == (3,)
    for i in range(3):
        # pytransform3d: (A2B, cov, B2C, cov) = (X_BC, Σ_BC, X_AB, Σ_AB) in monogram names
        M, Ci = pt.concat_globally_uncertain_transforms(Y.as_matrix(), S2, X.as_matrix(), S1[i])
        np.testing.assert_allclose(Z[i].as_matrix(), M, rtol=0, atol=1e-12)
        np.testing.assert_allclose(C[i], Ci, rtol=1e-9, atol=1e-15)


def test_object_arrays_of_real_numbers_convert():
    # pandas' .to_numpy() of mixed columns is an object array of floats: as_array refused it as
    # "objects that are not numbers" (scipy's Rotation takes it)
    from fractions import Fraction

    M = SO3.rx(0.3).as_matrix()
    assert SO3.from_matrix(M.astype(object)) == SO3.rx(0.3)
    assert np.all(SO3.from_matrix(np.stack([M, M]).astype(object)) == SO3.rx(0.3))
    X = SE3.from_translation(np.array([1, 2.5, np.float32(3)], dtype=object))
    assert X.translation.tolist() == [1.0, 2.5, 3.0]
    assert SO3.rx(Fraction(1, 2)) == SO3.rx(0.5)
    from posekit import Points, Twist

    assert Twist(np.zeros(6, dtype=object)).xi.dtype == np.float64
    assert Points(np.ones(3, dtype=object), "A").xyz.tolist() == [1.0, 1.0, 1.0]


@pytest.mark.parametrize(
    "value",
    (
        np.array(["1.5", 0.0, 0.0], dtype=object),  # float("1.5") would be 1.5
        np.array([True, 0.0, 0.0], dtype=object),
        np.array([None, 0.0, 0.0], dtype=object),
        np.array([1j, 0.0, 0.0], dtype=object),
        [SO3(), SO3()],
    ),
)
def test_object_arrays_of_other_things_stay_refused(value):
    with pytest.raises(TypeError, match=r"expected translations as real numbers"):
        SE3.from_translation(value)


def test_an_integer_beyond_float_range_is_an_input_error():
    from posekit import InputError

    with pytest.raises(InputError, match="beyond the float64 range"):
        SE3.from_translation([10**400, 0, 0])


@pytest.mark.parametrize(
    "build",
    (
        lambda: SO2.exp(True),
        lambda: SO2().plus(True),
        lambda: SO2.jac_left(False),
        lambda: SO2.hat(True),
        lambda: SO3.from_ypr(True, 0, 0),
        lambda: SO3.from_ypr(0.0, 0.0, np.True_),
    ),
)
def test_bool_scalars_on_the_fast_paths_are_refused(build):
    # SO2's one-angle shortcut and from_ypr's three-numbers shortcut took isinstance(x, int),
    # which a bool is: SO2.exp(True) was a 1 rad rotation past as_array's refusal
    with pytest.raises(TypeError, match="bool"):
        build()


def test_python_and_numpy_numbers_on_the_fast_paths_still_work():
    assert SO2.exp(2).log().tolist() == [2.0]
    assert SO2.exp(np.float32(0.5)) == SO2(0.5)
    assert SO3.from_ypr(1, 0, 0) == SO3.rz(1.0)
    assert SO3.from_ypr(np.float64(0.3), 0.0, 0) == SO3.rz(0.3)


def test_as_scipy_of_nan_rotations_keeps_them_nan():
    # NaN in, NaN out: as_scipy() of a NaN rotation raised scipy's 'Found zero norm
    # quaternions in `quat`' (a crash for one NaN element of a batch)
    pytest.importorskip("scipy")
    R = SO3.stack([SO3.rx(0.3), SO3(np.full((3, 3), np.nan)), SO3.rz(np.pi)])
    S = R.as_scipy()
    M = S.as_matrix()
    assert np.isnan(M[1]).all()
    np.testing.assert_allclose(M[[0, 2]], R.as_matrix()[[0, 2]], rtol=0, atol=1e-15)
    assert np.isnan(SO3(np.full((3, 3), np.nan)).as_scipy().as_matrix()).all()
    # and the finite path is unchanged: a round trip to rounding
    F = SO3.random(20, rng=13)
    np.testing.assert_allclose(SO3.from_scipy(F.as_scipy()).as_quat(), F.as_quat(), atol=1e-15)


@pytest.mark.parametrize(
    ("index", "reason"),
    (
        (1.0, "only integers"),
        ("a", "only integers"),
        (5, "index 5 is out of bounds for axis 0 with size 3"),
        ((slice(None), 7), "index 7 is out of bounds for axis 1 with size 4"),
        (np.array([True, False]), "boolean index did not match"),
        ((0, 0, 0), "2 batch axes; the matrix axes are not indexable"),
    ),
)
def test_a_refused_index_says_why(index, reason):
    # every refused index was explained as '2 batch axes; the matrix axes are not indexable',
    # a float index and an index out of bounds too
    with pytest.raises(IndexError, match=r"batch of shape \(3, 4\).*" + reason.replace("(", r"\(")):
        SO3.identity((3, 4))[index]


def test_a_refused_points_index_says_why():
    from posekit import Points

    P = Points(np.zeros((3, 3)))
    with pytest.raises(IndexError, match="only integers"):
        P[1.5]
    with pytest.raises(IndexError, match="1 batch axes; the coordinate axis is not indexable"):
        P[0, 0]


def test_points_coords_cannot_modify_the_points():
    # coords() returned the stored array itself: P.coords(3)[0] = 99 changed the (immutable)
    # Points, and so every transform applied to it afterwards
    from posekit import Points, Vectors

    for P in (Points(np.ones((2, 3)), "A"), Vectors(np.ones(2), "B")):
        c = P.coords(P.xyz.shape[-1])
        with pytest.raises(ValueError, match="read-only"):
            c[0] = 99.0
        assert np.all(P.xyz == 1.0)
    P = Points(np.ones((2, 3)), "B")
    assert np.all(SE3.from_translation([1.0, 0, 0]).with_frames("A", "B").apply(P).xyz[:, 0] == 2.0)


def test_se3_from_matrix_of_one_non_finite_matrix_is_nan_as_in_a_batch():
    # one 4x4 with a NaN translation and a non-rotation block raised NotARotationError, while
    # the same matrix in a batch (and SE2's one matrix) became a NaN element: the element is NaN
    M = np.eye(4)
    M[:3, :3] *= 2.0
    M[0, 3] = np.nan
    assert np.isnan(SE3.from_matrix(M).as_matrix()).all()
    assert np.isnan(SE3.from_matrix(M[None]).as_matrix()).all()
    N = np.eye(3)
    N[:2, :2] *= 2.0
    N[0, 2] = np.nan
    assert np.isnan(SE2.from_matrix(N).as_matrix()).all()
    from posekit.errors import NotARotationError

    M[0, 3] = 0.0  # finite: refused on both paths
    with pytest.raises(NotARotationError):
        SE3.from_matrix(M)
    with pytest.raises(NotARotationError):
        SE3.from_matrix(M[None])


def test_eig_axis_angle_of_one_rotation_is_a_float_as_the_log():
    # method="eig" returned the angle of one rotation as a 0-d ndarray, "log" an np.float64
    R = SO3.rx(0.3)
    for method in ("log", "eig"):
        axis, angle = R.as_axis_angle(method=method)
        assert type(angle) is np.float64 and axis.shape == (3,)
        assert abs(angle - 0.3) < 1e-14
    assert SO3.random(4, rng=2).as_axis_angle(method="eig")[1].shape == (4,)


def test_a_scipy_rotation_where_a_matrix_is_expected_names_the_way_out():
    # SE3(Rotation) said 'got objects that are not numbers'
    transform = pytest.importorskip("scipy.spatial.transform")
    with pytest.raises(TypeError, match=r"got a Rotation \(a scipy Rotation: SO3.from_scipy"):
        SE3(transform.Rotation.identity())
    with pytest.raises(TypeError, match=r"got a Rotation"):
        SO3.from_matrix(transform.Rotation.identity())
    if hasattr(transform, "RigidTransform"):
        with pytest.raises(TypeError, match=r"RigidTransform \(pass its .as_matrix\(\)"):
            SE3.from_matrix(transform.RigidTransform.identity())
