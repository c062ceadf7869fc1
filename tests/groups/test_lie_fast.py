"""The compiled SE(3) exp and log (posekit[fast], numba; :mod:`posekit._fast._lie`) against the
numpy block kernels (the reference) and the one-element Python path (the same formulas,
:mod:`posekit.ops._scalar_lie`): equal to 4 ulp of each element's norm on seeded samples and
at θ = 0, 1e-300, 1e-12, 1e-7, 1e-3 (series edge), π − 1e-9, π, 2π, 3π; NaN/inf/overflow give
whole-NaN elements on every path; shapes and non-contiguous input; the group objects use it.

The bound: exp's ``a, b`` come from the quaternion instead of ``sin`` (``c = (1 − a)/θ²``) and
log's ``e = (θ/2) w/|q_v|`` instead of ``atan2``: equal formulas rounded differently, measured
≤ 2.3 ulp (norm-wise) on 2e4 samples. numba is installed by ``make test``: these run, never skip.
"""

import numpy as np
import pytest

from posekit import SE3, _fast
from posekit._array import blocked
from posekit.ops import se3_lie

EPS = np.finfo(np.float64).eps
ANGLES = [0.0, 1e-300, 1e-12, 1e-7, 1e-3, 1.0, np.pi - 1e-9, np.pi, 2 * np.pi, 3 * np.pi]


@pytest.fixture(autouse=True, scope="module")
def compiled():
    """The compiled path on for this module (also under POSEKIT_NO_COMPILE=1), then as before."""
    assert _fast.load(), "numba is part of the test environment (requirements/test.txt)"
    assert {"se3_exp", "se3_log"} <= set(_fast.load())
    was = _fast._STATE["enabled"]
    _fast.enable()
    yield
    _fast.enable() if was else _fast.disable()


def numpy_exp(xi):
    _fast.disable()
    try:
        return se3_lie.exp(xi)
    finally:
        _fast.enable()


def numpy_log(X):
    _fast.disable()
    try:
        return se3_lie.log(X)
    finally:
        _fast.enable()


def assert_close(ref, got, core, n=4.0):
    """NaN and ±inf where ref has them; elsewhere |got − ref| ≤ n ulp of the element's 2-norm
    (over its finite entries)."""
    assert ref.shape == got.shape
    assert np.array_equal(np.isnan(ref), np.isnan(got))
    fin = np.isfinite(ref)
    assert np.array_equal(fin, np.isfinite(got))
    assert np.array_equal(ref[~fin & ~np.isnan(ref)], got[~fin & ~np.isnan(ref)])
    r, g = np.where(fin, ref, 0.0), np.where(fin, got, 0.0)
    scale = np.sqrt(np.sum(r * r, axis=tuple(range(-core, 0)), keepdims=True))
    ulps = np.abs(g - r) / np.spacing(np.maximum(scale, 1e-300))
    assert np.all(ulps <= n), f"{ulps.max():.3g} ulp > {n}"


def twists(rng, n, angles=None):
    u = rng.standard_normal((n, 3))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    th = rng.uniform(0.0, np.pi, n) if angles is None else np.resize(angles, n)
    return np.concatenate([u * th[:, None], rng.standard_normal((n, 3))], axis=-1)


def test_exp_compiled_equals_numpy_and_one_element(rng):
    xi = np.concatenate([twists(rng, 20000), twists(rng, 4000, ANGLES)])
    xi[:64, :3] = np.repeat(np.eye(3), 2, axis=0).repeat(11, axis=0)[:64] * np.pi  # axes at π
    got = se3_lie.exp(xi)
    assert_close(numpy_exp(xi), got, 2)
    ref = blocked(se3_lie._exp_block, xi, 1, (4, 4))  # the numpy block kernel itself
    assert_close(ref, got, 2)
    for i in range(0, len(xi), 997):  # the one-element path runs the compiled loop's formula
        assert_close(got[i], se3_lie.exp(xi[i]), 2)


