"""Review 16 (splines at every time scale): the spline fit runs in normalised time.

Before: knots far from unit scale overflowed inside the fit or in ``_coeffs``' series, a
RuntimeWarning instead of a spline or a refusal: intervals of 1e-160 s (``1/h³``), spans of
1e300 s (``h²``), 1e-50 s beside 1 s (the series evaluated at θ² ≈ 1e100, then discarded);
1e-20 s beside 1 s ended in numpy's "LinAlgError: Singular matrix"; keyframe times spanning
more than float range overflowed in ``np.diff``. Now the fit divides the intervals by the
power of two that brings the longest into [1, 2) (exact, so the cubics are those of the old
code bit for bit wherever it stayed in float range: checked against its saved outputs), rates
come back to seconds exactly, a rate past float range, a fit that still overflows (interval
ratios past ~1e100) and a rotation vector past ``MAX_TURN`` are refused by name.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation
from scipy.spatial.transform import RotationSpline as ScipySpline

from posekit import SE3, SO3, _fast
from posekit.errors import InputError
from posekit.trajectory import RotationSpline, SE3Spline, Slerp
from posekit.trajectory.spline import _coeffs

OLD = Path(__file__).parents[1] / "data" / "trajectory" / "review16_spline_old.npz"


def _cases():
    """Seeded random keyframes: K in 2..9, intervals log-uniform in [1e-2, 1e2] s (many time
    scales 2^e), rotations up to ~5 rad apart, query times random and at the knots. The saved
    outputs were written by the code before this review (commit 98f1f5a) from these cases,
    on the numpy and on the compiled path."""
    out = []
    for seed in range(12):
        rng = np.random.default_rng(1600 + seed)
        K = int(rng.integers(2, 10))
        h = 10.0 ** rng.uniform(-2, 2, K - 1)
        t = np.concatenate([[rng.uniform(-5, 5)], h]).cumsum()
        rv = rng.normal(size=(K, 3)) * rng.uniform(0.2, 1.5)
        p = rng.normal(size=(K, 3)) * 3.0
        tq = np.concatenate([rng.uniform(t[0], t[-1], 20), t])
        out.append((seed, t, rv, p, tq, "chord" if seed % 2 else "natural"))
    return out


def _outputs(t, rv, p, tq, boundary):
    R = SO3.from_rotvec(rv)
    X = SE3(R, p)
    rs = RotationSpline(t, R, boundary=boundary)
    xs = SE3Spline(t, X, boundary=boundary)
    sl = Slerp(t, R)
    return {
        "R": rs(tq).as_matrix(),
        "w": rs.angular_velocity(tq),
        "ws": rs.angular_velocity(tq, "space"),
        "a": rs.angular_acceleration(tq),
        "X": xs(tq).as_matrix(),
        "v": xs.linear_velocity(tq),
        "acc": xs.linear_acceleration(tq),
        "S": sl(tq).as_matrix(),
    }


ORDER = {"R": 0, "X": 0, "S": 0, "w": 1, "ws": 1, "v": 1, "a": 2, "acc": 2}


@pytest.fixture(params=["numpy", "compiled"])
def path(request):
    """The numpy or the compiled path (``posekit[fast]``: its ``so3.log`` differs in the last
    bits), each compared with the old code's outputs on that path; then as it was."""
    was = _fast._STATE["enabled"]
    if request.param == "compiled":
        assert _fast.load(), "numba is part of the test environment"
        _fast.enable()
    else:
        _fast.disable()
    yield request.param
    _fast.enable() if was else _fast.disable()


@pytest.mark.parametrize("case", _cases(), ids=lambda c: f"seed{c[0]}")
def test_results_are_those_of_the_code_before_normalised_time(case, path):
    """Equal to the stored outputs of the code before the change (bit for bit on the machine
    that stored them) to 1e-12 of each output's magnitude: the fit inverts 3×3 blocks through
    LAPACK, whose last bits differ between CPUs and BLAS builds (the project's rule: no test on
    the last bit of a LAPACK result). Scale exactness, below, is held bit for bit: both sides
    run here, on the same blocks."""
    seed, *args = case
    with np.load(OLD) as old:
        for key, value in _outputs(*args).items():
            ref = old[f"{path}_{seed}_{key}"]
            assert value.shape == ref.shape and np.array_equal(np.isnan(value), np.isnan(ref))
            scale = max(1.0, float(np.nanmax(np.abs(ref))))
            np.testing.assert_allclose(value, ref, rtol=0, atol=1e-12 * scale, err_msg=key)


