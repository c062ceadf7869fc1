"""GPS time against Python's calendar arithmetic, rollover and the half-week crossover."""

from __future__ import annotations

import datetime as dt

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from posekit import InputError
from posekit.gnss import full_week, gps_from_calendar, seconds_between, wrap_half_week

EPOCH = dt.datetime(1980, 1, 6)


@given(st.datetimes(dt.datetime(1980, 1, 6), dt.datetime(2199, 12, 31)))
def test_week_and_tow_match_datetime(t):
    week, tow = gps_from_calendar(
        t.year, t.month, t.day, t.hour, t.minute, t.second + t.microsecond * 1e-6
    )
    ref = t - EPOCH
    assert week == ref.days // 7
    assert tow == pytest.approx(
        (ref.days % 7) * 86400 + ref.seconds + ref.microseconds * 1e-6, abs=1e-9
    )


def test_published_epochs():
    assert [int(v) for v in gps_from_calendar(1980, 1, 6)] == [0, 0]
    assert [int(v) for v in gps_from_calendar(1999, 8, 22)] == [1024, 0]  # first rollover
    assert [int(v) for v in gps_from_calendar(2019, 4, 7)] == [2048, 0]  # second rollover
    week, tow = gps_from_calendar(5, 4, 2, 0, 0, 0.0)  # RINEX 2 two-digit year: 2005
    assert (week, tow) == (1316, 518400.0)
    week, tow = gps_from_calendar(99, 12, 31)
    assert week == 1042  # 1999


def test_batched():
    week, tow = gps_from_calendar(2005, 4, [2, 3, 9], 1, 0, [0.5, 0.0, 30.0])
    np.testing.assert_array_equal(week, [1316, 1317, 1317])
    np.testing.assert_array_equal(tow, [518400 + 3600.5, 3600.0, 6 * 86400 + 3630.0])


def test_bad_calendar_values():
    with pytest.raises(InputError, match=r"month 1\.\.12"):
        gps_from_calendar(2005, 13, 1)
    with pytest.raises(InputError, match="integer day"):
        gps_from_calendar(2005, 1, 1.5)


def test_half_week_crossover():
    np.testing.assert_array_equal(
        wrap_half_week([0.0, 302400.0, 302401.0, -302401.0, 604800.0 - 10.0, -604790.0]),
        [0.0, 302400.0, -302399.0, 302399.0, -10.0, 10.0],
    )


def test_seconds_between_keeps_precision():
    assert seconds_between(2048, 0.25, 2047, 604799.5) == 0.75
    # within a week the tows subtract directly: a nanosecond survives (1e-7 s would not,
    # as one float of seconds since 1980)
    assert seconds_between(1316, 518400.000000001, 1316, 518400.0) == 518400.000000001 - 518400.0
    assert seconds_between(1316, 518400.000000001, 1316, 518400.0) > 0


def test_full_week_resolves_rollover():
    assert full_week(37, 2083) == 2085
    assert full_week(1023, 2048) == 2047
    assert full_week(292, 1316) == 1316
    np.testing.assert_array_equal(full_week(np.array([0, 1023]), 1024), [1024, 1023])
    with pytest.raises(InputError, match="10-bit week"):
        full_week(1024, 2000)
