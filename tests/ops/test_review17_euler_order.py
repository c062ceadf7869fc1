"""Euler functions called in scipy's argument order (session 17): ``SO3.from_euler("zyx",
angles)`` said only that the second argument was not a sequence string; now the TypeError
names the expected order. The right order is unchanged."""

from __future__ import annotations

import numpy as np
import pytest

from posekit import SE3, SO3
from posekit.ops import euler


@pytest.mark.parametrize(
    "call",
    [
        lambda: SO3.from_euler("zyx", [0.1, 0.2, 0.3]),
        lambda: SO3.from_euler("zyx", np.zeros((5, 3)), convention="intrinsic"),
        lambda: SE3.from_euler("ZYX", [1.0, 2.0, 3.0]),
        lambda: euler.matrix_from_euler("zy'x''", [0.1, 0.2, 0.3]),
    ],
)
def test_from_euler_in_scipys_order_names_the_order(call):
    with pytest.raises(TypeError, match=r"from_euler\(angles, seq\).*sequence second"):
        call()


def test_from_matrix_functions_in_swapped_order_name_the_order():
    with pytest.raises(TypeError, match=r"euler_from_matrix\(R, seq\).*shape \(4, 3, 3\)"):
        euler.euler_from_matrix("zyx", np.tile(np.eye(3), (4, 1, 1)))
    with pytest.raises(TypeError, match=r"gimbal_lock_mask\(R, seq\)"):
        euler.gimbal_lock_mask("zyx", np.eye(3))


def test_a_non_string_sequence_keeps_its_own_message():
    with pytest.raises(TypeError, match="expected an Euler sequence as a string"):
        SO3.from_euler([0.1, 0.2, 0.3], [1, 2, 3])


def test_the_right_order_still_round_trips():
    a = np.array([0.1, -0.2, 0.3])
    R = SO3.from_euler(a, "zy'x''")
    np.testing.assert_allclose(R.as_euler("zy'x''"), a, rtol=0, atol=1e-15)
    ref = (
        SO3.from_rotvec([0, 0, a[0]])
        @ SO3.from_rotvec([0, a[1], 0])
        @ SO3.from_rotvec([a[2], 0, 0])
    )
    assert R.allclose(ref, atol=1e-15)
