"""The algebraic identities that replace transcendental calls in the Puma closed form
(``puma560.py`` docstring; both the numpy kernel and ``_closed_form.puma_pose``):

- ``_cos_sin(x, y, t)`` = cos, sin of ``atan2(y, x)`` as ``(x, y) / |(x, y)|`` (used for
  theta2 + theta3; ``puma_pose`` has it inline), with the fallback to ``cos t, sin t`` where
  ``|(x, y)|^2`` is zero, under- or overflows, or NaN; against mpmath and at the guard's edges;
- theta1 = ``atan2(py r - px d2, px r + py d2)`` = ``atan2(py, px) - atan2(d2, r)`` (mod 2 pi);
- theta3's up branch ``(sign(K) pi - atan2(K, |c3|)) + sign(K) pi_lo`` = ``atan2(K, -|c3|)``;
- poses where each identity sits at its edge (the wrist centre at the shoulder: the angle
  sum's fallback; s5 at the wrist tolerance; the snapped shoulder and elbow) reproduce their
  pose on the three paths within the tolerances the other tests use.
"""

from __future__ import annotations

import importlib
import math

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from posekit import _fast
from posekit.kinematics import _closed_form as cf
from posekit.kinematics import robots

from .test_puma_ur_paths import _three_paths

ULP1 = 2.0**-52  # ulp of 1
puma_module = importlib.import_module("posekit.kinematics.puma560")  # the module, not puma560()


def _np_cos_sin(x: float, y: float, t: float) -> tuple[float, float]:
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # as ik() calls it
        c, s = puma_module._cos_sin(np.array([x]), np.array([y]), np.array([t]))
    return float(c[0]), float(s[0])


def _exact_cos_sin(x: float, y: float) -> tuple[float, float]:
    mpmath.mp.prec = 120
    t = mpmath.atan2(mpmath.mpf(y), mpmath.mpf(x))
    return float(mpmath.cos(t)), float(mpmath.sin(t))


@settings(max_examples=300, deadline=None, derandomize=True)
@given(
    st.floats(-1e90, 1e90, allow_nan=False, allow_subnormal=False),
    st.floats(-1e90, 1e90, allow_nan=False, allow_subnormal=False),
)
def test_cos_sin_against_mpmath(x, y):
    """(x, y) / |(x, y)| is within 2 ulp of 1 of the exact cos, sin of atan2(y, x)."""
    c, s = _np_cos_sin(x, y, math.atan2(y, x))
    ce, se = _exact_cos_sin(x, y)
    if x == 0.0 and y == 0.0:
        ce, se = math.cos(math.atan2(y, x)), math.sin(math.atan2(y, x))  # the fallback
    assert abs(c - ce) <= 2 * ULP1 and abs(s - se) <= 2 * ULP1, (x, y, c - ce, s - se)


@pytest.mark.parametrize(
    "x, y, normalised",
    [
        (0.0, 0.0, False),  # zero: atan2's own angle
        (-0.0, 0.0, False),
        (1e-101, 1e-101, False),  # |(x, y)|^2 = 2e-202: below the guard, the trig fallback
        (1e-99, -3e-99, True),  # |(x, y)|^2 = 1e-197: above it
        (3e100, 4e100, False),  # |(x, y)|^2 = 2.5e201: above the upper guard
        (3e99, -4e99, True),
        (1.0, 0.0, True),
        (-1.0, -0.0, True),
    ],
)
def test_cos_sin_guard_edges(x, y, normalised):
    t = math.atan2(y, x)
    c, s = _np_cos_sin(x, y, t)
    if normalised:
        n = math.sqrt(x * x + y * y)
        assert (c, s) == (x / n, y / n)
    else:
        assert (c, s) == (math.cos(t), math.sin(t))
    assert abs(c - math.cos(t)) <= 2 * ULP1 and abs(s - math.sin(t)) <= 2 * ULP1
    assert (cf._TINY, cf._HUGE) == (puma_module._TINY, puma_module._HUGE)  # the inline copy


def test_cos_sin_nan_in_nan_out():
    for x, y in ((math.nan, 1.0), (1.0, math.nan), (math.inf, 1.0), (math.inf, math.inf)):
        t = math.atan2(y, x)
        want = (math.cos(t), math.sin(t)) if math.isfinite(t) else (math.nan, math.nan)
        np.testing.assert_array_equal(_np_cos_sin(x, y, t), want)


def test_theta1_one_atan2_is_the_angle_difference():
    """atan2(py r - px d2, px r + py d2) = atan2(py, px) - atan2(d2, r) modulo 2 pi (a few ulp),
    for both shoulder signs, r = 0 (snapped) included."""
    rng = np.random.default_rng(1)
    d2 = 0.15
    px, py = rng.uniform(-1.0, 1.0, (2, 20_000))
    rho2 = px * px + py * py
    keep = rho2 >= d2 * d2
    px, py, rho2 = px[keep], py[keep], rho2[keep]
    r_abs = np.sqrt(rho2 - d2 * d2)
    r_abs[:50] = 0.0
    for S in (1.0, -1.0):
        r = S * r_abs
        one = np.arctan2(py * r - px * d2, px * r + py * d2)
        two = np.arctan2(py, px) - np.arctan2(d2, r)
        d = np.abs(np.remainder(one - two + np.pi, 2 * np.pi) - np.pi)
        assert d.max() <= 8 * np.finfo(float).eps, d.max()
        assert np.all(np.abs(one) <= np.pi)


