"""The command line knows the named robots: ``posekit fk panda ...``, ``posekit ik ur5 ...``."""

from __future__ import annotations

import numpy as np

from posekit.kinematics import robots

from ..cli_helpers import run, run_json


def test_fk_panda_matches_the_library(capsys):
    q = [0, -17, 0, -126, 0, 115, 45]
    data = run_json(capsys, "fk", "panda", *q)
    X = robots.panda().fk_matrix(np.radians(q))
    assert data["robot"] == "panda" and data["frames"] == ["S0", "tool"]
    np.testing.assert_allclose(data["to"]["position"]["values"][0], X[:3, 3], atol=1e-15)
    rc, out, _ = run(capsys, "fk", "panda", *q, "--precision", "4")
    assert rc == 0 and "Franka Panda" in out and "0.4751" in out and "0.5151" in out


def test_ik_ur5_lists_eight_branches_and_finds_the_original(capsys):
    q = [10, -80, 70, -60, -90, 20]
    rc, out, _ = run(capsys, "ik", "ur5", "--fk", *q, "--precision", "3")
    assert rc == 0 and "all eight branches" in out
    assert "10.000   -80.000   70.000   -60.000  -90.000    20.000" in out
    # the Panda has no closed form: numeric IK, one solution (tests/cli/test_ik_numeric.py)
    rc, out, _ = run(capsys, "ik", "panda", "--fk", 0, 0, 0, -90, 0, 90, 0)
    assert rc == 0 and "numeric IK: converged" in out and "all eight branches" not in out


def test_fk_urdf_file(capsys):
    from .peers import URDF

    q = [0, -90, 90, 0, 0, 0]
    data = run_json(capsys, "fk", "--urdf", URDF["ur5"], "--tip", "tool0", *q)
    from posekit.kinematics import Robot

    X = Robot.from_urdf(URDF["ur5"], tip="tool0").fk_matrix(np.radians(q))
    assert data["frames"] == ["world", "tool0"]
    np.testing.assert_allclose(data["to"]["position"]["values"][0], X[:3, 3], atol=1e-15)
    rc, _, err = run(capsys, "fk", "--urdf", URDF["ur5"], 0, 0)
    assert rc != 0 and "leaf links" in err
