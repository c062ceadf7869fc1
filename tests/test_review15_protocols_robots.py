"""Session 15 review, the Python protocols of the robots: immutability, pickle and copies."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import posekit as pk

ROBOTS = [pk.puma560, pk.robots.ur5, pk.robots.panda, pk.robots.iiwa14]


@pytest.mark.parametrize("make", ROBOTS, ids=lambda f: f.__name__)
@pytest.mark.parametrize("name", ["tool", "base", "qlim", "joints", "n", "offset"])
def test_a_robot_refuses_rebinding_what_it_is_built_from(make: object, name: str) -> None:
    # `robot.tool = X` was accepted and ignored: fk kept the old tool (its kernels' copy)
    robot = make()  # type: ignore[operator]
    q = np.full(robot.n, 0.3)
    before = robot.fk_matrix(q)
    with pytest.raises(AttributeError, match=rf"cannot set \w+\.{name}: a robot is immutable"):
        setattr(robot, name, np.eye(4))
    with pytest.raises(AttributeError, match="immutable"):
        delattr(robot, name)
    assert np.array_equal(robot.fk_matrix(q), before)


def test_a_robot_with_a_new_tool_is_a_new_robot() -> None:
    tool = pk.SE3.from_translation([0.0, 0.0, 0.1]).as_matrix()
    a, b = pk.puma560(), pk.puma560(tool=tool)
    q = np.full(6, 0.3)
    assert np.allclose(b.fk_matrix(q), a.fk_matrix(q) @ tool, atol=1e-15)
    a.name = "mine"  # a label, not the chain: still free
    assert "mine" in repr(a)


@pytest.mark.parametrize("make", ROBOTS, ids=lambda f: f.__name__)
@pytest.mark.parametrize("protocol", [0, 2, pickle.HIGHEST_PROTOCOL])
def test_a_robot_pickles_and_copies(make: object, protocol: int) -> None:
    robot = make()  # type: ignore[operator]
    q = np.random.default_rng(5).uniform(-1, 1, (4, robot.n))
    for other in (pickle.loads(pickle.dumps(robot, protocol)), copy.deepcopy(robot)):
        assert type(other) is type(robot)
        assert np.array_equal(other.fk_matrix(q), robot.fk_matrix(q))
        with pytest.raises(AttributeError, match="immutable"):
            other.tool = None
