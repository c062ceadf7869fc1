"""Review 15 (the Lie calculus): the frame labels of ⊖ on each side.

Found: ``minus`` checked the labels as interpolation does (one reference frame, any bodies)
whichever side it used. ``side="left"`` is ``log(X Y⁻¹)``: ``X_AB Y_AC⁻¹ = X_AB X_CA`` is a
composition that ``@`` refuses (inner frames B and C), yet ``minus`` returned a finite twist;
and ``X_AB Y_CB⁻¹ = X_AB X_BC = X_AC``, a valid composition, was refused.
"""

import numpy as np
import pytest

from posekit import SE2, SE3, SO2, SO3
from posekit.errors import FrameError

GROUPS = [SO2, SE2, SO3, SE3]


def _pair(cls, rng, f1, f2):
    k = cls._dof
    return (
        cls.exp(0.5 * rng.standard_normal(k), frames=f1),
        cls.exp(0.5 * rng.standard_normal(k), frames=f2),
    )


@pytest.mark.parametrize("cls", GROUPS)
def test_left_minus_of_two_bodies_is_refused_as_the_composition_is(cls):
    rng = np.random.default_rng(15)
    X_AB, Y_AC = _pair(cls, rng, ("A", "B"), ("A", "C"))
    with pytest.raises(FrameError, match="inner frames"):
        X_AB @ Y_AC.inv()  # what log(X Y⁻¹) composes
    with pytest.raises(FrameError, match="'B' and 'C'"):
        X_AB.minus(Y_AC, side="left")
    with pytest.raises(FrameError, match="'B' and 'C'"):
        X_AB.minus(Y_AC, side="left", jacobians=True)
    # right: Y_AC⁻¹ X_AB = X_CB, valid, and equal to the log of that composition
    np.testing.assert_allclose(X_AB.minus(Y_AC), (Y_AC.inv() @ X_AB).log(), atol=1e-14)


@pytest.mark.parametrize("cls", GROUPS)
def test_left_minus_in_two_reference_frames_is_the_valid_composition(cls):
    rng = np.random.default_rng(16)
    X_AB, Y_CB = _pair(cls, rng, ("A", "B"), ("C", "B"))
    X_AC = X_AB @ Y_CB.inv()  # valid: X_AB X_BC
    assert X_AC.frames == ("A", "C")
    np.testing.assert_allclose(X_AB.minus(Y_CB, side="left"), X_AC.log(), atol=1e-14)
    with pytest.raises(FrameError, match="different frames"):
        X_AB.minus(Y_CB)  # right: Y_CB⁻¹ X_AB = X_BC X_AB, inner C and A


@pytest.mark.parametrize("cls", GROUPS)
@pytest.mark.parametrize("side", ["left", "right"])
def test_same_labels_or_unlabelled_poses_subtract_on_both_sides(cls, side):
    rng = np.random.default_rng(17)
    X, Y = _pair(cls, rng, ("A", "B"), ("A", "B"))
    tau = X.minus(Y, side=side)
    assert Y.plus(tau, side=side).allclose(X, atol=1e-12)
    U, V = _pair(cls, rng, None, ("A", "C"))  # one unlabelled: unchecked
    U.minus(V, side=side)
    V.minus(U, side=side)
