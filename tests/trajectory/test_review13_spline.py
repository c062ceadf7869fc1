"""Review 13 (trajectory): the rotation spline's nonlinear knot equations are solved by Newton.

The ``(dJ_r/dt) θ'`` term was iterated to a fixed point, which diverges where keyframes turn
fast for their spacing: 2 rad turns about x, y, z at times 0, 1, 1.1, 2.1 raised "did not
converge", and random rotations with intervals of 0.1 to 10 s failed for 40 of 200 natural
and 15 of 200 chord splines, though a C² spline exists for each. Newton's method (the term
changes only the diagonal blocks of the system's Jacobian) converges there, to the same
spline as before wherever the fixed point converged.
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit import SE3, SO3
from posekit.trajectory import RotationSpline, SE3Spline
from posekit.trajectory.spline import _d_term, _rates


def _turns(angle):
    """Keyframes turning ``angle`` about body x, then y, then z."""
    R = [np.eye(3)]
    for axis in np.eye(3):
        R.append(R[-1] @ SO3.from_rotvec(angle * axis).as_matrix())
    return SO3.from_matrix(np.array(R))


def _assert_c2(sp, t, natural):
    k = np.asarray(t)[1:-1]
    for f in (sp.angular_velocity, sp.angular_acceleration):
        left, right = f(np.nextafter(k, -np.inf)), f(k)
        np.testing.assert_allclose(left, right, rtol=0, atol=1e-9 * np.max(np.abs(right)))
    if natural:
        scale = np.max(np.abs(sp.angular_acceleration(np.linspace(t[0], t[-1], 101))))
        np.testing.assert_allclose(sp.angular_acceleration(t[[0, -1]]), 0.0, atol=1e-9 * scale)


def test_fast_turns_between_slow_ones_give_a_c2_spline():
    t = np.array([0.0, 1.0, 1.1, 2.1])
    R = _turns(2.0)
    sp = RotationSpline(t, R)  # raised InputError: "did not converge"
    np.testing.assert_array_equal(sp(t).as_matrix(), R.as_matrix())
    _assert_c2(sp, t, natural=True)
    # the body rate is the derivative of the curve (central differences, 1e-6 s)
    tq, e = np.array([0.5, 1.05, 1.6]), 1e-6
    Rp, Rm, R0 = sp(tq + e).as_matrix(), sp(tq - e).as_matrix(), sp(tq).as_matrix()
    W = np.swapaxes(R0, -1, -2) @ (Rp - Rm) / (2 * e)
    fd = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=-1)
    np.testing.assert_allclose(sp.angular_velocity(tq), fd, rtol=0, atol=1e-6)


@pytest.mark.parametrize("boundary", ["natural", "chord"])
def test_random_rotations_with_uneven_intervals_all_fit(boundary):
    rng = np.random.default_rng(9)
    for _ in range(60):
        K = int(rng.integers(3, 10))
        R = SO3.from_quat(rng.normal(size=(K, 4)))
        t = np.cumsum(10 ** rng.uniform(-1.0, 1.0, K))  # intervals of 0.1 .. 10 s
        sp = RotationSpline(t, R, boundary=boundary)
        np.testing.assert_array_equal(sp(t).as_matrix(), R.as_matrix())
        _assert_c2(sp, t, natural=boundary == "natural")


def test_the_newton_jacobian_is_the_derivative_of_the_d_term():
    rng = np.random.default_rng(3)
    phi = rng.normal(size=(6, 3)) * np.array([[1e-3], [0.1], [0.4], [1.0], [2.5], [3.1]])
    v = rng.normal(size=(6, 3)) * 3.0
    D, dD = _d_term(phi, v)
    np.testing.assert_allclose(D, _rates(phi, v, np.zeros_like(v))[1], rtol=0, atol=1e-13)
    e = 1e-6
    fd = np.stack(
        [(_d_term(phi, v + e * u)[0] - _d_term(phi, v - e * u)[0]) / (2 * e) for u in np.eye(3)],
        axis=-1,
    )
    np.testing.assert_allclose(dD, fd, rtol=0, atol=1e-8)


@pytest.mark.parametrize("K", [2, 3, 7])
def test_se3_spline_translation_takes_the_boundary_too(K):
    """The docs said "a natural cubic spline of the translation" for every boundary; with
    ``boundary="chord"`` the translation's end velocities are the end chords (as documented
    now): scipy's ``CubicSpline`` with those first derivatives."""
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(K)
    t = np.cumsum(rng.uniform(0.3, 1.5, K))
    p = rng.normal(size=(K, 3))
    X = SE3(SO3.from_rotvec(rng.normal(size=(K, 3))), p)
    chords = ((1, (p[1] - p[0]) / (t[1] - t[0])), (1, (p[-1] - p[-2]) / (t[-1] - t[-2])))
    tq = np.linspace(t[0], t[-1], 41)
    for boundary, bc in (("natural", "natural"), ("chord", chords)):
        sp, ref = SE3Spline(t, X, boundary=boundary), CubicSpline(t, p, bc_type=bc)
        np.testing.assert_allclose(sp(tq).translation, ref(tq), rtol=0, atol=1e-12)
        np.testing.assert_allclose(sp.linear_velocity(tq), ref(tq, 1), rtol=0, atol=1e-11)
