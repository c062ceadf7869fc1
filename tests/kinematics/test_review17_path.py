"""``kinematics.path._dist`` (the wrapped joint distance that picks IK branches along a path)
beside a NaN row (session 17): a branch that does not exist is NaN, ``np.max`` of the batch
was then NaN, ``NaN > 5π`` False, so rows wider than 5π took the in-place formula, exact only
up to 5π: a difference of 7π came out 3π instead of π. The guard now ignores NaN rows."""

from __future__ import annotations

import math

import numpy as np
import pytest

from posekit.kinematics.path import _dist


@pytest.mark.parametrize("wide", [5.5 * math.pi, 7.0 * math.pi, -9.25 * math.pi, 1e6])
def test_a_nan_row_does_not_change_a_wide_rows_distance(wide):
    a = np.array([[wide, 0.1, 0.0], [np.nan, 0.0, 0.0], [0.2, 0.0, 0.0]])
    b = np.zeros_like(a)
    alone = np.array([_dist(a[i : i + 1], b[i : i + 1])[0] for i in range(3)])
    both = _dist(a, b)
    # (the formula of a batch with a wide row may round the narrow rows otherwise: 1e-15)
    np.testing.assert_allclose(both[[0, 2]], alone[[0, 2]], rtol=0, atol=1e-12)
    assert np.isnan(both[1]) and np.isnan(alone[1])
    exact = abs(math.remainder(wide, 2.0 * math.pi))
    assert both[0] == pytest.approx(max(exact, 0.1), abs=1e-9)
