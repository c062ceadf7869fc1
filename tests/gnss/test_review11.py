"""Review 11: defects found by an adversarial review of the GNSS part, each pinned by a test that
failed before its fix.

Whole-number arguments (an ephemeris index, a GPS week) given as fractions or text were cast
silently; batch shapes that do not broadcast raised numpy's bare ValueError.
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit import InputError
from posekit.gnss import (
    gps_from_calendar,
    iono_free,
    klobuchar_delay,
    saastamoinen_delay,
    satellite_state,
    seconds_between,
    select,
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


@pytest.mark.parametrize("week", [1316.5, "1316", np.nan])
def test_seconds_between_refuses_a_week_that_is_not_a_whole_number(week):
    """seconds_between(1316.5, 0, 1316, 0) was 0.0 (the week truncated), not 302400."""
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