def _scaled(case, k):
    _, t, rv, p, tq, boundary = case
    return _outputs(np.ldexp(t, k), rv, p, np.ldexp(tq, k), boundary)


@pytest.mark.parametrize("k", [-400, -300, -64, -7, -1, 1, 7, 64, 300, 400])
@pytest.mark.parametrize("case", _cases()[:4], ids=lambda c: f"seed{c[0]}")
def test_at_a_power_of_two_time_scale_every_result_is_exactly_scaled(case, k):
    """Times × 2^k: the same poses bit for bit, rates × 2^-k, accelerations × 4^-k (exact);
    at 2^∓400 s the cubics stay in normalised time (``a · 8^±400`` is past or below the normal range)."""
    unit, scaled = _scaled(case, 0), _scaled(case, k)
    t = np.ldexp(case[1], k)
    assert (RotationSpline(t, SO3.from_rotvec(case[2]))._cubic.e != 0) == (abs(k) == 400)
    for key, value in scaled.items():
        assert np.array_equal(value, np.ldexp(unit[key], -k * ORDER[key])), key


@given(k=st.integers(-480, 480), seed=st.integers(0, 11))
def test_power_of_two_scales_are_exact_property(k, seed):
    case = _cases()[seed]
    unit, scaled = _scaled(case, 0), _scaled(case, k)
    for key, value in scaled.items():
        expect = np.ldexp(unit[key], -k * ORDER[key])
        normal = np.abs(expect) >= np.finfo(float).tiny  # 4^-480 a: below the normal range
        assert np.array_equal(value[normal], expect[normal]), key


def _keyframes(K=6, seed=3):
    rng = np.random.default_rng(seed)
    t = np.cumsum(np.r_[0.0, rng.uniform(0.5, 2.0, K - 1)])
    return t, rng.normal(size=(K, 3)), rng.normal(size=(K, 3))


@pytest.mark.parametrize("scale", [1e-100, 1e100])
def test_far_time_scales_match_scipy_and_the_unit_scale_spline(scale):
    t0, rv, p = _keyframes()
    t, R = t0 * scale, SO3.from_rotvec(rv)
    tq0 = np.linspace(t0[0], t0[-1], 33)
    tq = np.clip(tq0 * scale, t[0], t[-1])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        xs = SE3Spline(t, SE3(R, p))
        cs = CubicSpline(t, p, bc_type="natural")  # scipy solves these scales without trouble
        pos = xs(tq).as_matrix()[:, :3, 3]
        np.testing.assert_allclose(pos, cs(tq), rtol=0, atol=1e-13)
        np.testing.assert_allclose(xs.linear_velocity(tq) * scale, cs(tq, 1) * scale, atol=1e-13)
        acc = xs.linear_acceleration(tq) * scale**2
        np.testing.assert_allclose(acc, cs(tq, 2) * scale**2, atol=1e-12)
        sp, unit = RotationSpline(t, R, boundary="chord"), RotationSpline(t0, R, boundary="chord")
        np.testing.assert_allclose(sp(tq).as_matrix(), unit(tq0).as_matrix(), atol=1e-14)
        w, w0 = sp.angular_velocity(tq) * scale, unit.angular_velocity(tq0)
        np.testing.assert_allclose(w, w0, atol=1e-13)
        a, a0 = sp.angular_acceleration(tq) * scale**2, unit.angular_acceleration(tq0)
        np.testing.assert_allclose(a, a0, atol=1e-12)
        # scipy's RotationSpline (its fixed point stops at 1e-9: docs/motion.md) at 1e-100 s;
        # at 1e100 s it is 0.04 off its own unit-scale spline, so the reference is unit scale
        ref = ScipySpline(t if scale < 1 else t0, Rotation.from_rotvec(rv))
        rq = tq if scale < 1 else tq0
        np.testing.assert_allclose(sp(tq).as_matrix(), ref(rq).as_matrix(), atol=1e-6)
        np.testing.assert_allclose(w, ref(rq, 1) * (scale if scale < 1 else 1.0), atol=1e-5)
        slerp = Slerp(t, R)(tq).as_matrix()
        np.testing.assert_allclose(slerp, Slerp(t0, R)(tq0).as_matrix(), atol=1e-14)


