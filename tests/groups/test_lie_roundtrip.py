"""SO(3) exp ∘ log on dense near-π samples, on the numpy and the compiled path (issue #11), and
where its error comes from.

The causes of the old misses (exp(log R) − R above 1e-15 on 0.1-0.4 % of random rotations, up
to 1.55e-15), both in exp: (1) its diagonal entries written as ``1 − 2(q_j² + q_k²)/|q|²``, a
sum up to 2 rounded in [1, 2) (near θ = π every diagonal entry is there); they now come from the
normalised squares, ``(w² + q_i²) − (q_j² + q_k²)`` (:func:`posekit.ops._scalar.exp_matrix9`);
(2) ``w = 1 − tan²(θ/4)``, which cancels near π (58 misses in 10⁵ rotations within 1e-14 of
π); ``w = cos(θ/2)`` keeps its relative accuracy there (4 in 10⁵). Measured after both
(docs/lie.md): 1 in 10⁵ dense near-π rotations, 0-1 in 2·10⁵ uniform ones above 1e-15, all
≤ 1.11e-15; what was left then was log's rounding of the axis (~3 ulp in the matrix) plus
exp's, split here with mpmath. The compensated log (:func:`posekit.ops._scalar.rotvec_from_row4`)
removed that part: the strict bound now holds here except where R itself is orthonormal to no
better than 1.1e-15 (tests/ops/test_log_accuracy.py counts those on 10⁶). Inputs from
``matrix_from_quat`` (orthonormal only to 2e-15: no rotation is nearer to them than ~1e-15)
miss on ~0.05 %, by ≤ 1.33e-15.
"""

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fast_helpers import on_path
from posekit import _fast
from posekit.ops import quat, so3

ULP1 = np.spacing(1.0)


@pytest.fixture(autouse=True, scope="module")
def compiled():
    assert _fast.load(), "numba is part of the test environment (requirements/test.txt)"
    was = _fast._STATE["enabled"]
    yield
    _fast.enable() if was else _fast.disable()


def near_pi(rng, n, width=1e-6):
    axis = rng.standard_normal((n, 3))
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    theta = np.pi - rng.uniform(0.0, np.sqrt(width), n) ** 2  # dense towards π
    return axis * theta[:, None]


def round_trip_error(path, R):
    Y = on_path(path, lambda: so3.exp(so3.log(R)))
    return np.abs(Y - R).max(axis=(-2, -1))


def exact_exp(w):
    """Rodrigues in 40-digit arithmetic of the float vector ``w``, rounded to float64."""
    with mp.workdps(40):
        v = [mp.mpf(float(c)) for c in w]
        t = mp.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
        W = mp.matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
        E = mp.eye(3) + (mp.sin(t) / t) * W + ((1 - mp.cos(t)) / t**2) * (W * W)
        return np.array([[float(E[i, j]) for j in range(3)] for i in range(3)])


def uniform_rotvecs(rng, n):
    v = rng.standard_normal((n, 3))
    return v * (rng.uniform(0.0, np.pi, n) / np.linalg.norm(v, axis=-1))[:, None]


def orthonormality(R):
    return np.abs(np.einsum("...ki,...kj->...ij", R, R) - np.eye(3)).max(axis=(-2, -1))


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_exp_log_round_trip_is_within_1e_15(path, rng):
    """The issue's strict bound on every sample whose ``RᵀR − I`` is within 1e-15: exp(ω) near
    π (dense, π − θ ≤ 1e-6) and for θ in [0, π]. The one sample here beyond it (RᵀR − I =
    1.1e-15: R lies ~5e-16 from SO(3), exp adds its own rounding) misses by one ulp of 1/2
    (1.11e-15); tests/ops/test_log_accuracy.py counts such samples on 10⁶."""
    for w in (near_pi(rng, 20000), uniform_rotvecs(rng, 5000)):
        R = on_path(path, so3.exp, w)
        e = round_trip_error(path, R)
        assert e[orthonormality(R) <= 1e-15].max() <= 1e-15
        assert e.max() <= 1.2e-15


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_exp_log_round_trip_within_1e_14_of_pi(path, rng):
    """At π − θ ≤ 1e-14 and at π exactly: the strict bound (before the compensated log, its
    rounding of the axis left 4 in 10⁵ above 1e-15, by ≤ 1.11e-15)."""
    w = near_pi(rng, 20000, 1e-14)
    w = np.concatenate([w, np.pi * w[:5000] / np.linalg.norm(w[:5000], axis=-1, keepdims=True)])
    e = round_trip_error(path, on_path(path, so3.exp, w))
    assert e.max() <= 1e-15


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_exp_log_round_trip_on_large_samples(path, rng):
    """10⁵ uniform exp samples: the strict bound (0 misses in 3·10⁶ measured, docs/lie.md);
    inputs from matrix_from_quat (less orthonormal) miss rarely, by ≤ 1.33e-15."""
    R = on_path(path, so3.exp, uniform_rotvecs(rng, 100000))
    e = round_trip_error(path, R)
    assert e.max() <= 1e-15
    Q = quat.matrix_from_quat(quat.normalize(rng.standard_normal((20000, 4))))
    e = round_trip_error(path, Q)
    assert e.max() <= 1.4e-15 and np.mean(e > 1e-15) < 2e-3  # measured 0.05 %


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_exp_is_within_4_ulp_of_the_exact_rotation_near_pi(path, rng):
    w = np.concatenate([near_pi(rng, 60), near_pi(rng, 20, 1e-14), rng.uniform(-2, 2, (20, 3))])
    got = on_path(path, so3.exp, w)
    ref = np.stack([exact_exp(v) for v in w])
    assert np.abs(got - ref).max() <= 4 * ULP1  # measured ≤ 3.8 ulp of 1


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_the_round_trip_excess_is_the_inputs_distance_from_so3_plus_exps_rounding(path, rng):
    """Inputs from matrix_from_quat (orthonormal to ~1e-15): for the worst round trips,
    |exp(log R) − R| ≤ |exact_exp(log R) − R| + 4 ulp, and that log part is within R's own
    distance from SO(3) (exact_exp(log R) is the rotation log found; no rotation is nearer to R
    than R's distance from SO(3))."""
    R = quat.matrix_from_quat(quat.normalize(rng.standard_normal((5000, 4))))
    e = round_trip_error(path, R)
    worst = np.argsort(e)[-10:]
    w = on_path(path, so3.log, R[worst])
    for i, v in zip(worst, w, strict=True):
        log_part = np.abs(exact_exp(v) - R[i]).max()
        orth = np.abs(R[i].T @ R[i] - np.eye(3)).max()
        assert log_part <= orth + 2 * ULP1  # within R's own distance from SO(3)
        assert e[i] <= log_part + 4 * ULP1


@settings(max_examples=200, deadline=None, derandomize=True)
@given(
    st.floats(0.0, 1e-3),
    st.floats(-np.pi, np.pi),
    st.floats(0.0, np.pi),
    st.sampled_from(["numpy", "compiled"]),
)
def test_round_trip_near_pi_hypothesis(delta, lon, colat, path):
    axis = np.array([np.sin(colat) * np.cos(lon), np.sin(colat) * np.sin(lon), np.cos(colat)])
    w = np.tile(axis * (np.pi - delta), (2, 1))  # a batch of two: the batch kernels
    R = on_path(path, so3.exp, w)
    assert round_trip_error(path, R).max() <= 1e-15
    back = on_path(path, so3.log, R)  # log returns θ ≤ π: the same vector or its π-partner
    assert np.all(np.abs(np.linalg.norm(back, axis=-1) - (np.pi - delta)) <= 4 * ULP1)
