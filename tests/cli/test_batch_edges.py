"""Batch input edge cases a new user met (issue 10, section 4.8)."""

import numpy as np
import pytest

import posekit as pk
from cli_helpers import run


def test_a_1d_npy_of_k_values_is_one_row(capsys, tmp_path):
    np.save(tmp_path / "one.npy", np.array([30.0, 20.0, 10.0]))
    rc, out, err = run(capsys, "rot", "ypr", "--input", tmp_path / "one.npy", "--to", "quat")
    assert rc == 0, err
    q = [float(v) for v in out.splitlines()[1].split(",")]
    np.testing.assert_allclose(q, pk.SO3.from_ypr([30, 20, 10], degrees=True).as_quat(), atol=1e-15)


@pytest.mark.parametrize("shape", [(6,), (2,)])
def test_another_1d_npy_is_refused_saying_what_one_row_and_many_rows_are(capsys, tmp_path, shape):
    # regression: (3,) was one row, (6,) was refused with "shape (n, 3) required" only
    np.save(tmp_path / "flat.npy", np.zeros(shape))
    rc, _, err = run(capsys, "rot", "ypr", "--input", tmp_path / "flat.npy", "--to", "quat")
    assert rc == 1
    assert f"a 1-D array is one row of 3 (yaw,pitch,roll), got shape {shape}" in err
    assert "reshape(-1, 3)" in err


def test_a_2d_npy_of_the_wrong_width_names_both_shapes(capsys, tmp_path):
    np.save(tmp_path / "wide.npy", np.zeros((2, 4)))
    rc, _, err = run(capsys, "rot", "ypr", "--input", tmp_path / "wide.npy", "--to", "quat")
    assert rc == 1 and "shape (n, 3) with columns yaw,pitch,roll (or (3,) for one row)" in err


@pytest.mark.parametrize(("text", "shown"), [("1e400", "'1e400' (beyond the float64 range)"),
                                             ("-1E999", "'-1E999' (beyond the float64 range)"),
                                             ("-inf", "'-inf'"), ("NaN", "'NaN'")])  # fmt: skip
def test_a_non_finite_csv_value_is_quoted_as_written(capsys, tmp_path, text, shown):
    # regression: 1e400 was reported as "found inf"
    src = tmp_path / "a.csv"
    src.write_text(f"yaw,pitch,roll\n1,2,3\n0,{text},0\n")
    rc, _, err = run(capsys, "rot", "ypr", "--input", src, "--to", "quat")
    assert rc == 1
    assert f"a.csv, line 3, column 2 (pitch): expected a finite number, found {shown}" in err


def test_txt_is_read_as_csv_as_documented(capsys, tmp_path):
    (tmp_path / "a.txt").write_text("10,20,30\n")
    rc, out, _ = run(capsys, "rot", "ypr", "--input", tmp_path / "a.txt", "--to", "ypr")
    header, row = out.splitlines()
    assert rc == 0 and header == "yaw,pitch,roll"
    np.testing.assert_allclose([float(v) for v in row.split(",")], [10, 20, 30], atol=1e-12)


@pytest.mark.parametrize(("name", "got"), [("angles", "got a name without a suffix"),
                                           ("angles.json", "got '.json'")])  # fmt: skip
def test_an_unknown_or_missing_suffix_says_what_is_read(capsys, tmp_path, name, got):
    # regression: a path without a suffix got "expected a .csv or .npy file, got ''"
    (tmp_path / name).write_text("1,2,3\n")
    with pytest.raises(SystemExit) as exc:
        run(capsys, "rot", "ypr", "--input", tmp_path / name, "--to", "quat")
    err = capsys.readouterr().err
    assert exc.value.code == 2
    assert "expected .csv or .txt (comma-separated text) or .npy" in err and got in err


@pytest.mark.parametrize("content", ["", "yaw,pitch,roll\n", "# only a comment\n\n"])
@pytest.mark.parametrize("out_name", [None, "o.csv", "o.npy"])
def test_an_empty_input_is_said_on_stderr(capsys, tmp_path, content, out_name):
    # regression: an empty or header-only file silently wrote an empty output
    src = tmp_path / "empty.csv"
    src.write_text(content)
    argv = ["rot", "ypr", "--input", src, "--to", "quat"]
    if out_name:
        argv += ["--output", tmp_path / out_name]
    rc, out, err = run(capsys, *argv)
    assert rc == 0
    assert f"posekit: note: {src} holds no data rows; the output has none" in err
    if out_name is None:
        assert out == "w,x,y,z\n"
    elif out_name.endswith(".npy"):
        assert np.load(tmp_path / out_name).shape == (0, 4)
    else:
        assert (tmp_path / out_name).read_text() == "w,x,y,z\n"


def test_a_file_with_rows_gets_no_note(capsys, tmp_path):
    src = tmp_path / "a.csv"
    src.write_text("1,2,3\n")
    rc, _, err = run(capsys, "rot", "ypr", "--input", src, "--to", "quat")
    assert rc == 0 and "note" not in err
