"""The compiled GNSS path (posekit[fast], numba: posekit._fast._gnss) against the numpy path.

Same verdicts exactly (success, reason, satellites used and excluded by RAIM), and fixes within
FLOOR = 5e-8 m of each other: the fixes are defined only to the round-off floor of the
pseudorange arithmetic (ulp(2e7 m) = 3.7e-9 m per range, and a 1-ulp nudge moves a 0759 fix
by 1.1e-8 m: tests/gnss/test_spp_regression.py), and the compiled loops call libm's sin, cos,
atan2 where numpy calls its own, and sum the normal equations in another order (measured:
1.6e-8 m at most here). A tolerance of 1e-9 m would sit under one ulp of the ranges. The
plain-float formulas of posekit.ops._gnss are also checked as Python against numpy, without
numba; and a 120-epoch job in a fresh process does not load numba (the CLI's 1 s budget).

numba is installed by ``make test`` (requirements/test.txt): these tests run, never skip.
"""

from __future__ import annotations

import math
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from fast_helpers import both, compiled_kernels
from gnss_helpers import CASES, NAV, OBS, REFERENCE, _run
from posekit.gnss import Ephemerides, error_summary, solve_position, spp
from posekit.gnss import _lsq4 as lsq4
from posekit.gnss.corrections import klobuchar_delay, saastamoinen_delay, sagnac_rotate
from posekit.gnss.ephemeris import STATE_FIELDS, gather_fields, kepler
from posekit.gnss.positioning import _satellites_np
from posekit.gnss.simulate import simulate
from posekit.ops import _gnss as f

FLOOR = 5e-8  # m, see the module docstring
EXACT = ("success", "reason", "used", "excluded")
METRES = ("position", "clock_bias", "residuals", "iono_delay", "tropo_delay")


compiled = compiled_kernels("gnss_satellites", "gnss_wls_step")


def assert_same_fixes(ref, got):
    for key in EXACT:
        np.testing.assert_array_equal(getattr(got, key), getattr(ref, key), err_msg=key)
    for key in METRES:  # delays also relative: 1/sin(el) amplifies at the horizon
        a, b = getattr(ref, key), getattr(got, key)
        rtol = 1e-10 if key.endswith("delay") else 0.0
        np.testing.assert_allclose(b, a, rtol=rtol, atol=FLOOR, err_msg=key)
    np.testing.assert_allclose(got.azimuth, ref.azimuth, rtol=0, atol=1e-12)
    np.testing.assert_allclose(got.elevation, ref.elevation, rtol=0, atol=1e-12)
    for k, v in vars(ref.dop).items():
        np.testing.assert_allclose(getattr(got.dop, k), v, rtol=1e-9, atol=1e-12, err_msg=k)


@pytest.mark.parametrize("case", CASES)
def test_compiled_equals_numpy_on_0759_and_synthetic(case, obs, nav):
    """The six 0759 configurations (blunder with and without RAIM among them) and 300
    synthetic epochs x 10 satellites, noise-free and with noise, blunders and RAIM."""
    ref, got = both(_run, case, obs, nav)
    assert_same_fixes(ref, got)


def test_accuracy_on_0759_is_unchanged_on_both_paths(obs, nav):
    ref, got = both(spp, obs, nav)
    for r in (ref, got):
        s = error_summary(r, REFERENCE)
        got3 = (round(s.median_3d, 3), round(s.p95_3d, 3), round(s.max_3d, 3))
        assert got3 == (0.696, 2.718, 3.22)


def _epochs(obs, rows, **data):
    rows = np.asarray(rows)
    new = {k: v[rows].copy() for k, v in obs.data.items()}
    new.update(data)
    return replace(obs, week=obs.week[rows], tow=obs.tow[rows], flags=obs.flags[rows], data=new)


def test_three_satellites_nan_observations_and_no_ephemeris(obs, nav):
    c1 = obs.data["C1"].copy()
    first = np.flatnonzero(np.isfinite(c1[0]))
    c1[0, first[3:]] = np.nan  # three satellites left
    c1[1, first[0]] = np.nan  # one lost, still a fix
    c1[2, :] = np.nan  # nothing
    c1[3, first[1]] = np.inf  # not finite
    odd = _epochs(obs, [0, 1, 2, 3, 4], C1=c1[:5])
    ref, got = both(spp, odd, nav)
    assert_same_fixes(ref, got)
    assert list(got.reason) == ["too_few_satellites", "", "too_few_satellites", "", ""]
    later = Ephemerides(nav.prn, nav.toc_week + 1, nav.toc, {**nav.data, "week": nav["week"] + 1},
                        nav.ion)  # fmt: skip
    ref, got = both(spp, obs, later)
    assert_same_fixes(ref, got)
    assert set(got.reason) == {"no_ephemeris"} and np.isnan(got.position).all()


