"""Review 17: GNSS positioning at the edges of its inputs (weights of any spread, RAIM ties).

Weights: a weighted least-squares fix does not change when all weights are scaled by one
factor, and tiny relative weights mean "almost ignore", not "singular". Before session 17 a
weight spread beyond ~1e8..1e24 (one satellite at 1, the others at 1e-17) made the normal
equations look singular ("degenerate_geometry" for a fine geometry). The reference of a
spread ε → 0 is the equality-constrained fix (heavy satellites fitted exactly, the light ones
in least squares), solved here by its own KKT system.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fast_helpers import compiled_on, on_path
from gnss_helpers import DATA, REFERENCE, rinex3_obs
from posekit.errors import InputError
from posekit.gnss import read_nav, read_obs, solve_position, spp
from posekit.gnss.simulate import simulate

compiled = compiled_on()

X_TRUE = np.array([4.0e6, 1.0e6, 4.8e6])
PATHS = ("numpy", "compiled")
TOL = 1e-6  # m: Gauss-Newton's step tolerance here, 100x the round-off floor (~1e-8)
KW = {"tol": TOL, "max_iter": 50}  # (quadratic convergence: the error is far below TOL)


def _sky(rng: np.random.Generator, m: int) -> tuple[np.ndarray, np.ndarray]:
    """``m`` satellites 22,000 km away above ~12° at X_TRUE, and noisy pseudoranges."""
    up = X_TRUE / np.linalg.norm(X_TRUE)
    sats = []
    while len(sats) < m:
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        if u @ up > 0.2:
            sats.append(X_TRUE + 2.2e7 * u)
    S = np.array(sats)
    rho = np.linalg.norm(S - X_TRUE, axis=1) + 100.0 + rng.normal(0.0, 3.0, m)
    return S, rho


def _constrained(S: np.ndarray, rho: np.ndarray, heavy: np.ndarray) -> np.ndarray:
    """The limit ε → 0 of weights (1 heavy, ε light): min Σ_light r² s.t. r_heavy = 0."""
    y = np.r_[X_TRUE + 50.0, 0.0]
    for _ in range(50):
        d = S - y[:3]
        r = np.linalg.norm(d, axis=1)
        H = np.c_[-d / r[:, None], np.ones(len(S))]
        res = rho - r - y[3]
        Hh, Hl = H[heavy], H[~heavy]
        k = Hh.shape[0]
        K = np.block([[Hl.T @ Hl, Hh.T], [Hh, np.zeros((k, k))]])
        step = np.linalg.solve(K, np.r_[Hl.T @ res[~heavy], res[heavy]])[:4]
        y = y + step
        if np.linalg.norm(step) < 1e-9:
            break
    return y


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("scale", [1e-300, 1e-100, 1e100, 1e300])
def test_scaling_all_weights_gives_the_same_fix(path, scale):
    rng = np.random.default_rng(17)
    S, rho = _sky(rng, 8)
    w = rng.uniform(0.1, 1.0, 8)  # 1/σ² of σ in 1..3 m
    ref = on_path(path, solve_position, S, rho, weights=w, **KW)
    got = on_path(path, solve_position, S, rho, weights=w * scale, **KW)
    assert ref.success and got.success
    np.testing.assert_allclose(got.position, ref.position, rtol=0, atol=1e-5)
    np.testing.assert_allclose(got.clock_bias, ref.clock_bias, rtol=0, atol=1e-5)


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("eps", [1e-17, 1e-30, 1e-100, 1e-300])
@pytest.mark.parametrize("heavy_count", [1, 2, 3])
def test_light_satellites_are_almost_ignored_not_singular(path, eps, heavy_count):
    """1-3 satellites at weight 1, the other 4-6 at ε: the constrained fix (to 1e-5 m), not
    "degenerate_geometry" (before: degenerate for every ε here)."""
    rng = np.random.default_rng(heavy_count)
    for trial in range(4):
        m = 7 + trial % 2
        S, rho = _sky(rng, m)
        heavy = np.zeros(m, bool)
        heavy[rng.choice(m, heavy_count, replace=False)] = True
        ref = _constrained(S, rho, heavy)
        fix = on_path(path, solve_position, S, rho, weights=np.where(heavy, 1.0, eps), **KW)
        assert fix.success, fix.reason
        np.testing.assert_allclose(fix.position, ref[:3], rtol=0, atol=1e-5)
        np.testing.assert_allclose(fix.clock_bias, ref[3], rtol=0, atol=1e-5)
        # the DOP is the geometry's (unweighted): the same as with unit weights
        unit = on_path(path, solve_position, S, rho, **KW)
        np.testing.assert_allclose(fix.dop.gdop, unit.dop.gdop, rtol=1e-6)


def _mp_fix(S, rho, w, start):
    """The weighted least-squares fix by Gauss-Newton in 60-digit arithmetic (mpmath)."""
    import mpmath as mp

    with mp.workdps(60):
        y = [mp.mpf(float(v)) for v in start]
        for _ in range(30):
            N, b = mp.matrix(4, 4), mp.matrix(4, 1)
            for i in range(len(rho)):
                d = [mp.mpf(float(S[i, k])) - y[k] for k in range(3)]
                r = mp.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
                h = [-d[0] / r, -d[1] / r, -d[2] / r, mp.mpf(1)]
                res, wi = mp.mpf(float(rho[i])) - r - y[3], mp.mpf(float(w[i]))
                for a in range(4):
                    b[a] += wi * h[a] * res
                    for c in range(4):
                        N[a, c] += wi * h[a] * h[c]
            dx = mp.lu_solve(N, b)
            y = [y[k] + dx[k] for k in range(4)]
            if mp.norm(dx) < mp.mpf("1e-30"):
                break
        return np.array([float(v) for v in y])


@pytest.mark.parametrize("path", PATHS)
def test_weights_spread_over_25_decades_match_60_digit_arithmetic(path):
    """Log-uniform weights in [1e-25, 1] (measured: within 2e-8 m on both paths)."""
    rng = np.random.default_rng(9)
    for _ in range(6):
        m = int(rng.integers(6, 10))
        S, rho = _sky(rng, m)
        w = 10.0 ** rng.uniform(-25.0, 0.0, m)
        fix = on_path(path, solve_position, S, rho, weights=w, **KW)
        assert fix.success, fix.reason
        ref = _mp_fix(S, rho, w, np.r_[fix.position, fix.clock_bias])
        np.testing.assert_allclose(fix.position, ref[:3], rtol=0, atol=1e-6)


@pytest.mark.parametrize("path", PATHS)
def test_four_or_more_heavy_satellites_decide_alone(path):
    """4-7 satellites at 1, the rest (1-3) at 1e-17 or 1e-300: the heavy ones' own fix."""
    rng = np.random.default_rng(4)
    for trial in range(6):
        m = 7 + trial % 3
        S, rho = _sky(rng, m)
        heavy = np.zeros(m, bool)
        heavy[rng.choice(m, 4 + trial % 4, replace=False)] = True
        alone = on_path(path, solve_position, S[heavy], rho[heavy], **KW)
        for eps in (1e-17, 1e-300):
            w = np.where(heavy, 1.0, eps)
            fix = on_path(path, solve_position, S, rho, weights=w, **KW)
            assert fix.success, fix.reason
            np.testing.assert_allclose(fix.position, alone.position, rtol=0, atol=1e-5)


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("eps", [1e-12, 1e-17, 1e-300])
def test_one_tiny_weight_is_that_satellite_dropped(path, eps):
    rng = np.random.default_rng(3)
    S, rho = _sky(rng, 7)
    w = np.r_[np.ones(6), eps]
    fix = on_path(path, solve_position, S, rho, weights=w, **KW)
    dropped = on_path(path, solve_position, S[:6], rho[:6], **KW)
    assert fix.success
    np.testing.assert_allclose(fix.position, dropped.position, rtol=0, atol=1e-5)


