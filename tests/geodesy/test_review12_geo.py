"""Review 12 (revgeo): defects found by an adversarial review of geodesy, each pinned by a test
that failed before its fix."""

from __future__ import annotations

import numpy as np
import pytest

from posekit.errors import LatitudeError
from posekit.geodesy import (
    ecef_from_enu_vector,
    ned_from_ecef_vector,
    rotation_ecef_enu,
    rotation_ecef_ned,
)


@pytest.mark.parametrize(
    "fn",
    [
        rotation_ecef_enu,
        rotation_ecef_ned,
        lambda g: ecef_from_enu_vector([1.0, 2.0, 3.0], g),
        lambda g: ned_from_ecef_vector([1.0, 2.0, 3.0], g),
    ],
)
@pytest.mark.parametrize("shape", [(5,), (2, 3)])
def test_a_refused_origin_latitude_is_named_in_the_message(fn, shape):
    # before: the LatitudeError's index was right but its message said nothing of it
    # ('got 2.0 (radians); ...'), where the point conversions say 'at index 3'
    g = np.zeros(shape + (3,))
    flat = g.reshape(-1, 3)
    flat[3, 0], flat[4, 0] = 2.0, 3.0
    index = tuple(int(k) for k in np.unravel_index(3, shape))
    with pytest.raises(LatitudeError) as info:
        fn(g)
    assert info.value.index == index and info.value.value == 2.0
    where = index[0] if len(index) == 1 else index
    assert f"got 2.0 (radians) at index {where};" in str(info.value)
