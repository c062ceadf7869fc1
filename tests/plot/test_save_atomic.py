"""``plot.save`` writes whole or not at all, at the path it is given (session 13)."""

import pytest

pytest.importorskip("matplotlib")

from matplotlib.figure import Figure

from posekit import plot


def _figure():
    fig = Figure()
    fig.add_subplot().plot([0, 1], [1, 0])
    return fig


def test_a_path_without_a_suffix_is_written_there_in_matplotlibs_default_format(tmp_path):
    """matplotlib appends ".png" to a name without a suffix: the picture went to ``x.png``
    and ``save`` returned ``x``, a path that did not exist."""
    out = plot.save(_figure(), tmp_path / "x")
    assert out == tmp_path / "x" and [p.name for p in tmp_path.iterdir()] == ["x"]
    assert out.read_bytes()[:4] == b"\x89PNG"


def test_a_failed_save_keeps_the_old_picture(tmp_path, monkeypatch):
    old = plot.save(_figure(), tmp_path / "x.svg").read_bytes()

    def broken(self, fname, *args, **kwargs):
        with open(fname, "wb") as f:
            f.write(b"<?xml half")
        raise OSError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken)
    with pytest.raises(OSError, match="disk full"):
        plot.save(_figure(), tmp_path / "x.svg")
    assert (tmp_path / "x.svg").read_bytes() == old
    assert [p.name for p in tmp_path.iterdir()] == ["x.svg"]
