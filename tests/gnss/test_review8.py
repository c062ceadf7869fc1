"""Session 8's defect hunt in posekit.gnss and `posekit gnss`: one regression test per defect."""

from __future__ import annotations

import numpy as np
import pytest

from gnss_helpers import NAV, OBS, REFERENCE
from posekit.cli.main import main
from posekit.errors import InputError
from posekit.gnss import error_summary, gps_from_calendar, read_obs, sagnac_rotate, spp
from posekit.gnss.ephemeris import OMEGA_E


def _zero_c1_of_g03(tmp_path):
    """The 0759 file with the first epoch's C1 of G03 written as 0.000 (RINEX: missing)."""
    lines = OBS.read_text().split("\n")
    first = next(i for i, line in enumerate(lines) if line.startswith(" 05  4  2  0  0  0.0"))
    g03 = lines[first + 1]  # the first satellite of the epoch line is G03
    assert lines[first][32:35] == "G 3"
    lines[first + 1] = g03[:16] + f"{0.0:14.3f}  " + g03[32:]
    path = tmp_path / "zero.05o"
    path.write_text("\n".join(lines))
    return path


def test_a_written_zero_observation_is_missing(tmp_path):
    # RINEX 2.11 Table A2 and 3.0x: "missing observations are written as 0.0 or blanks"
    obs = read_obs(_zero_c1_of_g03(tmp_path))
    j = obs.satellites.index("G03")
    assert np.isnan(obs.data["C1"][0, j])
    assert obs.data["P2"][0, j] == pytest.approx(24767684.822)  # its other values are kept
    fix = spp(obs, NAV)
    assert fix.success.all()  # the epoch is fixed from the other 7 satellites
    assert not fix.used[0, j] and fix.used[0].sum() == 7
    assert np.linalg.norm(fix.position[0] - REFERENCE) < 5.0


def test_spp_drops_a_zero_pseudorange_given_in_memory(obs, nav):
    data = {k: v.copy() for k, v in obs.data.items()}
    data["C1"][0, obs.satellites.index("G03")] = 0.0  # not a range: no satellite is at 0 m
    from dataclasses import replace

    fix = spp(replace(obs, data=data), nav)
    assert fix.success[0] and fix.used[0].sum() == 7


@pytest.mark.parametrize(
    ("kw", "word"),
    [
        ({"humidity": float("nan")}, "humidity"),
        ({"humidity": 1.5}, "humidity"),
        ({"max_age": -5.0}, "max_age"),
        ({"max_age": float("nan")}, "max_age"),
    ],
)
def test_spp_refuses_bad_settings_up_front(obs, nav, kw, word):
    # before: NaN humidity failed every epoch as "too_few_satellites", a negative or NaN
    # max_age every epoch as "no_ephemeris", without saying why
    with pytest.raises(InputError, match=word):
        spp(obs, nav, **kw)


def test_error_summary_unchanged_on_the_real_file(obs, nav):
    s = error_summary(spp(obs, nav), REFERENCE)  # the fixes above changed no real epoch
    assert s.median_3d == pytest.approx(0.696, abs=1e-3) and s.epochs == 120


def test_saastamoinen_refuses_a_bool_and_accepts_numpy_numbers():
    from posekit.gnss import saastamoinen_delay

    with pytest.raises(InputError, match="humidity"):
        saastamoinen_delay([0.6, 2.4, 0.0], 0.5, humidity=True)
    one = saastamoinen_delay([0.6, 2.4, 0.0], 0.5, humidity=1.0)
    assert saastamoinen_delay([0.6, 2.4, 0.0], 0.5, humidity=np.int64(1)) == one


def test_select_refuses_a_negative_max_age(nav, obs):
    from posekit.gnss import select

    with pytest.raises(InputError, match="max_age"):
        select(nav, obs.prn, obs.week, obs.tow, max_age=-1.0)
    assert (select(nav, obs.prn, obs.week, obs.tow, max_age=0) == -1).sum() > 0  # 0 is valid


