"""Review 11's defect hunt in the command line: regression tests."""

from __future__ import annotations

import pytest

from posekit.cli.main import main


def test_tour_out_with_a_name_the_system_refuses_is_a_usage_error(tmp_path, capsys):
    """A folder name longer than the file system takes was a traceback (OSError: File name
    too long, raised inside argparse by Path.exists), not the documented usage error."""
    long = str(tmp_path / ("a" * 300))
    with pytest.raises(SystemExit) as exc:
        main(["tour", "--out", long])
    assert exc.value.code == 2
    captured = capsys.readouterr()
    assert "File name too long" in captured.err and "--out" in captured.err
    assert captured.out == ""  # refused before the tour printed anything


@pytest.mark.parametrize("suffix", [".csv", ".npy"])
@pytest.mark.parametrize("name", ["same", "link", "relative"])
def test_an_output_that_names_the_input_file_is_refused_and_the_input_kept(
    tmp_path, capsys, monkeypatch, suffix, name
):
    """geo/rot/fk/ik --input X --output X silently replaced X (the conversion written over
    its own input), where gnss refused it: now the same usage error, and X unchanged."""
    import os

    import numpy as np

    src = tmp_path / f"ecef{suffix}"
    if suffix == ".csv":
        src.write_text("x,y,z\n6378137,0,0\n0,6378137,0\n")
    else:
        np.save(src, np.array([[6378137.0, 0, 0], [0, 6378137.0, 0]]))
    before = src.read_bytes()
    out = {"same": src, "link": tmp_path / f"other{suffix}", "relative": src.name}[name]
    if name == "link":
        os.link(src, out)  # another name of the same file
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["geo", "ecef", "--to", "llh", "--input", str(src), "--output", str(out)])
    assert exc.value.code == 2
    assert "is the input file; it would be replaced" in capsys.readouterr().err
    assert src.read_bytes() == before


def test_an_output_beside_the_input_still_converts(tmp_path, capsys):
    src, out = tmp_path / "ecef.csv", tmp_path / "llh.csv"
    src.write_text("x,y,z\n6378137,0,0\n")
    assert main(["geo", "ecef", "--to", "llh", "--input", str(src), "--output", str(out)]) == 0
    assert out.read_text().splitlines()[1].startswith("0")
