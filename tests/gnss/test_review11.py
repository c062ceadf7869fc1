"""Review 11: defects found by an adversarial review of the GNSS part, each pinned by a test that
failed before its fix.

Whole-number arguments (an ephemeris index, a GPS week) given as fractions or text were cast
silently; batch shapes that do not broadcast raised numpy's bare ValueError; a pseudorange code
blank for one satellite lost it although the next code of the priority list was there.
"""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest

from gnss_helpers import OBS
from posekit import InputError
from posekit.gnss import (
    gps_from_calendar,
    iono_free,
    klobuchar_delay,
    read_obs,
    saastamoinen_delay,
    satellite_state,
    seconds_between,
    select,
    solve_position,
    spp,
)
from posekit.gnss.ephemeris import clock_polynomial


@pytest.fixture(scope="module")
def first(obs, nav):
    """One satellite's ephemeris index at the first epoch, and that epoch's (week, tow)."""
    idx = select(nav, obs.prn, obs.week[:1], obs.tow[:1])
    return int(idx[0, 0]), int(obs.week[0]), float(obs.tow[0])


# --- whole numbers --------------------------------------------------------------------------
@pytest.mark.parametrize("bad", [0.5, "3", np.nan, True])
def test_satellite_state_refuses_an_index_that_is_not_a_whole_number(nav, first, bad):
    i, week, tow = first
    index = i + bad if isinstance(bad, float) else bad
    with pytest.raises(InputError, match="index"):
        satellite_state(nav, index, week, tow)
    with pytest.raises(InputError, match="index"):
        clock_polynomial(nav, index, week, tow)


@pytest.mark.parametrize("bad", [0.5, "1316", np.inf])
def test_satellite_state_refuses_a_week_that_is_not_a_whole_number(nav, first, bad):
    """Week 1316.5 was taken as 1316: the satellite half a week off, a finite wrong answer."""
    i, week, tow = first
    w = week + bad if isinstance(bad, float) else bad
    with pytest.raises(InputError, match="week"):
        satellite_state(nav, i, w, tow)
    with pytest.raises(InputError, match="week"):
        clock_polynomial(nav, i, w, tow)


def test_satellite_state_takes_whole_floats_and_integers_alike(nav, first):
    i, week, tow = first
    a = satellite_state(nav, i, week, tow)
    b = satellite_state(nav, float(i), float(week), tow)
    np.testing.assert_array_equal(a.position, b.position)
    np.testing.assert_array_equal(a.clock, b.clock)


@pytest.mark.parametrize("week", [1316.5, "1316", np.nan, np.inf, 1e300])
def test_seconds_between_refuses_a_week_that_is_not_a_whole_number(week):
    """seconds_between(1316.5, 0, 1316, 0) was 0.0 (the week truncated), not 302400; 1e300
    (whole, but beyond int64) was a wrong finite number."""
    with pytest.raises(InputError, match="week"):
        seconds_between(week, 0.0, 1316, 0.0)
    with pytest.raises(InputError, match="week"):
        seconds_between(1316, 0.0, week, 0.0)


def test_seconds_between_of_whole_weeks(nav):
    assert seconds_between(1317.0, 1.5, 1316, 604799.0) == 2.5
    np.testing.assert_array_equal(
        seconds_between([1316, 1317], [0.0, 0.0], 1316, 0.0), [0.0, 604800.0]
    )


# --- batch shapes that do not broadcast ------------------------------------------------------
def test_satellite_state_names_shapes_that_do_not_broadcast(nav, first):
    i, week, tow = first
    with pytest.raises(InputError, match=r"broadcast.*index \(3,\), week \(2,\)"):
        satellite_state(nav, np.full(3, i), np.full(2, week), tow)
    with pytest.raises(InputError, match="broadcast"):
        clock_polynomial(nav, np.full(3, i), week, np.full(2, tow))


def test_select_names_weeks_and_tows_that_do_not_broadcast(nav, obs):
    with pytest.raises(InputError, match=r"week \(2,\), tow \(3,\)"):
        select(nav, [3], obs.week[:2], obs.tow[:3])


def test_corrections_name_shapes_that_do_not_broadcast(nav):
    with pytest.raises(InputError, match=r"\(3,\).*\(4,\)"):
        iono_free(np.ones(3), np.ones(4))
    with pytest.raises(InputError, match=r"\(3,\).*\(4, 3\).*\(4, 2\)"):
        klobuchar_delay(nav.ion, np.zeros(3), np.zeros((4, 3)), np.zeros((4, 2)))
    with pytest.raises(InputError, match=r"\(4, 3\).*\(3,\)"):
        saastamoinen_delay(np.zeros((4, 3)), np.ones(3))


