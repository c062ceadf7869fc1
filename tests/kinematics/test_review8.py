"""Regressions found by the session-8 review of kinematics (each failed before its fix)."""

import numpy as np
import pytest

from posekit import SE3
from posekit.kinematics import puma560


def _base():
    # world z is the base's -y: a partial mask in world axes is not one in base axes
    return SE3.rx(np.pi / 2) @ SE3.from_translation([0.5, -0.2, 0.1])


@pytest.mark.parametrize("base", [None, "rotated"])
@pytest.mark.parametrize("batch", [False, True])
def test_a_partial_position_mask_ignores_the_masked_out_axis_in_the_reach_test(base, batch):
    r = puma560(base=None if base is None else _base())
    # x, y of a reachable tool point, z far beyond the chain's reach: solvable in x, y
    q = np.array([0.3, -0.5, 1.0, 0.4, 0.7, -0.2])
    p = r.fk(q).translation + np.array([0.0, 0.0, 100.0])
    X = SE3.from_translation(p, frames=r.frames)
    mask = (0, 0, 0, 1, 1, 0)
    res = r.ik_numeric(SE3.stack([X, X]) if batch else X, mask=mask, rng=0)
    assert np.all(res.success), res.reason
    got = r.fk(res.q).translation
    assert np.allclose(got[..., :2], p[:2], atol=1e-9)
    # a target beyond reach in the masked-in axes is still refused without iterating
    far = SE3.from_translation(p + np.array([100.0, 0.0, 0.0]), frames=r.frames)
    res = r.ik_numeric(SE3.stack([far, far]) if batch else far, mask=mask, rng=0)
    assert np.all(res.reason == "beyond_reach")
