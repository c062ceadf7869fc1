"""The numpy log's Newton step on the half angle (:func:`posekit.ops._so3_log._newton`), taken
where ``np.arctan2`` is not libm's (SVML on x86 with AVX-512, found by
:func:`posekit.ops._so3_log.arctan2_is_libm`): forced on here, with ``np.arctan2`` moved by up
to 2 ulp (as tests/simd_sim.py's stress setting), and held to the claims of the compensated log
(within 2 ulp of the exact log, exp∘log within 1e-15, the paths within 2 ulp of each other) at
the edge cases too. References: 40-digit mpmath (tests/log_reference.py).
"""

import math

import mpmath as mp
import numba.np.npyimpl  # noqa: F401  (numba's ufunc tables, read before np.arctan2 is patched)
import numpy as np
import pytest

from fast_helpers import compiled_kernels, on_path
from log_reference import angle_sets, axes, exact_log, exact_row_log, moved_arctan2, ulps
from posekit.ops import _so3_log, quat, se3_lie, so3

compiled = compiled_kernels("rotvec_from_matrix", "se3_log")


@pytest.fixture
def refined(monkeypatch):
    """The Newton step on, ``np.arctan2`` moved by up to 2 ulp (not correctly rounded)."""
    monkeypatch.setitem(_so3_log._STATE, "refine", True)
    monkeypatch.setattr(np, "arctan2", moved_arctan2(2))


def libm_arctan2(y, x):
    """``math.atan2`` elementwise: an ``np.arctan2`` that is libm's on any CPU."""
    y, x = np.broadcast_arrays(np.asarray(y, dtype=np.float64), np.asarray(x, dtype=np.float64))
    got = [math.atan2(a, b) for a, b in zip(y.ravel().tolist(), x.ravel().tolist(), strict=True)]
    return np.array(got).reshape(y.shape)


def rows_log(rows):
    """:func:`posekit.ops._so3_log.write_rotvec_compensated` of rows ``(m, 4)``."""
    out = np.empty((len(rows), 3))
    w, x, y, z = (np.ascontiguousarray(c) for c in rows.T)
    _so3_log.write_rotvec_compensated(w, x, y, z, out)
    return out


def test_the_probe_tells_libm_from_a_moved_arctan2(monkeypatch):
    monkeypatch.setattr(np, "arctan2", libm_arctan2)
    assert _so3_log.arctan2_is_libm()
    for k in (1, 2):
        monkeypatch.setattr(np, "arctan2", moved_arctan2(k))
        assert not _so3_log.arctan2_is_libm()


def test_the_probe_on_this_numpy_never_claims_libm_wrongly():
    """Where the probe says libm, numpy's arctan2 equals math.atan2 on 2·10⁴ other pairs too
    (the plain numpy of an AVX2 or ARM machine: the probe says libm and the step stays off)."""
    rng = np.random.default_rng(7)
    y, x = rng.standard_normal((2, 20000)) * np.exp(rng.uniform(-30.0, 30.0, (2, 20000)))
    same = np.array_equal(np.arctan2(y, x), libm_arctan2(y, x))
    assert same or not _so3_log.arctan2_is_libm()


@pytest.mark.parametrize(("arctan2", "on"), [(libm_arctan2, False), (moved_arctan2(1), True)])
def test_the_flag_is_probed_on_the_first_batch(monkeypatch, rng, arctan2, on):
    monkeypatch.setitem(_so3_log._STATE, "refine", None)
    monkeypatch.setattr(np, "arctan2", arctan2)
    on_path("numpy", so3.log, so3.exp(axes(rng, 5)))
    assert _so3_log._STATE["refine"] is on


def half_angle_rows(rng, n):
    """Rows ``(w, v)`` of scale 1-4 with the half angle φ uniform in [0, π/2], small
    (log-uniform in [1e-9, 1]), within 1e-6 of π/2 and at π/2 (w = 0)."""
    phi = np.concatenate(
        [
            rng.uniform(0.0, np.pi / 2, n),
            np.exp(rng.uniform(-20.0, 0.0, n)),
            np.pi / 2 - rng.uniform(0.0, 1e-3, n) ** 2,
            np.full(n, np.pi / 2),
        ]
    )
    scale = rng.uniform(1.0, 4.0, len(phi))
    v = axes(rng, len(phi)) * (np.sin(phi) * scale)[:, None]
    w = np.where(phi == np.pi / 2, 0.0, np.cos(phi) * scale)
    return w, v


