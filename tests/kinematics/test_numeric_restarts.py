"""Numeric IK restarts: the configurations are a function of (target index, restart number)
only (``kinematics/_numeric_seeds.py``), so the numpy batch (parallel rounds), the compiled
solver (restarts in turn) and one target return the same solution for every target,
restarts included.

The hard targets: configurations near the joint limits, started from the opposite corner of
the limit box with few steps per attempt, so that many targets need several restarts.
"""

from __future__ import annotations

import numpy as np
import pytest

import posekit as pk
from fast_helpers import compiled_solver
from posekit import _fast
from posekit._fast._seeds import mix
from posekit.kinematics._numeric_seeds import restart_key, restart_q, uniforms
from posekit.ops import so3

from .conftest import mixed_chain
from .test_numeric_compiled import _gantry

MASK64 = (1 << 64) - 1


compiled = compiled_solver("chain_solve")  # one target uses the compiled solver too


def numpy_path(fn):
    _fast.disable()
    try:
        return fn()
    finally:
        _fast.enable()


def _mix_reference(z: int) -> int:
    """splitmix64's finaliser in Python integers (Steele, Lea & Flood 2014; Vigna's constants)."""
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
    return z ^ (z >> 31)


def _uniform_reference(key: int, t: int, r: int, j: int) -> float:
    g = 0x9E3779B97F4A7C15
    stream = _mix_reference((_mix_reference(t ^ key) + r * g) & MASK64)
    return (_mix_reference((stream + (j + 1) * g) & MASK64) >> 11) * 2.0**-53


def test_uniforms_equal_the_integer_reference_and_ignore_grouping():
    z = np.array([0, 1, 2**63, MASK64, 0x0123456789ABCDEF], dtype=np.uint64)
    assert [int(v) for v in mix(z)] == [_mix_reference(int(v)) for v in z]
    key = restart_key(12345)
    t, r = np.repeat(np.arange(40), 25), np.tile(np.arange(1, 26), 40)
    u = uniforms(key, t, r, 7)
    for m in (0, 17, 999):
        ref = [_uniform_reference(int(key), int(t[m]), int(r[m]), j) for j in range(7)]
        assert u[m].tolist() == ref
    perm = np.random.default_rng(0).permutation(t.size)  # any order, any grouping
    assert np.array_equal(uniforms(key, t[perm], r[perm], 7), u[perm])
    assert np.array_equal(uniforms(key, t[5:6], r[5:6], 7)[0], u[5])
    assert restart_key(12345) == key and restart_key(12346) != key
    g = np.random.default_rng(9)
    assert restart_key(g) != restart_key(g)  # a Generator: one draw each call


