"""The tour's figures are written, and `posekit tour --out DIR` lists them."""

import pytest

pytest.importorskip("matplotlib")

from posekit.cli.figures import write_tour_figures
from posekit.cli.main import main

NAMES = {"frames.png", "puma560.png", "puma560_ik.png", "euler.png", "enu.png", "puma560.gif"}


def test_write_tour_figures_creates_the_folder_and_non_empty_files(tmp_path):
    from PIL import Image

    out = tmp_path / "a" / "b"
    paths = write_tour_figures(out)
    assert {p.name for p in paths} == NAMES
    for p in paths:
        assert p.parent == out and p.stat().st_size > 1000
        with Image.open(p) as img:
            assert img.format == ("GIF" if p.suffix == ".gif" else "PNG")
    with Image.open(out / "puma560.gif") as img:
        assert img.n_frames == 20


def test_tour_out_returns_0_and_lists_the_files(tmp_path, capsys):
    assert main(["tour", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    for name in NAMES:
        assert f"wrote {tmp_path / name}" in out
        assert (tmp_path / name).stat().st_size > 0


def test_tour_out_without_matplotlib_says_so_before_printing_anything(
    capsys, monkeypatch, tmp_path
):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a: None if name == "matplotlib" else real(name, *a),
    )
    with pytest.raises(SystemExit) as exit_:
        main(["tour", "--out", str(tmp_path / "figs")])
    assert exit_.value.code == 2
    out, err = capsys.readouterr()
    assert out == "" and "pip install 'posekit[plot]'" in err
    assert not (tmp_path / "figs").exists()
