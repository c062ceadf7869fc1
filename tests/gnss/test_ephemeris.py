"""Satellites from the 0759 broadcast ephemerides vs an independent ICD evaluation in mpmath."""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from posekit.gnss import kepler, satellite_state, select
from posekit.gnss.ephemeris import F_REL, MU, OMEGA_E

mp.mp.dps = 40
WEEK = 604800


def icd_position_and_clock(nav, k: int, week: int, tow: float):
    """IS-GPS-200 Table 20-IV and 20.3.3.3.3.1, written out at 40 digits (Kepler by findroot)."""
    f = {n: mp.mpf(float(nav[n][k])) for n in nav.data}
    tk = mp.mpf((week - int(nav["week"][k])) * WEEK) + mp.mpf(tow) - f["toe"]
    if tk > 302400:
        tk -= WEEK
    if tk < -302400:
        tk += WEEK
    A = f["sqrt_a"] ** 2
    n = mp.sqrt(mp.mpf(MU) / A**3) + f["delta_n"]
    M = f["m0"] + n * tk
    E = mp.findroot(lambda E: E - f["e"] * mp.sin(E) - M, M)
    nu = mp.atan2(mp.sqrt(1 - f["e"] ** 2) * mp.sin(E), mp.cos(E) - f["e"])
    phi = nu + f["omega"]
    u = phi + f["cus"] * mp.sin(2 * phi) + f["cuc"] * mp.cos(2 * phi)
    r = A * (1 - f["e"] * mp.cos(E)) + f["crs"] * mp.sin(2 * phi) + f["crc"] * mp.cos(2 * phi)
    i = f["i0"] + f["idot"] * tk + f["cis"] * mp.sin(2 * phi) + f["cic"] * mp.cos(2 * phi)
    we = mp.mpf(OMEGA_E)
    Om = f["omega0"] + (f["omega_dot"] - we) * tk - we * f["toe"]
    xp, yp = r * mp.cos(u), r * mp.sin(u)
    pos = [
        xp * mp.cos(Om) - yp * mp.cos(i) * mp.sin(Om),
        xp * mp.sin(Om) + yp * mp.cos(i) * mp.cos(Om),
        yp * mp.sin(i),
    ]
    tc = mp.mpf((week - int(nav.toc_week[k])) * WEEK) + mp.mpf(tow) - mp.mpf(float(nav.toc[k]))
    rel = -2 * mp.sqrt(mp.mpf(MU)) / mp.mpf(299792458) ** 2 * f["e"] * f["sqrt_a"] * mp.sin(E)
    clock = f["af0"] + f["af1"] * tc + f["af2"] * tc**2 + rel
    return np.array([float(c) for c in pos]), float(clock)


def test_every_record_matches_the_icd_to_a_micrometre(nav):
    ks = np.arange(len(nav))
    for i, offset in enumerate((-5400.0, 0.0, 3600.0)):
        tow = nav["toe"] + offset
        st_ = satellite_state(nav, ks, nav["week"].astype(np.int64), tow)
        for k in ks[i::3]:  # each record once, at one of the three offsets
            pos, clock = icd_position_and_clock(nav, int(k), int(nav["week"][k]), float(tow[k]))
            assert np.max(np.abs(st_.position[k] - pos)) < 1e-6, k
            assert abs(st_.clock[k] - clock) < 1e-15, k  # 1e-15 s = 0.3 µm


def test_relativity_constant_is_the_icds():
    assert pytest.approx(-4.442807633e-10, rel=1e-9) == F_REL


def test_kepler_to_round_off_for_every_eccentricity_in_the_file(nav):
    e = np.unique(nav["e"])
    M = np.linspace(-np.pi, 3 * np.pi, 41)
    E = kepler(M[:, None], e[None, :])
    for j in range(0, e.size, 4):
        for i in range(0, M.size, 5):
            ref = mp.findroot(lambda x: x - e[j] * mp.sin(x) - M[i], M[i])  # noqa: B023
            assert abs(E[i, j] - float(ref)) <= 4 * np.spacing(max(1.0, abs(E[i, j])))
    resid = E - e * np.sin(E) - M[:, None]
    assert np.max(np.abs(resid)) <= 4 * np.spacing(3 * np.pi)


@given(st.floats(0.0, 0.95), st.floats(-10.0, 10.0))
def test_kepler_converges_for_any_elliptic_orbit(e, M):
    E = kepler(np.array(M), np.array(e))
    assert abs(E - e * np.sin(E) - M) <= 8 * np.spacing(max(1.0, abs(M)))


def test_kepler_nan_in_nan_out():
    assert np.isnan(kepler(np.array([np.nan, 1.0]), np.array([0.01, np.nan]))).all()


