"""Rotation and SE3 splines: through keyframes, C², scipy's RotationSpline, derivatives."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from scipy.spatial.transform import RotationSpline as ScipySpline

from posekit.errors import InputError
from posekit.groups import SE3, SO3
from posekit.trajectory import RotationSpline, SE3Spline
from posekit.trajectory.spline import _coeffs, _rates


def keyframes(rng, K=12, step=0.8):
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.3, 1.5, K - 1))])
    rv = np.cumsum(rng.normal(0.0, step, (K, 3)), axis=0)
    return t, SO3.from_rotvec(rv, frames=("W", "B"))


def body_rate_fd(f, t, h=1e-6):
    R0, Rp, Rm = f(t).as_matrix(), f(t + h).as_matrix(), f(t - h).as_matrix()
    W = R0.T @ (Rp - Rm) / (2 * h)
    return np.array([W[2, 1], W[0, 2], W[1, 0]])


def test_passes_through_every_keyframe_exactly(rng):
    t, R = keyframes(rng)
    sp = RotationSpline(t, R)
    out = sp(t)
    assert out.frames == ("W", "B") and out.shape == (12,)
    np.testing.assert_array_equal(out.as_matrix(), R.as_matrix())  # τ = 0: exp(0) = I exactly
    np.testing.assert_allclose(sp(t[1:] - 1e-13).as_matrix(), R.as_matrix()[1:], atol=1e-12)


@pytest.mark.parametrize("boundary", ["natural", "chord"])
def test_is_c2_at_the_knots(rng, boundary):
    t, R = keyframes(rng)
    sp = RotationSpline(t, R, boundary=boundary)
    k = t[1:-1]
    for f in (sp.angular_velocity, sp.angular_acceleration):
        left, right = f(np.nextafter(k, -np.inf)), f(k)
        scale = np.max(np.abs(right))
        np.testing.assert_allclose(left, right, rtol=0, atol=1e-9 * scale)
    if boundary == "natural":
        np.testing.assert_allclose(sp.angular_acceleration(t[[0, -1]]), 0.0, atol=1e-9)


def test_rates_are_the_derivatives_of_the_curve(rng):
    t, R = keyframes(rng)
    sp = RotationSpline(t, R)
    for tq in rng.uniform(t[0] + 1e-3, t[-1] - 1e-3, 10):
        np.testing.assert_allclose(body_rate_fd(sp, tq), sp.angular_velocity(tq), atol=2e-8)
        h = 1e-6
        fd = (sp.angular_velocity(tq + h) - sp.angular_velocity(tq - h)) / (2 * h)
        np.testing.assert_allclose(fd, sp.angular_acceleration(tq), atol=5e-7)
        Rq = sp(tq).as_matrix()
        np.testing.assert_allclose(sp.angular_velocity(tq, "space"), Rq @ sp.angular_velocity(tq))


def test_jacobian_derivative_term_against_finite_differences(rng):
    from posekit.ops import so3_lie

    for scale in (1e-4, 0.3, 0.6, 2.0, 3.1):
        th, v = rng.normal(size=3), rng.normal(size=3)
        th *= scale / np.linalg.norm(th)
        h = 1e-6
        fd = (so3_lie.jac_right(th + h * v) - so3_lie.jac_right(th - h * v)) / (2 * h) @ v
        np.testing.assert_allclose(_rates(th, v, np.zeros(3))[1], fd, atol=1e-8)
    s = np.array([0.2499999, 0.25, 0.2500001])  # series and closed form meet continuously
    for c in _coeffs(s):
        assert np.ptp(c) < 1e-7 * np.max(np.abs(c))


def test_chord_boundary_is_scipys_construction_and_the_difference_is_measured(rng):
    t, R = keyframes(rng)
    ours = RotationSpline(t, R, boundary="chord")
    theirs = ScipySpline(t, Rotation.from_matrix(R.as_matrix()))
    tq = np.linspace(t[0], t[-1], 2001)
    # scipy stops its fixed point at a relative change of 1e-9; its acceleration then jumps
    # by up to ~1e-5 at the knots (measured, docs/motion.md), ours by < 1e-8: the curves
    # agree to that level
    np.testing.assert_allclose(ours(tq).as_matrix(), theirs(tq).as_matrix(), atol=1e-4)
    np.testing.assert_allclose(ours.angular_velocity(tq), theirs(tq, 1), atol=1e-3)
    np.testing.assert_allclose(ours.angular_acceleration(tq), theirs(tq, 2), atol=1e-2)
    ours_jumps = [
        np.abs(ours.angular_acceleration(k - 1e-12) - ours.angular_acceleration(k)).max()
        for k in t[1:-1]
    ]
    assert max(ours_jumps) < 1e-8
    natural = RotationSpline(t, R)
    assert np.abs(natural(tq).as_matrix() - ours(tq).as_matrix()).max() > 1e-3  # not the same


def test_two_keyframes_and_small_rotations(rng):
    R = SO3.from_rotvec([[0, 0, 0], [0, 0, 1e-9]])
    sp = RotationSpline([0.0, 1.0], R)
    np.testing.assert_allclose(sp(0.5).as_rotvec(), [0, 0, 5e-10], rtol=1e-6)
    R = SO3.from_rotvec([[0, 0, 0], [0, 0, 1.0]])
    sp = RotationSpline([0.0, 2.0], R, boundary="chord")
    np.testing.assert_allclose(sp.angular_velocity([0.0, 1.0, 2.0]), [[0, 0, 0.5]] * 3, atol=1e-15)


def test_nan_times_give_nan_and_bad_input_is_refused(rng):
    t, R = keyframes(rng, K=4)
    sp = RotationSpline(t, R)
    out = sp(np.array([t[1], np.nan]))
    assert np.isnan(out.as_matrix()[1]).all() and np.isfinite(out.as_matrix()[0]).all()
    with pytest.raises(InputError, match=r"within \[0, "):
        sp(t[-1] + 1.0)
    with pytest.raises(InputError, match="strictly increasing"):
        RotationSpline(t[::-1], R)
    with pytest.raises(InputError, match=r"shape \(4,\)"):
        RotationSpline(t[:3], R)
    with pytest.raises(InputError, match="boundary"):
        RotationSpline(t, R, boundary="clamped")


def test_se3_spline_through_poses_c2_and_rates(rng):
    t, R = keyframes(rng, K=9)
    p = rng.normal(size=(9, 3))
    X = SE3(R, p, frames=("W", "B"))
    sp = SE3Spline(t, X)
    np.testing.assert_array_equal(sp(t).as_matrix(), X.as_matrix())
    assert sp(t).frames == ("W", "B")
    np.testing.assert_allclose(
        sp(t[3] + 0.1).as_matrix()[:3, :3], sp.rotation(t[3] + 0.1).as_matrix()
    )
    k = t[1:-1]
    for f in (sp.linear_velocity, sp.linear_acceleration, sp.angular_acceleration):
        left, right = f(np.nextafter(k, -np.inf)), f(k)
        np.testing.assert_allclose(left, right, atol=1e-9 * np.max(np.abs(right)))
    np.testing.assert_allclose(sp.linear_acceleration(t[[0, -1]]), 0.0, atol=1e-12)
    tq, h = t[2] + 0.2, 1e-6
    fd = (sp(tq + h).as_matrix()[:3, 3] - sp(tq - h).as_matrix()[:3, 3]) / (2 * h)
    np.testing.assert_allclose(fd, sp.linear_velocity(tq), atol=1e-8)
    np.testing.assert_allclose(sp.angular_velocity(tq), sp.rotation.angular_velocity(tq))


def test_se3_translation_is_scipys_natural_cubic_spline(rng):
    from scipy.interpolate import CubicSpline

    t, R = keyframes(rng, K=7)
    p = rng.normal(size=(7, 3))
    sp = SE3Spline(t, SE3(R, p))
    tq = np.linspace(t[0], t[-1], 301)
    ref = CubicSpline(t, p, bc_type="natural")
    np.testing.assert_allclose(sp(tq).as_matrix()[:, :3, 3], ref(tq), atol=1e-12)
    np.testing.assert_allclose(sp.linear_velocity(tq), ref(tq, 1), atol=1e-11)
    clamped = SE3Spline(t, SE3(R, p), boundary="chord")
    bc = ((1, (p[1] - p[0]) / (t[1] - t[0])), (1, (p[-1] - p[-2]) / (t[-1] - t[-2])))
    np.testing.assert_allclose(
        clamped(tq).as_matrix()[:, :3, 3], CubicSpline(t, p, bc_type=bc)(tq), atol=1e-12
    )


def test_slerp_matches_scipy_and_is_exact_at_keyframes(rng):
    from scipy.spatial.transform import Slerp as ScipySlerp

    from posekit.trajectory import Slerp

    t, R = keyframes(rng, K=20, step=0.6)
    ours = Slerp(t, R)
    theirs = ScipySlerp(t, Rotation.from_matrix(R.as_matrix()))
    tq = np.linspace(t[0], t[-1], 1001)
    np.testing.assert_allclose(ours(tq).as_matrix(), theirs(tq).as_matrix(), atol=1e-12)
    np.testing.assert_array_equal(ours(t).as_matrix(), R.as_matrix())
    assert ours(t[3]).frames == ("W", "B")


def test_non_finite_keyframes_are_refused(rng):
    from posekit.trajectory import Slerp

    t, R = keyframes(rng, K=5)
    bad = SO3.from_rotvec(np.vstack([R.as_rotvec()[:2], [[np.nan, 0, 0]], R.as_rotvec()[3:]]))
    for cls in (RotationSpline, Slerp):
        with pytest.raises(InputError, match="keyframe 2"):
            cls(t, bad)
    with pytest.raises(InputError, match="keyframe 2"):
        SE3Spline(t, SE3(bad, np.zeros((5, 3))))
