"""GNSS positioning on a simulated GPS-like constellation (24 satellites, 6 planes, 55°)."""

from __future__ import annotations

import numpy as np
import pytest

from posekit.geodesy import (
    aer_from_enu,
    ecef_from_geodetic,
    enu_from_aer,
    enu_from_ecef,
    geodetic_from_ecef,
)
from posekit.gnss import solve_position

ORBIT_RADIUS = 26_560e3  # GPS semi-major axis: ~20,200 km altitude
RNG = np.random.default_rng(20)


def constellation(phase: np.ndarray) -> np.ndarray:
    """Satellite ECEF ``(n, 24, 3)``: 6 planes × 4, inclination 55°, phase per epoch (rad)."""
    raan = np.repeat(np.radians(np.arange(6) * 60.0), 4)
    u = np.tile(np.radians([0.0, 90.0, 180.0, 270.0]), 6) + np.repeat(
        np.radians(np.arange(6) * 15.0), 4
    )
    u = u + phase[:, None]
    inc = np.radians(55.0)
    x_orb, y_orb = ORBIT_RADIUS * np.cos(u), ORBIT_RADIUS * np.sin(u)
    x = x_orb * np.cos(raan) - y_orb * np.cos(inc) * np.sin(raan)
    y = x_orb * np.sin(raan) + y_orb * np.cos(inc) * np.cos(raan)
    z = y_orb * np.sin(inc)
    return np.stack([x, y, z], -1)


def scenario(n: int, mask_deg: float = 10.0):
    """Receivers anywhere on Earth, visible satellites (elevation > mask) get weight 1."""
    llh = np.stack(
        [
            np.arcsin(RNG.uniform(-1, 1, n)),
            RNG.uniform(-np.pi, np.pi, n),
            RNG.uniform(-100, 9000, n),
        ],
        -1,
    )
    x = ecef_from_geodetic(llh)
    S = constellation(RNG.uniform(0, 2 * np.pi, n))
    el = aer_from_enu(enu_from_ecef(S, llh[:, None, :]), degrees=True)[..., 1]
    weights = (el > mask_deg).astype(float)
    assert np.all(weights.sum(-1) >= 4)
    clock = RNG.uniform(-3e5, 3e5, n)  # up to ~1 ms of receiver clock error, in metres
    rho = np.linalg.norm(S - x[:, None, :], axis=-1) + clock[:, None]
    return llh, x, clock, S, rho, weights


def test_exact_recovery_without_noise():
    _, x, clock, S, rho, w = scenario(300)
    S_before, rho_before = S.copy(), rho.copy()
    fix = solve_position(S, rho, weights=w)
    np.testing.assert_array_equal(S, S_before)
    np.testing.assert_array_equal(rho, rho_before)
    assert fix.success.all() and set(fix.reason.tolist()) == {""}
    assert np.max(np.linalg.norm(fix.position - x, axis=-1)) <= 1e-6
    assert np.max(np.abs(fix.clock_bias - clock)) <= 1e-6
    assert np.max(np.abs(fix.residuals[w > 0])) <= 1e-6
    assert np.max(fix.iterations) <= 12


def test_noise_matches_the_linearised_least_squares_prediction():
    _, x, clock, S, rho, w = scenario(200)
    sigma = 3.0
    noise = RNG.normal(0, sigma, rho.shape)
    default = solve_position(S, rho + noise, weights=w)
    gdop_ok = default.dop.gdop <= 100.0  # the default max_gdop refuses the rest as degenerate
    assert default.success.tolist() == gdop_ok.tolist()
    assert set(default.reason[~gdop_ok].tolist()) <= {"degenerate_geometry"}
    fix = solve_position(S, rho + noise, weights=w, max_gdop=1e4)  # all, to compare with theory
    assert fix.success.all()
    # independent prediction: δ = (AᵀWA)⁻¹ AᵀW ε with A at the true receiver position
    d = S - x[:, None, :]
    A = np.concatenate(
        [-d / np.linalg.norm(d, axis=-1, keepdims=True), np.ones(rho.shape + (1,))], -1
    )
    AtW = np.swapaxes(A * w[..., None], -1, -2)
    delta = np.linalg.solve(AtW @ A, (AtW @ noise[..., None]))[..., 0]
    # up to the second-order term of the range model, |δ|² / ρ (~3 mm for a 260 m error)
    tol = 1e-4 + 2.0 * np.sum(delta**2, axis=-1) / 2.0e7
    assert np.all(np.linalg.norm(fix.position - x - delta[:, :3], axis=-1) <= tol)
    assert np.all(np.abs(fix.clock_bias - clock - delta[:, 3]) <= tol)
    err = np.linalg.norm(fix.position - x, axis=-1)
    assert np.all(err <= 6 * sigma * fix.dop.pdop)  # within what the noise allows