def test_velocity_and_clock_rate_are_the_derivatives(nav):
    ks = np.arange(0, len(nav), 7)
    w, t = nav["week"][ks].astype(np.int64), nav["toe"][ks] + 1234.5
    h = 0.5
    a, b = satellite_state(nav, ks, w, t - h), satellite_state(nav, ks, w, t + h)
    s = satellite_state(nav, ks, w, t)
    # central difference: error ~ h²/6 · jerk (~1e-4 m/s³ at GPS orbits) -> 1e-5 m/s
    np.testing.assert_allclose(s.velocity, (b.position - a.position) / (2 * h), atol=1e-5)
    np.testing.assert_allclose(s.clock_rate, (b.clock - a.clock) / (2 * h), atol=1e-17)
    speed = np.linalg.norm(s.velocity + np.cross([0, 0, OMEGA_E], s.position), axis=-1)
    assert np.all((speed > 3.8e3) & (speed < 3.95e3))  # inertial speed of a GPS orbit, m/s


def test_week_crossover_gives_the_same_satellite(nav):
    k = np.array([0, 5])
    w = nav["week"][k].astype(np.int64)
    a = satellite_state(nav, k, w + 1, nav["toe"][k] - WEEK + 100.0)
    b = satellite_state(nav, k, w, nav["toe"][k] + 100.0)
    np.testing.assert_allclose(a.position, b.position, rtol=0, atol=1e-6)


def test_selection_nearest_healthy_within_age(nav):
    cand = np.flatnonzero(nav.prn == 3)
    toes = nav["toe"][cand]
    assert list(toes[:2]) == [518400.0, 525600.0]  # G03: 00:00 and 02:00
    t = [
        518400.0 + 10.0,
        518400.0 + 3599.0,
        518400.0 + 3600.0,
        518400.0 - 7200.0,
        518400.0 - 7201.0,
    ]
    idx = select(nav, [3], [1316] * 5, t)[:, 0]
    assert list(idx[:3]) == [cand[0], cand[0], cand[1]]  # nearest; a tie takes the later toe
    assert idx[3] == cand[0] and idx[4] == -1  # 2 h old is the limit
    assert (select(nav, [33], [1316], [518400.0]) == -1).all()  # no such PRN
    assert (select(nav, [3], [1316], [518400.0 + 3600.0], max_age=1000.0) == -1).all()


def test_selection_skips_unhealthy_records(nav):
    from posekit.gnss import Ephemerides

    data = {k: v.copy() for k, v in nav.data.items()}
    data["health"][nav.prn == 3] = 1.0
    sick = Ephemerides(nav.prn, nav.toc_week, nav.toc, data, nav.ion)
    assert (select(sick, [3], [1316], [518400.0]) == -1).all()
    st_ = satellite_state(sick, np.array([-1]), np.array([1316]), np.array([518400.0]))
    assert np.isnan(st_.position).all() and np.isnan(st_.clock).all()


def test_selection_uses_each_records_fit_interval(nav):
    """RINEX "fit interval" (hours; 0 or absent: 4 h, IS-GPS-200): valid within half of it."""
    from posekit.gnss import Ephemerides
    from posekit.gnss.ephemeris import fit_half_width

    assert np.isnan(nav["fit_interval"]).all()  # 0759 gives none: 2 h, as before
    np.testing.assert_array_equal(fit_half_width(nav), 7200.0)
    cand = np.flatnonzero(nav.prn == 3)
    last = cand[np.argmax(nav["week"][cand] * 604800.0 + nav["toe"][cand])]
    t = nav["toe"][last] + np.array([7200.0, 7201.0, 10800.0, 10801.0])
    w = [int(nav["week"][last])] * 4
    assert list(select(nav, [3], w, t)[:, 0]) == [last, -1, -1, -1]
    # 1 h is the fit interval *flag* some writers put in this field (GPS fits are >= 4 h)
    four = [True, False, False, False]
    for hours, valid in ((6.0, [True, True, True, False]), (0.0, four), (1.0, four), (3.9, four)):
        data = {k: v.copy() for k, v in nav.data.items()}
        data["fit_interval"][last] = hours
        six = Ephemerides(nav.prn, nav.toc_week, nav.toc, data, nav.ion)
        assert list(select(six, [3], w, t)[:, 0] == last) == valid
        assert (select(six, [3], w, t, max_age=7200.0)[:, 0] == [last, -1, -1, -1]).all()
    # the nearest record past its fit interval gives way to a valid neighbour: of G03's first
    # two records (2 h apart) the first fits 14 h, the second 4 h; 2 h 20 min after the second
    # toe it is the nearer one, but only the first is valid then
    first, second = cand[np.argsort(nav["week"][cand] * 604800.0 + nav["toe"][cand])[:2]]
    pair = np.array([first, second])
    data = {k: v[pair].copy() for k, v in nav.data.items()}
    data["fit_interval"][:] = [14.0, 4.0]
    mixed = Ephemerides(nav.prn[pair], nav.toc_week[pair], nav.toc[pair], data, nav.ion)
    assert nav["toe"][second] - nav["toe"][first] == 7200.0
    at = nav["toe"][second] + 8400.0
    assert select(mixed, [3], [int(nav["week"][second])], [at])[0, 0] == 0  # the first
    data["fit_interval"][:] = [4.0, 4.0]
    assert select(mixed, [3], [int(nav["week"][second])], [at])[0, 0] == -1  # neither
    data = {k: v for k, v in nav.data.items() if k != "fit_interval"}
    bare = Ephemerides(nav.prn, nav.toc_week, nav.toc, data, nav.ion)
    np.testing.assert_array_equal(fit_half_width(bare), 7200.0)