def test_1e_160_s_intervals_give_rotations_and_rates_but_refuse_the_acceleration():
    t0, rv, p = _keyframes(3)
    t, R = t0 * 1e-160, SO3.from_rotvec(rv)
    tq0 = np.linspace(t0[0], t0[-1], 9)
    tq = np.clip(tq0 * 1e-160, t[0], t[-1])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sp, unit = RotationSpline(t, R), RotationSpline(t0, R)
        np.testing.assert_allclose(sp(tq).as_matrix(), unit(tq0).as_matrix(), atol=1e-14)
        w = sp.angular_velocity(tq) * 1e-160  # ~1e160 rad/s: inside float range
        np.testing.assert_allclose(w, unit.angular_velocity(tq0), atol=1e-13)
        with pytest.raises(InputError, match=r"angular acceleration between times\[0\] = 0 and"):
            sp.angular_acceleration(tq)  # ~1e320 rad/s²: past float range
        xs, xu = SE3Spline(t, SE3(R, p)), SE3Spline(t0, SE3(R, p))
        np.testing.assert_allclose(xs(tq).as_matrix(), xu(tq0).as_matrix(), atol=1e-13)
        v = xs.linear_velocity(tq) * 1e-160
        np.testing.assert_allclose(v, xu.linear_velocity(tq0), atol=1e-12)
        with pytest.raises(InputError, match=r"linear acceleration .* is past float range"):
            xs.linear_acceleration(tq)


