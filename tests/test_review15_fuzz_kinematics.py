"""Wrong input to the module-level kinematics functions (session 15, lens: every public
function against wrong input): ik_numeric of something that is no robot says so."""

import numpy as np
import pytest

import posekit as pk


@pytest.mark.parametrize("robot", [None, "puma560", {"n": 6}, np.eye(4)])
def test_ik_numeric_of_no_robot_names_the_argument(robot):
    with pytest.raises(TypeError, match="expected robot as a posekit Robot"):
        pk.ik_numeric(robot, np.eye(4))  # was "'NoneType' object has no attribute 'frames'"


def test_ik_numeric_of_the_puma_still_solves():
    robot = pk.puma560()
    q = np.array([0.3, -0.4, 0.5, 0.2, -0.6, 0.7])
    res = pk.ik_numeric(robot, robot.fk(q), rng=0)
    assert bool(res.success)
    np.testing.assert_allclose(robot.fk(res.q).as_matrix(), robot.fk(q).as_matrix(), atol=1e-9)
