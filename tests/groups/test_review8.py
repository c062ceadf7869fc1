"""Regressions found by the session-8 review of groups (each failed before its fix)."""

import numpy as np
import pytest

from posekit import SE2, SE3, SO2, SO3
from posekit.errors import InputError


@pytest.mark.parametrize(
    "build",
    [
        lambda: SE3(SO3.random(3, rng=0), np.zeros((2, 3))),
        lambda: SE3(np.broadcast_to(np.eye(3), (3, 3, 3)), np.zeros((2, 3))),
        lambda: SE2(SO2.from_angle(np.zeros(3)), np.zeros((2, 2))),
    ],
)
def test_rotation_and_translation_batches_that_do_not_broadcast_name_both_shapes(build):
    with pytest.raises(InputError, match=r"batch shapes \(3,\) and \(2,\) do not broadcast"):
        build()


def test_rotation_and_translation_batches_broadcast():
    X = SE3(SO3.random(3, rng=0), np.zeros((2, 1, 3)))
    assert X.shape == (2, 3)
    assert SE2(SO2.from_angle(np.zeros(3)), np.zeros((2, 1, 2))).shape == (2, 3)
