"""User-facing polish: scalar results, reason identifiers, keyword names, the radians hint."""

from __future__ import annotations

import inspect
import re

import numpy as np
import pytest

from posekit.geodesy import (
    GRS80,
    SPHERE,
    WGS84,
    ecef_from_enu_vector,
    ecef_from_geodetic,
    ecef_from_ned_vector,
    enu_frame,
    enu_from_aer,
    enu_from_ecef_vector,
    ned_from_ecef_vector,
    rotation_ecef_enu,
    rotation_ecef_ned,
)
from posekit.gnss import solve as gnss
from posekit.gnss import solve_position
from posekit.gnss.bancroft import bancroft

LLH0 = np.array([0.3, 0.5, 0.0])
X_TRUE = ecef_from_geodetic(LLH0)


def _sky(az_deg, el_deg, bias=50.0):
    """Satellites at 22,000 km slant range in the given directions from LLH0, and ranges."""
    az, el = np.broadcast_arrays(np.asarray(az_deg, float), np.asarray(el_deg, float))
    aer = np.stack([az, el, np.full(az.shape, 2.2e7)], -1)
    S = X_TRUE + enu_from_aer(aer, degrees=True) @ rotation_ecef_enu(LLH0).T
    return S, np.linalg.norm(S - X_TRUE, axis=-1) + bias


GOOD = _sky([0, 70, 140, 210, 280, 0], [15, 30, 50, 20, 40, 88])
CONE4 = _sky([0, 90, 180, 270], 35.0)  # four satellites on one elevation cone


# --- scalars for one epoch ----------------------------------------------------------------


def test_single_epoch_gives_numpy_scalars_batches_arrays():
    fix = solve_position(*GOOD)
    assert type(fix.success) is np.bool_ and fix.success
    assert type(fix.reason) is str and fix.reason == ""
    assert type(fix.clock_bias) is np.float64 and type(fix.iterations) is np.int64
    for name, value in vars(fix.dop).items():
        assert type(value) is np.float64, name
    assert fix.position.shape == (3,) and fix.residuals.shape == (6,)
    np.testing.assert_allclose(fix.position, X_TRUE, atol=1e-6)
    bad = solve_position(GOOD[0], np.full(6, np.nan))
    assert type(bad.reason) is str and bad.reason == "not_finite" and type(bad.success) is np.bool_
    S = np.stack([GOOD[0], GOOD[0]])
    batch = solve_position(S, np.stack([GOOD[1], GOOD[1] + 1.0]))
    assert batch.success.shape == (2,) and batch.reason.tolist() == ["", ""]
    assert batch.clock_bias.shape == (2,) and batch.dop.gdop.shape == (2,)
    one = solve_position(GOOD[0][None], GOOD[1][None])  # batch shape (1,): arrays
    assert one.success.shape == (1,) and one.reason.shape == (1,)


# --- reasons: one style -------------------------------------------------------------------


