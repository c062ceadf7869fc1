"""RINEX readers on the real 0759 files, a RINEX 3 rewrite of them, and malformed files."""

from __future__ import annotations

import numpy as np
import pytest

from gnss_helpers import NAV, OBS, REFERENCE, rinex3_nav, rinex3_obs
from posekit import InputError
from posekit.gnss import read_nav, read_obs


def test_observation_header_and_shape(obs):
    h = obs.header
    assert h.version == 2.10 and h.marker == "0759" and h.interval == 30.0
    assert h.obs_types == {"G": ("L1", "C1", "L2", "P2")}
    np.testing.assert_array_equal(h.approx_position, REFERENCE)
    np.testing.assert_array_equal(h.antenna_delta, [0.0, 0.0, 0.0])
    assert len(obs) == 120 and obs.flags.max() == 0 and obs.skipped == {}
    assert obs.week[0] == 1316 and obs.tow[0] == 518400.0  # Saturday 2005-04-02 00:00 GPS
    # 30 s epochs; the receiver's time tags step by 1 ms now and then (its clock steering)
    np.testing.assert_allclose(np.diff(obs.tow), 30.0, atol=1.0001e-3)
    assert obs.tow[19] == 518400.0 + 9 * 60 + 30.001  # " 05  4  2  0  9 30.0010000"
    assert obs.satellites[:3] == ("G01", "G03", "G04") and list(obs.prn[:3]) == [1, 3, 4]


def test_observation_values_as_printed(obs):
    """The first epoch's lines, read by eye from the file (G03 is its first satellite)."""
    j = obs.satellites.index("G03")
    assert obs.data["L1"][0, j] == 55923622.160 and obs.data["C1"][0, j] == 24767686.375
    assert obs.data["L2"][0, j] == 43647388.242 and obs.data["P2"][0, j] == 24767684.822
    assert np.isnan(obs.data["C1"][0, obs.satellites.index("G01")])  # not tracked then
    assert int(np.sum(np.isfinite(obs.data["C1"][0]))) == 8


def test_navigation_header_and_records(nav):
    np.testing.assert_array_equal(
        nav.ion,
        [1.118e-08, 1.49e-08, -5.96e-08, -5.96e-08, 8.806e04, 1.638e04, -1.966e05, -1.311e05],
    )
    assert nav.leap_seconds == 13 and nav.skipped == {}
    assert nav.prn[0] == 1 and nav.toc[0] == 518400.0 + 7200.0 and nav.toc_week[0] == 1316
    assert nav["af0"][0] == 3.966595977540e-04 and nav["sqrt_a"][0] == 5.153636478420e03
    assert nav["toe"][0] == 5.256e05 and nav["week"][0] == 1316 and nav["iodc"][0] == 396.0
    assert nav["tgd"][0] == -3.259629011150e-09 and np.isnan(nav["fit_interval"][0])
    assert len(nav) == len(nav.prn) == len(nav["e"])


def test_rinex3_reads_the_same_values(obs, nav, tmp_path):
    o3, n3 = tmp_path / "x.obs", tmp_path / "x.nav"
    o3.write_text(rinex3_obs(obs, 5))
    n3.write_text(rinex3_nav(nav, 20))
    a, b = read_obs(o3), read_nav(n3)
    assert a.header.version == 3.04 and a.skipped == {"R": 5}
    assert a.header.obs_types["G"] == ("L1C", "C1C", "L2W", "C2W")
    seen = [obs.satellites.index(s) for s in a.satellites]
    np.testing.assert_array_equal(a.data["C1C"], obs.data["C1"][:5, seen])
    np.testing.assert_array_equal(a.data["C2W"], obs.data["P2"][:5, seen])
    np.testing.assert_array_equal(a.tow, obs.tow[:5])
    assert b.skipped == {"R": 1, "E": 1} and b.leap_seconds == 13
    np.testing.assert_allclose(b.ion, nav.ion, rtol=1e-4)  # the header's 4 digits
    for name in ("af0", "e", "sqrt_a", "toe", "m0", "omega_dot", "tgd", "week", "health"):
        np.testing.assert_array_equal(b[name], nav[name][:20])
    np.testing.assert_array_equal(b.toc, nav.toc[:20])


def _lines(path):
    return path.read_text().splitlines(keepends=True)


def test_truncated_observation_file_names_file_and_line(tmp_path):
    bad = tmp_path / "cut.05o"
    lines = _lines(OBS)
    bad.write_text("".join(lines[:22]))  # inside the first epoch's satellites
    with pytest.raises(InputError, match=r"cut\.05o, line 22: file ends early"):
        read_obs(bad)


def test_malformed_observation_value(tmp_path):
    bad = tmp_path / "bad.05o"
    lines = _lines(OBS)
    lines[20] = "  55923622.1x0    24767686.375\n"
    bad.write_text("".join(lines))
    with pytest.raises(InputError, match=r"bad\.05o, line 21: expected a number"):
        read_obs(bad)