def _shifted(nav: Ephemerides, seconds: float) -> Ephemerides:
    """``nav`` with every toe and toc ``seconds`` later (continuous weeks): other orbits, but
    the same ones for simulate and spp."""
    toe = nav["week"] * 604800.0 + nav["toe"] + seconds
    toc = nav.toc_week * 604800.0 + nav.toc + seconds
    data = {**nav.data, "week": np.floor(toe / 604800.0), "toe": np.mod(toe, 604800.0)}
    return Ephemerides(nav.prn, np.floor(toc / 604800.0).astype(np.int64),
                       np.mod(toc, 604800.0), data, nav.ion)  # fmt: skip


def test_half_week_crossover(nav):
    """Epochs across the end of GPS week 1316, with ephemerides from both weeks: transmit
    times fall in the previous week (tow < 0.07 s) and ``t − toe`` crosses the week."""
    moved = _shifted(nav, 79200.0)  # the 00:00-02:00 records now at 22:00-24:00 and beyond
    secs = np.concatenate(
        [np.arange(-1800.0, 0.0, 30.0), [0.01, 0.05, 0.1], np.arange(30.0, 1800.0, 30.0)]
    )
    t = 1317 * 604800.0 + secs
    week = np.floor(t / 604800.0).astype(np.int64)
    sim = simulate(moved, REFERENCE, week, t - week * 604800.0, elevation_mask=np.deg2rad(10))
    ref, got = both(spp, sim, moved)
    assert_same_fixes(ref, got)
    assert got.success.all()
    np.testing.assert_allclose(got.position, np.broadcast_to(REFERENCE, got.position.shape),
                               rtol=0, atol=2e-4)  # fmt: skip


def test_solve_position_compiled_equals_numpy():
    """The public solver (Bancroft, WLS steps, DOP compiled): random geometry, 4 to 9
    satellites, with weights 0, NaN ranges, a coplanar (degenerate) and an exact-4 epoch."""
    rng = np.random.default_rng(7)
    n, m = 600, 9
    x = rng.normal(size=(n, 3)) * 1e3 + REFERENCE
    u = rng.normal(size=(n, m, 3))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    S = 2.6e7 * u
    rho = np.linalg.norm(S - x[:, None], axis=-1) + rng.normal(size=(n, m)) * 3.0 + 1e4
    W = (rng.random((n, m)) > 0.2).astype(float) * rng.uniform(0.5, 2.0, (n, m))
    W[0, 4:] = 0.0  # exactly four
    rho[1, 2] = np.nan  # a NaN range in a used satellite
    S[2, :, 2] = 0.0  # all satellites in the equatorial plane through the centre
    ref, got = both(solve_position, S, rho, weights=W)
    np.testing.assert_array_equal(got.reason, ref.reason)
    np.testing.assert_array_equal(got.iterations, ref.iterations)
    np.testing.assert_allclose(got.position, ref.position, rtol=0, atol=FLOOR)
    np.testing.assert_allclose(got.clock_bias, ref.clock_bias, rtol=0, atol=FLOOR)
    for k, v in vars(ref.dop).items():
        np.testing.assert_allclose(getattr(got.dop, k), v, rtol=1e-9, atol=1e-12, err_msg=k)
    assert (ref.reason == "").sum() > n // 2 and len(set(ref.reason)) >= 3


# --- the plain-float formulas as Python (no numba), against the numpy reference -------------


def test_satellite_formula_equals_the_numpy_path(nav):
    k = np.arange(len(nav))
    w = nav["week"][k].astype(np.int64)
    tow = nav["toe"][k] + np.linspace(-7000.0, 7000.0, k.size)
    P = np.linspace(2.0e7, 2.5e7, k.size)
    P[3] = np.nan
    state, rho = _satellites_np(nav, k[:, None], w[:, None], tow[:, None], P[:, None], True)
    fields = gather_fields(nav, k, STATE_FIELDS)
    for i in k:
        x, y, z, r = f.satellite1(tuple(float(v[i]) for v in fields[:-1]), float(w[i]),
                                  float(tow[i]), float(P[i]), True)  # fmt: skip
        assert np.allclose([x, y, z], state.position[i, 0], rtol=0, atol=1e-7)
        assert r == pytest.approx(rho[i, 0], abs=1e-7) or (math.isnan(r) and np.isnan(rho[i, 0]))