@pytest.mark.parametrize("k", [-3, -1, 0, 1, 3])
def test_the_newton_half_angle_ignores_atan2s_last_bits(rng, k):
    """``a + a_lo`` within 0.7 ulp of ``φ = atan2(|v|, |w|)`` (40 digits) whatever ``a``'s error
    (k ulp here; measured max 0.60, mean 0.15; a correctly rounded atan2 alone: 0.52, 0.18)."""
    w, v = half_angle_rows(rng, 150)
    aw = np.abs(w)
    s, n, n_lo = _so3_log._norm(*v.T.copy())
    a = (np.arctan2(n, aw).view(np.int64) + k).view(np.float64)
    a_lo = _so3_log._newton(a, n, n_lo, aw, s)
    with mp.workdps(40):
        err = [
            float(mp.mpf(hi) + mp.mpf(lo) - mp.atan2(mp.norm([mp.mpf(c) for c in r]), mp.mpf(b)))
            / np.spacing(hi)
            for hi, lo, r, b in zip(a, a_lo, v, aw, strict=True)
        ]
    err = np.abs(err)
    assert err.max() <= 0.7 and err.mean() <= 0.25


def test_the_refined_log_is_within_2_ulp_of_the_exact_log(refined, rng):
    """As test_log_accuracy's bound, with each atan2 up to 2 ulp off (the first-order
    correction then reaches 3 ulp and its mean error doubles)."""
    w = np.concatenate(list(angle_sets(rng, 100).values()))
    R = so3.exp(w)
    ref = np.stack([exact_log(r) for r in R])
    err = ulps(on_path("numpy", so3.log, R), ref)
    assert err.max() <= 2.0
    plain = ulps(quat.rotvec_from_quat(quat.quat_from_matrix(R)), ref)
    assert err.mean() < 0.8 * plain.mean()


def test_the_refined_log_barely_depends_on_atan2(monkeypatch, rng):
    """The same rotations through the step with atan2 correctly rounded and 2 ulp off: within
    1 ulp of |ω| of each other (the first-order formula: up to 2-3)."""
    monkeypatch.setitem(_so3_log._STATE, "refine", True)
    R = so3.exp(np.concatenate(list(angle_sets(rng, 2000).values())))
    monkeypatch.setattr(np, "arctan2", libm_arctan2)
    a = on_path("numpy", so3.log, R)
    monkeypatch.setattr(np, "arctan2", moved_arctan2(2))
    b = on_path("numpy", so3.log, R)
    assert (np.abs(a - b) / np.spacing(np.linalg.norm(a, axis=-1, keepdims=True))).max() <= 1.0


def test_edge_rows_against_the_exact_log(refined, rng):
    """θ → 0 (down to the double-double range's edge, |v|² just above 1e-270), θ near π and
    exactly π (w = 0, the canonical sign), π/2 (φ = π/4, where the step changes side): within
    2 ulp of |ω| of the 40-digit log."""
    u = axes(rng, 30)
    rows = [np.concatenate([[4.0], 2e-135 * u[0]])]
    for phi in (1e-12, 1e-7, 1e-3, np.pi / 4, np.pi / 2 - 1e-9, np.pi / 2 - 1e-15):
        rows += [np.concatenate([[3.0 * np.cos(phi)], 3.0 * np.sin(phi) * c]) for c in u[:5]]
    rows += [np.concatenate([[0.0], c]) for c in u]
    rows = np.array(rows)
    got = rows_log(rows)
    ref = np.stack([exact_row_log(r) for r in rows])
    assert ulps(got, ref).max() <= 2.0
    at_pi = np.linalg.norm(got[-30:], axis=-1)
    assert np.abs(at_pi - np.pi).max() <= np.spacing(np.pi)


def test_q_and_minus_q_give_the_same_bits_and_scalings_the_same_vector(refined, rng):
    """``q`` and ``−q`` give the same vector bit for bit (at w = 0 both signs the canonical
    one); ``2^±400 q`` (every operation but atan2 scales exactly, and atan2 is not trusted)
    the same to 1 ulp of |ω|, and bit for bit with a libm atan2."""
    w, v = half_angle_rows(rng, 200)
    rows = np.concatenate([w[:, None], v], axis=-1)
    ref = rows_log(rows)
    np.testing.assert_array_equal(rows_log(-rows), ref)
    scale = np.spacing(np.linalg.norm(ref, axis=-1, keepdims=True))
    for k in (400, -400):
        assert (np.abs(rows_log(np.ldexp(rows, k)) - ref) / scale).max() <= 1.0
    np.arctan2 = libm_arctan2  # (the fixture restores it)
    ref = rows_log(rows)
    for other in (np.ldexp(rows, 400), -np.ldexp(rows, -400)):
        np.testing.assert_array_equal(rows_log(other), ref)