def test_sagnac_rotate_broadcasts_its_batch_shapes():
    s = np.array([[2.0e7, 1.0e7, 5.0e6]])  # (1, 3) against travel times (2,)
    tau = np.array([0.07, 0.08])
    got = sagnac_rotate(s, tau)
    th = OMEGA_E * tau
    x, y, z = s[0]
    want = np.stack(
        [np.cos(th) * x + np.sin(th) * y, np.cos(th) * y - np.sin(th) * x, np.full(2, z)], -1
    )
    assert got.shape == (2, 3)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-8)


def test_sagnac_rotate_names_shapes_that_do_not_broadcast():
    with pytest.raises(InputError, match=r"\(2, 3\) and \(3,\)"):
        sagnac_rotate(np.ones((2, 3)), np.ones(3))


def test_cli_output_into_a_missing_folder_names_the_users_path(tmp_path, capsys):
    dest = tmp_path / "nowhere" / "fixes.csv"
    assert main(["gnss", str(OBS), str(NAV), "--output", str(dest)]) == 1
    err = capsys.readouterr().err
    assert str(dest) in err and "does not exist" in err
    assert ".part" not in err and ".fixes.csv." not in err  # not the temporary's name


def test_cli_output_onto_a_folder_is_a_clear_error(tmp_path, capsys):
    folder = tmp_path / "fixes.csv"
    folder.mkdir()
    assert main(["gnss", str(OBS), str(NAV), "--output", str(folder)]) == 1
    assert "is a folder" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == [folder] and list(folder.iterdir()) == []


@pytest.mark.parametrize(
    ("hms", "want"),
    [
        ((23, 59, 60.0), (1317, 0.0)),  # Saturday 23:59:60 is the next week's start
        ((23, 59, 60.5), (1317, 0.5)),
        ((24, 0, 0.0), (1317, 0.0)),
        ((0, 0, -1.0), (1316, 518399.0)),  # a negative second stays in the week
        ((0, 0, 1e6), (1318, 1e6 - 86400.0 - 604800.0)),
    ],
)
def test_tow_is_brought_into_the_week(hms, want):
    # documented: tow in [0, 604800); before, (2005-04-02, 23:59:60) gave tow = 604800 of week 1316
    week, tow = gps_from_calendar(2005, 4, 2, *hms)
    assert (int(week), float(tow)) == want
    assert 0.0 <= tow < 604800.0


def test_tow_carry_keeps_non_finite_seconds_in_their_week():
    week, tow = gps_from_calendar(2005, 4, 2, 0, 0, [np.nan, np.inf, -1e-20])
    assert list(week) == [1316, 1316, 1316] and np.isnan(tow[0]) and tow[1] == np.inf
    assert gps_from_calendar(1980, 1, 6, 0, 0, -1e-20) == (0, 0.0)  # rounds to the week start


@pytest.mark.parametrize("blunder", [5.0e6, -2.0e6])
def test_raim_also_acts_when_a_gross_blunder_leaves_too_few_satellites(obs, nav, blunder):
    # documented: "a failing epoch with >= 6 satellites is solved again without each satellite";
    # before, only epochs failing the chi-square test were: a 5000 km blunder dragged the iterate
    # until fewer than 4 satellites stayed above the mask ("too_few_satellites") and RAIM left it
    from dataclasses import replace

    j = obs.satellites.index("G07")
    data = {k: v.copy() for k, v in obs.data.items()}
    data["C1"][0, j] += blunder
    bad = replace(obs, data=data)
    plain = spp(bad, nav)
    assert not plain.success[0] and plain.success[1:].all()
    fde = spp(bad, nav, raim=True)
    assert fde.success.all()
    assert fde.excluded[0, j] and fde.excluded[0].sum() == 1 and not fde.excluded[1:].any()
    good = spp(obs, nav)
    assert good.used[0, j] and not fde.used[0, j]
    np.testing.assert_array_equal(fde.used[0], good.used[0] & (np.arange(len(obs.prn)) != j))
    assert np.linalg.norm(fde.position[0] - REFERENCE) < 5.0
    np.testing.assert_array_equal(fde.position[1:], good.position[1:])