def test_kepler_and_clock_formulas(nav):
    rng = np.random.default_rng(1)
    M = rng.uniform(-10, 10, 200)
    e = rng.uniform(0, 0.9, 200)
    E = kepler(M, e)
    for i in range(M.size):
        assert abs(f.kepler1(M[i], e[i]) - E[i]) <= 4 * np.spacing(abs(E[i]) + 1.0)
    assert math.isnan(f.kepler1(math.nan, 0.01))
    for d in (-302401.0, 302399.5, 604800.0, -1e6, 0.0):
        assert f.wrap_half_week1(d) == d - 604800.0 * np.round(d / 604800.0)
    assert [f.nan_to_num1(v) for v in (math.nan, math.inf, -math.inf, 2.0)] == list(
        np.nan_to_num([math.nan, math.inf, -math.inf, 2.0])
    )


def test_atmosphere_and_sagnac_formulas(nav):
    rng = np.random.default_rng(2)
    lat, lon = rng.uniform(-1.5, 1.5, 300), rng.uniform(-3.1, 3.1, 300)
    az, el = rng.uniform(0, 2 * np.pi, 300), rng.uniform(-0.1, 1.57, 300)
    h, tow = rng.uniform(-200.0, 1.2e4, 300), rng.uniform(0, 604800, 300)
    llh = np.stack([lat, lon, h], -1)
    iono = klobuchar_delay(nav.ion, tow, llh, np.stack([az, el], -1))
    with np.errstate(invalid="ignore"):
        tropo = saastamoinen_delay(llh, el, humidity=0.7)
    for i in range(300):
        pi = math.pi
        got = f.klobuchar1(*map(float, nav.ion), tow[i], lat[i] / pi, lon[i] / pi,
                           math.cos(az[i]), math.sin(az[i]), el[i] / pi)  # fmt: skip
        assert got == pytest.approx(iono[i], rel=1e-12) or math.isnan(got) == np.isnan(iono[i])
        z = f.saastamoinen_zenith(lat[i], h[i], 0.7)
        t = f.saastamoinen1(z, el[i], math.sin(el[i]))
        assert (math.isnan(t) and np.isnan(tropo[i])) or t == pytest.approx(tropo[i], rel=1e-12)
    s = rng.normal(size=(50, 3)) * 2e7
    tau = rng.uniform(0.06, 0.09, 50)
    rot = sagnac_rotate(s, tau)
    for i in range(50):
        assert f.sagnac1(s[i, 0], s[i, 1], tau[i]) == (rot[i, 0], rot[i, 1])


def test_normal_equation_formulas_equal_lsq4():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(200, 8, 4)) * [1.0, 1.0, 1.0, 3.0]
    A[0, :, 3] = A[0, :, 2]  # singular
    fac = lsq4.factor(A.copy())
    y = rng.normal(size=(200, 4))
    x, Q = lsq4.solve(fac, y), lsq4.inverse(fac)
    for i in range(200):
        N = fac.N[i] if not fac.singular[i] else np.swapaxes(A[i], 0, 1) @ A[i]
        n = tuple(float(N[r, c]) for r, c in ((0, 0), (1, 0), (2, 0), (3, 0), (1, 1), (2, 1),
                                               (3, 1), (2, 2), (3, 2), (3, 3)))  # fmt: skip
        *xi, singular = f.ldl_solve4(n, tuple(y[i]), f.SCREEN)
        assert singular == fac.singular[i]
        np.testing.assert_allclose(xi, x[i], rtol=1e-12, atol=1e-12)
        q, sing = f.inverse4(n, 1e10)
        assert sing == fac.singular[i]
        full = np.array(q)[[0, 1, 2, 3, 1, 4, 5, 6, 2, 5, 7, 8, 3, 6, 8, 9]].reshape(4, 4)
        np.testing.assert_allclose(full, Q[i], rtol=1e-12, atol=1e-15)


def test_small_jobs_stay_on_numpy_in_a_fresh_process():
    """120 epochs (the 0759 files, what ``posekit gnss`` runs) never load numba: 1-2 s."""
    code = (
        "import sys; from posekit.gnss import spp, read_obs, read_nav;"
        f"r = spp(read_obs({str(OBS)!r}), read_nav({str(NAV)!r}));"
        "print(int(r.success.sum()), 'numba' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["120", "False"]
