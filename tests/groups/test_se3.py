"""SE3: the lecture's homogeneous transforms, closed-form inverse, points vs free vectors."""

import numpy as np
import pytest

from posekit import SE3, SO3, FrameError


def test_lecture_inverse_identity_batch():
    X = SE3.random((7, 3), rng=1, scale=5.0)
    I = np.broadcast_to(np.eye(4), (7, 3, 4, 4))
    tol = 2e-15 * (1 + np.abs(X.translation).max())  # rounding grows with |t|
    np.testing.assert_allclose((X @ X.inv()).as_matrix(), I, atol=tol)
    np.testing.assert_allclose((X.inv() @ X).as_matrix(), I, atol=tol)


def test_inverse_is_closed_form_single_and_batch_agree():
    X = SE3.random(5, rng=2, scale=3.0)
    single = np.stack([X[i].inv().as_matrix() for i in range(5)])
    np.testing.assert_allclose(X.inv().as_matrix(), single, atol=1e-15)
    np.testing.assert_allclose(X.inv().as_matrix(), np.linalg.inv(X.as_matrix()), atol=1e-13)


def test_tl_times_rtilde_is_the_lecture_matrix():
    R = SO3.rz(0.4) @ SO3.ry(-1.1)
    t = np.array([0.3, -2.0, 5.0])
    X = SE3.from_translation(t) @ SE3.from_rotation(R)
    expected = np.eye(4)
    expected[:3, :3] = R.as_matrix()
    expected[:3, 3] = t
    np.testing.assert_allclose(X.as_matrix(), expected, atol=1e-15)
    np.testing.assert_allclose(SE3(R, t).as_matrix(), expected, atol=0)


def test_points_are_translated_vectors_only_rotated():
    X = SE3(SO3.rz(np.pi / 2), [1.0, 0.0, 0.0])
    np.testing.assert_allclose(X.apply([1.0, 0.0, 0.0]), [1.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(X @ np.array([1.0, 0.0, 0.0]), [1.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(X.apply_vectors([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-15)


def test_labels_cancel_and_mismatch_raises_with_fix():
    X_AB = SE3.random(rng=3, frames=("A", "B"))
    X_BC = SE3.random(rng=4, frames=("B", "C"))
    X_CB = X_BC.inv()
    assert (X_AB @ X_BC).frames == ("A", "C")
    assert X_CB.frames == ("C", "B")
    with pytest.raises(FrameError, match=r"X_CB\.inv\(\) gives X_BC"):
        X_AB @ X_CB


def test_input_arrays_not_modified_and_objects_do_not_alias():
    M = SE3.random(rng=5).as_matrix()
    keep = M.copy()
    X = SE3.from_matrix(M)
    M[0, 3] = 99.0
    assert X.as_matrix()[0, 3] == keep[0, 3]
    p = np.array([[1.0, 2.0, 3.0]])
    X.apply(p)
    np.testing.assert_array_equal(p, [[1.0, 2.0, 3.0]])


def test_bad_shapes_name_expected_and_got():
    with pytest.raises(ValueError, match=r"expected points of shape \(\.\.\., 3\), got \(4, 2\)"):
        SE3.identity().apply(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="bottom row"):
        SE3.from_matrix(np.ones((4, 4)))
