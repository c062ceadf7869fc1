"""Regressions found by the second review of geodesy (each failed before its fix)."""

import warnings

import numpy as np
import pytest

from posekit import geodesy as gd
from posekit.gnss import solve_position


def _constellation(rng, n_sat):
    rx = gd.ecef_from_geodetic([0.8, 0.2, 300.0])
    az = rng.uniform(0, 2 * np.pi, n_sat)
    el = rng.uniform(np.deg2rad(20), np.deg2rad(80), n_sat)
    enu = gd.enu_from_aer(np.stack([az, el, np.full(n_sat, 2.2e7)], -1))
    sats = gd.ecef_from_enu(enu, [0.8, 0.2, 300.0])
    return sats, np.linalg.norm(sats - rx, axis=-1) + 1e4, rx


def test_weights_are_scale_free():
    sats, rho, rx = _constellation(np.random.default_rng(1), 7)
    for scale in (1e-300, 1.0, 1e100, 1e300):
        fix = solve_position(sats, rho, weights=np.full(7, scale))
        assert fix.success and np.linalg.norm(fix.position - rx) < 1e-6


def test_settings_are_validated():
    sats, rho, _ = _constellation(np.random.default_rng(2), 6)
    for kw in (
        {"max_iter": 0},
        {"max_iter": 2.5},
        {"tol": 0},
        {"tol": np.nan},
        {"max_gdop": 0},
        {"max_residual": -1},
    ):
        with pytest.raises(ValueError):
            solve_position(sats, rho, **kw)


def test_large_residuals_keep_the_residuals_that_find_the_outlier():
    sats, rho, _ = _constellation(np.random.default_rng(3), 6)
    rho = rho.copy()
    rho[2] += 5e4
    fix = solve_position(sats, rho)
    assert not fix.success and fix.reason == "large_residuals"
    assert np.isfinite(fix.residuals).all()
    assert np.isnan(fix.position).all()
    # in this geometry the largest residual points at the blunder; excluding it gives the fix
    worst = int(np.argmax(np.abs(fix.residuals)))
    assert worst == 2
    w = np.ones(6)
    w[worst] = 0.0
    assert solve_position(sats, rho, weights=w).success


def test_four_satellites_with_a_blunder_say_so():
    rng = np.random.default_rng(4)
    reasons = []
    for _ in range(40):
        sats, rho, _ = _constellation(rng, 4)
        rho = rho.copy()
        rho[0] += 3e6
        reasons.append(solve_position(sats, rho).reason)
    assert "inconsistent_pseudoranges" in reasons
    assert all(r != "" for r in reasons if r == "inconsistent_pseudoranges")


def test_local_frames_raise_no_warnings_on_inf_and_refuse_radians_slips():
    o = [0.5, 0.2, 10.0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isnan(gd.enu_from_geodetic([0.1, 0.1, np.inf], o)).any()
        assert np.isnan(gd.ecef_from_enu([np.inf, 0, 0], o)).any()
        assert np.isnan(gd.enu_from_ecef([1, 2, 3], [0.1, 0.1, np.inf])).any()
    with pytest.raises(ValueError, match="degrees=True"):
        gd.rotation_ecef_enu([48.137, 11.575, 0.0])
    with pytest.raises(ValueError, match="degrees=True"):
        gd.enu_from_ecef_vector([1.0, 0, 0], [48.137, 11.575, 0.0])