def test_weight_ratios_past_float_range_still_count():
    """1e300 beside 1e-300: the ratio 1e-600 underflows when the weights are normalised; the
    light satellites are still used (1e-308), not dropped into "too_few_satellites"."""
    rng = np.random.default_rng(5)
    S, rho = _sky(rng, 7)
    heavy = np.r_[True, np.zeros(6, bool)]
    fix = solve_position(S, rho, weights=np.where(heavy, 1e300, 1e-300), **KW)
    assert fix.success, fix.reason
    np.testing.assert_allclose(fix.position, _constrained(S, rho, heavy)[:3], rtol=0, atol=1e-5)


def test_batch_of_stiff_and_plain_epochs_matches_one_by_one():
    """The QR redo runs on the refused epochs only; the others keep the fast path's bits."""
    rng = np.random.default_rng(11)
    S = np.empty((6, 8, 3))
    rho = np.empty((6, 8))
    for k in range(6):
        S[k], rho[k] = _sky(rng, 8)
    w = np.ones((6, 8))
    w[::2, 1:] = 1e-20
    batch = solve_position(S, rho, weights=w, **KW)
    assert batch.success.all()
    for k in range(6):
        one = solve_position(S[k], rho[k], weights=w[k], **KW)
        np.testing.assert_allclose(batch.position[k], one.position, rtol=0, atol=1e-6)


