"""Batch mode refuses the options it would ignore, and offers the gimbal-lock flag (--lock)."""

import numpy as np
import pytest

import posekit as pk
from posekit.cli.main import main


def usage_error(capsys, *argv):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    assert exc.value.code == 2
    return capsys.readouterr().err


@pytest.fixture
def files(tmp_path):
    (tmp_path / "joints.csv").write_text("q1,q2,q3,q4,q5,q6\n0,0,90,0,0,0\n")
    (tmp_path / "ypr.csv").write_text("yaw,pitch,roll\n10,20,30\n40,90,10\n")
    h = repr(np.sqrt(0.5))
    (tmp_path / "poses.csv").write_text(f"x,y,z,qw,qx,qy,qz\n0.92,0.15,0,{h},0,{h},0\n")
    (tmp_path / "llh.csv").write_text("lat,lon,h\n48,11,500\n")
    return tmp_path


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["fk", "puma560", "--input", "joints.csv", "--links"], "--links is for single"),
        (["fk", "puma560", "--input", "joints.csv", "--output", "q.npy", "--precision", "3"],
         "--precision rounds CSV output"),
        (["ik", "puma560", "--input", "poses.csv", "--atol", "1e-3"], "--atol is for single"),
        (["geo", "llh", "--input", "llh.csv", "--to", "ecef", "--origin", 0, 0, 0], "--origin is for enu"),
        (["rot", "ypr", "--input", "ypr.csv", "--to", "quat", "--lock"], "--lock flags Euler and ypr"),
        (["rot", "ypr", 1, 2, 3, "--to", "ypr", "--lock"], "--lock is for batch files"),
        (["rot", "ypr", 1, 2, 3, "--atol", "1e-3"], "--atol is for matrix input, not ypr"),
        (["ik", "puma560", "--fk", *[0] * 6, "--atol", "1e-3"], "--atol is for a --matrix target"),
        (["rot", "ypr", 1, 2, 3, "--to", "quat", "quat"], "--to names quat more than once"),
        (["rot", "ypr", 1, 2, 3, "--to", "euler", "zy'x''", "euler:zy′x″"], "names euler:zy'x'' more"),
        (["geo", "llh", 0, 0, 0, "--to", "ecef", "ecef"], "--to names ecef more than once"),
    ],
)  # fmt: skip
def test_options_that_would_be_ignored_are_refused(capsys, files, monkeypatch, argv, message):
    monkeypatch.chdir(files)
    assert message in usage_error(capsys, *argv)
    assert not (files / "out.csv").exists()


def test_lock_column_flags_gimbal_lock_rows(capsys, files, monkeypatch):
    monkeypatch.chdir(files)
    outputs = ["ypr", "rotvec", "euler:zyz:intrinsic"]
    argv = ["rot", "ypr", "--input", "ypr.csv", "--output", "out.csv", "--to", *outputs, "--lock"]
    assert main(argv) == 0
    assert "2 rows -> out.csv" in capsys.readouterr().err
    head, *rows = (files / "out.csv").read_text().splitlines()
    cols = head.split(",")
    assert cols == ["ypr.yaw", "ypr.pitch", "ypr.roll", "ypr.lock", "rx", "ry", "rz",
                    "euler:zy'z''.z", "euler:zy'z''.y'", "euler:zy'z''.z''",
                    "euler:zy'z''.lock"]  # fmt: skip
    table = np.array([r.split(",") for r in rows], dtype=float)
    R = pk.SO3.from_ypr([[10, 20, 30], [40, 90, 10]], degrees=True)
    np.testing.assert_array_equal(table[:, 3], R.gimbal_lock("zy'x''").astype(float))
    np.testing.assert_array_equal(table[:, 3], [0.0, 1.0])
    np.testing.assert_array_equal(table[:, 10], R.gimbal_lock("zyz", convention="intrinsic"))


def test_one_row_is_one_row(capsys, files, monkeypatch):
    monkeypatch.chdir(files)
    assert main(["fk", "puma560", "--input", "joints.csv", "--output", "p.csv"]) == 0
    assert capsys.readouterr().err == "posekit: 1 row -> p.csv\n"


def test_gimbal_lock_note_names_the_rows(capsys):
    assert main(["rot", "ypr", "10", "20", "30", "40", "90", "10", "0", "-90", "0", "--to", "ypr"]) == 0  # fmt: skip
    note = capsys.readouterr().out.splitlines()[-1]
    assert note == "gimbal lock in ypr (rows 2, 3): the third angle is set to 0 (it is free)"
    assert main(["rot", "ypr", "10", "20", "30", "40", "90", "10", "--to", "ypr"]) == 0
    assert "gimbal lock in ypr (row 2):" in capsys.readouterr().out
    assert main(["rot", "ypr", "40", "90", "10", "--to", "ypr"]) == 0
    assert capsys.readouterr().out.splitlines()[-1].startswith("gimbal lock in ypr: the third")


def test_precision_rounds_batch_csv(capsys, files, monkeypatch):
    monkeypatch.chdir(files)
    assert main(["rot", "ypr", "--input", "ypr.csv", "--to", "quat", "--precision", "3"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "w,x,y,z"
    q = pk.SO3.from_ypr([10, 20, 30], degrees=True).as_quat()
    assert lines[1] == ",".join(f"{v:.3f}" for v in q)
    assert all("-0.000" not in line for line in lines)
