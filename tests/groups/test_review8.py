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


@pytest.mark.parametrize("index", [(0, 1), (slice(None), 0), 5])
def test_an_index_beyond_the_batch_names_the_batch_shape_not_the_matrix_axes(index):
    R = SO3.random(3, rng=0)
    with pytest.raises(IndexError, match=r"SO3 batch of shape \(3,\)") as info:
        R[index]
    assert "3-dimensional" not in str(info.value)


def test_indexing_the_batch_still_works_with_ellipsis_none_and_masks():
    R = SO3.random((2, 3), rng=0)
    assert R[..., 0].shape == (2,) and R[None].shape == (1, 2, 3)
    assert R[np.array([True, False])].shape == (1, 3)
    assert np.array_equal(R[1, 2].as_matrix(), R.as_matrix()[1, 2])
