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
