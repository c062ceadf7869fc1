"""Session 8's ops review: tolerances refused when they would switch a check off."""

import numpy as np
import pytest

import posekit as pk
from posekit.errors import InputError
from posekit.ops import euler


@pytest.mark.parametrize("tol", [float("nan"), -1e-3, float("inf")])
def test_gimbal_lock_mask_refuses_a_tolerance_that_is_no_threshold(tol):
    R = euler.matrix_from_euler([0.3, np.pi / 2, 0.2], "zy'x''")
    assert euler.gimbal_lock_mask(R, "zy'x''")  # the lock itself is seen
    with pytest.raises(InputError, match="expected a finite tolerance"):
        euler.gimbal_lock_mask(R, "zy'x''", tol=tol)
    with pytest.raises(InputError, match="expected a finite tolerance"):
        pk.SO3.from_matrix(R).gimbal_lock("zy'x''", tol=tol)


@pytest.mark.parametrize("tol", ["1e-6", None, [1e-6]])
def test_gimbal_lock_mask_refuses_a_tolerance_that_is_no_number(tol):
    R = np.eye(3)
    with pytest.raises(TypeError, match="expected the tolerance"):
        euler.gimbal_lock_mask(R, "zy'x''", tol=tol)


def test_gimbal_lock_mask_takes_numpy_and_int_tolerances():
    R = euler.matrix_from_euler([0.3, np.pi / 2 - 1e-7, 0.2], "zy'x''")  # |cos β| = 1e-7
    assert not euler.gimbal_lock_mask(R, "zy'x''")
    assert euler.gimbal_lock_mask(R, "zy'x''", tol=np.float32(1e-6))
    assert euler.gimbal_lock_mask(R, "zy'x''", tol=1)
