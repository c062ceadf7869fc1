"""Review 11 (trajectory): out-of-range and unsorted times are named in the digits that tell
them apart (``:g`` printed 2.0000001 as 2 and epoch seconds as 1.7e+09)."""

from __future__ import annotations

import numpy as np
import pytest

from posekit import SO3, InputError
from posekit.trajectory import RotationSpline, Slerp, jtraj

R = SO3.from_rotvec([[0.0, 0, 0], [0, 0, 1], [0, 1, 1]])


@pytest.mark.parametrize("kind", [RotationSpline, Slerp])
def test_a_time_just_past_the_last_keyframe_is_named_exactly(kind):
    sp = kind([0.0, 1.0, 2.0], R)
    with pytest.raises(InputError, match=r"within \[0, 2\], got 2.0000001$"):
        sp(2.0000001)
    with pytest.raises(InputError, match=r"within \[0, 2\], got -1e-09$"):
        sp(np.array([1.0, -1e-9]))


def test_epoch_keyframe_times_are_named_to_the_fraction():
    t0 = 1_700_000_000.0
    sp = RotationSpline(t0 + np.array([0.0, 1.0, 2.5]), R)
    with pytest.raises(InputError, match=r"within \[1700000000, 1700000002.5\], got 1700000002.75"):
        sp(t0 + 2.75)


def test_unsorted_epoch_times_are_named_to_the_fraction():
    t = 1_700_000_000.0 + np.array([0.0, 0.5, 0.25, 1.0])
    with pytest.raises(InputError, match=r"t\[2\] = 1700000000.25 < t\[1\] = 1700000000.5"):
        jtraj([0.0], [1.0], t)