def test_dop_against_an_independent_enu_formula():
    llh, _, _, S, rho, w = scenario(50)
    fix = solve_position(S, rho, weights=w)
    aer = aer_from_enu(enu_from_ecef(S, llh[:, None, :]))
    az, el = aer[..., 0], aer[..., 1]
    H = np.stack(
        [-np.cos(el) * np.sin(az), -np.cos(el) * np.cos(az), -np.sin(el), np.ones_like(el)], -1
    )
    H = H * w[..., None]
    Q = np.linalg.inv(np.swapaxes(H, -1, -2) @ H)
    q = np.diagonal(Q, axis1=-2, axis2=-1)
    np.testing.assert_allclose(fix.dop.gdop, np.sqrt(q.sum(-1)), rtol=1e-9)
    np.testing.assert_allclose(fix.dop.pdop, np.sqrt(q[:, :3].sum(-1)), rtol=1e-9)
    np.testing.assert_allclose(fix.dop.hdop, np.sqrt(q[:, 0] + q[:, 1]), rtol=1e-9)
    np.testing.assert_allclose(fix.dop.vdop, np.sqrt(q[:, 2]), rtol=1e-9)
    np.testing.assert_allclose(fix.dop.tdop, np.sqrt(q[:, 3]), rtol=1e-9)


def test_dop_of_a_hand_derived_geometry():
    """Three satellites on the horizon 120° apart plus one at the zenith (derived by hand):
    HᵀH = diag(3/2, 3/2, [[1, -1], [-1, 4]]) so HDOP = VDOP = √(4/3), TDOP = √(1/3),
    PDOP = √(8/3), GDOP = √3."""
    llh0 = np.array([0.7, -1.2, 300.0])
    aer = np.array(
        [[0.0, 0.0, 2.2e7], [120.0, 0.0, 2.3e7], [240.0, 0.0, 2.4e7], [0.0, 90.0, 2.0e7]]
    )
    x = ecef_from_geodetic(llh0)
    S = ecef_from_geodetic(llh0) + (enu_from_aer(aer, degrees=True) @ _R(llh0).T)
    rho = np.linalg.norm(S - x, axis=-1) + 123.0
    fix = solve_position(S, rho)
    assert fix.success
    np.testing.assert_allclose(fix.position, x, atol=1e-6)
    np.testing.assert_allclose(
        [fix.dop.hdop, fix.dop.vdop, fix.dop.tdop, fix.dop.pdop, fix.dop.gdop],
        np.sqrt([4 / 3, 4 / 3, 1 / 3, 8 / 3, 3.0]),
        rtol=1e-9,
    )


def _R(llh0):
    from posekit.geodesy import rotation_ecef_enu

    return rotation_ecef_enu(llh0)


def test_weight_zero_excludes_an_outlier_and_nan():
    _, x, _, S, rho, w = scenario(20)
    first_visible = np.argmax(w > 0, axis=-1)
    bad = rho.copy()
    bad[np.arange(20), first_visible] += 1000.0
    w_out = w.copy()
    w_out[np.arange(20), first_visible] = 0.0
    fix = solve_position(S, bad, weights=w_out)
    assert fix.success.all()
    np.testing.assert_allclose(fix.position, x, atol=1e-6)
    np.testing.assert_allclose(fix.residuals[np.arange(20), first_visible], 1000.0, atol=1e-5)
    bad[np.arange(20), first_visible] = np.nan
    assert solve_position(S, bad, weights=w_out).success.all()
    nan_fix = solve_position(S, bad, weights=w)
    assert not nan_fix.success.any() and set(nan_fix.reason.tolist()) == {"not_finite"}
    assert np.isnan(nan_fix.position).all()


