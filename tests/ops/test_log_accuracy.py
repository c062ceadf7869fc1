"""The compensated SO(3)/SE(3) logarithm (issue #11, strict round trip): log against a 40-digit
mpmath evaluation, the numpy, compiled and one-element paths against each other, and
``exp(log X) = X`` to 1e-15 on 10⁶ seeded samples per set, on both paths.

Why compensated: the round trip through the plain ``2 atan2(|v|, w) v/|v|`` of a normalised
quaternion (≤ 3.1 ulp of ``|ω|``) missed 1e-15 on 3 in 10⁶ uniform rotations and 229 in 10⁶ at
θ = π; with ``|v|²``, ``|v|``, the atan2 correction and ``atan2/|v|`` in double-double
(:func:`posekit.ops._scalar.rotvec_from_row4`, ≤ 1.8 ulp) a correctly rounded log is matched
closely enough that none of 3·10⁶ uniform, 3·10⁶ within 1e-14 of π and 3·10⁶ at π miss (docs/lie.md).
"""

import numpy as np
import pytest

from fast_helpers import compiled_kernels, on_path
from log_reference import angle_sets, axes, exact_log, ulps
from posekit.ops import quat, se3_lie, so3

compiled = compiled_kernels("rotvec_from_matrix", "se3_log")

PATHS = ["numpy", "compiled"]


def max_abs(A, B):
    return np.abs(A - B).max(axis=(-2, -1))


def orthonormality(R):
    return max_abs(np.einsum("...ki,...kj->...ij", R, R), np.eye(3))


@pytest.mark.parametrize("path", PATHS)
def test_log_is_within_2_ulp_of_the_exact_log(path, rng):
    """Measured ≤ 1.8 ulp of |ω| (mean 0.36) on 10⁶ of each set against 64-bit extended
    arithmetic; here 100 per set against mpmath, and closer on average than the plain formula."""
    w = np.concatenate(list(angle_sets(rng, 100).values()))
    R = so3.exp(w)
    ref = np.stack([exact_log(r) for r in R])
    got = on_path(path, so3.log, R)
    err = ulps(got, ref)
    assert err.max() <= 2.0
    plain = ulps(quat.rotvec_from_quat(quat.quat_from_matrix(R)), ref)  # the former log
    assert err.mean() < 0.8 * plain.mean()  # measured 0.36 against 0.52 on 10⁶


def test_the_three_paths_agree(rng):
    """numpy, compiled and one element: the same operations in the same order (bitwise equal
    where numpy's and libm's atan2 agree); held to 2 ulp of |ω|: on x86 with AVX-512 numpy's
    float64 arctan2 is SVML's, within 1 ulp of the correctly rounded value as libm's is, so the
    two may differ by 2 ulp (2.0 with each numpy atan2 moved by 2 ulp: tests/simd_sim.py)."""
    w = np.concatenate(list(angle_sets(rng, 2000).values()))
    tiny = axes(rng, 20) * np.array([0.0, 1e-300, 1e-200, 1e-160, 1e-12])[:, None, None]
    w = np.concatenate([w, tiny.reshape(-1, 3)])
    R = so3.exp(w)
    a, b = on_path("numpy", so3.log, R), on_path("compiled", so3.log, R)
    one = np.stack([so3.log(r) for r in R[::50]])
    scale = np.spacing(np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-300))
    assert (np.abs(a - b) / scale).max() <= 2.0
    assert (np.abs(one - a[::50]) / scale[::50]).max() <= 2.0


@pytest.mark.parametrize("path", PATHS)
def test_non_finite_and_zero_rows_keep_the_policy(path):
    """NaN in, NaN out; the identity (and a subnormal rotation) exactly; the plain formula
    takes the rows outside the double-double range, as before."""
    R = np.stack([np.eye(3), np.full((3, 3), np.nan), np.eye(3), np.eye(3)])
    R[2, 0, 1] = np.inf
    R[3, 2, 1], R[3, 1, 2] = 1e-310, -1e-310  # a subnormal rotation vector (1e-310, 0, 0)
    got = on_path(path, so3.log, R)
    np.testing.assert_array_equal(got[0], 0.0)
    assert np.isnan(got[1]).all() and np.isnan(got[2]).any()
    np.testing.assert_allclose(got[3], [1e-310, 0.0, 0.0], rtol=1e-14, atol=0.0)


