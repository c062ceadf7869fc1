"""fk says the unit of each joint: a URDF's prismatic joint is metres, not "[deg]"."""

from __future__ import annotations

import numpy as np
import pytest

from cli_helpers import RP_URDF, run, run_json

PP = RP_URDF.replace('name="j1" type="revolute"', 'name="j1" type="prismatic"')


@pytest.fixture
def urdf(tmp_path):
    def write(text):
        path = tmp_path / "arm.urdf"
        path.write_text(text)
        return str(path)

    return write


@pytest.mark.parametrize("radians", [False, True])
def test_a_prismatic_column_is_headed_in_metres(capsys, urdf, radians):
    angle = "rad" if radians else "deg"
    extra = ["--radians"] if radians else []
    rc, out, _ = run(capsys, "fk", "--urdf", urdf(RP_URDF), "30", "0.2", *extra)
    assert rc == 0
    assert out.splitlines()[1] == f"joint values [{angle}; q2 in m]:"
    doc = run_json(capsys, "fk", "--urdf", urdf(RP_URDF), "30", "0.2", *extra)
    assert doc["joint_units"] == [angle, "m"]
    # the value itself is metres either way: x = (0.1 + 0.2) cos(q1)
    q1 = 30.0 if radians else np.radians(30.0)
    np.testing.assert_allclose(
        doc["to"]["position"]["values"][0][:2], [0.3 * np.cos(q1), 0.3 * np.sin(q1)]
    )


def test_all_prismatic_and_all_revolute_titles(capsys, urdf):
    rc, out, _ = run(capsys, "fk", "--urdf", urdf(PP), "0.1", "0.2")
    assert rc == 0 and out.splitlines()[1] == "joint values [m]:"
    assert run_json(capsys, "fk", "--urdf", urdf(PP), "0.1", "0.2")["joint_units"] == ["m", "m"]
    rc, out, _ = run(capsys, "fk", "puma560", "0", "0", "0", "0", "0", "0")
    assert rc == 0 and out.splitlines()[1] == "joint angles [deg]:"
    doc = run_json(capsys, "fk", "puma560", "0", "0", "0", "0", "0", "0", "--radians")
    assert doc["joint_units"] == ["rad"] * 6