def test_too_few_satellites():
    _, _, _, S, rho, w = scenario(4)
    with pytest.raises(ValueError, match="at least 4 satellites"):
        solve_position(S[:, :3], rho[:, :3])
    w = w.copy()
    w[1] = 0.0
    w[1, :3] = 1.0  # epoch 1: only three usable
    fix = solve_position(S, rho, weights=w)
    assert fix.success.tolist() == [True, False, True, True]
    assert fix.reason[1] == "too_few_satellites"
    assert np.isnan(fix.position[1]).all() and np.isfinite(fix.position[[0, 2, 3]]).all()


def test_degenerate_geometry_is_refused():
    """All satellites at one elevation: u·a = const for every line of sight, so H is singular."""
    llh0 = np.array([0.3, 0.5, 0.0])
    aer = np.stack([np.arange(6) * 60.0, np.full(6, 35.0), np.full(6, 2.2e7)], -1)
    x = ecef_from_geodetic(llh0)
    S = x + enu_from_aer(aer, degrees=True) @ _R(llh0).T
    rho = np.linalg.norm(S - x, axis=-1) + 50.0
    fix = solve_position(S, rho)
    assert not fix.success and fix.reason == "degenerate_geometry"
    assert np.isnan(fix.position).all()


def test_batches_broadcast_and_errors():
    _, x, clock, S, rho, w = scenario(6)
    fix = solve_position(S.reshape(2, 3, 24, 3), rho.reshape(2, 3, 24), weights=w.reshape(2, 3, 24))
    assert (
        fix.position.shape == (2, 3, 3)
        and fix.dop.gdop.shape == (2, 3)
        and fix.residuals.shape == (2, 3, 24)
    )
    np.testing.assert_allclose(fix.position.reshape(6, 3), x, atol=1e-6)
    one = solve_position(S[0], rho[0], weights=w[0])  # a single epoch: batch shape ()
    assert one.position.shape == (3,) and one.success.shape == () and bool(one.success)
    many = solve_position(S[0], rho[:1] + np.arange(3.0)[:, None], weights=w[0])  # 3 clocks
    np.testing.assert_allclose(many.clock_bias, clock[0] + np.arange(3.0), atol=1e-6)
    with pytest.raises(ValueError, match=r"\(\.\.\., m, 3\)"):
        solve_position(S, rho[:, :5])
    with pytest.raises(ValueError, match="weights"):
        solve_position(S, rho, weights=-w)
    slow = solve_position(S, rho, weights=w, max_iter=1, x0=np.zeros(3))
    assert set(slow.reason.tolist()) == {"not_converged"} and np.isnan(slow.position).all()
    warm = solve_position(S, rho, weights=w, x0=x + 10.0)
    assert np.all(warm.iterations <= 3) and warm.success.all()


@pytest.mark.parametrize("h_max", [1e4, 2e6, 1e7])
def test_receivers_in_the_air_and_in_orbit(h_max):
    """Aircraft, LEO and MEO receivers below the constellation, from the default start."""
    n = 150
    llh = np.stack(
        [np.arcsin(RNG.uniform(-1, 1, n)), RNG.uniform(-np.pi, np.pi, n), RNG.uniform(0, h_max, n)],
        -1,
    )
    x = ecef_from_geodetic(llh)
    S = constellation(RNG.uniform(0, 2 * np.pi, n))
    el = aer_from_enu(enu_from_ecef(S, llh[:, None, :]))[..., 1]
    earth_limb = -np.arcsin(np.minimum(1.0, 6.4e6 / np.linalg.norm(x, axis=-1)))
    w = (el > earth_limb[:, None] + 0.1).astype(float)  # not hidden behind the Earth
    rho = np.linalg.norm(S - x[:, None, :], axis=-1) + 1e3
    fix = solve_position(S, rho, weights=w)
    assert fix.success.all()
    assert np.max(np.linalg.norm(fix.position - x, axis=-1)) <= 1e-6


# --- review H1 / L1: wrong roots, residuals, rank ------------------------------------------


def _exact_or_flagged(fix, x, tol=1e-3):  # a wrong root is thousands of km off
    err = np.linalg.norm(fix.position - x, axis=-1)
    wrong = fix.success & ~(err <= tol)
    assert not wrong.any(), f"wrong fixes reported as success: {err[wrong]}"
    assert np.all(np.isnan(fix.position[~fix.success]))
    return err


