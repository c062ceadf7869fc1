"""``SO3(S)``, ``SE3(X)``, ``SO2(S)``, ``SE2(X)``: the copy constructors of the immutable group
objects. The same elements (bit for bit), batch shape and drift bound; the labels kept unless
``frames=`` is given, a clash a FrameError (never silently relabelled); other groups refused
with what to do."""

import numpy as np
import pytest

from posekit import SE2, SE3, SO2, SO3, FrameError, InputError


def samples():
    return [
        SO3.random((2, 3), rng=1),
        SE3.random(4, rng=2),
        SO2.from_angle(np.linspace(-3, 3, 5)),
        SE2(SO2.from_angle([0.5, 1.5]), [[1.0, 2.0], [3.0, 4.0]]),
        SO3.rz(np.pi),
        SE3.identity(),
    ]


@pytest.mark.parametrize("X", samples(), ids=lambda X: f"{type(X).__name__}{X.shape}")
def test_the_copy_is_the_same_elements_and_labels(X):
    cls = type(X)
    for labels in (None, ("A", "B")):
        Y = X.with_frames(*labels) if labels else X
        Z = cls(Y)
        assert type(Z) is cls and Z.shape == Y.shape and Z.frames == Y.frames
        assert np.array_equal(Z.as_matrix(), Y.as_matrix())
        assert Z._drift == Y._drift
        assert cls(Y, frames=labels).frames == labels  # the same labels given: fine
    assert cls(X, frames=("C", "D")).frames == ("C", "D")  # unlabelled: labelled now
    with pytest.raises(FrameError, match=r"labelled X_AB but frames=\('C', 'D'\) was given"):
        cls(X.with_frames("A", "B"), frames=("C", "D"))


def test_the_copy_shares_nothing_writeable():
    X = SE3.random(3, rng=0)
    Y = SE3(X)
    M = Y.as_matrix()
    M[:] = 0.0
    assert np.array_equal(X.as_matrix(), SE3(X).as_matrix()) and not np.all(X.as_matrix() == 0)


def test_other_groups_are_refused_with_what_to_do():
    X = SE3.random(rng=0)
    with pytest.raises(TypeError, match="got an SE3 object"):
        SO3(X)
    with pytest.raises(TypeError, match=r"SE3\(X\) alone copies an SE3; with a translation"):
        SE3(X, [1.0, 2.0, 3.0])
    with pytest.raises(TypeError, match="got an SO2 object"):
        SO3(SO2(0.3))
    with pytest.raises(InputError, match="degrees=True applies to angles, not to an SO2"):
        SO2(SO2(0.3), degrees=True)
    assert SE3(SO3.rz(0.3)) == SE3.from_rotation(SO3.rz(0.3))  # a rotation: as before
    assert SE2(SO2(0.3), [1.0, 2.0]).translation.tolist() == [1.0, 2.0]