def test_calendar_fields_that_do_not_broadcast_are_named():
    with pytest.raises(InputError, match=r"broadcast.*\(2,\).*\(3,\)"):
        gps_from_calendar(np.array([2005, 2006]), np.array([4, 5, 6]), 2)
    with pytest.raises(InputError, match="broadcast"):
        gps_from_calendar(np.array([2005, 2006]), 4, 2, 0, 0, np.zeros(3))


def test_the_corrections_still_broadcast_as_numpy_does(nav):
    """A (3,) tow against (2, 3) positions: one row of times for each row of positions."""
    llh = np.zeros((2, 3, 3))
    azel = np.tile([0.3, 0.7], (2, 3, 1))
    d = klobuchar_delay(nav.ion, np.array([0.0, 3600.0, 7200.0]), llh, azel)
    assert d.shape == (2, 3)
    np.testing.assert_array_equal(d[0], d[1])
    assert iono_free(np.ones((2, 1)), np.ones(3)).shape == (2, 3)
    assert saastamoinen_delay(np.zeros((2, 1, 3)), np.full(3, 0.5)).shape == (2, 3)


# --- RINEX: observation types inside an event record -------------------------------------------
def _with_event(tmp_path, types_line: str):
    """The 0759 file with an event record (flag 4, "header information follows") after its first
    epoch, declaring ``types_line``, the second epoch's values written in the order C1 L1 P2 L2."""
    src = OBS.read_text().splitlines(keepends=True)
    end = next(i for i, line in enumerate(src) if "END OF HEADER" in line) + 1
    n1 = int(src[end][29:32])
    n2 = int(src[end + 1 + n1][29:32])
    second = src[end + 1 + n1 : end + 2 + n1 + n2]

    def reordered(line: str) -> str:
        f = [line.rstrip("\n")[i : i + 16].ljust(16) for i in range(0, 64, 16)]
        return (f[1] + f[0] + f[3] + f[2]).rstrip() + "\n"

    event = " 05  4  2  0  0 15.0000000  4  1\n" + types_line
    lines = src[: end + 1 + n1] + [event, second[0]] + [reordered(s) for s in second[1:]]
    path = tmp_path / "event.05o"
    path.write_text("".join(lines))
    return path


def test_observation_types_changed_by_an_event_record_are_refused(tmp_path):
    """They were read past, so the second epoch's L1 phase (56072048.441 cycles) came out as its
    C1 pseudorange: every value after the event under another code's name."""
    new = f"{'     4    C1    L1    P2    L2':60}# / TYPES OF OBSERV\n"
    with pytest.raises(InputError, match=r"event\.05o, line \d+: .*L1 C1 L2 P2.*C1 L1 P2 L2"):
        read_obs(_with_event(tmp_path, new))


def test_an_event_record_repeating_the_header_types_still_reads(tmp_path, obs):
    same = f"{'     4    L1    C1    L2    P2':60}# / TYPES OF OBSERV\n"
    path = _with_event(tmp_path, same)
    text = path.read_text().splitlines(keepends=True)  # values back in the header's order
    end = next(i for i, line in enumerate(text) if "END OF HEADER" in line) + 1
    n1 = int(text[end][29:32])
    start = end + 1 + n1 + 3  # past the event's two lines and the second epoch line
    n2 = int(text[start - 1][29:32])
    for k in range(start, start + n2):
        f = [text[k].rstrip("\n")[i : i + 16].ljust(16) for i in range(0, 64, 16)]
        text[k] = (f[1] + f[0] + f[3] + f[2]).rstrip() + "\n"
    path.write_text("".join(text))
    o = read_obs(path)
    assert len(o) == 2
    j, k = o.satellites.index("G03"), obs.satellites.index("G03")
    assert o.data["C1"][1, j] == obs.data["C1"][1, k] == 24795930.671
    assert o.data["L1"][1, j] == obs.data["L1"][1, k]


