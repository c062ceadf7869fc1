"""Review 12 (groups, frame labels): defects found by the adversarial review of session 12.

(1) ``SE2.from_rotation(R_AB)`` dropped the labels of a labelled ``SO2`` (the result was
unlabelled), and ``SE2.from_rotation(R_AB, frames=("C", "D"))`` silently relabelled it, where
``SE2(R_AB)``, ``SE3(R_AB)`` and ``SE3.from_rotation(R_AB)`` keep the rotation's labels and
refuse contradicting ``frames=`` (docs/conventions.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit import SE2, SE3, SO2, SO3
from posekit.errors import FrameError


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
