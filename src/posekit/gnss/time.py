"""GPS time: week number and seconds of week, rollover, and the half-week crossover.

GPS time counts from 1980-01-06 00:00:00 (a Sunday) without leap seconds; it is written as a
week number and seconds of week ``tow`` in [0, 604800). A time is kept as the pair
``(week, tow)`` (int64, float64), so a tow's resolution stays ~1e-10 s (a single float of
seconds since 1980 would resolve only ~1e-7 s). Differences ``t − toe`` between a time and an
ephemeris reference time are wrapped into [−302400, 302400] s (IS-GPS-200, 20.3.3.4.3: "if tk
is greater than 302,400 seconds, subtract 604,800 seconds ...").
The broadcast week is 10 bits (mod 1024: rollovers 1999-08-22 and 2019-04-07);
:func:`full_week` resolves it with a reference week. RINEX navigation files already carry the
continuous week.
"""

from __future__ import annotations

import math

import numpy as np

from posekit._array import as_array, broadcast_batch, real_array
from posekit.errors import InputError

__all__ = [
    "SECONDS_PER_WEEK",
    "full_week",
    "gps_from_calendar",
    "gps_from_calendar_one",
    "seconds_between",
    "whole_numbers",
    "wrap_half_week",
]

SECONDS_PER_WEEK = 604800.0
HALF_WEEK = 302400.0
_GPS_EPOCH_DAYS = 3657  # days from 1970-01-01 to 1980-01-06


def _days_from_civil(year: np.ndarray, month: np.ndarray, day: np.ndarray) -> np.ndarray:
    """Days since 1970-01-01 of a proleptic Gregorian date (integer arithmetic, batched).

    The era-based formula of H. Hinnant, "chrono-compatible low-level date algorithms" (2013).
    """
    y = year - (month <= 2)
    era = np.floor_divide(y, 400)
    yoe = y - era * 400
    mp = (month + 9) % 12
    doy = (153 * mp + 2) // 5 + day - 1
    doe = yoe * 365 + yoe // 4 - yoe // 100 + doy
    return era * 146097 + doe - 719468


