"""Session 15 review, the Python protocols of the paths (Slerp, RotationSpline, SE3Spline):
read-only knots and labels, a repr that says what the path is, pickle and copies."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import posekit as pk
from posekit.trajectory import RotationSpline, SE3Spline, Slerp

RNG = np.random.default_rng(151)
R = pk.SO3.from_rotvec(RNG.normal(size=(5, 3))).with_frames("W", "B")
X = pk.SE3(R, RNG.normal(size=(5, 3)))
T = [0.0, 0.5, 1.5, 2.0, 4.0]


def fresh() -> list[object]:
    return [Slerp(T, R), RotationSpline(T, R), SE3Spline(T, X), SE3Spline(T, X.with_frames(None))]


PATHS = fresh()
IDS = ["Slerp", "RotationSpline", "SE3Spline", "SE3Spline-unlabelled"]


@pytest.mark.parametrize("path", PATHS, ids=IDS)
@pytest.mark.parametrize("name", ["times", "frames"])
def test_knots_and_labels_cannot_be_rebound(path: object, name: str) -> None:
    # `spline.times = new` was accepted: `spline.times` said one thing, the spline evaluated
    # (and refused times outside) the old knots
    before = getattr(path, name)
    with pytest.raises(AttributeError):
        setattr(path, name, np.array([0.0, 2.0, 4.0, 6.0, 8.0]))
    assert getattr(path, name) is before
    assert path.times.flags.writeable is False  # type: ignore[attr-defined]


def test_the_rotation_of_an_se3_spline_cannot_be_rebound() -> None:
    sp = PATHS[2]
    with pytest.raises(AttributeError):
        sp.rotation = PATHS[1]  # type: ignore[misc]
    assert sp(1.0).frames == sp.rotation(1.0).frames == ("W", "B")  # type: ignore[operator]


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_repr_says_what_the_path_is(path: object) -> None:
    # it was the default "<posekit.trajectory.spline.Slerp object at 0x...>"
    text = repr(path)
    name = type(path).__name__
    assert text.startswith(f"{name}(5 keyframes, t in [0, 4]")
    labels = path.frames  # type: ignore[attr-defined]
    assert ("frames=('W', 'B')" in text) == (labels is not None)


@pytest.mark.parametrize("k", range(4), ids=IDS)
@pytest.mark.parametrize("protocol", [0, 2, pickle.HIGHEST_PROTOCOL])
def test_pickle_and_copies_evaluate_the_same(k: int, protocol: int) -> None:
    path = fresh()[k]  # (the tests above tried to rebind PATHS' attributes)
    t = np.linspace(0.0, 4.0, 9)
    want = path(t)  # type: ignore[operator]
    for other in (pickle.loads(pickle.dumps(path, protocol)), copy.deepcopy(path)):
        got = other(t)
        assert type(other) is type(path) and other.frames == path.frames  # type: ignore[attr-defined]
        assert np.array_equal(got.as_matrix(), want.as_matrix()) and got.frames == want.frames
