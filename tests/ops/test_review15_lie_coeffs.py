"""Review 15 (the Lie calculus): the scalar coefficients of the Jacobians at their series
switch points and at huge angles, against 50-digit (and, at huge angles, 800-digit) mpmath.

Found: ``q3 = (2θ − 3 sin θ + θ cos θ)/(2θ⁵)`` switched from its series to the closed form at
``s = θ² = 1`` where the closed form cancels ~90 ulp (136 measured just above the switch; ``q2``
~20): a jump of two orders of magnitude in the error. And the closed forms divided by ``θ³``,
``θ⁴``, ``θ⁵`` in one go: ``θ⁴`` overflows at ``|ω| ≈ 1.1e77``, ``θ³`` at ``5.6e102``, so
``sinc3``, ``q2`` flushed to 0 there while ``θ²`` is still finite: ``J_l(ω)`` of SO(3) came back
as the zero matrix at ``|ω| = 1e103`` (true: ``≈ u uᵀ``) and SE(3)'s ``Q`` block off by ~|v|.
"""

import math

import mpmath as mp
import numpy as np
import pytest

from posekit import SE3, SO3
from posekit.ops import _lie_coeffs as cf
from posekit.ops import se3_lie, so3_lie

EPS = 2.0**-52
NAMES = ["sinc", "cosc", "sinc3", "q2", "q3", "half_cot", "cotc"]


def _ref(name: str, s: float) -> mp.mpf:
    with mp.workdps(50):
        t = mp.sqrt(mp.mpf(s))
        return {
            "sinc": lambda: mp.sin(t) / t,
            "cosc": lambda: (1 - mp.cos(t)) / t**2,
            "sinc3": lambda: (t - mp.sin(t)) / t**3,
            "q2": lambda: (t * t + 2 * mp.cos(t) - 2) / (2 * t**4),
            "q3": lambda: (2 * t - 3 * mp.sin(t) + t * mp.cos(t)) / (2 * t**5),
            "half_cot": lambda: (t / 2) * mp.cot(t / 2),
            "cotc": lambda: (1 - (t / 2) * mp.cot(t / 2)) / t**2,
        }[name]()


def _ulp_err(got: float, want: mp.mpf) -> float:
    with mp.workdps(50):
        return float(abs(mp.mpf(got) - want) / abs(want)) / EPS


@pytest.mark.parametrize("switch", [1e-6, 1.0, 6.0])
def test_every_coefficient_is_within_a_few_ulp_on_both_sides_of_each_switch(switch):
    """Both sides of each threshold (10 values within 1e-11 relative): ≤ 3 ulp, ``cotc`` ≤ 8
    (its closed form cancels ~12x at θ = 1). Before: ``q3`` 136 ulp, ``q2`` 16 just above 1."""
    below = [switch * (1 - k * 1e-12) for k in range(1, 6)]
    above = [switch * (1 + k * 1e-12) for k in range(0, 5)]
    s = np.array(below + above)
    for name in NAMES:
        limit = 8.0 if name == "cotc" else 3.0
        arr = getattr(cf, name)(s)
        one = [cf.all_floats(float(x))[NAMES.index(name)] for x in s]
        for x, a, o in zip(s.tolist(), arr.tolist(), one, strict=True):
            want = _ref(name, x)
            assert _ulp_err(a, want) <= limit, (name, x, _ulp_err(a, want))
            assert _ulp_err(o, want) <= limit, (name, x, _ulp_err(o, want))


def test_q_coefficients_are_accurate_between_the_old_and_new_switch():
    """Seeded ``s`` in [1, 9]: ``q2``, ``q3`` within 3 ulp (before: up to ~90 in [1, 2])."""
    s = np.random.default_rng(15).uniform(1.0, 9.0, 120)
    for name in ("q2", "q3"):
        got = getattr(cf, name)(s)
        errs = [_ulp_err(g, _ref(name, x)) for x, g in zip(s.tolist(), got.tolist(), strict=True)]
        assert max(errs) <= 3.0, (name, max(errs))


def _so3_jl_ref(w: np.ndarray) -> np.ndarray:
    with mp.workdps(400):
        v = [mp.mpf(float(x)) for x in w]
        t = mp.sqrt(sum(x * x for x in v))
        a, b, c = mp.sin(t) / t, (1 - mp.cos(t)) / t**2, (t - mp.sin(t)) / t**3
        W = [[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]]
        return np.array(
            [
                [float(a * (i == j) + b * W[i][j] + c * v[i] * v[j]) for j in range(3)]
                for i in range(3)
            ]
        )