def test_malformed_epoch_line(tmp_path):
    bad = tmp_path / "bad.05o"
    lines = _lines(OBS)
    lines[17] = " 05  4 xx  0  0  0.0000000  0  8G 3G 7G 8G11G19G20G24G28\n"
    bad.write_text("".join(lines))
    with pytest.raises(InputError, match="line 18: expected an epoch time"):
        read_obs(bad)


def test_truncated_navigation_record(tmp_path):
    bad = tmp_path / "cut.05n"
    bad.write_text("".join(_lines(NAV)[:16]))
    with pytest.raises(InputError, match=r"cut\.05n, line 16: file ends early: expected broadcast"):
        read_nav(bad)


def test_missing_orbit_value_is_refused(tmp_path):
    bad = tmp_path / "bad.05n"
    lines = _lines(NAV)
    lines[14] = lines[14][:22] + " " * 19 + lines[14][41:]  # e of the first record blanked
    bad.write_text("".join(lines))
    with pytest.raises(InputError, match="line 15: expected a number for e of G01"):
        read_nav(bad)


@pytest.mark.parametrize("reader", [read_obs, read_nav])
def test_wrong_kind_of_file_and_missing_file(reader, tmp_path):
    other = NAV if reader is read_obs else OBS
    with pytest.raises(InputError, match="line 1: expected"):
        reader(other)
    with pytest.raises(InputError, match="cannot read RINEX file"):
        reader(tmp_path / "nothing.05o")
    empty = tmp_path / "empty"
    empty.write_text("")
    with pytest.raises(InputError, match="file ends early"):
        reader(empty)


def test_header_without_end(tmp_path):
    bad = tmp_path / "head.05o"
    bad.write_text("".join(_lines(OBS)[:12]))
    with pytest.raises(InputError, match="expected END OF HEADER"):
        read_obs(bad)


def test_event_records_and_other_systems_in_rinex2(tmp_path):
    lines = _lines(OBS)
    event = " 05  4  2  0  0 15.0000000  4  1\n" + f"{'a comment':60}COMMENT\n"
    slips = " 05  4  2  0  0 15.0000000  6  2G 3G 7\n" + "  55923622.160    24767686.375\n" * 2
    glo = lines[17].replace("  8G 3G", "  9R 5G 3G", 1)
    body = lines[:17] + [event, slips, glo, "  21000000.000    21000000.000\n"] + lines[18:]
    path = tmp_path / "mixed.05o"
    path.write_text("".join(body))
    o = read_obs(path)
    assert o.skipped == {"R": 1} and len(o) == 120
    np.testing.assert_array_equal(o.data["C1"], read_obs(OBS).data["C1"])


def test_rinex3_files_give_the_same_fixes(obs, nav, tmp_path):
    from posekit.gnss import spp

    o3, n3 = tmp_path / "x.obs", tmp_path / "x.nav"
    o3.write_text(rinex3_obs(obs, 6))
    n3.write_text(rinex3_nav(nav, len(nav)))
    fix3 = spp(o3, n3)
    fix2 = spp(obs, nav)
    assert fix3.success.all()
    np.testing.assert_allclose(fix3.position, fix2.position[:6], rtol=0, atol=1e-6)


def test_rinex2_continuation_lines(tmp_path):
    """More than 9 observation types and 12 satellites: both continue on further lines."""
    codes = ["C1", "P1", "P2", "L1", "L2", "D1", "D2", "S1", "S2", "C2", "C5"]
    sats = [f"G{p:02d}" for p in range(1, 15)]
    head = [
        f"{'2.11':>9}{'':11}{'OBSERVATION DATA':20}{'G':20}RINEX VERSION / TYPE",
        (f"{len(codes):6d}" + "".join(f"{c:>6}" for c in codes[:9])).ljust(60)
        + "# / TYPES OF OBSERV",
        (" " * 6 + "".join(f"{c:>6}" for c in codes[9:])).ljust(60) + "# / TYPES OF OBSERV",
        f"{'':60}END OF HEADER",
    ]
    epoch = " 21  3  4  5  6  7.5000000  0" + f"{len(sats):3d}" + "".join(sats[:12])
    body = [epoch, " " * 32 + "".join(sats[12:])]
    for j in range(len(sats)):
        vals = [1000.0 * (j + 1) + k for k in range(len(codes))]
        fields = [f"{v:14.3f}  " for v in vals]
        body += ["".join(fields[i : i + 5]).rstrip() for i in range(0, len(fields), 5)]
    path = tmp_path / "long.21o"
    path.write_text("\n".join(head + body) + "\n")
    o = read_obs(path)
    assert o.header.obs_types["G"] == tuple(codes)
    assert o.satellites == tuple(sats)
    for k, c in enumerate(codes):
        np.testing.assert_array_equal(o.data[c][0], 1000.0 * np.arange(1, 15) + k)
    assert o.tow[0] == 4 * 86400 + 5 * 3600 + 6 * 60 + 7.5  # 2021-03-04 is a Thursday
