"""Review 9: the design questions of the GNSS part, each decided and pinned.

Plot checks (the sky plot's elevation mask, results without epochs), the week of ``toe`` near
a week rollover in :func:`~posekit.gnss.ephemeris.select`, and the reason given for an epoch
that a gross blunder drags away from every satellite.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gnss_helpers import REFERENCE
from posekit import InputError
from posekit.gnss import SppResult, spp


@pytest.fixture(scope="module")
def result(obs, nav):
    return spp(obs, nav)


def _epochs(r: SppResult, rows: slice) -> SppResult:
    """``r`` cut to the epochs ``rows`` (every per-epoch field, the DOP too)."""
    kw = {}
    for f in dataclasses.fields(r):
        v = getattr(r, f.name)
        if f.name == "dop":
            v = type(v)(*(x[rows] for x in vars(v).values()))
        elif isinstance(v, np.ndarray):
            v = v[rows]
        kw[f.name] = v
    return SppResult(**kw)


# --- plot.gnss ------------------------------------------------------------------------------
@pytest.mark.parametrize("mask", [-5, -0.1, 90.5, 95, np.nan, np.inf, "10", True, [10]])
def test_sky_plot_refuses_a_mask_it_cannot_draw(result, mask):
    pytest.importorskip("matplotlib")
    from posekit.plot.gnss import sky_plot

    # before: -5 and 95 drew the dashed circle outside the axes (the rim is the horizon, so
    # nothing showed), NaN drew nothing, True drew a mask at 1 degree, "10" was a bare TypeError
    with pytest.raises(InputError, match=r"mask_deg as None or a number of degrees in \[0, 90\]"):
        sky_plot(result, mask_deg=mask)


@pytest.mark.parametrize("mask", [0, 0.0, 5, np.float64(15.0), np.int64(30), 90])
def test_sky_plot_draws_every_mask_from_the_horizon_to_the_zenith(result, mask):
    pytest.importorskip("matplotlib")
    from posekit.plot.gnss import sky_plot

    ax = sky_plot(result, mask_deg=mask)
    (line,) = [ln for ln in ax.lines if ln.get_gid() == "sky:mask"]
    np.testing.assert_allclose(line.get_data()[1], 90.0 - float(mask))
    assert not any(ln.get_gid() == "sky:mask" for ln in sky_plot(result, mask_deg=None).lines)


def test_gnss_plots_refuse_a_result_without_epochs_and_a_non_result(result):
    pytest.importorskip("matplotlib")
    from posekit.plot.gnss import enu_error_plot, sky_plot

    empty = _epochs(result, slice(0, 0))
    assert len(empty) == 0
    # before: enu_error_plot raised numpy's IndexError (time[0] of no epochs)
    with pytest.raises(InputError, match="at least one epoch, got 0 epochs"):
        enu_error_plot(empty, REFERENCE)
    with pytest.raises(InputError, match="at least one epoch, got 0 epochs"):
        sky_plot(empty)
    with pytest.raises(TypeError, match=r"expected an SppResult .*got ndarray"):
        enu_error_plot(result.position, REFERENCE)


def test_enu_error_plot_of_failed_epochs_is_a_picture_of_nothing_fixed(result):
    """Kept: epochs that all failed are data (the picture says 0/T fixed), not an error."""
    pytest.importorskip("matplotlib")
    from posekit.plot.gnss import enu_error_plot

    failed = dataclasses.replace(result, success=np.zeros(len(result), bool))
    title = enu_error_plot(failed, REFERENCE).axes[1].get_title()
    assert f"(0/{len(result)} epochs)" in title and "median nan m" in title


# --- ephemeris selection at a week rollover -------------------------------------------------
WEEK = 604800.0


def _one_record(nav, toe: float, week_field: float, toc_week: int, toc: float):
    """G03's first record moved to ``toe`` / ``toc`` with the week field as a writer put it (a
    self-consistent record: the orbit is defined relative to its own toe)."""
    from posekit.gnss import Ephemerides

    k = np.flatnonzero(nav.prn == 3)[:1]
    data = {name: v[k].copy() for name, v in nav.data.items()}
    data["toe"][:] = toe
    data["week"][:] = week_field
    return Ephemerides(nav.prn[k], np.array([toc_week]), np.array([toc]), data, nav.ion)


def test_select_takes_toe_in_the_week_nearest_toc_as_rtklib(nav):
    """A record with toe = toc = Sunday 00:00 of week 1317 whose week field is 1316 (the week of
    transmission, as receivers write the broadcast WN). Before: select read toe a week early,
    refused the record all Sunday morning and took it a week too early instead."""
    from posekit.gnss.ephemeris import satellite_state, select, toe_time

    right = _one_record(nav, 0.0, 1317.0, 1317, 0.0)
    written = _one_record(nav, 0.0, 1316.0, 1317, 0.0)
    np.testing.assert_array_equal(toe_time(written), toe_time(right))
    assert toe_time(right)[0] == 1317 * WEEK
    weeks, tows = [1317, 1317, 1316, 1316, 1317], [100.0, 7200.0, 604700.0, 100.0, 7201.0]
    want = [0, 0, 0, -1, -1]  # within 2 h of toe on either side of the rollover, else none
    for nav1 in (right, written):
        assert list(select(nav1, [3], weeks, tows)[:, 0]) == want
    # the state is the same whichever week was written (t - toe wraps by half a week)
    idx = np.zeros(3, np.int64)
    w, s = np.array([1317, 1317, 1316]), np.array([100.0, 7200.0, 604700.0])
    a, b = satellite_state(right, idx, w, s), satellite_state(written, idx, w, s)
    np.testing.assert_array_equal(a.position, b.position)
    np.testing.assert_array_equal(a.clock, b.clock)


def test_select_takes_a_toe_before_the_rollover_written_with_the_toc_week(nav):
    """toe 16 s before the rollover (Saturday 23:59:44 of week 1316) written with week 1317, the
    week of its toc (Sunday 00:00): before, toe was read a week late and the record refused."""
    from posekit.gnss.ephemeris import select, toe_time

    rec = _one_record(nav, WEEK - 16.0, 1317.0, 1317, 0.0)
    assert toe_time(rec)[0] == 1317 * WEEK - 16.0
    got = select(rec, [3], [1316, 1317, 1317, 1318], [WEEK - 7216.0, 7184.0, 7185.0, 604700.0])
    assert list(got[:, 0]) == [0, 0, -1, -1]


def test_select_is_unchanged_where_toe_and_toc_share_their_week(nav):
    """Every record of the 0759 file: toe_time is the written week and toe exactly."""
    from posekit.gnss.ephemeris import toe_time

    np.testing.assert_array_equal(toe_time(nav), nav["week"] * WEEK + nav["toe"])


# --- the reason of an epoch a gross blunder drags off ---------------------------------------
def _with_blunder(obs, sat: str, metres: float, epochs=slice(0, 3)):
    j = obs.satellites.index(sat)
    data = {k: v.copy() for k, v in obs.data.items()}
    data["C1"][epochs, j] += metres
    return dataclasses.replace(obs, data=data), j


@pytest.mark.parametrize("blunder", [-1.0e4, 1.0e4, 1.0e5, -2.0e6, 5.0e6])
def test_a_gross_blunder_is_named_by_the_residual_test_not_too_few_satellites(obs, nav, blunder):
    # before: "too_few_satellites" with 8 satellites observed: the closed-form start fitted to
    # the blunder lies 7 km below the ellipsoid (-10 km on G07), where Saastamoinen is undefined,
    # so every satellite left the model; now the start's residuals are tested (σ = 100 m).
    # +10 km was solve_position's "large_residuals": the same verdict, now one name
    bad, j = _with_blunder(obs, "G07", blunder)
    plain = spp(bad, nav)
    assert list(plain.reason[:3]) == ["residual_test"] * 3
    assert plain.success[3:].all() and np.isnan(plain.position[:3]).all()
    fde = spp(bad, nav, raim=True)  # RAIM still finds and removes it
    assert fde.success.all() and fde.excluded[:3, j].all() and fde.excluded.sum() == 3
    assert np.linalg.norm(fde.position[:3] - REFERENCE, axis=-1).max() < 10.0


def test_truly_too_few_satellites_above_the_mask_stay_too_few(obs, nav):
    """Kept: ranges that fit one position but leave fewer than 4 satellites above the mask."""
    r = spp(obs, nav, elevation_mask=40.0, degrees=True)
    seen = np.rad2deg(r.elevation) >= 40.0
    few = seen.sum(-1) < 4
    assert few.any() and (~few).any()
    assert set(r.reason[few]) == {"too_few_satellites"}
    assert set(r.reason[~few]) <= {"", "degenerate_geometry"}  # 4 high satellites: GDOP > 30
    # and the 150 m blunder of the existing test is the fix's own chi-square test, as before
    bad, _ = _with_blunder(obs, "G07", 150.0)
    assert list(spp(bad, nav).reason[:3]) == ["residual_test"] * 3


def test_select_refuses_fractional_weeks_and_non_numeric_prns(nav):
    from posekit.gnss.ephemeris import satellite_state, select

    # before: week 1316.5 was truncated to 1316 (a silently shifted time), "G03" int()'s error
    with pytest.raises(InputError, match=r"expected week as whole numbers, got \[1316\.5\]"):
        select(nav, [3], [1316.5], [518400.0])
    for bad in (["G03"], [3.5], [np.nan]):
        with pytest.raises(InputError, match="expected prn as whole numbers"):
            select(nav, bad, [1316], [518400.0])
    whole = select(nav, np.array([3.0]), np.array([1316.0]), [518400.0])
    np.testing.assert_array_equal(whole, select(nav, [3], [1316], [518400.0]))
    # -1 is "none"; -2 was read as "none" too, silently
    with pytest.raises(InputError, match=r"indices -1 \.\. 161 \(from select\), got -2"):
        satellite_state(nav, np.array([0, -2]), np.array([1316, 1316]), np.array([5e5, 5e5]))


# --- GPS time: calendar fields and the half-week wrap ---------------------------------------
def test_calendar_hours_and_minutes_out_of_range_are_refused(tmp_path):
    from gnss_helpers import NAV, OBS
    from posekit.gnss import read_nav, read_obs
    from posekit.gnss.time import gps_from_calendar, gps_from_calendar_one

    # before: hour 25 was 01:00 of the next day and minute 75 an hour later, silently; a
    # string year was numpy's "ufunc 'remainder' not supported"
    for hm in ((25, 0), (-1, 0), (3, 60), (3, -1)):
        with pytest.raises(InputError, match=r"expected hour 0\.\.24 and minute 0\.\.59"):
            gps_from_calendar(2005, 4, 2, *hm, 0.0)
        with pytest.raises(InputError, match=r"expected hour 0\.\.24 and minute 0\.\.59"):
            gps_from_calendar_one(2005, 4, 2, *hm, 0.0)
    with pytest.raises(InputError, match="expected an integer year"):
        gps_from_calendar("2005", 4, 2)
    # kept (documented): an hour 24 and a second 60 carry, here into the next week
    assert gps_from_calendar_one(2005, 4, 2, 24, 0, 0.0) == (1317, 0.0)
    assert tuple(map(float, gps_from_calendar(2005, 4, 2, 23, 59, 60.0))) == (1317.0, 0.0)
    # a corrupt epoch line of a file is named with its line
    text = OBS.read_text().replace(" 05  4  2  0  0  0.0000000", " 05  4  2 25  0  0.0000000", 1)
    (tmp_path / "bad.05o").write_text(text)
    with pytest.raises(InputError, match="valid calendar date"):
        read_obs(tmp_path / "bad.05o")
    text = NAV.read_text().replace(" 1 05  4  2  2  0  0.0", " 1 05  4  2 26  0  0.0", 1)
    (tmp_path / "bad.05n").write_text(text)
    with pytest.raises(InputError, match="clock line"):
        read_nav(tmp_path / "bad.05n")


def test_wrap_half_week_of_inf_is_nan_without_a_warning():
    from posekit.gnss.time import wrap_half_week

    # before: RuntimeWarning "invalid value encountered in subtract" (an error under -W error)
    got = wrap_half_week([np.inf, -np.inf, np.nan, 302401.0, -302401.0])
    np.testing.assert_array_equal(got, [np.nan, np.nan, np.nan, -302399.0, 302399.0])