def test_tiny_huge_and_non_finite_rows_keep_the_policy(refined, rng):
    """Rows scaled by 1e∓150 leave the double-double range and take the plain formula, as
    before (within 4 ulp of the exact log); as test_log_accuracy: NaN in, NaN out, the
    identity zero exactly, a subnormal rotation vector kept."""
    w, v = half_angle_rows(rng, 10)
    rows = np.concatenate([w[:, None], v], axis=-1)[:30]  # w ≠ 0 (matrices' rows have |w| ≥ 1)
    for scale in (1e-150, 1e150):
        got = rows_log(rows * scale)
        plain = np.empty_like(got)
        quat.write_rotvec_from_rows(*(rows * scale).T.copy(), plain)
        np.testing.assert_array_equal(got, plain)
        ref = np.stack([exact_row_log(r) for r in rows])
        assert ulps(got, ref).max() <= 4.0
    R = np.stack([np.eye(3), np.full((3, 3), np.nan), np.eye(3), np.eye(3)])
    R[2, 0, 1] = np.inf
    R[3, 2, 1], R[3, 1, 2] = 1e-310, -1e-310
    got = on_path("numpy", so3.log, R)
    np.testing.assert_array_equal(got[0], 0.0)
    assert np.isnan(got[1]).all() and np.isnan(got[2]).any()
    np.testing.assert_allclose(got[3], [1e-310, 0.0, 0.0], rtol=1e-14, atol=0.0)


def test_the_refined_numpy_path_agrees_with_the_others(refined, rng):
    """numpy (the step, atan2 2 ulp off), compiled and one element (libm's atan2, no step):
    within 2 ulp of |ω| of each other (SO(3) and the rotation part of SE(3))."""
    w = np.concatenate(list(angle_sets(rng, 2000).values()))
    R = so3.exp(w)
    a, b = on_path("numpy", so3.log, R), on_path("compiled", so3.log, R)
    one = np.stack([so3.log(r) for r in R[::50]])
    scale = np.spacing(np.linalg.norm(b, axis=-1, keepdims=True))
    assert (np.abs(a - b) / scale).max() <= 2.0
    assert (np.abs(one - a[::50]) / scale[::50]).max() <= 2.0
    X = se3_lie.exp(np.concatenate([w[:5000], rng.standard_normal((5000, 3))], axis=-1))
    xa, xb = on_path("numpy", se3_lie.log, X), on_path("compiled", se3_lie.log, X)
    np.testing.assert_array_equal(xa[:, :3], on_path("numpy", so3.log, X[:, :3, :3]))
    assert (np.abs(xa - xb) / np.spacing(np.linalg.norm(xb, axis=-1, keepdims=True))).max() <= 4.0


def orthonormality(R):
    return np.abs(np.einsum("...ki,...kj->...ij", R, R) - np.eye(3)).max(axis=(-2, -1))


def test_the_refined_round_trips(refined):
    """exp(log R) = R to 1e-15 on 10⁵ of each seeded set where R is orthonormal to 1e-15 (the
    strict bound of test_log_accuracy), both signs at π; SE(3) on 10⁵ twists."""
    sets = angle_sets(np.random.default_rng(20261219), 100_000)
    for name, w in [*sets.items(), ("-pi", -sets["pi"])]:
        R = so3.exp(w)
        back = on_path("numpy", so3.log, R)
        e = np.abs(so3.exp(back) - R).max(axis=(-2, -1))
        assert e[orthonormality(R) <= 1e-15].max() <= 1e-15, name
        assert e.max() <= 1.2e-15, name
    rng = np.random.default_rng(20261220)
    xi = np.concatenate([sets["uniform"], rng.standard_normal((100_000, 3))], axis=-1)
    X = se3_lie.exp(xi)
    back = on_path("numpy", se3_lie.log, X)
    Y = se3_lie.exp(back)
    assert np.abs(Y[:, :3, :3] - X[:, :3, :3]).max() <= 1e-15
    t = np.linalg.norm(Y[:, :3, 3] - X[:, :3, 3], axis=-1)
    assert (t / np.maximum(1.0, np.linalg.norm(X[:, :3, 3], axis=-1))).max() <= 1e-15
    assert (np.linalg.norm(back - xi, axis=-1) / np.linalg.norm(xi, axis=-1)).max() <= 1e-15
