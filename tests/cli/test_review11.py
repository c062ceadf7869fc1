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