def test_degenerate_geometry_stays_degenerate_whatever_the_weights():
    """Five satellites on one cone about the receiver (flat geometry): the QR redo must not
    turn a rank-deficient geometry into a fix."""
    up = X_TRUE / np.linalg.norm(X_TRUE)
    e = np.cross([0.0, 0.0, 1.0], up)
    e /= np.linalg.norm(e)
    n = np.cross(up, e)
    az = np.linspace(0.0, 2 * np.pi, 5, endpoint=False)
    u = 0.6 * up + 0.8 * (np.cos(az)[:, None] * e + np.sin(az)[:, None] * n)
    S = X_TRUE + 2.2e7 * u
    rho = np.linalg.norm(S - X_TRUE, axis=1) + 10.0
    for w in (np.ones(5), np.r_[1.0, np.full(4, 1e-20)]):
        fix = solve_position(S, rho, weights=w)
        assert fix.reason == "degenerate_geometry"


def test_stiff_constant_is_shared_by_both_paths():
    from posekit.gnss import wls
    from posekit.ops import _gnss

    assert wls.STIFF is _gnss.STIFF  # one constant: the compiled step reads ops._gnss.STIFF


# --- RAIM: which exclusion is the blunder (session 17) ------------------------------------

NAV_FILE = DATA / "07590920.05n"
MASK = np.deg2rad(12.0)


@pytest.fixture(scope="module")
def nav17():
    return read_nav(NAV_FILE)


def _epoch(nav, tow, bias, offsets):
    """One simulated epoch at the 0759 station: the satellites of ``offsets`` (id -> metres of
    noise and blunder added to the noise-free C1), the others removed."""
    one = simulate(nav, REFERENCE, 1316, [tow], clock_bias=[bias], elevation_mask=MASK)
    C1 = one.data["C1"].copy()
    for j, sat in enumerate(one.satellites):
        C1[0, j] = C1[0, j] + offsets[sat] if sat in offsets else np.nan
    return dataclasses.replace(one, data={"C1": C1})


# two 6-satellite epochs of 1 m noise and a ~100 m blunder where the old rule (χ²/dof within 1
# and fixes > 3 (σ_j + σ_k) apart) excluded a good satellite: 178 m and 113 m off, "success"
WRONGLY_EXCLUDED = [
    (522528.75172290363, 13829.883169687559,
     dict(G04=-116.735, G07=-0.273, G11=0.564, G20=0.554, G24=-0.395, G28=0.411)),
    (525246.2790619668, 21787.69923293082,
     dict(G04=0.419, G07=-0.71, G11=0.108, G20=1.383, G24=-1.372, G28=-97.493)),
]  # fmt: skip


@pytest.mark.parametrize("tow, bias, offsets", WRONGLY_EXCLUDED)
def test_raim_refuses_where_a_good_satellite_is_as_likely_the_blunder(nav17, tow, bias, offsets):
    fix = spp(_epoch(nav17, tow, bias, offsets), nav17, raim=True)
    assert fix.reason[0] == "residual_test" and not fix.excluded.any()
    assert np.isnan(fix.position).all()


def test_raim_posterior_of_a_misidentification():
    """Two passing exclusions Δχ² apart: P(the other) = e^(−Δχ²/2) / (1 + e^(−Δχ²/2)); counted
    only when their fixes lie more than σ_j + σ_k apart; 0 where nothing passed."""
    from posekit.gnss._raim import _RISK, _misidentified

    inf = np.inf
    chi = np.array([[1.0, 1.3, inf], [1.0, 1.5, inf], [1.0, 1.0, 9.0], [inf, inf, inf]])
    dof = np.ones_like(chi)
    at = np.zeros(chi.shape + (3,))
    at[:, 1, 0] = 100.0  # the second candidate 100 m away
    at[2, 1, 0] = 5.0  # ... but 5 m in row 2: within σ_j + σ_k = 10 m
    sigma = np.full(chi.shape, 5.0)
    p = _misidentified(chi, chi / dof, at, sigma)
    e = np.exp(-0.15), np.exp(-0.25)
    np.testing.assert_allclose(p[:2], [e[0] / (1 + e[0]), e[1] / (1 + e[1])], rtol=1e-12)
    assert p[2] == 0.0 and p[3] == 0.0
    assert p[0] > _RISK > p[1]  # Δχ² 0.3: unidentified; 0.5: identified


