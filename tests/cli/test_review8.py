"""Session 8's defect hunt in posekit._files and the command line: regression tests."""

from __future__ import annotations

import os

import pytest

from posekit._files import replaced_atomically


def test_a_missing_folder_is_reported_with_the_destination_not_the_temporary(tmp_path):
    # before: FileNotFoundError naming '.../.out.csv.k2j3h4.part' (a name the caller never saw)
    dest = tmp_path / "nowhere" / "out.csv"
    with pytest.raises(FileNotFoundError) as info, replaced_atomically(dest) as tmp:
        tmp.write_text("never")
    assert info.value.filename == str(dest)
    assert ".part" not in str(info.value) and str(dest) in str(info.value)
    assert os.listdir(tmp_path) == []


def test_a_structured_npy_is_named_as_such(tmp_path, capsys):
    # before: "a 1-D array is one row of 3 (lat,lon,h), got shape (2,)": about the shape,
    # while the array had the three columns as named fields
    import numpy as np

    from posekit.cli.main import main

    path = tmp_path / "track.npy"
    np.save(path, np.zeros(2, dtype=[("lat", "f8"), ("lon", "f8"), ("h", "f8")]))
    assert main(["geo", "llh", "--input", str(path), "--to", "ecef"]) == 1
    err = capsys.readouterr().err
    assert "structured array with fields lat,lon,h" in err and "shape (n, 3)" in err


def test_traj_says_when_the_rate_had_to_round(capsys):
    # before: --duration 1 --rate 1.5 gave samples 0.5 s apart (2 Hz) without a word
    from posekit.cli.main import main

    q = ["0", "0", "90", "0", "0", "0"]
    argv = ["traj", "puma560", "--from", *q, "--to", *q, "--duration", "1"]
    assert main([*argv, "--rate", "1.5"]) == 0
    out, err = capsys.readouterr()
    assert [line.split(",")[0] for line in out.splitlines()[1:]] == ["0.0", "0.5", "1.0"]
    assert "3 samples 0.5 s apart (2 Hz)" in err
    assert main([*argv, "--rate", "2"]) == 0
    assert capsys.readouterr().err == ""  # a whole number of steps: no note
