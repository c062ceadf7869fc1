"""SO2 and SE2: the lecture's 2D rotation matrix and 2D homogeneous transform."""

import numpy as np
import pytest
from hypothesis import given

from posekit import SE2, SO2, FrameError
from strategies import angles


@given(angles)
def test_so2_is_the_lecture_matrix(theta):
    c, s = np.cos(theta), np.sin(theta)
    np.testing.assert_array_equal(SO2.from_angle(theta).as_matrix(), [[c, -s], [s, c]])
    wrapped = np.arctan2(np.sin(theta), np.cos(theta))
    assert (
        abs(SO2.from_angle(theta).as_angle() - wrapped) < 1e-15 or abs(abs(wrapped) - np.pi) < 1e-15
    )


def test_so2_change_of_frame_and_composition():
    R = SO2.from_angle(90, degrees=True)
    np.testing.assert_allclose(R @ np.array([1.0, 0.0]), [0.0, 1.0], atol=1e-16)
    np.testing.assert_allclose((SO2(0.3) @ SO2(0.4)).as_angle(), 0.7, atol=1e-15)
    np.testing.assert_allclose((SO2(0.3) @ SO2(0.3).inv()).as_matrix(), np.eye(2), atol=5e-16)


def test_se2_lecture_form_and_inverse():
    X = SE2.from_xytheta(1.0, 2.0, 30.0, degrees=True)
    c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
    np.testing.assert_allclose(X.as_matrix(), [[c, -s, 1], [s, c, 2], [0, 0, 1]], atol=1e-15)
    np.testing.assert_allclose((X @ X.inv()).as_matrix(), np.eye(3), atol=1e-15)
    np.testing.assert_allclose(X.as_xytheta(degrees=True), [1.0, 2.0, 30.0], atol=1e-13)
    T = SE2.from_translation([1.0, 2.0]) @ SE2.from_rotation(SO2(np.pi / 6))
    assert T.allclose(X, atol=1e-15)


def test_se2_points_and_vectors_and_batches():
    X = SE2.from_xytheta(np.array([0.0, 1.0]), 0.0, np.pi / 2)
    assert X.shape == (2,)
    np.testing.assert_allclose(X.apply([1.0, 0.0]), [[0.0, 1.0], [1.0, 1.0]], atol=1e-15)
    np.testing.assert_allclose(X.apply_vectors([1.0, 0.0]), [[0.0, 1.0], [0.0, 1.0]], atol=1e-15)


def test_planar_labels_and_bad_input():
    X_AB = SE2.from_xytheta(1, 0, 0, frames=("A", "B"))
    with pytest.raises(FrameError):
        X_AB @ X_AB
    assert (X_AB @ X_AB.inv()).frames == ("A", "A")
    with pytest.raises(ValueError, match="2D rotation"):
        SO2.from_matrix(np.ones((2, 2)))
    with pytest.raises(ValueError, match=r"\(\.\.\., 2\)"):
        X_AB.apply(np.zeros(3))


def test_planar_points_vectors_and_nearest():
    from posekit import Points, Vectors

    X_AB = SE2.from_xytheta(1.0, 0.0, np.pi / 2, frames=("A", "B"))
    p = X_AB.apply(Points([1.0, 0.0], frame="B"))
    assert p.frame == "A"
    np.testing.assert_allclose(p.xyz, [1.0, 1.0], atol=1e-15)
    v = X_AB @ Vectors([1.0, 0.0], frame="B")
    np.testing.assert_allclose(v.xyz, [0.0, 1.0], atol=1e-15)
    with pytest.raises(FrameError):
        X_AB.apply(Points([0.0, 0.0], frame="A"))
    with pytest.raises(ValueError, match="2D points"):
        X_AB.apply(Points([0.0, 0.0, 0.0], frame="B"))
    with pytest.raises(TypeError, match="use apply"):
        X_AB.apply_vectors(Points([0.0, 0.0], frame="B"))
    R = SO2.from_angle(0.3, frames=("A", "B"))
    assert R.apply(Vectors([1.0, 0.0], frame="B")).frame == "A"
    drifted = SO2.from_angle(0.3).as_matrix() * 1.2
    assert SO2.nearest(drifted).allclose(SO2.from_angle(0.3), atol=1e-15)
    with pytest.raises(ValueError, match=r"SO2\.nearest"):
        SO2.from_matrix(drifted)
    assert np.isnan(SO2.from_matrix([[np.inf, 0], [0, 1]]).as_matrix()).all()