def test_a_utf8_bom_and_utf8_header_text_are_read(tmp_path, obs):
    # before: a BOM made line 1 unreadable ("expected a RINEX file starting with ..."), and a
    # UTF-8 letter in a header line shifted its label (2 replacement characters for 1 letter),
    # so MARKER NAME 'Zürich' was silently dropped
    text = OBS.read_text().replace(f"{'0759':60}MARKER NAME", f"{'Zürich 0759':60}MARKER NAME")
    path = tmp_path / "bom.05o"
    path.write_bytes(b"\xef\xbb\xbf" + text.encode("utf-8"))
    got = read_obs(path)
    assert got.header.marker == "Zürich 0759"
    assert got.header.version == 2.10 and len(got) == 120
    np.testing.assert_array_equal(got.data["C1"], obs.data["C1"])


def test_bytes_that_are_not_utf8_still_read_as_one_character_each(tmp_path, obs):
    text = OBS.read_bytes().replace(
        b"0759" + b" " * 56 + b"MARKER NAME", b"Z\xfcrich" + b" " * 54 + b"MARKER NAME"
    )
    path = tmp_path / "latin1.05o"
    path.write_bytes(text)
    assert read_obs(path).header.marker == "Z\ufffdrich"  # Latin-1 ü: one byte, one column


def _rinex3_with_first_satellite_line(obs, tmp_path, replace_with):
    from gnss_helpers import rinex3_obs

    lines = rinex3_obs(obs, 3).split("\n")
    i = next(k for k, line in enumerate(lines) if line.startswith(">"))
    lines[i + 1] = replace_with(lines[i + 1])
    path = tmp_path / "v3.rnx"
    path.write_text("\n".join(lines))
    return path, i + 2  # the file's line number of that satellite line


@pytest.mark.parametrize(
    "replace_with",
    [lambda s: "", lambda s: "G", lambda s: "   " + s[3:], lambda s: "G1x" + s[3:]],
    ids=["blank", "letter-only", "no-id", "not-digits"],
)
def test_rinex3_bad_satellite_id_names_the_line(obs, tmp_path, replace_with):
    # before: IndexError (a blank line), ValueError from int('') (a bare 'G'), or the
    # satellite silently counted as another system ('0') in skipped
    path, number = _rinex3_with_first_satellite_line(obs, tmp_path, replace_with)
    with pytest.raises(InputError, match=rf"line {number}: expected a satellite id"):
        read_obs(path)


def test_rinex3_lower_case_system_letter_is_gps(obs, tmp_path):
    path, _ = _rinex3_with_first_satellite_line(obs, tmp_path, lambda s: "g" + s[1:])
    got = read_obs(path)  # as the RINEX 2 reader already did: before, counted as system 'g'
    assert "G03" in got.satellites and "g" not in got.skipped


def test_rinex2_bad_satellite_id_names_the_epoch_line(tmp_path):
    text = OBS.read_text().replace("0  8G 3G 7G 8G11", "0  8G 3GX7G 8G11", 1)
    path = tmp_path / "bad.05o"
    path.write_text(text)
    with pytest.raises(InputError, match=r"line 18: expected a satellite id"):
        read_obs(path)


def test_select_names_shapes_it_cannot_take(nav, obs):
    # before: numpy's "could not broadcast input array from shape (2,2) into shape (2,)"
    from posekit.gnss import select

    with pytest.raises(InputError, match=r"\(T,\), got \(2,\) and \(2, 2\)"):
        select(nav, [3, 7], obs.week[:4].reshape(2, 2), obs.tow[:4].reshape(2, 2))


