"""Labelled groups and located points: the lecture's index cancellation, checked at run time."""

import numpy as np
import pytest

from posekit import SE2, SE3, SO2, SO3, FrameError, Points, Vectors


def test_every_constructor_accepts_frames():
    f = ("A", "B")
    made = [
        SO3.rx(0.1, frames=f),
        SO3.from_quat([1, 0, 0, 0], frames=f),
        SO3.from_matrix(np.eye(3), frames=f),
        SO3.from_rotvec([0, 0, 0.2], frames=f),
        SO3.identity(frames=f),
        SO3.random(rng=1, frames=f),
        SE3(SO3.rx(0.1), [1, 2, 3], frames=f),
        SE3.from_matrix(np.eye(4), frames=f),
        SE3.from_translation([1, 2, 3], frames=f),
        SE3.from_rotation(np.eye(3), frames=f),
        SE2.from_xytheta(1, 2, 0.3, frames=f),
        SO2.from_angle(0.3, frames=f),
    ]
    assert all(m.frames == f for m in made)
    assert SE3.identity().frames is None


def test_monogram_repr_and_relabel():
    X = SE3.from_translation([1, 0, 0], frames=("A", "B"))
    assert repr(X).startswith("SE3[A←B](")
    assert X.with_frames("W", "C").frames == ("W", "C")
    assert X.with_frames(None).frames is None
    with pytest.raises(TypeError, match="two non-empty strings"):
        SE3.identity(frames=("A",))


def test_composition_cancels_and_mismatch_names_all_four_labels():
    X_AB = SE3.random(rng=1, frames=("A", "B"))
    X_BC = SE3.random(rng=2, frames=("B", "C"))
    X_CB = X_BC.inv()
    assert (X_AB @ X_BC).frames == ("A", "C")
    assert X_AB.inv().frames == ("B", "A")
    with pytest.raises(FrameError) as info:
        X_AB @ X_CB
    msg = str(info.value)
    assert all(s in msg for s in ("X_AB", "X_CB", "'A'", "'B'", "'C'"))
    assert "X_CB.inv() gives X_BC" in msg
    # FrameError is a ValueError
    assert isinstance(info.value, ValueError)
    # reference-side mismatch suggests inverting the left operand
    X_AD = SE3.random(rng=3, frames=("A", "D"))
    with pytest.raises(FrameError, match=r"X_AB\.inv\(\) gives X_BA"):
        X_AB @ X_AD


def test_mixing_policy_drops_labels_never_invents():
    X_AB = SE3.random(rng=1, frames=("A", "B"))
    T = SE3.random(rng=2)
    assert (X_AB @ T).frames is None
    assert (T @ X_AB).frames is None
    np.testing.assert_allclose((X_AB @ T).as_matrix(), X_AB.as_matrix() @ T.as_matrix(), atol=1e-15)


def test_points_in_the_right_frame_are_translated_vectors_rotated():
    X_AB = SE3(SO3.rz(np.pi / 2), [1.0, 0.0, 0.0], frames=("A", "B"))
    p_B = Points([1.0, 0.0, 0.0], frame="B")
    v_B = Vectors([1.0, 0.0, 0.0], frame="B")
    p_A = X_AB.apply(p_B)
    assert isinstance(p_A, Points) and p_A.frame == "A"
    np.testing.assert_allclose(p_A.xyz, [1.0, 1.0, 0.0], atol=1e-15)
    v_A = X_AB @ v_B
    assert isinstance(v_A, Vectors) and v_A.frame == "A"
    np.testing.assert_allclose(v_A.xyz, [0.0, 1.0, 0.0], atol=1e-15)
    with pytest.raises(TypeError, match="use apply"):
        X_AB.apply_vectors(p_B)


def test_points_in_the_wrong_frame_raise():
    X_AB = SE3.random(rng=4, frames=("A", "B"))
    with pytest.raises(FrameError, match="expressed in 'C'"):
        X_AB.apply(Points([0, 0, 0], frame="C"))
    with pytest.raises(FrameError, match=r"X_AB\.inv\(\)"):
        X_AB.apply(Points([0, 0, 0], frame="A"))
    with pytest.raises(FrameError):
        SO3.rx(0.2, frames=("A", "B")).apply(Vectors([1, 0, 0], frame="A"))


