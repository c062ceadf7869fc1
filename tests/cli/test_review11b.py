"""Review 11 (kinematics commands: fk, ik): defects found by the hunt, regression tests."""

from __future__ import annotations

import json

import numpy as np

from posekit.cli.main import main

NAMELESS = """<robot><link name="a"/><link name="b"/>
<joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
  <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2"/></joint></robot>"""


def test_fk_of_a_urdf_without_a_robot_name_is_not_headed_none(tmp_path, capsys):
    # the text answer began "None, 1 configuration" (the missing name printed as None),
    # while the JSON answer called the same robot "urdf"
    path = tmp_path / "nameless.urdf"
    path.write_text(NAMELESS)
    assert main(["fk", "--urdf", str(path), "90"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0] == "urdf, 1 configuration"
    assert main(["fk", "--urdf", str(path), "90", "--json"]) == 0
    answer = json.loads(capsys.readouterr().out)
    assert answer["robot"] == "urdf"
    # the pose itself: Rz(90 deg) about the joint at x = 0.3
    np.testing.assert_allclose(answer["to"]["position"]["values"][0], [0.3, 0.0, 0.0], atol=1e-15)


def test_fk_does_not_call_a_configuration_at_its_limit_outside(capsys):
    # iiwa14's limits are radians(120): read back in degrees 119.99999999999999, so fk's note
    # said "outside the joint limits: q2 = 120 (limits -120 .. 120)" while the same answer's
    # within_limits (the library's test, in radians) was true
    from posekit.kinematics.robots import iiwa14

    robot = iiwa14()
    q = [0, 120, 0, -120, 0, 120, 175]
    assert bool(robot.within_limits(q, degrees=True))
    assert main(["fk", "iiwa14", *map(str, q)]) == 0
    assert "outside the joint limits" not in capsys.readouterr().out
    assert main(["fk", "iiwa14", *map(str, q), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["from"]["within_limits"] == [True]
    # one step beyond still is named, with its row
    assert main(["fk", "iiwa14", *map(str, q), "0", "120.001", "0", "0", "0", "0", "0"]) == 0
    out = capsys.readouterr().out
    assert "outside the joint limits: row 2: q2 = 120.001 (limits -120 .. 120)" in out
