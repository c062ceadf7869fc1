"""Review 12 (groups, frame labels): defects found by the adversarial review of session 12.

(1) ``SE2.from_rotation(R_AB)`` dropped the labels of a labelled ``SO2`` (the result was
unlabelled), and ``SE2.from_rotation(R_AB, frames=("C", "D"))`` silently relabelled it, where
``SE2(R_AB)``, ``SE3(R_AB)`` and ``SE3.from_rotation(R_AB)`` keep the rotation's labels and
refuse contradicting ``frames=`` (docs/conventions.md).
(2) ``X.apply(Points(...))`` / ``Vectors`` (and ``X @ Points``, ``apply_vectors``) with a batch
that does not broadcast with the transforms' raised numpy's bare ValueError ("operands could
not be broadcast together with remapped shapes"); plain arrays got an InputError naming both
batch shapes, and so do located points and vectors now.
(3) A twist in the wrong frame given to ``X.adjoint`` named the transform by gluing the two
labels: ``Ad(X_worldbase)`` for ``X_world_base`` (every other message writes the monogram,
with ``_`` between names longer than one letter).
(4) ``p_A - p_B`` (points in different frames) said "cannot subtract points in 'B' and points
in 'A'": the frames in the reverse order of the expression, as if ``p_B - p_A`` had been
written; the shape error likewise. The messages now say what is subtracted from (added to)
what, in the expression's order.
(5) ``Points(p_B, "A")`` (a Points where coordinates are expected, e.g. an attempt to relabel)
and ``Twist(twist)`` were refused as "got objects that are not numbers" (the Twist's "of shape
(..., 1)"), though ``as_array`` names a posekit object and its way out everywhere else.
(6) ``stack`` / ``concatenate`` of differently labelled elements listed the labels as the
``str`` of tuples in a list (``["('A', 'B')", 'None']``); the message now names them as every
other frame message does (``X_AB, unlabelled``) and says how to proceed.
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit import SE2, SE3, SO2, SO3, Points, Twist, Vectors
from posekit.errors import FrameError, InputError


@pytest.mark.parametrize(
    ("pose", "rotation"),
    [(SE2, SO2(0.3, frames=("A", "B"))), (SE3, SO3.rz(0.3, frames=("A", "B")))],
    ids=["SE2", "SE3"],
)
def test_from_rotation_keeps_a_labelled_rotations_frames_and_refuses_others(pose, rotation):
    X = pose.from_rotation(rotation)
    assert X.frames == ("A", "B")
    assert np.array_equal(X.rotation.as_matrix(), rotation.as_matrix())
    assert pose.from_rotation(rotation, frames=("A", "B")).frames == ("A", "B")
    assert pose.from_rotation(rotation.with_frames(None), frames=("C", "D")).frames == ("C", "D")
    assert pose.from_rotation(rotation.with_frames(None)).frames is None
    with pytest.raises(FrameError, match=r"labelled X_AB but frames=\('C', 'D'\)"):
        pose.from_rotation(rotation, frames=("C", "D"))


@pytest.mark.parametrize(
    "call",
    [
        lambda X, p: X.apply(Points(p, "B")),
        lambda X, p: X.apply(Vectors(p, "B")),
        lambda X, p: X @ Points(p, "B"),
        lambda X, p: X.apply_vectors(Vectors(p, "B")),
        lambda X, p: X.rotation.apply(Points(p, "B")),
        lambda X, p: X.apply(p),
    ],
    ids=["apply-points", "apply-vectors", "matmul-points", "apply_vectors", "SO3", "array"],
)
def test_located_points_whose_batch_does_not_broadcast_are_an_input_error(call):
    X = SE3.random(2, rng=1, frames=("A", "B"))
    with pytest.raises(InputError, match=r"batch shapes \(2,\) and \(3,\) do not broadcast"):
        call(X, np.zeros((3, 3)))
    out = call(X, np.zeros((2, 3)))  # the broadcasting batch still maps, labels and all
    if isinstance(out, np.ndarray):
        assert out.shape == (2, 3)
    else:
        assert out.shape == (2,) and out.frame == "A"


def test_planar_located_points_whose_batch_does_not_broadcast_are_an_input_error():
    X = SE2.from_xytheta([1.0, 2.0], [0.0, 0.0], [0.0, 0.5], frames=("A", "B"))
    with pytest.raises(InputError, match=r"batch shapes \(2,\) and \(3,\) do not broadcast"):
        X.apply(Points(np.zeros((3, 2)), "B"))


@pytest.mark.parametrize(
    ("frames", "name"), [(("world", "base"), "X_world_base"), (("A", "B"), "X_AB")]
)
def test_a_twist_in_the_wrong_frame_names_the_transform_by_its_monogram(frames, name):
    X = SE3.from_translation([1.0, 0.0, 0.0], frames=frames)
    with pytest.raises(FrameError) as err:
        X.adjoint(Twist(np.zeros(6), frames[0]))
    assert f"Ad({name})" in str(err.value)
    assert f"twists in {frames[1]!r} to {frames[0]!r}" in str(err.value)


@pytest.mark.parametrize(
    ("call", "text"),
    [
        (lambda: Points([1, 2, 3], "A") - Points([1, 2, 3], "B"),
         "cannot subtract points in 'B' from points in 'A'"),
        (lambda: Points([1, 2, 3], "A") - Vectors([1, 2, 3], "B"),
         "cannot subtract vectors in 'B' from points in 'A'"),
        (lambda: Points([1, 2, 3], "A") + Vectors([1, 2, 3], "B"),
         "cannot add vectors in 'B' to points in 'A'"),
        (lambda: Vectors([1, 2, 3], "B") + Points([1, 2, 3], "A"),
         "cannot add points in 'A' to vectors in 'B'"),
        (lambda: Points([1, 2], "A") - Points([1, 2, 3], "A"),
         r"cannot subtract points of shape \(3,\) from points of shape \(2,\)"),
    ],
)  # fmt: skip
def test_point_arithmetic_errors_name_the_operands_in_the_expressions_order(call, text):
    with pytest.raises((FrameError, InputError), match=text):
        call()


@pytest.mark.parametrize(
    ("call", "text"),
    [
        (lambda: Points(Points([1, 2, 3], "B"), "A"), r"got Points \(use \.xyz"),
        (lambda: Vectors(Points([1, 2, 3], "B")), r"got Points \(use \.xyz"),
        (lambda: Points([Points([1, 2, 3], "B")]), "got a list of posekit objects"),
        (lambda: Points(SE3()), r"got an SE3 object \(use its \.as_matrix\(\)"),
        (lambda: Twist(Twist(np.zeros(6), "B")), r"shape \(\.\.\., k\).*got a Twist \(use its \.xi"),
    ],
)  # fmt: skip
def test_a_posekit_object_where_coordinates_are_expected_is_named(call, text):
    with pytest.raises(TypeError, match=text):
        call()
    assert Points(np.array([1, 2, 3]), "A").xyz.dtype == np.float64  # numbers still pass
    assert Twist(np.zeros(3), "A").shape == ()


@pytest.mark.parametrize("join", [SE3.stack, SE3.concatenate])
def test_joining_differently_labelled_elements_names_the_monograms(join):
    X = SE3.identity(2, frames=("world", "base"))
    with pytest.raises(FrameError, match=r"different frames: X_AB, X_world_base \(a batch"):
        join([X, SE3.identity(2, frames=("A", "B"))])
    with pytest.raises(FrameError, match=r"different frames: X_world_base, unlabelled \("):
        join([X, SE3.identity(2)])
    assert join([X, X]).frames == ("world", "base")
