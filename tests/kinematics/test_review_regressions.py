"""Regressions found by the second review of kinematics (each failed before its fix)."""

import numpy as np
import pytest

from posekit.kinematics import puma560


@pytest.mark.parametrize("bad", [(3, 3, np.nan), (3, 0, np.inf)])
def test_numeric_ik_refuses_a_non_finite_bottom_row_single_and_batch(bad):
    r = puma560()
    X = r.fk_matrix([0.3, -0.5, 1.0, 0.4, 0.7, -0.2])
    i, j, v = bad
    X[i, j] = v
    one, many = r.ik_numeric(X), r.ik_numeric(X[None])
    assert not one.success and one.reason == "not_finite"
    assert not many.success[0] and many.reason[0] == "not_finite"
    assert r.ik(X).reason == "not_finite"


def test_beyond_reach_wins_over_inside_the_shoulder_cylinder():
    r = puma560()
    X = np.eye(4)
    X[:3, 3] = [0.0, 0.0, 2.0]  # on the axis (inside the cylinder) and 2 m up (beyond reach)
    assert r.ik(X).reason == "beyond_reach"
    assert r.ik(X[None]).reason[0] == "beyond_reach"
    assert r.ik_numeric(X).reason == "beyond_reach"
    X[:3, 3] = [0.0, 0.05, 0.3]  # inside the cylinder, within the sphere
    assert r.ik(X).reason == "inside_shoulder_cylinder"