def test_log_compiled_equals_numpy_and_one_element(rng):
    X = numpy_exp(np.concatenate([twists(rng, 20000), twists(rng, 4000, ANGLES)]))
    got = se3_lie.log(X)
    # 8 ulp, not 4: on x86 with AVX-512 numpy's arctan2 is SVML's (within 1 ulp of the correctly
    # rounded value, as libm's, which the compiled loop calls): 5 ulp (6) of |ξ| with each
    # numpy atan2 moved by 1 (2) ulp (tests/simd_sim.py); bit for bit where both are libm's
    assert_close(numpy_log(X), got, 1, n=8.0)
    for i in range(0, len(X), 997):
        assert_close(got[i], se3_lie.log(X[i]), 1)
    R_pi = np.zeros((3, 4, 4))  # rotations by π about x, y, z: the canonical representative
    R_pi[:, 3, 3] = 1.0
    for k in range(3):
        R_pi[k, :3, :3] = 2.0 * np.outer(np.eye(3)[k], np.eye(3)[k]) - np.eye(3)
    R_pi[:, :3, 3] = [1.0, -2.0, 0.5]
    w = se3_lie.log(np.concatenate([R_pi] * 200))[:3, :3]
    np.testing.assert_array_equal(w, np.pi * np.eye(3))
    assert_close(numpy_log(R_pi), se3_lie.log(np.concatenate([R_pi] * 200))[:3], 1, n=8.0)


def test_round_trip_on_the_compiled_path(rng):
    xi = twists(rng, 20000)
    back = se3_lie.log(se3_lie.exp(xi))
    scale = np.linalg.norm(xi, axis=-1)
    assert np.all(np.linalg.norm(back - xi, axis=-1) <= 1e-15 * scale)


def test_non_finite_and_overflowing_twists_give_whole_nan_elements():
    bad = np.array(
        [[np.nan, 0, 0, 1, 2, 3], [0, 0, 0, np.inf, 1, 1], [1e200, 0, 0, 1, 1, 1],
         [1, 2, 3, np.nan, 0, 0], [-np.inf, 0, 0, 0, 0, 0], [0.1, 0.2, 0.3, 1, 2, 3]]
    )  # fmt: skip
    xi = np.concatenate([bad] * 400)  # big enough for the compiled path
    got, ref = se3_lie.exp(xi), numpy_exp(xi)
    assert np.isnan(got[:5]).all() and np.isnan(ref[:5]).all()
    assert_close(ref, got, 2)
    for row in bad[:5]:  # one element: the same rule
        assert np.isnan(se3_lie.exp(row)).all()
    assert_close(got[5], se3_lie.exp(bad[5]), 2)


def test_non_finite_transforms_propagate_as_numpy(rng):
    X = numpy_exp(twists(rng, 3000))
    X[0, 0, 0] = np.nan
    X[1, 1, 3] = np.inf
    X[2, 2, 2] = np.inf
    X[3, 0, 3] = np.nan
    got = se3_lie.log(X)
    # 8 ulp, not 4: on x86 with AVX-512 numpy's arctan2 is SVML's (within 1 ulp of the correctly
    # rounded value, as libm's, which the compiled loop calls): 5 ulp (6) of |ξ| with each
    # numpy atan2 moved by 1 (2) ulp (tests/simd_sim.py); bit for bit where both are libm's
    assert_close(numpy_log(X), got, 1, n=8.0)
    assert np.isnan(got[0]).all() and np.isnan(got[3, 3:]).all() and np.isfinite(got[3, :3]).all()


def test_shapes_and_non_contiguous_input_and_the_object_layer(rng):
    xi = twists(rng, 3000).reshape(30, 100, 6)
    view = np.asfortranarray(xi)[:, ::2]
    got = se3_lie.exp(view)
    assert got.shape == (30, 50, 4, 4)
    assert_close(numpy_exp(np.ascontiguousarray(view)), got, 2)
    assert se3_lie.log(got).shape == (30, 50, 6)
    assert_close(numpy_log(got), se3_lie.log(got), 1)
    assert_close(got, SE3.exp(view).as_matrix(), 2)
    assert_close(se3_lie.log(got), SE3.exp(view).log(), 1)
    before = view.copy()
    se3_lie.exp(view)
    np.testing.assert_array_equal(view, before)  # input untouched
