"""Satellites from broadcast ephemerides: selection, ECEF position / velocity, clock correction.

The IS-GPS-200 user algorithm (IS-GPS-200N, Table 20-IV "Elements of Coordinate Systems"):
``A = √A²``, ``n = √(μ/A³) + Δn``, ``tk = t − toe`` (half-week crossover), ``M = M0 + n tk``,
Kepler's equation ``E − e sin E = M`` (Newton's method to round-off), true anomaly ``ν``,
argument of latitude ``Φ = ν + ω`` with the second-harmonic corrections (Cus, Cuc, Crs, Crc,
Cis, Cic), ``Ω = Ω0 + (Ω̇ − Ω̇e) tk − Ω̇e toe``, and the rotation of the orbital plane into
WGS84 ECEF. Velocity: the time derivative of the same expressions (IS-GPS-200N Table 20-IV
continued). Clock (20.3.3.3.3.1): ``Δt = af0 + af1 (t − toc) + af2 (t − toc)² + F e √A sin E``
with ``F = −2√μ / c²``; the L1 C/A user subtracts ``TGD`` (20.3.3.3.3.2), the L1/L2
ionosphere-free user does not. Everything is batched over any leading shape; no loop over
satellites or epochs except the per-PRN search of :func:`select`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from posekit._array import as_array, broadcast_batch
from posekit._record import ArrayRecord
from posekit.errors import InputError
from posekit.gnss.rinex_nav import Ephemerides
from posekit.gnss.time import SECONDS_PER_WEEK, whole_numbers, wrap_half_week

__all__ = [
    "CLOCK_FIELDS",
    "MU",
    "OMEGA_E",
    "ORBIT_FIELDS",
    "STATE_FIELDS",
    "C",
    "SatelliteState",
    "check_max_age",
    "clock_from_fields",
    "clock_polynomial",
    "field_table",
    "fit_half_width",
    "gather_fields",
    "kepler",
    "satellite_state",
    "select",
    "state_from_fields",
    "toe_time",
    "usable_records",
]

C = 299792458.0  # speed of light, m/s (IS-GPS-200)
MU = 3.986005e14  # WGS84 gravitational constant for GPS, m³/s² (IS-GPS-200 20.3.3.4.3)
OMEGA_E = 7.2921151467e-5  # WGS84 Earth rotation rate, rad/s (IS-GPS-200)
F_REL = -2.0 * np.sqrt(MU) / C**2  # relativistic clock constant, s/√m (= −4.442807633e-10)
MAX_AGE = 7200.0  # |t − toe| of a 4 h fit interval, s (its half; RTKLIB's MAXDTOE)


@dataclass(frozen=True, eq=False)
class SatelliteState(ArrayRecord):
    """Satellites at the given times (...): ``position, velocity (..., 3)`` ECEF m, m/s (the
    ECEF frame at that time); ``clock, clock_rate (...)`` s, s/s (af polynomial + relativity,
    TGD not applied); ``tgd (...)`` s; ``accuracy (...)`` m (URA); NaN where no ephemeris."""

    position: np.ndarray
    velocity: np.ndarray
    clock: np.ndarray
    clock_rate: np.ndarray
    tgd: np.ndarray
    accuracy: np.ndarray


def select(
    nav: Ephemerides,
    prn: object,
    week: object,
    tow: object,
    *,
    max_age: float | None = None,
) -> np.ndarray:
    """Index ``(T, S)`` of each satellite's ephemeris at each time, -1 where none is valid.

    Among the healthy records (health 0) of that PRN that can give a satellite
    (:func:`usable_records`: a record corrupted by a bit error in the receiver's decoding is
    never chosen), the one with ``toe`` nearest the time
    (on a tie the later ``toe``) that is valid then: ``|t − toe|`` within half its fit
    interval (:func:`fit_half_width`: the RINEX field in hours, 0, absent or below 4 h
    meaning 4 h, so 2 h as RTKLIB's MAXDTOE), or within ``max_age`` seconds for every record when given.
    Where the nearest is not valid and the other neighbour is, the other. ``toe`` is taken in
    the week that puts it nearest ``toc`` (:func:`toe_time`). ``prn (S,)``, ``week, tow (T,)``.
    """
    check_max_age(max_age)
    prn = np.atleast_1d(whole_numbers(prn, "prn"))
    w, s = whole_numbers(week, "week"), as_array(tow, (), "tow")
    broadcast_batch(("week", w), ("tow", s))
    t = np.atleast_1d(w * SECONDS_PER_WEEK + s)
    if prn.ndim != 1 or t.ndim != 1:
        raise InputError(
            f"expected prn of shape (S,) and week, tow of shape (T,), got {prn.shape} and {t.shape}"
        )
    toe_abs = toe_time(nav)
    limit = fit_half_width(nav) if max_age is None else np.full(len(nav), float(max_age))
    healthy = (nav["health"] == 0) & usable_records(nav)
    out = np.full((t.shape[0], prn.shape[0]), -1, dtype=np.int64)
    for j, p in enumerate(prn):  # a loop over satellites (<= 32), never over epochs
        cand = np.flatnonzero(healthy & (nav.prn == p))
        if cand.size == 0:
            continue
        cand = cand[np.argsort(toe_abs[cand], kind="stable")]
        toes = toe_abs[cand]
        k = np.clip(np.searchsorted(toes, t), 1, max(cand.size - 1, 1))
        lo, hi = np.maximum(k - 1, 0), np.minimum(k, cand.size - 1)
        d_lo, d_hi = np.abs(t - toes[lo]), np.abs(toes[hi] - t)
        ok_lo, ok_hi = d_lo <= limit[cand[lo]], d_hi <= limit[cand[hi]]
        best = np.where((d_hi <= d_lo) & ok_hi | ~ok_lo, hi, lo)
        out[:, j] = np.where(ok_lo | ok_hi, cand[best], -1)
    return out


def usable_records(nav: Ephemerides) -> np.ndarray:
    """True ``(N,)`` for the records whose orbit and clock fields are finite and whose orbit is
    an ellipse (``sqrt_a > 0``, ``0 ≤ e < 1``); others give no satellite (RTKLIB's ``eph2pos``
    refuses ``A ≤ 0``): one with ``e = 1.5`` made every epoch fail as ``"not_finite"``."""
    ok = np.ones(len(nav), bool)
    for name in (*ORBIT_FIELDS, "af0", "af1", "af2"):
        ok &= np.isfinite(nav[name])
    with np.errstate(invalid="ignore"):
        return ok & (nav["sqrt_a"] > 0.0) & (nav["e"] >= 0.0) & (nav["e"] < 1.0)


def toe_time(nav: Ephemerides) -> np.ndarray:
    """``toe`` of each record ``(N,)`` as seconds since the GPS epoch, in the week that puts it
    within half a week of ``toc`` (RTKLIB's ``adjweek``): the week field as written may be the
    week of transmission (the navigation message's WN), one less than the week of a ``toe``
    just past a rollover; :func:`satellite_state` is unaffected (it wraps ``t − toe``).
    """
    toc_abs = nav.toc_week * SECONDS_PER_WEEK + nav.toc
    return toc_abs + wrap_half_week(nav["week"] * SECONDS_PER_WEEK + nav["toe"] - toc_abs)


def check_max_age(max_age: object) -> None:
    """``max_age`` is None or a finite number of seconds ≥ 0, else :class:`InputError`."""
    if max_age is None:
        return
    if (
        isinstance(max_age, bool)
        or not isinstance(max_age, int | float | np.integer | np.floating)
        or not 0.0 <= float(max_age) < np.inf
    ):
        raise InputError(f"expected max_age as a finite number of seconds >= 0, got {max_age!r}")


def fit_half_width(nav: Ephemerides) -> np.ndarray:
    """Half the fit interval of each record ``(N,)``, s: the RINEX "fit interval" in hours
    (IS-GPS-200N 20.3.3.4.3.1: the curve fit interval, 4 h for the fit interval flag 0 and
    longer for flag 1; RINEX 2.11 Table A4 writes 0 where unknown). A GPS fit interval is never
    shorter than 4 h, so anything below (0, the flag 1 that some writers put in this field,
    NaN for absent, negative) means 4 h."""
    hours = nav.data.get("fit_interval", np.full(len(nav), np.nan))
    with np.errstate(invalid="ignore"):
        return np.where(hours >= 4.0, hours, 4.0) * 1800.0


def kepler(M: np.ndarray, e: np.ndarray) -> np.ndarray:
    """Eccentric anomaly ``E`` with ``E − e sin E = M`` (rad), Newton's method to round-off.

    Start ``E = M + e sin M``; Newton converges quadratically for GPS eccentricities (< 0.03)
    and in general for e < 1 from this start. Iterates until the step is below 1e-15·(1+|E|),
    then takes one more step (at most 30); NaN in, NaN out.
    """
    M, e = as_array(M, (), "mean anomaly M"), as_array(e, (), "eccentricity e")  # complex:
    with np.errstate(invalid="ignore"):  # complex E came back; sin(±inf): NaN, no warning
        E = M + e * np.sin(M)
        for _ in range(30):
            step = (E - e * np.sin(E) - M) / (1.0 - e * np.cos(E))
            E = E - step
            if not np.any(np.abs(step) > 1e-15 * (1.0 + np.abs(E))):
                break
    return E


def gather_fields(nav: Ephemerides, index: np.ndarray, names: tuple[str, ...]) -> list[np.ndarray]:
    """The fields ``names`` of the records ``index (...)`` (``nav.data`` or ``toc``,
    ``toc_week``), NaN where -1: one take from a ``(k, N + 1)`` table whose last column is NaN
    (so index -1 lands there)."""
    if index.size and (index.max() >= len(nav) or index.min() < -1):
        bad = int(index.max() if index.max() >= len(nav) else index.min())
        raise InputError(
            f"expected ephemeris indices -1 .. {len(nav) - 1} (from select), got {bad}"
        )
    return list(field_table(nav, names)[:, np.where(index >= 0, index, len(nav))])


def field_table(nav: Ephemerides, names: tuple[str, ...]) -> np.ndarray:
    """The fields ``names`` of every record, ``(k, N + 1)`` with a NaN last column."""
    table = np.full((len(names), len(nav) + 1), np.nan)
    for k, name in enumerate(names):
        table[k, :-1] = getattr(nav, name) if name in ("toc", "toc_week") else nav[name]
    return table


ORBIT_FIELDS = (
    "sqrt_a", "delta_n", "m0", "e", "omega", "cus", "cuc", "crs", "crc", "cis", "cic",
    "i0", "idot", "omega0", "omega_dot", "toe", "week",
)  # fmt: skip
CLOCK_FIELDS = ("af0", "af1", "af2", "toc", "toc_week")
#: what a satellite state needs, in this order (the rows of :func:`field_table`)
STATE_FIELDS = ORBIT_FIELDS + CLOCK_FIELDS + ("tgd", "accuracy")


def clock_from_fields(clock: list[np.ndarray], w: np.ndarray, s: np.ndarray) -> np.ndarray:
    """The clock polynomial of the gathered fields ``CLOCK_FIELDS`` at ``(w, s)``."""
    af0, af1, af2, toc, toc_week = clock
    dt = wrap_half_week((w - toc_week) * SECONDS_PER_WEEK + (s - toc))
    return af0 + dt * (af1 + dt * af2)


def clock_polynomial(nav: Ephemerides, index: object, week: object, tow: object) -> np.ndarray:
    """The clock polynomial ``af0 + af1 (t − toc) + af2 (t − toc)²`` (s) alone, no relativity."""
    idx, w, s = _times(index, week, tow)
    return clock_from_fields(gather_fields(nav, idx, CLOCK_FIELDS), w, s)


def _times(index: object, week: object, tow: object) -> tuple[np.ndarray, ...]:
    """``index`` and ``week`` as int64 (whole numbers, else InputError), ``tow`` as float64;
    their shapes must broadcast (else an InputError naming them)."""
    idx, w = whole_numbers(index, "ephemeris index"), whole_numbers(week, "week")
    s = as_array(tow, (), "tow")
    broadcast_batch(("index", idx), ("week", w), ("tow", s))
    return idx, w, s


def satellite_state(nav: Ephemerides, index: object, week: object, tow: object) -> SatelliteState:
    """Satellite ECEF position, velocity and clock at GPS times ``(week, tow)`` (...).

    ``index (...)``: the ephemeris of each (from :func:`select`; -1 gives NaN). The position
    is in the ECEF frame *at that time* (the Sagnac rotation to the receive time is the
    caller's, see :func:`posekit.gnss.corrections.sagnac_rotate`).
    """
    idx, w, s = _times(index, week, tow)
    return state_from_fields(gather_fields(nav, idx, STATE_FIELDS), w, s, rates=True)


def state_from_fields(
    fields: list[np.ndarray], w: np.ndarray, s: np.ndarray, *, rates: bool
) -> SatelliteState:
    """:func:`satellite_state` from the gathered fields ``STATE_FIELDS``; without ``rates`` velocity
    and clock rate are NaN (not computed: single point positioning needs neither)."""
    k = len(ORBIT_FIELDS)
    # a record that is no orbit (sqrt_a = 0, e >= 1, inf: select never picks one) gives NaN or
    # inf, without numpy's warnings
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        position, velocity, sinE, cosE, Edot = _orbit(fields[:k], w, s, rates)
    af0, af1, af2, toc, toc_week = fields[k : k + len(CLOCK_FIELDS)]
    tgd, acc = fields[k + len(CLOCK_FIELDS) :]
    e, sqrt_a = fields[3], fields[0]
    dt = wrap_half_week((w - toc_week) * SECONDS_PER_WEEK + (s - toc))
    rel = F_REL * e * sqrt_a
    clock = af0 + dt * (af1 + dt * af2) + rel * sinE
    return SatelliteState(
        position=position,
        velocity=velocity,
        clock=clock,
        clock_rate=af1 + 2.0 * af2 * dt + rel * cosE * Edot,  # NaN without rates
        tgd=tgd,
        accuracy=acc,
    )


def _orbit(
    fields: list[np.ndarray], w: np.ndarray, s: np.ndarray, rates: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity ``(..., 3)``, sin and cos of the eccentric anomaly and its rate
    (IS-GPS-200 Table 20-IV) from the gathered fields ``ORBIT_FIELDS``; velocity and rate NaN
    unless ``rates``."""
    (sqrt_a, dn, m0, e, omega, cus, cuc, crs, crc, cis, cic, i0, idot, om0, omdot, toe, wk) = fields
    A = sqrt_a * sqrt_a
    n = np.sqrt(MU / (A * A * A)) + dn
    tk = wrap_half_week((w - wk) * SECONDS_PER_WEEK + (s - toe))
    E = kepler(m0 + n * tk, e)
    sinE, cosE = np.sin(E), np.cos(E)
    q = np.sqrt(1.0 - e * e)
    phi = np.arctan2(q * sinE, cosE - e) + omega
    s2, c2 = np.sin(2.0 * phi), np.cos(2.0 * phi)
    u = phi + cus * s2 + cuc * c2
    r = A * (1.0 - e * cosE) + crs * s2 + crc * c2
    inc = i0 + idot * tk + cis * s2 + cic * c2
    Om = om0 + (omdot - OMEGA_E) * tk - OMEGA_E * toe
    cu, su = np.cos(u), np.sin(u)
    xp, yp = r * cu, r * su
    cO, sO, ci, si = np.cos(Om), np.sin(Om), np.cos(inc), np.sin(inc)
    x, y, z = xp * cO - yp * ci * sO, xp * sO + yp * ci * cO, yp * si
    position = np.stack([x, y, z], axis=-1)
    if not rates:
        return position, np.full(position.shape, np.nan), sinE, cosE, np.full(E.shape, np.nan)
    # rates: the chain rule through the same steps
    Edot = n / (1.0 - e * cosE)
    phidot = q * Edot / (1.0 - e * cosE)
    udot = phidot * (1.0 + 2.0 * (cus * c2 - cuc * s2))
    rdot = A * e * sinE * Edot + 2.0 * phidot * (crs * c2 - crc * s2)
    idt = idot + 2.0 * phidot * (cis * c2 - cic * s2)
    Omdot = omdot - OMEGA_E
    xpd, ypd = rdot * cu - yp * udot, rdot * su + xp * udot
    vx = xpd * cO - ypd * ci * sO + yp * si * idt * sO - y * Omdot
    vy = xpd * sO + ypd * ci * cO - yp * si * idt * cO + x * Omdot
    vz = ypd * si + yp * ci * idt
    return position, np.stack([vx, vy, vz], axis=-1), sinE, cosE, Edot
