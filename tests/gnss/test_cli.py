"""`posekit gnss OBS NAV`: per-epoch fixes, the summary, CSV and JSON output, errors."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from gnss_helpers import NAV, OBS, REFERENCE
from posekit.cli.main import main

REF = [str(v) for v in REFERENCE]


def test_text_output_and_summary(capsys):
    assert main(["gnss", str(OBS), str(NAV), "--reference-from-header"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split()[:4] == ["time_gps", "x", "y", "z"]
    assert len(out) == 1 + 120 + 2
    assert out[1].split()[0] == "2005-04-02T00:00:00.000"
    assert out[-2] == "fixed 120 of 120 epochs"
    assert "median 0.696 m, 95% 2.718 m, worst 3.220 m" in out[-1]


def test_csv_output_is_written_whole(tmp_path, capsys):
    dest = tmp_path / "fixes.csv"
    assert main(["gnss", str(OBS), str(NAV), "--reference", *REF, "--output", str(dest)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("fixed 120 of 120") and "time_gps" not in out
    rows = list(csv.DictReader(dest.open()))
    assert len(rows) == 120 and rows[0]["reason"] == ""
    enu = np.array([[float(r[k]) for k in "enu"] for r in rows])
    assert np.median(np.linalg.norm(enu, axis=-1)) == pytest.approx(0.696, abs=1e-3)
    assert [p.name for p in tmp_path.iterdir()] == ["fixes.csv"]  # no temporary left


def test_json_output(capsys):
    assert (
        main(["gnss", str(OBS), str(NAV), "--reference", *REF, "--json", "--iono", "iono-free"])
        == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert doc["command"] == "gnss" and doc["summary"]["fixed"] == 120
    assert doc["summary"]["median_3d"] == pytest.approx(2.572, abs=1e-3)
    assert len(doc["epochs"]) == 120 and doc["epochs"][0]["sats"] >= 6


def test_without_reference_there_is_no_error_column(capsys):
    assert main(["gnss", str(OBS), str(NAV), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["epochs"][0]["e"] is None and "median_3d" not in doc["summary"]


def test_errors(tmp_path, capsys):
    assert main(["gnss", str(OBS), str(tmp_path / "none.05n")]) == 1
    assert "cannot read RINEX file" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["gnss", str(OBS), str(NAV), "--mask", "95"])
    assert exc.value.code == 2
    with pytest.raises(SystemExit) as exc:
        main(["gnss", str(OBS), str(NAV), "--reference-from-header", "--reference", *REF])
    assert exc.value.code == 2
    bad = tmp_path / "cut.05o"
    bad.write_text("".join(OBS.read_text().splitlines(keepends=True)[:30]))
    assert main(["gnss", str(bad), str(NAV), "--json"]) == 1
    captured = capsys.readouterr()
    assert "cut.05o, line 30" in captured.err and json.loads(captured.out)["error"]
