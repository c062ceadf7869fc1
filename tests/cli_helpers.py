"""Running ``posekit`` in-process for the CLI tests: exit status, stdout, stderr, parsed JSON."""

import json

from posekit.cli.main import main


def run(capsys, *argv):
    """``(status, stdout, stderr)`` of ``posekit argv`` (arguments str()-ed)."""
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def run_json(capsys, *argv):
    """The parsed ``--json`` output of a command that must succeed."""
    rc, out, err = run(capsys, *argv, "--json")
    assert rc == 0, err
    return json.loads(out)


#: A revolute joint about z, then a prismatic one along the turned x from x = 0.1 m (limits
#: -1 .. 1 rad and 0 .. 0.5 m): the smallest chain whose joints have two units.
RP_URDF = """<robot name="rp"><link name="base"/><link name="l1"/><link name="l2"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
  <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="d2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0.1 0 0"/>
  <axis xyz="1 0 0"/><limit lower="0" upper="0.5" effort="1" velocity="1"/></joint></robot>"""


def rp_urdf(folder):
    """:data:`RP_URDF` written to ``folder / "rp.urdf"``; its path."""
    path = folder / "rp.urdf"
    path.write_text(RP_URDF)
    return path