def test_review_case_geo_receiver_outside_the_constellation():
    """5 satellites, receiver at GEO: Gauss-Newton from the centre reached a point 69,812 km off
    with residuals 1.8e6 m and called it converged. Bancroft's start gives the exact fix; a
    start that leads astray is refused by the residual test."""
    rx = np.array([4.2164e7, 0.0, 0.0])
    tz = [(0.3, 1e7), (-0.4, -1e7), (0.1, -2e7), (-0.2, 2e7), (0.5, 0.0)]
    S = np.array([[2.6e7 * np.cos(t), 2.6e7 * np.sin(t), z] for t, z in tz])
    rho = np.linalg.norm(S - rx, axis=1) + 3e4
    fix = solve_position(S, rho)
    assert fix.success and fix.reason == ""
    np.testing.assert_allclose(fix.position, rx, atol=1e-6)
    np.testing.assert_allclose(fix.clock_bias, 3e4, atol=1e-6)
    astray = solve_position(S, rho, x0=np.zeros(3))  # the old start
    assert not astray.success and astray.reason == "large_residuals"
    assert np.isnan(astray.position).all()


def test_review_case_four_satellites_mirror_root():
    """4 satellites: Gauss-Newton from the centre converged to the second exact solution,
    1.95e8 m away. Bancroft gives both roots; the one near the Earth is the receiver. Its
    GDOP is 161, so the default max_gdop = 100 refuses it; a looser limit returns it exactly."""
    S = np.array(
        [
            [24593504.309014667, -8228131.833687106, -5735066.898471355],
            [17693711.564713616, 14831491.166281244, -13129853.039895037],
            [7884053.384757981, -36738.71245261948, -25362845.906823896],
            [26000573.992779855, 4222204.523823232, -3402461.0218173796],
        ]
    )
    rx = np.array([3544489.539856484, 4816401.613779764, -2212560.1786495023])
    rho = np.linalg.norm(S - rx, axis=1) + 252406.9877623343
    fix = solve_position(S, rho)
    assert not fix.success and fix.reason == "degenerate_geometry" and 150 < fix.dop.gdop < 170
    loose = solve_position(S, rho, max_gdop=1e3)
    assert loose.success
    np.testing.assert_allclose(loose.position, rx, atol=1e-6)
    np.testing.assert_allclose(loose.clock_bias, 252406.9877623343, atol=1e-6)
    np.testing.assert_allclose(loose.residuals, 0.0, atol=1e-6)


def _pick_visible(x, S, k, rng, mask_deg=None):
    """k satellites per epoch, chosen at random among those in view (elevation mask on the
    ground; for receivers in space: line of sight clear of the Earth)."""
    if mask_deg is not None:
        llh = geodetic_from_ecef(x)
        visible = aer_from_enu(enu_from_ecef(S, llh[:, None, :]), degrees=True)[..., 1] > mask_deg
    else:
        d = S - x[:, None, :]
        t = np.clip(-np.sum(x[:, None, :] * d, -1) / np.sum(d * d, -1), 0.0, 1.0)
        visible = np.linalg.norm(x[:, None, :] + t[..., None] * d, axis=-1) > 6.45e6
    key = np.where(visible, rng.uniform(size=visible.shape), -1.0)
    idx = np.argsort(-key, axis=-1)[:, :k]
    keep = np.take_along_axis(visible, idx, -1).all(-1)
    return np.take_along_axis(S, idx[..., None], 1)[keep], keep


def _receivers(rng, n, h_lo, h_hi):
    llh = np.stack(
        [
            np.arcsin(rng.uniform(-1, 1, n)),
            rng.uniform(-np.pi, np.pi, n),
            rng.uniform(h_lo, h_hi, n),
        ],
        -1,
    )
    return ecef_from_geodetic(llh)