# --- solve_position's arguments -------------------------------------------------------------
def _geometry():
    rng = np.random.default_rng(7)
    x = np.array([-3976219.5, 3382372.5, 3652513.0])
    u = rng.normal(size=(7, 3)) + 2.0 * x / np.linalg.norm(x)  # above the horizon, mostly
    S = x + 2.2e7 * u / np.linalg.norm(u, axis=-1, keepdims=True)
    return S, np.linalg.norm(S - x, axis=-1) + 1234.5


@pytest.mark.parametrize("shape", [(6,), (2, 6), (7, 2)])
def test_solve_position_names_weights_of_the_wrong_shape(shape):
    """Weights (6,) for 7 pseudoranges raised numpy's "operands could not be broadcast"."""
    S, rho = _geometry()
    with pytest.raises(InputError, match=rf"weights.*{re.escape(str(shape))}"):
        solve_position(S, rho, weights=np.ones(shape))


def test_solve_position_takes_weights_that_broadcast():
    S, rho = _geometry()
    a = solve_position(S, rho)
    for w in (1.0, np.ones(7), np.ones((1, 7))):
        b = solve_position(S, rho, weights=w)
        np.testing.assert_array_equal(np.reshape(b.position, (-1, 3))[0], a.position)


@pytest.mark.parametrize("bad", ["wgs84", None, 6378137.0])
def test_solve_position_refuses_an_ellipsoid_that_is_not_one(bad):
    """ellipsoid="wgs84" was an AttributeError ('str' object has no attribute 'a')."""
    S, rho = _geometry()
    with pytest.raises(TypeError, match="expected ellipsoid as a posekit Ellipsoid"):
        solve_position(S, rho, ellipsoid=bad)


# --- spp: a receiver where the troposphere model is undefined ---------------------------------
@pytest.mark.parametrize("height", [10500.0, 20000.0, -700.0])
def test_a_receiver_outside_the_troposphere_model_is_named_so(nav, height):
    """An aircraft at 10.5 km sees 8 satellites above the mask, yet every epoch failed as
    "too_few_satellites" (documented: fewer than 4 above the mask): Saastamoinen is undefined
    above 10 km (NaN, not an invented 0), which dropped every satellite."""
    from posekit.geodesy import ecef_from_geodetic
    from posekit.gnss import spp
    from posekit.gnss.simulate import simulate

    x = ecef_from_geodetic([35.16, 139.61, height], degrees=True)
    o = simulate(nav, x, np.full(3, 1316), 518400.0 + 30.0 * np.arange(3), tropo=False)
    r = spp(o, nav)
    seen = np.rad2deg(r.elevation) >= 10.0
    assert seen.sum(-1).min() >= 4
    assert list(r.reason) == ["outside_atmosphere_model"] * 3
    assert not r.success.any() and np.isnan(r.position).all()
    fixed = spp(o, nav, tropo=None)  # what the reason points to
    assert fixed.success.all()
    np.testing.assert_allclose(fixed.position, np.broadcast_to(x, (3, 3)), atol=1e-3)


def test_a_receiver_inside_the_troposphere_model_is_unchanged(nav):
    from posekit.geodesy import ecef_from_geodetic
    from posekit.gnss import spp
    from posekit.gnss.simulate import simulate

    x = ecef_from_geodetic([35.16, 139.61, 9000.0], degrees=True)
    o = simulate(nav, x, np.full(3, 1316), 518400.0 + 30.0 * np.arange(3))
    r = spp(o, nav)
    assert r.success.all()
    np.testing.assert_allclose(r.position, np.broadcast_to(x, (3, 3)), atol=1e-3)


# --- RINEX 3.05 navigation: GLONASS records of five lines --------------------------------------
def test_a_rinex_305_mixed_navigation_file_with_glonass_is_read(tmp_path, nav):
    """RINEX 3.05 added a fourth broadcast-orbit line to GLONASS records (status flags, L1/L2
    group delay, URAI, health), five lines in all; read_nav skipped four, took the fifth for a
    record's first line and refused a valid file ("expected a satellite system letter")."""
    from gnss_helpers import rinex3_nav
    from posekit.gnss import read_nav

    lines = rinex3_nav(nav, 3).splitlines(keepends=True)
    lines[0] = lines[0].replace("     3.04", "     3.05", 1)
    glo = next(i for i, line in enumerate(lines) if line.startswith("R05"))
    four = "    " + "".join(f"{v:19.12E}".replace("E", "D") for v in (0.0, 0.0, 1.0, 0.0))
    lines.insert(glo + 4, four + "\n")
    path = tmp_path / "mixed305.rnx"
    path.write_text("".join(lines))
    got = read_nav(path)
    assert got.skipped == {"R": 1, "E": 1}
    np.testing.assert_array_equal(got.prn, nav.prn[:3])
    for name in ("toe", "sqrt_a", "m0", "af0"):
        np.testing.assert_array_equal(got[name], nav[name][:3])


