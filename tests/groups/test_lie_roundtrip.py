"""SO(3) exp ∘ log on dense near-π samples, on the numpy and the compiled path (issue #11), and
where its error comes from.

Measured (docs/lie.md, "exp ∘ log near π"): on 4·10⁴ random rotations and 4·10⁴ rotations
with π − θ ≤ 1e-6, ``max |exp(log R) − R|`` is ≤ 1.6e-15 and exceeds 1e-15 on 0.1-0.5 % of the
samples, on both paths. The error splits (mpmath, 40 digits) into the input's own distance
from SO(3) (``R`` from ``matrix_from_quat`` or ``exp`` is orthonormal only to ~1e-15, and no
rotation is nearer to it than that) plus the rounding of exp's quaternion → matrix assembly,
each ≤ 9e-16; the trigonometric part (tan(θ/4), or cos(θ/2) with sin(θ/2)/θ) is not the cause:
the cos/sin variant was measured with more excess samples (0.75 %), not fewer. The strict
1e-15 on every sample is therefore not asserted; these tests hold the measured bounds.
"""

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from posekit import _fast
from posekit.ops import quat, so3

ULP1 = np.spacing(1.0)


@pytest.fixture(autouse=True, scope="module")
def compiled():
    assert _fast.load(), "numba is part of the test environment (requirements/test.txt)"
    was = _fast._STATE["enabled"]
    yield
    _fast._STATE["enabled"] = was


def on_path(path, fn, *args):
    (_fast.disable if path == "numpy" else _fast.enable)()
    try:
        return fn(*args)
    finally:
        _fast.enable()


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


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_exp_log_round_trip_near_pi_and_uniform(path, rng):
    uniform = quat.matrix_from_quat(quat.normalize(rng.standard_normal((20000, 4))))
    dense = on_path(path, so3.exp, near_pi(rng, 20000))
    for R in (uniform, dense):
        e = round_trip_error(path, R)
        assert e.max() <= 2e-15
        assert np.mean(e > 1e-15) < 0.01  # measured 0.1-0.5 %


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_exp_is_within_4_ulp_of_the_exact_rotation_near_pi(path, rng):
    w = np.concatenate([near_pi(rng, 60), near_pi(rng, 20, 1e-14), rng.uniform(-2, 2, (20, 3))])
    got = on_path(path, so3.exp, w)
    ref = np.stack([exact_exp(v) for v in w])
    assert np.abs(got - ref).max() <= 4 * ULP1  # measured ≤ 3.8 ulp of 1


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_the_round_trip_excess_is_the_inputs_distance_from_so3_plus_exps_rounding(path, rng):
    """For the worst samples, |exp(log R) − R| ≤ |exact_exp(log R) − R| + 4 ulp: log itself adds
    nothing beyond the input's own non-orthonormality (exact_exp(log R) is the rotation log
    found; its distance to R is at least R's distance from SO(3))."""
    R = quat.matrix_from_quat(quat.normalize(rng.standard_normal((5000, 4))))
    e = round_trip_error(path, R)
    worst = np.argsort(e)[-10:]
    w = on_path(path, so3.log, R[worst])
    for i, v in zip(worst, w, strict=True):
        log_part = np.abs(exact_exp(v) - R[i]).max()
        orth = np.abs(R[i].T @ R[i] - np.eye(3)).max()
        assert log_part <= orth + 2 * ULP1  # within R's own distance from SO(3)
        assert e[i] <= log_part + 4 * ULP1


@settings(max_examples=60, deadline=None, derandomize=True)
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
    assert round_trip_error(path, R).max() <= 2e-15
    back = on_path(path, so3.log, R)  # log returns θ ≤ π: the same vector or its π-partner
    assert np.all(np.abs(np.linalg.norm(back, axis=-1) - (np.pi - delta)) <= 4 * ULP1)
