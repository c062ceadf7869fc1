"""Regressions found by the session-8 review of frames (each failed before its fix)."""

import numpy as np
import pytest

from posekit import SE3
from posekit.errors import InputError
from posekit.frames import FrameGraph


def _graph():
    g = FrameGraph()
    g.add(SE3.random(3, rng=1).with_frames("w", "b"), stamps=[0.0, 1.0, 2.0])
    g.add(SE3.from_translation([1, 2, 3], frames=("b", "c")))
    return g


@pytest.mark.parametrize("at", [np.array([0.5, 1.5]), [[0.5], [1.5]], np.zeros((0,))])
def test_a_frame_to_itself_at_times_has_the_batch_shape_of_the_times(at):
    g = _graph()
    shape = np.shape(at)
    for a in ("w", "c"):
        X = g.get(a, a, at=at)
        assert X.shape == shape == g.get("w", "c", at=at).shape
        assert X.frames == (a, a)
        assert np.array_equal(X.as_matrix(), np.broadcast_to(np.eye(4), shape + (4, 4)))
    assert g.get("w", "w", at=0.5).shape == ()


@pytest.mark.parametrize("at", ["soon", ["0.5"], [1.0, None]])
def test_times_that_are_not_numbers_are_refused_clearly(at):
    g = _graph()
    with pytest.raises((InputError, TypeError), match="times at"):
        g.get("w", "c", at=at)


def test_a_static_batch_path_at_times_broadcasts_with_the_times_or_is_refused():
    g = FrameGraph()
    X_ab = SE3.random(4, rng=0).with_frames("a", "b")
    g.add(X_ab)
    g.add(SE3.random(rng=1).with_frames("b", "c"))
    want = g.get("a", "c").as_matrix()  # (4, 4, 4)
    got = g.get("a", "c", at=np.zeros((2, 1)))
    assert got.shape == (2, 4)
    assert np.array_equal(got.as_matrix(), np.broadcast_to(want, (2, 4, 4, 4)))
    assert g.get("a", "c", at=np.zeros(4)).shape == (4,)
    assert g.get("a", "c", at=0.0).shape == (4,)
    with pytest.raises(InputError, match=r"\(4,\) do not broadcast with times of shape \(3,\)"):
        g.get("a", "c", at=np.zeros(3))


@pytest.mark.parametrize("extrapolate", [True, False, "1", None, -1.0, float("nan")])
def test_extrapolate_must_be_seconds_not_a_bool(extrapolate):
    g = _graph()
    with pytest.raises(InputError, match="extrapolate as seconds"):
        g.get("w", "c", at=2.5, extrapolate=extrapolate)


def test_extrapolate_in_seconds_still_continues_the_last_interval():
    g = _graph()
    X = g.get("w", "c", at=2.5, extrapolate=0.5)
    assert X.allclose(g.get("w", "c", at=[2.5], extrapolate=np.float64(0.5))[0], atol=1e-15)
    assert g.get("w", "c", at=2.0, extrapolate=0).shape == ()