def test_reasons_are_snake_case_identifiers_empty_on_success():
    """The IK results use "" on success and snake_case identifiers; so does the GNSS fix."""
    S, rho = GOOD
    w_three = np.r_[1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
    outlier = rho.copy()
    outlier[0] += 2e4
    cases = {
        "": solve_position(S, rho),
        "not_finite": solve_position(S, np.where(np.arange(6) == 2, np.nan, rho)),
        "too_few_satellites": solve_position(S, rho, weights=w_three),
        "not_converged": solve_position(S, rho, x0=np.zeros(3), max_iter=1),
        "large_residuals": solve_position(S, outlier),
        "degenerate_geometry": solve_position(*CONE4),
    }
    for expected, fix in cases.items():
        assert fix.reason == expected and bool(fix.success) == (expected == "")
    constants = [
        gnss.CONVERGED, gnss.TOO_FEW, gnss.DEGENERATE, gnss.NOT_CONVERGED, gnss.NON_FINITE,
        gnss.LARGE_RESIDUALS, gnss.AMBIGUOUS,
    ]  # fmt: skip
    assert gnss.CONVERGED == "" and gnss.AMBIGUOUS == "ambiguous_4_satellites"
    assert all(re.fullmatch(r"[a-z0-9_]*", c) for c in constants)


def test_max_iter_is_the_keyword_in_both_modules():
    from posekit.kinematics import ik_numeric

    assert "max_iter" in inspect.signature(solve_position).parameters
    assert "max_iter" in inspect.signature(ik_numeric).parameters
    with pytest.raises(TypeError):
        solve_position(*GOOD, max_iterations=5)  # type: ignore[call-arg]
    few = solve_position(*GOOD, x0=np.zeros(3), max_iter=2)
    assert few.reason == "not_converged" and few.iterations == 2


# --- a singular closed form with 4 satellites ---------------------------------------------


def test_four_satellites_singular_bancroft_is_degenerate_not_ambiguous():
    """QA: 4 satellites on one elevation cone were "ambiguous" by default while the same epoch
    with x0 was "degenerate geometry". Bancroft's system is singular there even after the
    origin move, so the default start now reports the degenerate geometry too."""
    S, rho = CONE4
    W = np.ones((1, 4))
    *_, ambiguous, singular4, _inconsistent = bancroft(S[None], rho[None], W, 1e3, WGS84)
    assert singular4.tolist() == [True] and ambiguous.tolist() == [False]
    default = solve_position(S, rho)
    prior = solve_position(S, rho, x0=X_TRUE + 100.0)
    assert default.reason == prior.reason == "degenerate_geometry"
    assert not default.success and np.isnan(default.position).all()
    assert np.isnan(default.dop.gdop)  # refused before a point was reached: nothing judged
    # in a batch, the other epochs are unaffected; a regular 4-satellite epoch still solves
    S4, rho4 = _sky([0, 120, 240, 0], [20, 30, 25, 80])
    batch = solve_position(np.stack([S, S4]), np.stack([rho, rho4]))
    assert batch.reason.tolist() == ["degenerate_geometry", ""]
    np.testing.assert_allclose(batch.position[1], X_TRUE, atol=1e-6)


# --- ellipsoid= on the rotations ----------------------------------------------------------


ROTATIONS = [rotation_ecef_enu, rotation_ecef_ned]
VECTORS = [enu_from_ecef_vector, ecef_from_enu_vector, ned_from_ecef_vector, ecef_from_ned_vector]


@pytest.mark.parametrize("fn", ROTATIONS + VECTORS)
def test_rotations_take_ellipsoid_keyword_only(fn):
    param = inspect.signature(fn).parameters["ellipsoid"]
    assert param.kind is inspect.Parameter.KEYWORD_ONLY and param.default is WGS84
    llh0 = np.array([[48.1, 11.6, 500.0], [-33.9, 151.2, 0.0]])
    v = np.array([1.0, -2.0, 3.0])
    args = (llh0,) if fn in ROTATIONS else (v, llh0)
    ref = fn(*args, degrees=True)
    for ell in (WGS84, GRS80, SPHERE):  # geodetic lat/lon only: the same rotation
        np.testing.assert_array_equal(fn(*args, ellipsoid=ell, degrees=True), ref)
    with pytest.raises(TypeError, match="Ellipsoid"):
        fn(*args, ellipsoid="WGS84")


def test_vector_functions_match_the_frame_rotation():
    llh0 = np.array([48.1, 11.6, 500.0])
    v = np.array([[1.0, 0.0, 0.0], [0.3, -0.2, 5.0]])
    R = enu_frame(llh0, degrees=True, ellipsoid=GRS80).as_matrix()[:3, :3]
    np.testing.assert_allclose(
        enu_from_ecef_vector(v, llh0, ellipsoid=GRS80, degrees=True), v @ R, atol=1e-15
    )


# --- the radians trap ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "call",
    [
        lambda llh: ecef_from_geodetic(llh),
        lambda llh: ecef_from_geodetic(np.stack([llh, llh])),
        lambda llh: enu_frame(llh),
    ],
)
def test_latitude_in_degrees_passed_as_radians_suggests_degrees(call):
    with pytest.raises(ValueError, match=r"48\.137 is in degrees, pass degrees=True"):
        call(np.array([48.137, 11.575, 519.0]))
    with pytest.raises(ValueError) as not_degrees:  # no valid latitude in degrees either
        call(np.array([148.0, 11.575, 519.0]))
    assert "degrees=True" not in str(not_degrees.value)
    with pytest.raises(ValueError) as in_degrees:  # already in degrees: no hint
        ecef_from_geodetic(np.array([91.0, 0.0, 0.0]), degrees=True)
    assert "pass degrees=True" not in str(in_degrees.value)
    assert np.isfinite(ecef_from_geodetic(np.array([1.5, 0.0, 0.0]))).all()  # no heuristics