def test_satellite_state_refuses_an_index_beyond_the_records(nav, obs):
    # before: IndexError "index 10000 is out of bounds for axis 1 with size 163"
    from posekit.gnss import satellite_state

    with pytest.raises(InputError, match=rf"-1 \.\. {len(nav) - 1} .*got 10000"):
        satellite_state(nav, 10000, obs.week[0], obs.tow[0])
    assert np.isnan(satellite_state(nav, -1, obs.week[0], obs.tow[0]).position).all()


def test_cli_refuses_a_header_position_of_zeros_as_the_reference(tmp_path, capsys):
    # RINEX writers put 0 0 0 where the position is unknown; before, the summary reported
    # errors of 6371 km from the Earth's centre
    x, y, z = (f"{v:14.4f}" for v in REFERENCE)
    text = OBS.read_text().replace(f"{x}{y}{z}", f"{0.0:14.4f}" * 3, 1)
    path = tmp_path / "zeros.05o"
    path.write_text(text)
    with pytest.raises(SystemExit) as info:
        main(["gnss", str(path), str(NAV), "--reference-from-header"])
    assert info.value.code == 2
    assert "0 0 0 (unknown)" in capsys.readouterr().err


def test_cli_output_onto_an_input_file_is_refused(tmp_path, capsys):
    # before: `posekit gnss copy.o NAV --output copy.o` replaced the RINEX file with the CSV
    copy = tmp_path / "copy.05o"
    copy.write_bytes(OBS.read_bytes())
    with pytest.raises(SystemExit) as info:
        main(["gnss", str(copy), str(NAV), "--output", str(tmp_path / "." / copy.name)])
    assert info.value.code == 2 and "is an input file" in capsys.readouterr().err
    assert copy.read_bytes() == OBS.read_bytes()


def test_cli_names_its_own_option_when_the_nav_file_has_no_klobuchar(tmp_path, capsys):
    # before: "no ION ALPHA / ION BETA for iono='klobuchar'", the library's keyword
    nav = tmp_path / "noion.05n"
    lines = NAV.read_text().splitlines(True)
    nav.write_text("".join(x for x in lines if not x[60:].startswith(("ION ALPHA", "ION BETA"))))
    assert main(["gnss", str(OBS), str(nav)]) == 1
    err = capsys.readouterr().err
    assert "--iono klobuchar" in err and "--iono none" in err and "iono='" not in err
    assert main(["gnss", str(OBS), str(nav), "--iono", "none"]) == 0


def test_a_fit_interval_flag_written_as_hours_does_not_halve_the_fixes(obs, nav):
    # some writers put the fit interval flag (1: "more than 4 h") in RINEX's hours field;
    # before, 1 was taken as a 1 h fit, every record valid 30 min around its toe only, and
    # 60 of the 120 epochs failed as no_ephemeris
    from dataclasses import replace

    data = dict(nav.data)
    data["fit_interval"] = np.ones(len(nav))
    fix = spp(obs, replace(nav, data=data))
    assert fix.success.all()
    np.testing.assert_array_equal(fix.position, spp(obs, nav).position)


@pytest.mark.parametrize("shape", [(2, 3), (1, 1, 3), (121, 3)])
def test_error_summary_names_a_reference_of_the_wrong_shape(obs, nav, shape):
    # before: IndexError for (1, 1, 3), "cannot apply: batch shapes ..." for (2, 3)
    fix = spp(obs, nav)
    with pytest.raises(InputError, match=r"\(3,\) or \(T, 3\) = \(120, 3\), got"):
        error_summary(fix, np.broadcast_to(REFERENCE, shape))


def test_error_summary_takes_a_reference_per_epoch(obs, nav):
    fix = spp(obs, nav)
    one = error_summary(fix, REFERENCE)
    per_epoch = error_summary(fix, np.tile(REFERENCE, (len(fix), 1)))
    assert per_epoch.median_3d == pytest.approx(one.median_3d, abs=1e-9)