def _simulated(nav, epochs, seed):
    """``epochs`` seeded epochs at 0759: 6-8 satellites above 12°, noise 1, 2, 3 or 5 m, one
    blunder of 10-200 m (either sign) on one of them."""
    rng = np.random.default_rng(seed)
    tow = 518400.0 + rng.uniform(0, 3 * 3600, epochs)
    obs = simulate(nav, REFERENCE, 1316, tow, clock_bias=rng.uniform(0, 3e4, epochs),
                   elevation_mask=MASK)  # fmt: skip
    C1 = obs.data["C1"].copy()
    m, sig = rng.choice((6, 7, 8), epochs), rng.choice((1.0, 2.0, 3.0, 5.0), epochs)
    blunder = rng.uniform(10, 200, epochs) * rng.choice([-1, 1], epochs)
    bad = np.full(epochs, -1)
    for t in range(epochs):
        seen = np.flatnonzero(np.isfinite(C1[t]))
        keep = rng.choice(seen, min(m[t], seen.size), replace=False)
        C1[t, np.setdiff1d(seen, keep)] = np.nan
        C1[t, keep] += rng.normal(0, sig[t], keep.size)
        bad[t] = rng.choice(keep)
        C1[t, bad[t]] += blunder[t]
    return dataclasses.replace(obs, data={"C1": C1}), bad


def test_raim_rates_on_simulated_blunders(nav17):
    """1000 seeded epochs (the session-17 study in small; docs/gnss.md has the 18,000).
    Measured: the blunder excluded in 817 (the old rule: 810), a good satellite in 29 (28),
    51 epochs refused (59); bounded with a few epochs of margin."""
    obs, bad = _simulated(nav17, 1000, 7)
    fix = spp(obs, nav17, raim=True)
    t = np.arange(bad.size)
    right = fix.success & fix.excluded[t, bad]
    wrong = fix.success & fix.excluded.any(-1) & ~fix.excluded[t, bad]
    assert right.sum() >= 814 and wrong.sum() <= 32 and (~fix.success).sum() <= 55


# --- RINEX: a satellite listed twice in one epoch ----------------------------------------


def _with_duplicate(tmp_path, version, change):
    """The first epoch of 0759 with G03's record repeated (``change``: its C1 300 m off)."""
    if version == 2:
        lines = (DATA / "07590920.05o").read_text().splitlines()
        h = next(i for i, line in enumerate(lines) if "END OF HEADER" in line)
        epoch, records = lines[h + 1], lines[h + 2 : h + 10]
        assert epoch[30:32] == " 8" and epoch[32:35] == "G 3"
        copy = records[0].replace("24767686.375", "24767986.375") if change else records[0]
        text = [*lines[: h + 1], epoch[:29] + "  9" + epoch[32:] + "G03", *records, copy]
    else:
        lines = rinex3_obs(read_obs(DATA / "07590920.05o"), 1).splitlines()
        at = next(i for i, line in enumerate(lines) if line.startswith("G03"))
        copy = lines[at].replace("24767686.375", "24767986.375") if change else lines[at]
        lines[at - 1] = lines[at - 1][:32] + f"{int(lines[at - 1][32:35]) + 1:3d}"
        text = [*lines, copy]
    path = tmp_path / f"dup{version}.obs"
    path.write_text("\n".join(text) + "\n")
    return path


@pytest.mark.parametrize("version", [2, 3])
def test_a_satellite_twice_with_other_values_is_refused(tmp_path, version):
    """Before: the later record replaced the earlier one silently (C1 300 m off)."""
    with pytest.raises(InputError, match="G03 is listed again with other observations"):
        read_obs(_with_duplicate(tmp_path, version, True))


@pytest.mark.parametrize("version", [2, 3])
def test_a_satellite_repeated_verbatim_is_read_once(tmp_path, version):
    obs = read_obs(_with_duplicate(tmp_path, version, False))
    j = obs.satellites.index("G03")
    assert obs.data["C1" if version == 2 else "C1C"][0, j] == 24767686.375
    assert obs.satellites.count("G03") == 1


@pytest.mark.parametrize("raim", [False, True])
def test_epochs_without_gps_satellites_fail_by_name(nav17, raim):
    """A file with no GPS satellite (a Galileo-only RINEX 3 file keeps none): every epoch is
    "too_few_satellites"; with raim=True it raised numpy's 'attempt to get argmin of an empty
    sequence'."""
    obs = read_obs(DATA / "07590920.05o")
    none = dataclasses.replace(
        obs, satellites=(), prn=obs.prn[:0], data={k: v[:, :0] for k, v in obs.data.items()}
    )
    fix = spp(none, nav17, raim=raim)
    assert (fix.reason == "too_few_satellites").all() and fix.used.shape == (len(obs), 0)