def test_a_rinex_304_glonass_record_stays_four_lines(tmp_path, nav):
    from gnss_helpers import rinex3_nav
    from posekit.gnss import read_nav

    path = tmp_path / "mixed304.rnx"
    path.write_text(rinex3_nav(nav, 3))
    got = read_nav(path)
    assert got.skipped == {"R": 1, "E": 1} and len(got) == 3


# --- GPS time: a week that int64 cannot hold ---------------------------------------------------
@pytest.mark.parametrize("second", [1e25, -1e25, 1e300])
def test_seconds_beyond_any_int64_week_are_refused(second):
    """second=1e25 gave week -9223372036854774492 (numpy's cast of an out-of-range float, with
    a RuntimeWarning): a finite, wrong week."""
    with pytest.raises(InputError, match=r"second.*week"):
        gps_from_calendar(2005, 4, 2, 0, 0, second)
    with pytest.raises(InputError, match=r"second.*week"):
        gps_from_calendar(2005, 4, 2, 0, 0, np.array([0.0, second]))


def test_large_seconds_that_fit_still_carry():
    week, tow = gps_from_calendar(2005, 4, 2, 0, 0, 1e18)
    assert week == 1316 + (518400 + 10**18) // 604800 and tow == (518400 + 10**18) % 604800
    week, tow = gps_from_calendar(2005, 4, 2, 0, 0, [np.nan, np.inf])  # kept in their week
    assert list(week) == [1316, 1316] and np.isnan(tow[0]) and tow[1] == np.inf


def test_a_rinex3_event_changing_another_systems_types_still_reads(tmp_path, obs):
    """Only GPS's types matter in 3.x (each satellite its own line; others are read past)."""
    from gnss_helpers import rinex3_obs

    lines = rinex3_obs(obs, 3).splitlines(keepends=True)
    second = next(i for i, line in enumerate(lines) if line.startswith(">") and i > 10)
    new_r = f"{'R    3 C1C L1C D1C':60}SYS / # / OBS TYPES\n"
    lines.insert(second, "> 2005 04 02 00 00 15.0000000  4  1\n" + new_r)
    path = tmp_path / "event.rnx"
    path.write_text("".join(lines))
    o = read_obs(path)
    assert len(o) == 3
    j, k = o.satellites.index("G03"), obs.satellites.index("G03")
    np.testing.assert_array_equal(o.data["C1C"][:, j], obs.data["C1"][:3, k])
    new_g = f"{'G    4 C1C L1C C2W L2W':60}SYS / # / OBS TYPES\n"
    lines.insert(second, "> 2005 04 02 00 00 16.0000000  4  1\n" + new_g)
    path.write_text("".join(lines))
    with pytest.raises(InputError, match="system G"):
        read_obs(path)


def test_a_code_missing_for_one_satellite_falls_back_to_the_next_code_there(obs, nav):
    """spp took the first code the file lists for every satellite: a file listing C1 and P1
    with C1 blank for one satellite lost that satellite although its P1 was there (RTKLIB
    picks by code priority per observation). Here P1 carries the C1 values exactly, so the
    fix must be the file's own, bit for bit, and that satellite used as before."""
    j = 2
    C1 = obs.data["C1"].copy()
    C1[:, j] = np.nan  # blank for one satellite
    P1 = np.full_like(C1, np.nan)
    P1[:, j] = obs.data["C1"][:, j]
    mixed = replace(obs, data={**obs.data, "C1": C1, "P1": P1})
    ref, got = spp(obs, nav), spp(mixed, nav)
    np.testing.assert_array_equal(got.used, ref.used)
    assert got.used[:, j].any()
    np.testing.assert_array_equal(got.position, ref.position)
    # C1 where both are there: P1 of other values elsewhere changes nothing
    other = replace(obs, data={**obs.data, "P1": obs.data["C1"] + 10.0})
    np.testing.assert_array_equal(spp(other, nav).position, ref.position)
    # neither code: the satellite is not used
    none = replace(obs, data={**obs.data, "C1": C1})
    assert not spp(none, nav).used[:, j].any()