def gps_from_calendar(
    year: object,
    month: object,
    day: object,
    hour: object = 0,
    minute: object = 0,
    second: object = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """GPS ``(week, tow)`` of a calendar time on the GPS time scale, batched.

    Parameters
    ----------
    year, month, day, hour, minute : array_like of int, broadcast together
        A two-digit year (RINEX 2) means 1980–2079.
    second : array_like of float

    Returns
    -------
    week : ndarray of int64, tow : ndarray of float64 (seconds of week)
        ``tow`` in [0, 604800): a second 60, an hour 24 or a negative second carries into
        the neighbouring week.
    """
    fields = ("year", "month", "day", "hour", "minute")
    values = (year, month, day, hour, minute)
    ints = [whole_numbers(v, f"an integer {name}") for name, v in zip(fields, values, strict=True)]
    s = as_array(second, (), "second")
    broadcast_batch(*zip(fields, ints, strict=True), ("second", s))
    y, mo, d, h, mi = ints
    y = np.where(y < 80, y + 2000, np.where(y < 100, y + 1900, y))
    if np.any((mo < 1) | (mo > 12) | (d < 1) | (d > 31)):
        raise InputError(f"expected month 1..12 and day 1..31, got {mo!r}, {d!r}")
    if np.any((h < 0) | (h > 24) | (mi < 0) | (mi > 59)):  # hour 25 was the next day, silently
        raise InputError(f"expected hour 0..24 and minute 0..59, got {h!r}, {mi!r}")
    yb, mb, db = np.broadcast_arrays(y, mo, d)
    first = _days_from_civil(yb, mb, np.ones_like(db))
    length = _days_from_civil(yb + (mb == 12), mb % 12 + 1, np.ones_like(db)) - first
    short = db > length  # 31 April, 29 February of a common year
    if np.any(short):
        k = int(np.flatnonzero(short)[0])
        when = f"{yb.flat[k]:04d}-{mb.flat[k]:02d}-{db.flat[k]:02d}"
        raise InputError(f"expected a day within its month, got {when}")
    days = _days_from_civil(y, mo, d) - _GPS_EPOCH_DAYS
    week = np.floor_divide(days, 7)
    tow = (days - 7 * week) * 86400.0 + h * 3600.0 + mi * 60.0 + s
    week, tow = _into_week(week, tow)
    return np.broadcast_arrays(week, tow)  # type: ignore[return-value]


def gps_from_calendar_one(
    year: int, month: int, day: int, hour: int, minute: int, second: float
) -> tuple[int, float]:
    """:func:`gps_from_calendar` of one time given as Python numbers (the RINEX readers' epoch
    lines): the same rules and errors, in integer arithmetic without numpy (~20x faster)."""
    y = year + 2000 if year < 80 else year + 1900 if year < 100 else year
    if not (1 <= month <= 12 and 1 <= day <= 31):
        raise InputError(f"expected month 1..12 and day 1..31, got {month!r}, {day!r}")
    if not (0 <= hour <= 24 and 0 <= minute <= 59):
        raise InputError(f"expected hour 0..24 and minute 0..59, got {hour!r}, {minute!r}")
    nxt = (y + 1, 1) if month == 12 else (y, month + 1)
    if day > _days_one(*nxt, 1) - _days_one(y, month, 1):
        raise InputError(f"expected a day within its month, got {y:04d}-{month:02d}-{day:02d}")
    days = _days_one(y, month, day) - _GPS_EPOCH_DAYS
    week = days // 7
    tow = (days - 7 * week) * 86400.0 + hour * 3600.0 + minute * 60.0 + second
    carry = math.floor(tow / SECONDS_PER_WEEK) if math.isfinite(tow) else 0
    tow -= carry * SECONDS_PER_WEEK
    if math.isfinite(tow) and tow >= SECONDS_PER_WEEK:  # -1e-20 + 604800 rounds to 604800
        carry, tow = carry + 1, tow - SECONDS_PER_WEEK
    return week + carry, tow


def _days_one(y: int, m: int, d: int) -> int:
    """:func:`_days_from_civil` for Python integers."""
    y -= m <= 2
    era = y // 400
    yoe = y - era * 400
    doy = (153 * ((m + 9) % 12) + 2) // 5 + d - 1
    return era * 146097 + yoe * 365 + yoe // 4 - yoe // 100 + doy - 719468


def _into_week(week: np.ndarray, tow: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(week, tow)`` with ``tow`` carried into [0, 604800) (second 60, hour 24, ...)."""
    with np.errstate(invalid="ignore"):
        carry = np.floor(tow / SECONDS_PER_WEEK)
        carry = np.where(np.isfinite(carry), carry, 0.0)
        tow = tow - carry * SECONDS_PER_WEEK
        up = np.isfinite(tow) & (tow >= SECONDS_PER_WEEK)  # -1e-20 + 604800 rounds to 604800
        carry = carry + up
        tow = np.where(up, tow - SECONDS_PER_WEEK, tow)
    if np.any(np.abs(carry) >= 2.0**62):  # numpy's cast of such a float is a wrong week
        bad = float(np.ravel(tow + carry * SECONDS_PER_WEEK)[np.argmax(np.abs(carry))])
        raise InputError(
            f"expected a second that keeps the GPS week within int64 (±2^62 weeks), got a "
            f"time {bad:g} s from the start of its week"
        )
    return week + carry.astype(np.int64), tow


def whole_numbers(x: object, name: str) -> np.ndarray:
    """``x`` as int64 where every value is a whole number, else :class:`InputError` (a week of
    1316.5 was truncated to 1316, a PRN "G03" was int()'s bare ValueError, "3" was 3; a float
    beyond ±2^62, where int64's cast goes wrong, and NaN are refused too)."""
    try:
        a = np.asarray(x)
    except (TypeError, ValueError):  # a ragged list
        raise InputError(f"expected {name} as whole numbers, got {x!r}") from None
    if a.dtype.kind in "iu":
        return a.astype(np.int64)
    if a.dtype.kind in "fO":  # float16 (2^62 overflowed it, with a warning), '>f8', objects:
        a = real_array(x, name)  # float64 (a bool, text or None among objects: a TypeError)
    if a.dtype.kind != "f" or not np.all((np.abs(a) < 2.0**62) & (a == np.round(a))):
        raise InputError(f"expected {name} as whole numbers, got {x!r}")
    return a.astype(np.int64)


def seconds_between(week: object, tow: object, week0: object, tow0: object) -> np.ndarray:
    """``t − t0`` in seconds for GPS times given as (week, tow), without loss of precision;
    the weeks must be whole numbers."""
    w, w0 = whole_numbers(week, "week"), whole_numbers(week0, "week0")
    s, s0 = as_array(tow, (), "tow"), as_array(tow0, (), "tow0")
    broadcast_batch(("week", w), ("tow", s), ("week0", w0), ("tow0", s0))
    return (w - w0) * SECONDS_PER_WEEK + (s - s0)


def wrap_half_week(dt: object) -> np.ndarray:
    """A time difference (s) brought into [−302400, 302400] by whole weeks (week crossover).

    IS-GPS-200 20.3.3.4.3: ``tk = t − toe`` is "corrected" by ±604800 s when it leaves that
    interval; the same holds for ``t − toc`` of the clock polynomial.
    """
    d = as_array(dt, (), "time difference dt")
    with np.errstate(invalid="ignore"):  # ±inf: NaN (no week brings it into range)
        return d - SECONDS_PER_WEEK * np.round(d / SECONDS_PER_WEEK)


def full_week(week10: object, reference_week: object) -> np.ndarray:
    """The continuous GPS week of a 10-bit broadcast week (0..1023) nearest ``reference_week``.

    E.g. broadcast week 37 with reference 2083 (2019-12) is week 2085 (37 + 2·1024).
    """
    w = whole_numbers(week10, "a 10-bit week number week10")
    if np.any((w < 0) | (w > 1023)):
        raise InputError(f"expected a 10-bit week number 0..1023, got {week10!r}")
    ref = whole_numbers(reference_week, "reference_week")  # 2083.9 was truncated to 2083
    broadcast_batch(("week10", w), ("reference_week", ref))
    return w + 1024 * np.round((ref - w) / 1024.0).astype(np.int64)