_TYPES = "     4    L1    C1    L2    P2                              # / TYPES OF OBSERV"


@pytest.mark.parametrize(
    ("types", "message"),
    [
        (f"{'     6    L1    C1    L2    P2    S1':60}# / TYPES OF OBSERV", "line 13: expected 6"),
        (_TYPES.replace("     4", "     3"), "line 12: expected 3 observation types in all"),
    ],
)
def test_an_observation_type_count_that_disagrees_with_the_list_is_refused(
    tmp_path, types, message
):
    # before: 6 declared and 5 listed read as 5 (the data lines of a 6-type file would then
    # misalign: 1 line per satellite instead of 2); 3 declared and 4 listed silently dropped P2
    assert len(types) == len(_TYPES)
    path = tmp_path / "types.05o"
    path.write_text(OBS.read_text().replace(_TYPES, types, 1))
    with pytest.raises(InputError, match=message):
        read_obs(path)


def test_rinex3_type_count_across_continuation_lines_still_reads(obs, nav, tmp_path):
    from gnss_helpers import rinex3_obs

    path = tmp_path / "v3.rnx"
    path.write_text(rinex3_obs(obs, 5))
    assert read_obs(path).header.obs_types["G"] == ("L1C", "C1C", "L2W", "C2W")


@pytest.mark.parametrize(("ymd", "shown"), [((2005, 2, 29), "2005-02-29"),
                                             ((1900, 2, 29), "1900-02-29"),
                                             ((5, 4, 31), "2005-04-31")])  # fmt: skip
def test_a_day_beyond_its_month_is_refused(ymd, shown):
    # before: 2005-02-31 was read as 2005-03-03 (a RINEX epoch line with a corrupted date too)
    with pytest.raises(InputError, match=f"day within its month, got {shown}"):
        gps_from_calendar(*ymd)


def test_leap_days_and_month_ends_are_days():
    import datetime as dt

    for y, m, d in ((2004, 2, 29), (2000, 2, 29), (2005, 12, 31), (2005, 4, 30)):
        week, tow = gps_from_calendar(y, m, d)
        days = (dt.date(y, m, d) - dt.date(1980, 1, 6)).days
        assert (int(week), float(tow)) == (days // 7, (days % 7) * 86400.0)
    week, tow = gps_from_calendar([2005, 2004], 2, [28, 29])  # batched: both valid
    assert list(week) == [1312, 1260]


def test_the_readers_scalar_calendar_equals_the_batched_one():
    # the readers convert each epoch line with gps_from_calendar_one (the numpy version costs
    # ~50 µs a call); the same rules, errors and carries
    from posekit.gnss.time import gps_from_calendar_one

    rng = np.random.default_rng(8)
    for _ in range(3000):
        y = int(rng.choice([rng.integers(0, 100), rng.integers(1980, 2200)]))
        mo, d = int(rng.integers(1, 13)), int(rng.integers(1, 32))
        h, mi = int(rng.integers(0, 25)), int(rng.integers(0, 60))
        s = float(rng.choice([rng.uniform(-1.0, 61.0), 0.0, 60.0, 30.001]))
        try:
            want = gps_from_calendar(y, mo, d, h, mi, s)
        except InputError as exc:
            with pytest.raises(InputError, match=str(exc)):
                gps_from_calendar_one(y, mo, d, h, mi, s)
            continue
        got = gps_from_calendar_one(y, mo, d, h, mi, s)
        assert got == (int(want[0]), float(want[1])) and isinstance(got[0], int)


@pytest.mark.parametrize("name", ["fixes.npy", "fixes", "fixes.zarr"])
def test_cli_output_suffix_must_say_csv(tmp_path, capsys, name):
    # before: --output fixes.npy wrote CSV text under a .npy name (np.load then fails)
    with pytest.raises(SystemExit) as info:
        main(["gnss", str(OBS), str(NAV), "--output", str(tmp_path / name)])
    assert info.value.code == 2 and "expected a .csv or .txt file" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
