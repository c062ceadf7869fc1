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