def test_affine_rules_of_points_and_vectors():
    p, q = Points([1.0, 2.0, 3.0], "A"), Points([0.0, 2.0, 1.0], "A")
    d = p - q
    assert isinstance(d, Vectors) and d.frame == "A"
    assert isinstance(q + d, Points)
    np.testing.assert_array_equal((q + d).xyz, p.xyz)
    with pytest.raises(FrameError):
        p - Points([0, 0, 0], "B")
    with pytest.raises(TypeError):
        p + q  # adding two positions has no meaning
    # the difference of two points transforms like a vector (translation cancels)
    X_BA = SE3.random(rng=5, frames=("B", "A"))
    np.testing.assert_allclose((X_BA @ p - X_BA @ q).xyz, (X_BA @ d).xyz, atol=1e-14)


def test_located_points_are_batched_and_copied():
    raw = np.zeros((4, 3))
    pts = Points(raw, "B")
    raw[0, 0] = 7.0
    assert pts.xyz[0, 0] == 0.0
    assert pts.shape == (4,) and len(pts) == 4 and pts[1:].shape == (3,)
    out = SE3.random(4, rng=6, frames=("A", "B")).apply(pts)
    assert out.shape == (4,) and out.frame == "A"


def test_coordinate_change_vs_rotation_careful():
    """The lecture's slide "Koordinatentransformation vs. Rotation — Vorsicht!".

    One matrix R(θ), two readings: (1) change of frame p^A = T_B^A p^B of the *same* point P;
    (2) rotation of another point Q (q^A = p^B) by θ inside frame A, giving P.
    """
    theta = np.deg2rad(30)
    T_AB = SO2.from_angle(theta, frames=("A", "B"))
    p_B = np.array([2.0, 0.0])
    # reading 1: the same point, new coordinates
    p_A = T_AB.apply(p_B)
    np.testing.assert_allclose(p_A, [2 * np.cos(theta), 2 * np.sin(theta)], atol=1e-15)
    # reading 2: Q with q^A = p^B, rotated by θ about A's origin (polar form, by hand), is P
    q_A = p_B
    r, phi = np.hypot(*q_A), np.arctan2(q_A[1], q_A[0])
    rotated_by_hand = r * np.array([np.cos(phi + theta), np.sin(phi + theta)])
    np.testing.assert_allclose(rotated_by_hand, p_A, atol=1e-15)
    rotate_in_A = T_AB.with_frames("A", "A")  # the same matrix as an operator within A
    np.testing.assert_allclose(rotate_in_A.apply(q_A), rotated_by_hand, atol=1e-15)
    # same numbers, different meaning: in 3D the labels catch the wrong reading
    X_AB = SE3(SO3.rz(theta), [0.0, 0.0, 0.0], frames=("A", "B"))
    q_A = Points([2.0, 0.0, 0.0], frame="A")
    with pytest.raises(FrameError):
        X_AB.apply(q_A)  # not a change of frame: q is already in A
    rotated = X_AB.with_frames("A", "A").apply(q_A)
    assert rotated.frame == "A"
    np.testing.assert_allclose(rotated.xyz[:2], p_A, atol=1e-15)


def test_reversed_order_suggests_swapping():
    X_WB = SE3.identity(frames=("W", "B"))
    X_BG = SE3.identity(frames=("B", "G"))
    with pytest.raises(FrameError, match=r"Did you mean X_WB @ X_BG \(= X_WG\)"):
        X_BG @ X_WB


def test_single_points_refuse_indexing():
    with pytest.raises(TypeError, match="cannot be indexed"):
        Points([1.0, 2.0, 3.0])[0]


def test_points_compare_by_value_and_frame():
    assert Points([1, 2, 3], "A") == Points([1, 2, 3], "A")
    assert Points([1, 2, 3], "A") != Points([1, 2, 3], "B")
    assert Vectors([1, 0, 0]) == Vectors([1, 0, 0])
    assert Points([1, 0, 0]) != Vectors([1, 0, 0])
    np.testing.assert_array_equal(
        Points([[1, 2, 3], [0, 0, 0]]) == Points([[1, 2, 3], [1, 0, 0]]), [True, False]
    )


def test_points_compare_across_shapes_and_dimensions():
    np.testing.assert_array_equal(
        Points(np.zeros((3, 3)), "A") == Points([0, 0, 0], "B"), [False] * 3
    )
    np.testing.assert_array_equal(
        Points([0, 0, 0], "B") == Points(np.zeros((3, 3)), "A"), [False] * 3
    )
    assert (Points([0, 0], "A") == Points([0, 0, 0], "A")) is False