def test_theta3_up_from_down():
    """(sign(K) pi - atan2(K, |c3|)) + sign(K) pi_lo = atan2(K, -|c3|) within 2.5 ulp of pi,
    against mpmath (IEEE atan2 at K = +-0: mpmath has no signed zero): the down value's
    ``np.arctan2`` is within 0.5 ulp (glibc) or ~1.5 (SVML: numpy on AVX-512 CPUs; measured 2
    ulp of pi in all under tests/simd_sim.py, 1 here), plus the sum's rounding; K = +-1 (|c3| = 0)
    takes the down value in the kernels (c3 = -0.0 is not negative), which is atan2(K, -0.0)
    itself."""
    rng = np.random.default_rng(2)
    K = np.concatenate([rng.uniform(-1.0, 1.0, 2000), [0.0, -0.0, 1e-300, -1e-300, 1 - 1e-16]])
    c = np.sqrt((1.0 - K) * (1.0 + K))
    up = (np.copysign(math.pi, K) - np.arctan2(K, c)) + np.copysign(puma_module._PI_LO, K)
    mpmath.mp.prec = 120
    exact = np.array([float(mpmath.atan2(mpmath.mpf(k), -mpmath.mpf(ci))) if k != 0.0
                      else math.atan2(k, -ci) for k, ci in zip(K, c, strict=True)])  # fmt: skip
    assert np.abs(up - exact).max() <= 2.5 * np.spacing(math.pi)
    np.testing.assert_array_equal(np.sign(up), np.sign(exact))
    assert cf._PI_LO == puma_module._PI_LO == float(mpmath.pi - mpmath.mpf(math.pi))
    assert math.atan2(1.0, -0.0) == math.atan2(1.0, 0.0) == math.pi / 2


@pytest.fixture(scope="module")
def robot():
    return robots.puma560()


def _with_wrist_centre(robot, T, pw):
    Y = T.copy()
    Y[:3, 3] = pw + robot.d6 * T[:3, 2]
    return Y


def _round_trip(robot, res, X):
    ok = np.asarray(res.valid)
    F = robot.fk_matrix(np.where(ok[..., None], res.q, 0.0))
    return np.abs(F - X[:, None])[ok].max(initial=0.0)


def test_wrist_centre_at_the_shoulder_point_falls_back(robot):
    """p_w on the shoulder circle at z = 0 with a2 = d4, in exact floats: r = 0 (snapped),
    K = -1 exactly, so u = v = 0 and theta2's atan2 arguments (X, Y) are exact zeros: cos,
    sin (theta2 + theta3) come from _cos_sin's fallback (puma_pose: inline). Every branch still reproduces the
    pose, and the three paths agree."""
    assert robot.a2 == robot.d4
    d2 = robot.d2
    rot = {  # exact rotations whose approach axis (column 2) is horizontal
        (0.0, -1.0): [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
        (1.0, 0.0): [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]],
        (0.0, 1.0): [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]],
    }
    X = []
    for pw in ([d2, 0.0, 0.0], [0.0, d2, 0.0], [-d2, 0.0, 0.0], [0.0, -d2, 0.0]):
        for R in rot.values():
            T = np.eye(4)
            T[:3, :3] = R
            X.append(_with_wrist_centre(robot, T, np.array(pw)))
    X = np.stack(X)
    res = _three_paths(robot, X)
    assert res.reachable.all() and res.singular_shoulder.all()
    assert (res.cond_shoulder == 0.0).all() and (res.cond_elbow == 0.0).all()  # r = c3 = 0
    assert _round_trip(robot, res, X) <= 1e-12


@pytest.mark.parametrize("s5", [5e-14, 9.9e-14, 1.01e-13, 2e-13, 1e-12])
def test_wrist_tolerance_boundary(robot, s5):
    """theta5 = +-s5 around WRIST_TOL: above it theta4 = atan2(M23, M13) with cos, sin =
    M13/s5, M23/s5 (exact: every branch within 1e-12 of the pose); at or below it theta4 from
    the reference (dropping at most s5). The three paths agree (theta4, theta6 held to the
    pose they reach: ill-conditioned there)."""
    rng = np.random.default_rng(8)
    q = robot.random_q(rng, 40)
    q[:, 4] = np.where(np.arange(40) % 2 == 0, s5, -s5)
    X = robot.fk_matrix(q)
    loose = np.ones(40, dtype=bool)
    res = _three_paths(robot, X, loose=loose)
    err = _round_trip(robot, res, X)
    assert err <= 1e-12 + 2 * s5, err
    cw = np.asarray(res.cond_wrist)
    sing = np.asarray(res.singular_wrist)
    np.testing.assert_array_equal(sing, (cw <= puma_module.WRIST_TOL) & res.valid)
    if s5 >= 2e-13:
        assert not sing.any() and err <= 1e-12
    if s5 <= 5e-14:
        assert sing.any()


def test_snapped_shoulder_and_elbow_round_trip(robot):
    """On the shoulder cylinder (r snapped to 0) and at full reach (K snapped to 1) the
    identities' inputs are exact zeros: every branch reproduces its (snapped) pose."""
    rng = np.random.default_rng(12)
    X = []
    reach = math.sqrt(robot.d2**2 + (robot.a2 + robot.d4) ** 2)
    for _ in range(20):
        T = robot.fk_matrix(robot.random_q(rng))
        pw = T[:3, 3] - robot.d6 * T[:3, 2]
        cyl = pw.copy()
        cyl[:2] *= robot.d2 / np.hypot(*cyl[:2])
        X.append(_with_wrist_centre(robot, T, cyl))
        X.append(_with_wrist_centre(robot, T, pw * (reach / np.linalg.norm(pw))))
    X = np.stack(X)
    res = _three_paths(robot, X)
    assert res.reachable.all()
    assert res.singular_shoulder[0::2].all() and res.singular_elbow[1::2].all()
    assert _round_trip(robot, res, X) <= 1e-12


def test_compiled_path_is_in_use():
    assert _fast.load() and _fast.kernel("closed_form") is not None
