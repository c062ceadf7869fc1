"""One JSON layout for every subcommand (docs/cli.md, "--json"): checked on each of them."""

import json

import numpy as np
import pytest

import posekit as pk
from cli_helpers import run, run_json

COMMANDS = {
    "rot": ["rot", "ypr", 30, 20, 10, 0, 90, 0, "--to", "quat", "matrix", "euler", "zxz", "--extrinsic"],
    "rot-xyzw": ["rot", "matrix", 1, 0, 0, 0, 1, 0, 0, 0, 1, "--to", "quat", "--xyzw"],
    "fk": ["fk", "puma560", 0, 0, 90, 0, 0, 0, 20, -40, 60, 10, 30, 45, "--links"],
    "ik": ["ik", "puma560", "--fk", 20, -40, 60, 10, 30, 45],
    "ik-nearest": ["ik", "puma560", "--fk", 20, -40, 60, 10, 30, 45, "--nearest", 0, 0, 0, 0, 0, 0],
    "geo": ["geo", "llh", 48, 11, 500, 0, 0, 0, "--to", "ecef", "enu", "aer", "--origin", 48, 11, 0],
}  # fmt: skip


def check_block(block, n_rows=None):
    """A ``{"columns", "values"}`` block: nested rows as wide as the columns; every other
    field holds one entry per row."""
    cols, rows = block["columns"], block["values"]
    assert isinstance(cols, list) and all(isinstance(c, str) for c in cols)
    assert isinstance(rows, list) and rows and all(len(r) == len(cols) for r in rows)
    assert n_rows is None or len(rows) == n_rows
    for key, value in block.items():
        if key not in ("columns", "values", "repr"):
            assert isinstance(value, list) and len(value) == len(rows), key
    return len(rows)


@pytest.mark.parametrize("name", list(COMMANDS))
def test_every_subcommand_answers_in_the_one_layout(capsys, name):
    doc = run_json(capsys, *COMMANDS[name])
    assert list(doc)[:2] == ["command", "units"] and list(doc)[-2:] == ["from", "to"]
    assert doc["command"] == COMMANDS[name][0]
    assert doc["units"] == {"angles": "deg", "lengths": "m"}
    assert isinstance(doc["from"]["repr"], str)
    n = check_block(doc["from"])
    assert doc["to"] and all(isinstance(k, str) for k in doc["to"])
    for key, block in doc["to"].items():
        rows = check_block(block)
        if key != "branches":  # one row per input item; ik's branches: eight per pose
            assert rows == n, key
    for key, block in doc["to"].items():
        if key == "quat":  # one quaternion vocabulary: rot's columns everywhere
            assert block["columns"] in (["w", "x", "y", "z"], ["x", "y", "z", "w"])


def test_radians_say_so_in_every_subcommand(capsys):
    for argv in (["rot", "ypr", 1, 2, 3], ["fk", "puma560", 0, 0, 0, 0, 0, 0],
                 ["ik", "puma560", "--fk", 0.1, 0.2, 0.3, 0.1, 0.2, 0.3],
                 ["geo", "llh", 0.1, 0.2, 0]):  # fmt: skip
        assert run_json(capsys, *argv, "--radians")["units"] == {"angles": "rad", "lengths": "m"}


def test_keys_are_the_canonical_names_whatever_was_typed(capsys):
    # regression: geo --to llh answered under "geodetic", rot --to quaternion under "quat",
    # while the page said "as written"; now the page says canonical, and that is what comes
    geo = run_json(capsys, "geo", "ecef", 6378137, 0, 0, "--to", "llh")
    assert list(geo["to"]) == ["geodetic"]
    rot = run_json(capsys, "rot", "ypr", 1, 2, 3, "--to", "quaternion", "axisangle")
    assert list(rot["to"]) == ["quat", "axis-angle"]


def test_ik_branches_are_one_block_with_per_row_flags(capsys):
    # regression: each branch's q was a bare list, not a {"columns", "values"} block
    doc = run_json(capsys, *COMMANDS["ik"])
    robot = pk.puma560()
    sol = robot.ik(robot.fk([20, -40, 60, 10, 30, 45], degrees=True))
    b = doc["to"]["branches"]
    np.testing.assert_allclose(b["values"], np.degrees(sol.q), atol=1e-12)
    assert b["columns"] == ["q1", "q2", "q3", "q4", "q5", "q6"]
    assert [
        f"{s} {e} {w}" for s, e, w in zip(b["shoulder"], b["elbow"], b["wrist"], strict=True)
    ] == list(sol.branches)
    np.testing.assert_allclose(b["cond_wrist"], sol.cond_wrist, atol=1e-15)


def test_a_data_error_under_json_is_an_error_object(capsys):
    rc, out, err = run(capsys, "geo", "llh", 91, 0, 0, "--json")
    assert rc == 1 and json.loads(out) == {
        "command": "geo",
        "error": err.removeprefix("posekit: error: ").strip(),
    }