def test_uniforms_are_uniform_and_independent():
    key = restart_key(7)
    n = 200_000
    u = uniforms(key, np.arange(n) // 50, np.arange(n) % 50 + 1, 3)
    assert ((u >= 0) & (u < 1)).all()
    sigma = np.sqrt(1 / 12 / n)
    assert np.abs(u.mean(axis=0) - 0.5).max() < 5 * sigma
    assert np.abs(u.var(axis=0) - 1 / 12).max() < 5 * np.sqrt(1 / 180 / n)
    hist = np.histogram(u[:, 0], bins=20, range=(0, 1))[0]  # chi^2 with 19 dof
    chi2 = ((hist - n / 20) ** 2 / (n / 20)).sum()
    assert chi2 < 50  # P(chi2_19 > 50) ~ 1e-4
    for a, b in ((u[:, 0], u[:, 1]), (u[:-1, 0], u[1:, 0]), (u[:-50, 2], u[50:, 2])):
        assert abs(np.corrcoef(a, b)[0, 1]) < 5 / np.sqrt(n)  # joints, restarts, targets


def test_restart_q_lies_in_the_random_q_box():
    for robot in (pk.robots.panda(), _gantry(), mixed_chain()):
        q = restart_q(robot, restart_key(1), np.arange(3000), np.ones(3000, dtype=np.int64))
        lo, width = robot._sample_box()
        assert q.shape == (3000, robot.n) and ((q >= lo) & (q <= lo + width)).all()
        assert robot.within_limits(q).all()


def test_compiled_kernel_draws_the_same_restarts():
    """The compiled solver's in-loop draw (``_chain._restart``) is ``restart_q``, bit for bit."""
    from posekit._fast import _chain  # loaded by the fixture (numba)

    key = restart_key(3)
    for robot in (pk.robots.panda(), _gantry()):
        box = robot._sample_box()
        for t, r in ((0, 1), (5, 17), (123_456, 49), (2**40, 2**31)):
            got = _chain._restart(box, np.array([key, 0], np.uint64), t, r, np.empty(robot.n))
            assert np.array_equal(got, restart_q(robot, key, np.array([t]), np.array([r]))[0])


def _hard(robot, n, seed):
    """Targets of configurations near the limits, and q0 at the opposite corner."""
    rng = np.random.default_rng(seed)
    lo, width = robot._sample_box()
    u = rng.choice([0.02, 0.98], (n, robot.n)) + rng.uniform(-0.01, 0.01, (n, robot.n))
    return robot.fk_matrix(lo + width * u), lo + width * (1.0 - u)


# (robot, steps per attempt that make restarts common, mask, q agreement of the successes).
# The q agreement: round-off through the iterations (Cholesky vs LU, the FK's operation order);
# a redundant task keeps it along its self-motion, where nothing pulls it back (measured up to
# 4e-8 on 1,000 random Panda targets, 1.2e-9 here; 6 joints: 7e-14), the task itself converges.
ROBOTS = {
    "puma560": (pk.puma560, 15, None, 1e-10),
    "ur5": (pk.robots.ur5, 6, None, 1e-10),
    "gantry": (_gantry, 6, None, 1e-10),
    "panda": (pk.robots.panda, 15, None, 1e-6),
    "mixed": (mixed_chain, 15, "position", 1e-6),
}


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_compiled_batch_equals_numpy_batch_restarts_included(name):
    make, max_iter, mask, q_tol = ROBOTS[name]
    robot = make()
    X, q0 = _hard(robot, 160, 1)
    kw = dict(q0=q0, mask=mask, tol=1e-10, max_iter=max_iter, restarts=30, rng=3)
    ref = numpy_path(lambda: robot.ik_numeric(X, **kw))
    got = robot.ik_numeric(X, **kw)
    assert (ref.restarts > 0).sum() >= 20 and (ref.restarts > 1).sum() >= 5  # restarts ran
    assert np.array_equal(got.success, ref.success) and got.success.mean() >= 0.4
    s = got.success
    assert np.array_equal(got.restarts[s], ref.restarts[s])
    assert np.array_equal(got.iterations[s], ref.iterations[s])
    assert np.abs(got.q - ref.q)[s].max() <= q_tol
    assert (got.restarts[~s] == 30).all() and (ref.restarts[~s] == 30).all()
    Y = numpy_path(lambda: robot.fk_matrix(got.q[s]))  # verified independently
    assert np.abs(Y[:, :3, 3] - X[s, :3, 3]).max() <= 1e-10
    if mask is None:
        R = X[s, :3, :3] @ np.swapaxes(Y[:, :3, :3], -1, -2)
        assert np.linalg.norm(so3.rotvec_from_matrix(R), axis=-1).max() <= 1e-10
    assert robot.within_limits(got.q).all() and robot.within_limits(ref.q).all()


@pytest.mark.parametrize("name", ["puma560", "panda"])
def test_one_target_equals_its_batch_row(name):
    """One target is target index 0: it equals a batch of one and row 0 of any batch, on both
    paths; the numpy path's one-target loop equals its parallel rounds."""
    make, _, _, q_tol = ROBOTS[name]
    robot = make()
    X, q0 = _hard(robot, 20, 2)
    kw = dict(tol=1e-10, max_iter=15, restarts=20, rng=5)
    seen = 0
    for i in range(20):
        rows = [X[i : i + 1], np.concatenate([X[i : i + 1], X[:7]])]
        starts = [q0[i : i + 1], np.concatenate([q0[i : i + 1], q0[:7]])]
        runs = [lambda i=i: robot.ik_numeric(X[i], q0=q0[i], **kw)]
        runs += [
            lambda a=a, b=b: robot.ik_numeric(a, q0=b, **kw)
            for a, b in zip(rows, starts, strict=True)
        ]
        results = [fn() for fn in runs] + [numpy_path(fn) for fn in runs]
        one = results[0]
        seen += int(one.restarts) > 0
        for r in results[1:]:
            r_s, r_k = np.ravel(r.success)[0], np.ravel(r.restarts)[0]
            assert r_s == one.success and r_k == one.restarts
            if one.success:
                assert np.abs(np.reshape(r.q, (-1, robot.n))[0] - one.q).max() <= q_tol
                assert np.ravel(r.iterations)[0] == one.iterations
    assert seen >= 8, seen  # targets that needed restarts