def _se3_q_ref(w: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Barfoot (2017) eq. 7.86 as matrix products, 800 digits (the terms cancel to |v|/θ)."""
    with mp.workdps(800):
        wm, vm = [mp.mpf(float(x)) for x in w], [mp.mpf(float(x)) for x in r]

        def hat(a):
            return mp.matrix([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])

        t = mp.sqrt(sum(x * x for x in wm))
        P, V = hat(wm), hat(vm)
        c1 = (t - mp.sin(t)) / t**3
        c2 = (t * t + 2 * mp.cos(t) - 2) / (2 * t**4)
        c3 = (2 * t - 3 * mp.sin(t) + t * mp.cos(t)) / (2 * t**5)
        Q = (
            V / 2
            + c1 * (P * V + V * P + P * V * P)
            + c2 * (P * P * V + V * P * P - 3 * P * V * P)
            + c3 * (P * V * P * P + P * P * V * P)
        )
        return np.array([[float(Q[i, j]) for j in range(3)] for i in range(3)])


U = np.array([0.6, 0.8, 0.0])
V = np.array([1.0, -2.0, 0.5])


@pytest.mark.parametrize("theta", [1e80, 1e103, 1e120, 1e150])
def test_so3_jacobian_at_huge_angles_is_not_flushed_to_zero(theta):
    """``J_l(θu) → u uᵀ`` as θ grows (``(θ − sin θ)/θ³ · θ² uuᵀ``); it was the zero matrix from
    ``θ³`` overflowing at 5.6e102. Right = transpose; one element and batch alike."""
    w = theta * U
    want = _so3_jl_ref(w)
    assert np.abs(want - np.outer(U, U)).max() < 1e-15  # the reference is what it should be
    for J in (so3_lie.jac_left(w), so3_lie.jac_left(w[None])[0], SO3.jac_left(w)):
        np.testing.assert_allclose(J, want, rtol=0, atol=4 * EPS)
    np.testing.assert_allclose(so3_lie.jac_right(w), want.T, rtol=0, atol=4 * EPS)


@pytest.mark.parametrize("theta", [1e70, 1e80, 1e110, 1e150])
def test_se3_q_block_at_huge_angles_is_right_to_eps_of_v(theta):
    """SE(3)'s ``Q`` is ~|v|/θ there (O(|v|) terms cancelling); with ``θ⁴`` overflowing at
    1.1e77 it was off by ~|v| (1.1 at 1e80). Now within a few eps·|v|, one element and batch."""
    xi = np.r_[theta * U, V]
    want = _se3_q_ref(xi[:3], V)
    tol = 8 * EPS * np.linalg.norm(V)
    for J in (se3_lie.jac_left(xi), se3_lie.jac_left(xi[None])[0], SE3.jac_left(xi)):
        np.testing.assert_allclose(J[3:, :3], want, rtol=0, atol=tol)
        np.testing.assert_allclose(J[:3, :3], _so3_jl_ref(xi[:3]), rtol=0, atol=4 * EPS)


def test_past_the_overflow_of_theta_squared_it_stays_nan():
    """``|ω| > 1.3e154`` (θ² = inf): NaN, as documented (unchanged)."""
    assert np.isnan(so3_lie.jac_left(1e155 * U)).all()
    assert np.isnan(se3_lie.jac_left(np.r_[1e155 * U, V])).all()
    assert all(math.isnan(c) for c in cf.all_floats(math.inf))


@pytest.mark.parametrize("omega", [1e110, -1e130])
def test_se2_jacobian_column_at_huge_angles_is_not_flushed_to_zero(omega):
    """``J_l[1:, 0] = ((ω − sin ω)/ω²) v + ((1 − cos ω)/ω²) (v_y, −v_x)`` ≈ v/ω there; with
    ``θ³`` overflowing (``sinc3 = 0``) it came back as 0 beside a V block of the same size."""
    from posekit.ops import se2_lie

    xi = np.array([omega, 1.5, -0.5])
    with mp.workdps(400):
        w = mp.mpf(omega)
        g1, g2 = (w - mp.sin(w)) / w**2, (1 - mp.cos(w)) / w**2
        want = [float(g1 * 1.5 + g2 * -0.5), float(g1 * -0.5 - g2 * 1.5)]
    for J in (se2_lie.jac_left(xi), se2_lie.jac_left(xi[None])[0]):
        np.testing.assert_allclose(J[1:, 0], want, rtol=1e-14, atol=0)
