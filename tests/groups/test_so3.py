"""SO3 objects: constructors, conversions, batching, labels, interop, bad input."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from posekit import SE3, SO3, FrameError
from strategies import batch_shapes, unit_quat


def test_public_constructors_agree():
    axis, angle = np.array([0.0, 0.0, 1.0]), 0.7
    ref = SO3.rz(angle)
    assert SO3.from_axis_angle(axis, angle).allclose(ref, atol=1e-15)
    assert SO3.from_rotvec(axis * angle).allclose(ref, atol=1e-15)
    assert SO3.from_quat([np.cos(0.35), 0, 0, np.sin(0.35)]).allclose(ref, atol=1e-15)
    assert SO3.from_xyzw([0, 0, np.sin(0.35), np.cos(0.35)]).allclose(ref, atol=1e-15)
    assert SO3.from_matrix(ref.as_matrix()).allclose(ref, atol=0)
    assert SO3.rz(np.rad2deg(angle), degrees=True).allclose(ref, atol=1e-15)
    assert SO3.from_axis_angle(axis, 40.1, degrees=True).allclose(
        SO3.rz(np.deg2rad(40.1)), atol=1e-15
    )


@given(unit_quat)
def test_q_and_minus_q_compare_equal(q):
    assert SO3.from_quat(q).allclose(SO3.from_quat(-q), atol=1e-15)
    out = SO3.from_quat(q).as_quat()
    assert out[0] >= 0
    assert min(np.abs(out - q).max(), np.abs(out + q).max()) < 1e-14


def test_xyzw_round_trip_and_order_is_explicit():
    R = SO3.random(10, rng=1)
    np.testing.assert_allclose(R.as_xyzw(), R.as_quat()[:, [1, 2, 3, 0]], atol=0)
    assert SO3.from_xyzw(R.as_xyzw()).allclose(R, atol=1e-15)


def test_batches_index_like_arrays():
    R = SO3.random((4, 5), rng=2)
    assert R.shape == (4, 5)
    assert len(R) == 4
    assert R[1].shape == (5,)
    assert R[1, 2].shape == ()
    assert R[..., 0].shape == (4,)
    assert R[np.array([True, False, True, False])].shape == (2, 5)
    np.testing.assert_array_equal(R[1, 2].as_matrix(), R.as_matrix()[1, 2])
    assert len(list(R)) == 4
    with pytest.raises(TypeError):
        len(SO3.identity())


def test_compose_broadcasts_and_applies_points():
    A = SO3.random(6, rng=3)
    B = SO3.random((2, 1), rng=4)
    assert (B @ A).shape == (2, 6)
    p = np.arange(18.0).reshape(6, 3)
    np.testing.assert_allclose(A @ p, np.einsum("nij,nj->ni", A.as_matrix(), p), atol=1e-14)
    np.testing.assert_allclose(A.apply(p), A @ p, atol=0)


def test_fixed_axes_equal_rotated_axes_in_reverse_order():
    # lecture: rotating a point about fixed x, then fixed y, then fixed z (one step at a time)
    # equals R(xyz fixed) = R(z, ψ) R(y, θ) R(x, φ) = R(zy'x'', ψ, θ, φ)
    phi, theta, psi = 0.3, -0.7, 1.9
    p = np.array([0.2, 0.5, -1.0])
    step = SO3.rz(psi).apply(SO3.ry(theta).apply(SO3.rx(phi).apply(p)))
    fixed = SO3.from_euler([phi, theta, psi], "xyz", convention="extrinsic")
    rotated = SO3.from_euler([psi, theta, phi], "zy'x''")
    np.testing.assert_allclose(fixed.apply(p), step, atol=1e-15)
    assert fixed.allclose(rotated, atol=1e-15)


def test_slerp_and_angle_to():
    a, b = SO3.rz(0.2), SO3.rz(1.4)
    mid = a.slerp(b, 0.5)
    assert mid.allclose(SO3.rz(0.8), atol=1e-15)
    path = a.slerp(b, np.linspace(0, 1, 7))
    assert path.shape == (7,)
    np.testing.assert_allclose(a.angle_to(b), 1.2, atol=1e-15)
    np.testing.assert_allclose(SO3.rx(np.pi).angle_to(SO3.identity()), np.pi, atol=1e-15)
    tiny = SO3.rx(1e-12)
    np.testing.assert_allclose(tiny.angle_to(SO3.identity()), 1e-12, rtol=1e-12)


def test_from_matrix_tolerance_projection_and_refusal(rng):
    R = SO3.random(rng=5).as_matrix()
    drifted = R + rng.normal(0, 1e-8, (3, 3))
    S = SO3.from_matrix(drifted)
    err = np.abs(S.as_matrix().T @ S.as_matrix() - np.eye(3)).max()
    assert err < 1e-15 * 4  # projected onto a rotation
    with pytest.raises(ValueError, match=r"SO3\.nearest"):
        SO3.from_matrix(R * 1.01)
    with pytest.raises(ValueError, match="det"):
        SO3.from_matrix(np.diag([1.0, 1.0, -1.0]))
    assert SO3.nearest(R * 1.01).allclose(SO3.from_matrix(R), atol=1e-14)
    assert SO3.from_matrix(R * 1.01, atol=0.05).allclose(SO3.from_matrix(R), atol=1e-14)


def test_zero_and_nan_quaternions():
    with pytest.raises(ValueError, match="zero quaternion"):
        SO3.from_quat([0, 0, 0, 0])
    assert np.isnan(SO3.from_quat([np.nan, 0, 0, 1]).as_matrix()).all()
    with pytest.raises(ValueError, match="non-zero rotation axis"):
        SO3.from_axis_angle([0, 0, 0], 1.0)


def test_nan_matrix_propagates():
    R = SO3.from_matrix(np.full((3, 3), np.nan))
    assert np.isnan(R.as_quat()).all()


@given(
    hnp.arrays(
        np.float64,
        hnp.array_shapes(min_dims=1, max_dims=3, max_side=5),
        elements=st.floats(-10, 10),
    )
)
def test_wrong_shapes_raise_value_error_naming_shapes(a):
    for make, trailing in (
        (SO3.from_quat, (4,)),
        (SO3.from_rotvec, (3,)),
        (SO3.from_matrix, (3, 3)),
    ):
        if a.shape[-len(trailing) :] == trailing:
            continue
        with pytest.raises(ValueError, match=r"expected .* of shape \(\.\.\., .*got"):
            make(a)


@given(hnp.arrays(np.float64, st.just((3,)), elements=st.floats(-10, 10)), batch_shapes)
def test_inputs_never_modified(v, shape):
    v = np.broadcast_to(v, shape + (3,)).copy()
    keep = v.copy()
    R = SO3.from_rotvec(v)
    R.apply(v)
    R.as_rotvec()
    np.testing.assert_array_equal(v, keep)


def test_type_errors_and_matmul_refusals():
    with pytest.raises(TypeError):
        SO3.from_quat(["a", "b", "c", "d"])
    with pytest.raises(TypeError):
        SO3.identity() @ SE3.identity()
    with pytest.raises(TypeError):
        np.eye(3) @ SO3.identity()


def test_labels_on_rotations():
    R_AB = SO3.rx(0.1, frames=("A", "B"))
    R_BC = SO3.ry(0.2, frames=("B", "C"))
    assert (R_AB @ R_BC).frames == ("A", "C")
    assert R_AB.inv().frames == ("B", "A")
    with pytest.raises(FrameError):
        R_AB @ R_AB
    assert "SO3[A←B]" in repr(R_AB)
    assert (
        R_AB @ SO3.identity()
    ).frames is None  # unlabelled operand: labels dropped, never invented


def test_random_is_uniform_enough():
    R = SO3.random(20000, rng=7).as_matrix()
    # Haar measure: E[R] = 0 and E[trace] = 0
    assert np.abs(R.mean(axis=0)).max() < 0.02
    assert abs(np.trace(R, axis1=1, axis2=2).mean()) < 0.03


def test_scipy_interop():
    Rotation = pytest.importorskip("scipy.spatial.transform").Rotation
    R = SO3.random(50, rng=8)
    sp = R.as_scipy()
    np.testing.assert_allclose(sp.as_matrix(), R.as_matrix(), atol=1e-15)
    assert SO3.from_scipy(sp).allclose(R, atol=4e-15)
    v = np.random.default_rng(9).uniform(-3, 3, (50, 3))
    np.testing.assert_allclose(
        SO3.from_rotvec(v).as_matrix(), Rotation.from_rotvec(v).as_matrix(), atol=1e-14
    )
    Rm = Rotation.from_rotvec(v).as_matrix()
    np.testing.assert_allclose(
        SO3.from_matrix(Rm).as_rotvec(), Rotation.from_matrix(Rm).as_rotvec(), atol=1e-13
    )


def test_euler_through_the_object_layer():
    ypr = np.array([0.3, -0.2, 1.1])
    R = SO3.from_euler(ypr, "zy'x''")
    assert R.allclose(SO3.rz(0.3) @ SO3.ry(-0.2) @ SO3.rx(1.1), atol=1e-15)
    assert R.allclose(SO3.from_ypr(*ypr), atol=0)
    assert R.allclose(SO3.from_euler(ypr[::-1], "xyz", convention="extrinsic"), atol=1e-15)
    np.testing.assert_allclose(R.as_ypr(), ypr, atol=1e-15)
    np.testing.assert_allclose(
        R.as_euler("zyx", convention="intrinsic", degrees=True), np.rad2deg(ypr), atol=1e-13
    )
    with pytest.raises(ValueError, match="convention"):
        SO3.from_euler(ypr, "zyx")
    with pytest.raises(ValueError, match=r"(?i)mujoco"):
        SO3.from_euler(ypr, "ZYX", convention="intrinsic")


def test_gimbal_lock_is_data_not_a_warning():
    import warnings

    R = SO3.from_ypr(0.7, np.pi / 2, 0.2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ang = R.as_ypr()
    assert R.gimbal_lock("zy'x''").item()
    assert ang[2] == 0.0  # documented rule: third angle 0
    assert SO3.from_ypr(*ang).allclose(R, atol=4e-15)
    near = SO3.from_ypr(0.7, np.pi / 2 - 1e-9, 0.2)
    assert not near.gimbal_lock("zy'x''").item()
    assert near.gimbal_lock("zy'x''", tol=1e-6).item()
    assert SO3.from_ypr(*near.as_ypr()).allclose(near, atol=4e-15)


def test_review_regressions_values_and_types():
    # a NaN anywhere gives a whole NaN rotation (never 5·I passing as a rotation)
    R = SO3.from_matrix([[np.nan, 0, 0], [0, 5, 0], [0, 0, 5]])
    assert np.isnan(R.as_matrix()).all() and np.isnan(R.apply([0, 1, 0])).all()
    assert np.isnan(SO3.from_matrix([[np.inf, 0, 0], [0, 1, 0], [0, 0, 1]]).as_matrix()).all()
    # huge and tiny axes are normalised without overflow or underflow
    assert SO3.from_axis_angle([1e200, 0, 0], 1.0).allclose(SO3.rx(1.0), atol=1e-15)
    assert SO3.from_axis_angle([1e-200, 0, 0], 1.0).allclose(SO3.rx(1.0), atol=1e-15)
    assert SO3.from_quat([1e-300, 0, 0, 0]).allclose(SO3.identity(), atol=0)
    assert SO3.from_quat([9e307, 9e307, 9e307, 9e307]).allclose(
        SO3.from_quat([1, 1, 1, 1]), atol=1e-15
    )
    # numpy integers as shapes
    assert SO3.identity(np.int64(3)).shape == (3,)
    assert SO3.random(np.int64(2), rng=1).shape == (2,)
    assert SE3.random((np.int64(2), 3), rng=1).shape == (2, 3)
    with pytest.raises(TypeError, match="batch shape"):
        SO3.identity("3")
    # non-groups where a group is needed: TypeError, not AttributeError
    with pytest.raises(TypeError, match="angle_to"):
        SO3.identity().angle_to(np.eye(3))
    with pytest.raises(TypeError, match="slerp"):
        SO3.identity().slerp(np.eye(3), 0.5)
    with pytest.raises(TypeError, match="interpolate"):
        SE3.identity().interpolate(np.eye(4), 0.5)
    with pytest.raises(FrameError):
        SO3.rx(0.1, frames=("A", "B")).angle_to(SO3.rx(0.2, frames=("B", "C")))
    # `@` composes or applies, nothing else
    with pytest.raises(TypeError):
        SE3.identity() @ 2
    with pytest.raises(TypeError):
        SO3.identity() @ 2.0


def test_equality_is_elementwise_with_a_tolerance_and_respects_labels():
    q = np.array([0.5, 0.5, -0.5, 0.5])
    assert SO3.from_quat(q) == SO3.from_quat(-q)
    assert SO3.identity() == SO3.identity()
    assert SO3.rx(0.1) != SO3.rx(0.2)
    np.testing.assert_array_equal(SO3.rx(np.array([0.1, 0.2])) != SO3.rx(0.1), [False, True])
    eq = SO3.rx(np.array([0.1, 0.2])) == SO3.rx(0.1)
    np.testing.assert_array_equal(eq, [True, False])
    assert SE3.identity(frames=("A", "B")) != SE3.identity(frames=("C", "D"))
    assert not SE3.identity(frames=("A", "B")).allclose(SE3.identity(frames=("C", "D")))
    assert SE3.identity(frames=("A", "B")).allclose(SE3.identity())  # unlabelled: no contradiction
    with pytest.raises(TypeError):
        hash(SO3.identity())


def test_random_rotations_have_the_haar_angle_distribution():
    # Haar measure: the rotation angle has density (1 − cos θ)/π on [0, π]
    theta = np.linalg.norm(SO3.random(50000, rng=11).as_rotvec(), axis=-1)
    for a in (np.pi / 4, np.pi / 2, 3 * np.pi / 4):
        expected = (a - np.sin(a)) / np.pi
        assert abs(np.mean(theta < a) - expected) < 0.006


def test_round_trips_of_array_forms_for_batches():
    R = SO3.random(3, rng=0)  # a batch of exactly 3: unpacking (*R.as_ypr()) would be wrong
    assert np.all(SO3.from_ypr(R.as_ypr()) == R)
    assert np.all(SO3.from_ypr(*R.as_ypr().T) == R)
    from posekit import SE2

    T = SE2.from_xytheta([1, 2, 3], [4, 5, 6], [0.1, 0.2, 0.3])
    assert np.all(SE2.from_xytheta(T.as_xytheta()) == T)
    with pytest.raises(TypeError, match="yaw, pitch and roll"):
        SO3.from_ypr(0.1, 0.2)


def test_convenience_constructors_stack_reshape_and_repr():
    assert SO3() == SO3.identity()
    assert SE3.rx(0.3).allclose(SE3.from_rotation(SO3.rx(0.3)), atol=0)
    T = SE3.from_euler([0.3, 0.2, 0.1], "zy'x''", [1.0, 2.0, 3.0], frames=("A", "B"))
    assert T.rotation.allclose(SO3.from_ypr(0.3, 0.2, 0.1).with_frames("A", "B"), atol=0)
    np.testing.assert_array_equal(T.translation, [1.0, 2.0, 3.0])
    S = SO3.stack([SO3.rx(0.1), SO3.ry(0.2), SO3.rz(0.3)])
    assert S.shape == (3,) and S[1] == SO3.ry(0.2)
    C = SO3.concatenate([S, S[:2]])
    assert C.shape == (5,)
    assert C.reshape(5, 1).shape == (5, 1)
    with pytest.raises(FrameError):
        SO3.stack([SO3.rx(0.1, frames=("A", "B")), SO3.rx(0.1, frames=("A", "C"))])
    with pytest.raises(TypeError):
        SO3.stack([SO3.rx(0.1), SE3.identity()])
    text = repr(SO3.rx(np.array([0.1, 0.2])))
    assert "shape=(2,)" in text and "0.995004" in text
    assert "-0." not in repr(SO3.rx(0.3) @ SO3.rx(0.3).inv())


def test_labels_of_a_labelled_rotation_carry_into_se3():
    R_AB = SO3.rx(0.1, frames=("A", "B"))
    assert SE3(R_AB, [1, 0, 0]).frames == ("A", "B")
    assert SE3.from_rotation(R_AB).frames == ("A", "B")
    with pytest.raises(FrameError, match="relabel"):
        SE3(R_AB, [1, 0, 0], frames=("C", "D"))
    with pytest.raises(ValueError, match=r"SE3\.from_matrix"):
        SE3(np.eye(4))


def test_helpful_errors_for_batches_and_objects():
    with pytest.raises(ValueError, match=r"batch shapes \(4,\) and \(5,\) do not broadcast"):
        SE3.random(4, rng=0).apply(np.zeros((5, 3)))
    with pytest.raises(ValueError, match=r"cannot compose: batch shapes \(4,\) and \(5,\)"):
        SE3.random(4, rng=0) @ SE3.random(5, rng=0)
    with pytest.raises(ValueError, match=r"np\.swapaxes\(x, -1, -2\)"):
        SE3.identity().apply(np.zeros((3, 2)))
    with pytest.raises(TypeError, match=r"got an SO3 object"):
        SE3.from_matrix(SO3.identity())
    with pytest.raises(ValueError, match="atol="):
        SO3.from_matrix(np.round(SO3.rz(0.3).as_matrix(), 4))
    assert SO3.from_matrix(np.round(SO3.rz(0.3).as_matrix(), 4), atol=1e-3).allclose(
        SO3.rz(0.3), atol=1e-4
    )


def test_comparing_bodies_in_one_reference_frame():
    A = SO3.identity(frames=("W", "A"))
    B = SO3.rz(1.0, frames=("W", "B"))
    np.testing.assert_allclose(A.angle_to(B), 1.0, atol=1e-15)
    mid = SE3.from_rotation(A).interpolate(SE3.from_rotation(B), 0.5)
    assert mid.frames is None  # a pose between two bodies: labels not invented
    assert mid.rotation.allclose(SO3.rz(0.5), atol=1e-15)
    with pytest.raises(FrameError, match="different frames"):
        A.angle_to(SO3.identity(frames=("V", "B")))
    assert bool(SO3.from_ypr(0, np.pi / 2, 0).gimbal_lock("zy'x''")) is True
    assert isinstance(SO3.from_ypr(0, np.pi / 2, 0).gimbal_lock("zy'x''"), np.bool_)


def test_review_round_two_regressions():
    from posekit import SO2, geodesy

    # a finite non-rotation is refused on the single path too (not turned into NaN)
    with pytest.raises(ValueError, match="rotation"):
        SO3.from_matrix(np.eye(3) * 1e200)
    with pytest.raises(ValueError, match="rotation"):
        SO3.from_matrix(np.eye(3)[None] * 1e200)
    # rounding drift of long products: projected cheaply, orthonormal to ~1 ulp
    R = np.eye(3)
    for i in range(100):
        R = R @ SO3.random(rng=i).as_matrix()
    S = SO3.from_matrix(R).as_matrix()
    assert np.abs(S.T @ S - np.eye(3)).max() < 5e-16
    assert np.abs(S - R).max() < 1e-14
    # stack/concatenate count batch axes only
    # single elements are stacked (scipy's concatenate does so); a mix is refused
    both = SO3.concatenate([SO3.rx(0.1), SO3.ry(0.2)])
    assert both.shape == (2,) and both[1] == SO3.ry(0.2)
    with pytest.raises(ValueError, match=r"use SO3\.stack"):
        SO3.concatenate([SO3.rx(0.1), SO3.ry([0.2, 0.3])])
    with pytest.raises(np.exceptions.AxisError):
        SO3.stack([SO3.rx(0.1), SO3.ry(0.2)], axis=1)
    assert SO3.stack([SO3.rx(np.zeros(4))] * 2, axis=-1).shape == (4, 2)
    with pytest.raises(ValueError, match=r"batch of shape \(3,\) into \(3, 3\)"):
        SO3.random(3, rng=1).reshape(3, 3)
    # == at ECEF scale: a round trip compares equal
    X = geodesy.enu_frame([48.137, 11.575, 519.0], degrees=True)
    assert X.inv().inv() == X
    assert SE3(X.rotation, X.translation + 1e-3) != X
    # inf is never projected to a finite rotation
    M = np.eye(2)
    M[0, 0] = np.inf
    assert np.isnan(SO2.nearest(M).as_matrix()).all()
    # interpolate names itself
    with pytest.raises(FrameError, match="cannot interpolate"):
        SE3.identity(frames=("W", "A")).interpolate(SE3.identity(frames=("V", "B")), 0.5)
    # the eigenvector method follows the same sign rule at π as the logarithm here
    ax = np.array([0.0, -1.0, 1.0]) / np.sqrt(2)
    Rpi = SO3.from_axis_angle(ax, np.pi)
    np.testing.assert_allclose(
        Rpi.as_axis_angle(method="eig")[0], Rpi.as_axis_angle()[0], atol=1e-12
    )


def test_single_and_batch_rotation_vectors_agree_on_degenerate_quaternions():
    from posekit.ops import quat, vec

    for q in ([5e-324, 0, 0, 0], [0, 0, 0, 0], [1, 0, 0, 0], [np.nan, 0, 0, 0]):
        q = np.array(q, dtype=float)
        np.testing.assert_array_equal(quat.rotvec_from_quat(q), quat.rotvec_from_quat(q[None])[0])
    v = np.array([np.inf, np.nan, 0.0])
    assert np.isnan(vec.norm(v)) and np.isnan(vec.norm(v[None])[0])


@pytest.mark.parametrize("angle", [np.inf, -np.inf, np.nan])
def test_non_finite_angle_on_the_single_path_gives_nan_without_warning(angle):
    # regression: the one-rotation fast path multiplied (0, 0, 1) by inf and warned
    M = SO3.from_axis_angle([0.0, 0.0, 1.0], angle).as_matrix()
    assert M.shape == (3, 3) and np.isnan(M).all()


@pytest.mark.parametrize("atol", [np.nan, np.inf, -1e-9, "1e-3"])
def test_a_tolerance_that_would_switch_the_checks_off_is_refused(atol):
    # regression: atol=nan made every `err > atol` false, so any matrix passed as a rotation
    scaled = 2.0 * np.eye(3)
    error = TypeError if isinstance(atol, str) else ValueError
    with pytest.raises(error, match="atol"):
        SO3.from_matrix(scaled, atol=atol)
    with pytest.raises(error, match="atol"):
        SE3.from_matrix(np.diag([2.0, 2.0, 2.0, 1.0]), atol=atol)
    with pytest.raises(error, match="atol"):
        SO3.identity().allclose(SO3.identity(), atol=atol)