def test_four_satellites_never_a_mirror_root():
    """A seeded batch of 4-satellite epochs on the ground, 5° mask: the old start (the Earth's
    centre, as x0) converges to the second exact solution on some of them; the default start
    returns the receiver on all (or refuses the geometry by GDOP)."""
    rng = np.random.default_rng(5)
    x = _receivers(rng, 4000, -100.0, 9000.0)
    S, keep = _pick_visible(x, constellation(rng.uniform(0, 2 * np.pi, 4000)), 4, rng, 5.0)
    x = x[keep]
    clock = rng.uniform(-3e5, 3e5, len(x))
    rho = np.linalg.norm(S - x[:, None, :], axis=-1) + clock[:, None]
    old = solve_position(S, rho, x0=np.zeros(3), max_gdop=1e6)
    old_err = np.linalg.norm(old.position - x, axis=-1)
    mirror = old.success & (old_err > 1e3)
    assert mirror.sum() >= 2  # the batch holds the hard cases
    fix = solve_position(S, rho)
    _exact_or_flagged(fix, x)
    assert fix.success.mean() > 0.95
    loose = solve_position(S, rho, max_gdop=1e6)
    err = _exact_or_flagged(loose, x)
    assert loose.success.all() and np.all(err[mirror] <= 1e-5)
    np.testing.assert_allclose(loose.clock_bias[mirror], clock[mirror], atol=1e-6)


@pytest.mark.parametrize("k", [4, 5, 6, 8])
def test_receivers_at_geo_are_exact_or_flagged(k):
    """GEO receivers see GPS satellites across the Earth. With 4 satellites the second exact
    solution is often just as plausible: refused as ambiguous; with more, exact or refused."""
    rng = np.random.default_rng(100 + k)
    x = _receivers(rng, 1500, 35_786e3 - 1e5, 35_786e3 + 1e5)
    S, keep = _pick_visible(x, constellation(rng.uniform(0, 2 * np.pi, 1500)), k, rng)
    x = x[keep]
    rho = np.linalg.norm(S - x[:, None, :], axis=-1) + rng.uniform(-3e5, 3e5, len(x))[:, None]
    for kw in ({}, {"max_gdop": 1e6}):
        fix = solve_position(S, rho, **kw)
        _exact_or_flagged(fix, x)
        reasons = set(fix.reason.tolist())
        if k == 4:
            assert "ambiguous_4_satellites" in reasons
        else:
            assert "ambiguous_4_satellites" not in reasons
            assert fix.success.mean() > 0.95
    warm = solve_position(S, rho, x0=x + 1e3, max_gdop=1e6)  # a prior resolves the ambiguity
    assert np.all(np.linalg.norm(warm.position - x, axis=-1) <= 1e-3)


def test_large_residuals_are_refused():
    _, _, _, S, rho, w = scenario(40)
    keep = w.sum(-1) >= 7  # redundant enough that one outlier cannot hide in the fit
    S, rho, w = S[keep], rho[keep], w[keep]
    first_visible = np.argmax(w > 0, axis=-1)
    bad = rho.copy()
    bad[np.arange(len(rho)), first_visible] += 2e4  # one 20 km outlier per epoch
    fix = solve_position(S, bad, weights=w)
    assert set(fix.reason.tolist()) == {"large_residuals"} and np.isnan(fix.position).all()
    assert solve_position(S, bad, weights=w, max_residual=1e5).success.all()  # documented knob
    noisy = solve_position(S, rho + RNG.normal(0, 3.0, rho.shape), weights=w)
    assert noisy.success.all()
    # the RMS is weighted, in metres: the scale of the weights does not matter
    assert solve_position(S, bad, weights=w * 1e-6).reason.tolist() == fix.reason.tolist()


def test_rank_deficient_geometry_has_infinite_dop():
    """Three usable satellites of eight: DOP inf (the old Hadamard test let a finite 1.7e8 out)."""
    _, _, _, S, rho, _ = scenario(5)
    fix = solve_position(S[:, :8], rho[:, :8], weights=np.r_[[1.0] * 3, [0.0] * 5])
    assert not fix.success.any()
    assert set(fix.reason.tolist()) == {"too_few_satellites"}
    for v in vars(fix.dop).values():
        assert np.all(np.isinf(v))
    llh0 = np.array([0.3, 0.5, 0.0])  # six satellites on one elevation cone: singular H
    aer = np.stack([np.arange(6) * 60.0, np.full(6, 35.0), np.full(6, 2.2e7)], -1)
    x = ecef_from_geodetic(llh0)
    S1 = x + enu_from_aer(aer, degrees=True) @ _R(llh0).T
    cone = solve_position(S1, np.linalg.norm(S1 - x, axis=-1) + 50.0)
    assert cone.reason == "degenerate_geometry" and np.isinf(cone.dop.gdop)