def test_subnormal_intervals_still_interpolate_rotations():
    t = np.array([0.0, 5e-324, 1e-323])  # the smallest intervals there are
    R = SO3.from_rotvec([[0.0, 0.0, 0.0], [0.3, 0.1, 0.0], [0.2, 0.5, 0.4]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sp, sl = RotationSpline(t, R), Slerp(t, R)
        assert np.array_equal(sp(t).as_matrix(), R.as_matrix())
        assert np.allclose(sl(t).as_matrix(), R.as_matrix(), atol=1e-15)
        # no time lies inside such an interval; its cubics are those of 1 s intervals exactly
        assert np.array_equal(sp._cubic.coef, RotationSpline([0.0, 1.0, 2.0], R)._cubic.coef)
        with pytest.raises(InputError, match=r"angular velocity .* past float range"):
            sp.angular_velocity(t[1])


@pytest.mark.parametrize(
    ("t", "match"),
    [
        # a ratio of 1e600: the shortest interval is 0 in normalised time (Slerp refuses too)
        ([0.0, 1e-300, 1e300], r"within MAX_RATIO = 2\^340 .*, got 1e-300 s between times\[0\]"),
        # 1/h³ of the shortest past float range, in normalised time: was a RuntimeWarning
        ([0.0, 1e-200, 1.0, 2.0], r"within MAX_RATIO .*, got 1e-200 s .* beside 1 s"),
        ([0.0, 1e-160, 1.0, 2.0], r"within MAX_RATIO .*, got 1e-160 s between times\[0\] = 0"),
        # was "LinAlgError: Singular matrix"
        ([0.0, 1e-20, 1.0, 2.0], r"did not converge.* rad in 1e-20 s between times\[0\] = 0"),
        # converges, but ~1e50 rad on the 1 s interval: rounding noise as rotations
        ([0.0, 1.01e-50, 1.0, 2.0], r"would turn .* rad between times\[1\] = 1\.01e-50 and "),
    ],
)
def test_intervals_too_unlike_their_neighbours_are_refused_naming_the_knots(t, match):
    R = SO3.from_rotvec(np.random.default_rng(0).normal(size=(len(t), 3)) * 2.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match=match):
            RotationSpline(t, R)
        if t[1] > 1e-300:
            Slerp(t, R)  # piecewise geodesics need no fit: they still work
        else:
            with pytest.raises(InputError, match="ratios are within float range"):
                Slerp(t, R)


def test_a_translation_spline_past_float_range_is_refused_by_name():
    R = SO3.from_rotvec(np.zeros((3, 3)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        p = [[0.0, 0.0, 0.0], [1e308, 0.0, 0.0], [0.0, 0.0, 0.0]]
        with pytest.raises(InputError, match=r"translation spline overflows.* 1e\+308 m in 1 s"):
            SE3Spline([0.0, 1.0, 2.0], SE3(R, p))  # 6 Δp/h² overflowed (and norm() in the message)
        R4 = SO3.from_rotvec(np.zeros((4, 3)))  # rotations that need no fit
        with pytest.raises(InputError, match="within MAX_RATIO"):
            SE3Spline([0.0, 1e-200, 1.0, 2.0], SE3(R4, np.eye(4)[:, :3]))


def test_unlike_but_representable_intervals_still_give_the_spline():
    """1e-5 s beside 1 s: the C² spline spins ~1e4 rad on the long interval (honestly)."""
    t = np.array([0.0, 1e-5, 1.0, 2.0])
    R = SO3.from_rotvec(np.random.default_rng(0).normal(size=(4, 3)) * 2.0)
    sp = RotationSpline(t, R)
    assert np.array_equal(sp(t).as_matrix(), R.as_matrix())
    k = t[1:-1]
    left, right = sp.angular_acceleration(np.nextafter(k, -np.inf)), sp.angular_acceleration(k)
    np.testing.assert_allclose(left, right, rtol=0, atol=1e-6 * np.abs(right).max())


@pytest.mark.parametrize("make", [RotationSpline, Slerp, SE3Spline])
@pytest.mark.parametrize("t", [[-1e308, 1e308], [-1e308, 0.0, 1e308]])
def test_times_spanning_more_than_float_range_are_refused(make, t):
    R = SO3.from_rotvec(np.zeros((len(t), 3)))
    frames = SE3(R, np.zeros((len(t), 3))) if make is SE3Spline else R
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match="duration within float range"):
            make(t, frames)


def test_spans_of_1e300_s_work():
    t = np.array([0.0, 1e300, 1.5e300])
    R = SO3.from_rotvec([[0.0, 0.0, 0.0], [0.3, 0.1, 0.0], [0.2, 0.5, 0.4]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sp, unit = RotationSpline(t, R), RotationSpline(t / 1e300, R)
        tq = np.linspace(0.0, 1.5, 7)
        np.testing.assert_allclose(sp(tq * 1e300).as_matrix(), unit(tq).as_matrix(), atol=1e-14)
        w = sp.angular_velocity(tq * 1e300) * 1e300
        np.testing.assert_allclose(w, unit.angular_velocity(tq), atol=1e-13)
        assert np.abs(sp.angular_acceleration(tq * 1e300)).max() < 1e-290


def test_translations_whose_differences_overflow_are_refused():
    R = SO3.from_rotvec(np.zeros((2, 3)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match=r"differences are within float range.*keyframes 0, 1"):
            SE3Spline([0.0, 1.0], SE3(R, [[-1e308, 0.0, 0.0], [1e308, 0.0, 0.0]]))


def test_coeffs_evaluate_each_form_only_where_it_is_used():
    s = np.array([0.0, 0.1, 0.2499, 0.25, 4.0, 1e20, 1e100, np.nan])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = _coeffs(s)  # the series at 1e100 overflowed (then was discarded)
    for i, x in enumerate(s):
        one = _coeffs(np.array([x]))  # the same value, element by element
        for g, o in zip(got, one, strict=True):
            assert np.array_equal(g[i : i + 1], o, equal_nan=True)
    th = np.sqrt(s[3:7])
    np.testing.assert_allclose(got[0][3:7], (1 - np.cos(th)) / s[3:7], rtol=1e-13)
    np.testing.assert_allclose(got[1][3:7], (th - np.sin(th)) / th**3, rtol=1e-13)
    assert np.isnan([g[-1] for g in got]).all()


@pytest.mark.parametrize("boundary", ["natural", "chord"])
@pytest.mark.parametrize("scale", [1e-150, 1.0, 1e150])
def test_two_keyframes_give_the_geodesic_at_every_scale(boundary, scale):
    R = SO3.from_rotvec([[0.1, 0.0, 0.0], [0.3, 2.5, -1.0]])
    t = np.array([0.0, 2.0]) * scale
    tq = np.linspace(t[0], t[1], 11)
    sp, sl = RotationSpline(t, R, boundary=boundary), Slerp(t, R)
    np.testing.assert_allclose(sp(tq).as_matrix(), sl(tq).as_matrix(), atol=1e-15)
    w = sp.angular_velocity(tq) * scale
    np.testing.assert_allclose(w, np.broadcast_to(w[0], w.shape), atol=1e-15)
    np.testing.assert_allclose(sp.angular_acceleration(tq) * scale**2, 0.0, atol=1e-14)


def test_a_quaternion_and_its_negative_give_the_same_spline():
    rng = np.random.default_rng(7)
    q = rng.normal(size=(6, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    t = np.cumsum(rng.uniform(0.1, 1.0, 6))
    tq = np.linspace(t[0], t[-1], 25)
    sign = np.where(rng.random(6) < 0.5, -1.0, 1.0)[:, None]  # flip some keyframes only
    a, b = RotationSpline(t, SO3.from_quat(q)), RotationSpline(t, SO3.from_quat(sign * q))
    np.testing.assert_allclose(a(tq).as_matrix(), b(tq).as_matrix(), atol=1e-15)
    np.testing.assert_allclose(a.angular_velocity(tq), b.angular_velocity(tq), atol=1e-13)