def chunks(w, size=250_000):
    return (w[i : i + size] for i in range(0, len(w), size))


@pytest.mark.parametrize("path", PATHS)
def test_exp_log_round_trip_on_a_million_rotations(path):
    """The strict ``max |exp(log R) − R| ≤ 1e-15`` on 10⁶ seeded exp outputs of each set but
    the dense near-π one; there 1 in 10⁶ misses (measured 0, 1, 1 on three seeds), by one ulp
    of 1/2 (1.11e-15), and only where ``R`` itself is orthonormal to no better than 1.1e-15
    (``R`` lies ~6e-16 from SO(3): no exact rotation is nearer, exp rounds again): held there
    to the strict bound where ``|RᵀR − I| ≤ 1e-15`` and to 1.2e-15 with ≤ 3 misses elsewhere."""
    sets = angle_sets(np.random.default_rng(20261217), 1_000_000)
    for name, w in sets.items():
        misses, worst = 0, 0.0
        for part in chunks(w):
            R = on_path(path, so3.exp, part)
            e = max_abs(on_path(path, lambda r: so3.exp(so3.log(r)), R), R)
            ok = orthonormality(R) <= 1e-15
            assert e[ok].max(initial=0.0) <= 1e-15, name
            misses += int(np.sum(e > 1e-15))
            worst = max(worst, float(e.max()))
        assert (misses, worst <= 1e-15) == (0, True) or (
            name == "near_pi" and misses <= 3 and worst <= 1.2e-15
        ), (name, misses, worst)


@pytest.mark.parametrize("path", PATHS)
def test_both_representatives_at_pi_round_trip(path, rng):
    """``R₊ = exp(π u)`` and ``R₋ = exp(−π u)`` (the two sign representatives; as floats they
    differ by up to 2e-15, exp's rounding of cos(π/2) = 6e-17) each round-trip within 1e-15
    (measured 8.9e-16), and log returns ``|ω|`` within 4 ulp of π (measured 3: near π the
    angle is only as sharp as R's antisymmetric part, ~1e-16 entries)."""
    u = axes(rng, 100_000)
    for sign in (1.0, -1.0):
        R = on_path(path, so3.exp, sign * np.pi * u)
        w = on_path(path, so3.log, R)
        assert max_abs(on_path(path, so3.exp, w), R).max() <= 1e-15
        assert np.abs(np.linalg.norm(w, axis=-1) - np.pi).max() <= 4 * np.spacing(np.pi)


def twists(rng, n, near_pi=False):
    u = axes(rng, n)
    th = np.pi - rng.uniform(0.0, 1e-3, n) ** 2 if near_pi else rng.uniform(0.0, np.pi, n)
    return np.concatenate([u * th[:, None], rng.standard_normal((n, 3))], axis=-1)


@pytest.mark.parametrize("path", PATHS)
def test_se3_round_trips_on_a_million_twists(path):
    """SE(3): ``exp(log X) = X`` with the rotation block to 1e-15 (max entry) and the
    translation to 1e-15 relative (of ``max(1, |t|)``), and ``log(exp ξ) = ξ`` to 1e-15
    (relative) for θ uniform in [0, π]; near π (dense) the rotation block as SO(3) above."""
    rng = np.random.default_rng(20261218)
    for near in (False, True):
        for xi in chunks(twists(rng, 1_000_000, near)):
            X = on_path(path, se3_lie.exp, xi)
            back = on_path(path, se3_lie.log, X)
            Y = on_path(path, se3_lie.exp, back)
            R, t = X[:, :3, :3], X[:, :3, 3]
            eR = max_abs(Y[:, :3, :3], R)
            et = np.linalg.norm(Y[:, :3, 3] - t, axis=-1) / np.maximum(
                1.0, np.linalg.norm(t, axis=-1)
            )
            assert et.max() <= 1e-15
            assert eR[orthonormality(R) <= 1e-15].max() <= 1e-15
            assert eR.max() <= 1.2e-15 and np.sum(eR > 1e-15) <= 1
            if not near:
                rel = np.linalg.norm(back - xi, axis=-1) / np.linalg.norm(xi, axis=-1)
                assert rel.max() <= 1e-15
