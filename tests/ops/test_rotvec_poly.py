"""The libm-free half-angle functions of the compiled rotation-vector loop
(``posekit.ops._scalar.half_angle_poly``) against mpmath at 40 digits: ``cos(θ/2)`` and
``sin(θ/2)/θ`` within 2 ulp (measured 1.3 and 1.6) of the exact values at the float θ = √θ²
over the whole range θ² ∈ [0, 22], densely near θ = π (where cos(θ/2) → 0 and must keep its
relative accuracy), at the branch point h = π/4, near 0 and at the ends; and beside libm's
(``half_angle_libm``, the numpy and one-element paths) to the same bound."""

import math

import mpmath as mp
import numpy as np
import pytest

from posekit.ops._scalar import HALF_ANGLE_POLY_MAX, half_angle_libm, half_angle_poly


def exact(theta2):
    with mp.workdps(40):
        t = mp.mpf(math.sqrt(theta2))
        if t == 0:
            return 1.0, 0.5
        return mp.cos(t / 2), mp.sin(t / 2) / t


def ulps(got, ref):
    with mp.workdps(40):
        r = mp.mpf(ref)
        return float(abs(mp.mpf(got) - r) / mp.mpf(np.spacing(abs(float(r)))))


def samples(rng):
    pi2 = math.pi**2
    return np.concatenate([
        rng.uniform(0.0, HALF_ANGLE_POLY_MAX, 1500),
        (math.pi - rng.uniform(0.0, 1e-4, 400) ** 2) ** 2,  # dense towards θ = π
        (math.pi / 2 * (1 + rng.uniform(-1e-6, 1e-6, 100))) ** 2,  # h = π/4: the branch point
        rng.uniform(0.0, 1e-3, 200) ** 4,  # near 0
        [0.0, 5e-324, 1e-300, 1e-16, 1e-6, pi2, np.nextafter(pi2, 0), (math.pi / 2) ** 2,
         HALF_ANGLE_POLY_MAX, 3 * math.pi**2 / 2],
    ])  # fmt: skip


@pytest.mark.parametrize("which", ["poly", "libm"])
def test_half_angle_within_2_ulp_of_mpmath(which, rng):
    worst = [0.0, 0.0]
    for t2 in samples(rng):
        t2 = float(t2)
        got = half_angle_poly(t2) if which == "poly" else half_angle_libm(t2, math.sqrt(t2))
        for j, (g, r) in enumerate(zip(got, exact(t2), strict=True)):
            worst[j] = max(worst[j], ulps(g, r))
    assert worst[0] <= 2.0 and worst[1] <= 2.0, worst


def test_poly_range_covers_every_logarithm_and_stays_reduced():
    # θ ≤ π (every log output) is inside; at the top the reduced argument π/2 − θ/2 stays ≥ −π/4
    assert math.pi**2 < HALF_ANGLE_POLY_MAX
    assert math.pi / 2 - math.sqrt(HALF_ANGLE_POLY_MAX) / 2 >= -math.pi / 4
    c, k = half_angle_poly(0.0)
    assert (c, k) == (1.0, 0.5)  # the identity exactly
