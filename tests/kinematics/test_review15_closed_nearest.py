"""Session 15 review, closed forms: ``ClosedFormIKResult.nearest`` on joints whose limits are
wider than 4 pi (or absent), where a reference several turns out has a legal representative
that the old window ``x - 2 pi, x, x + 2 pi`` never reached."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fast_helpers import both, compiled_on
from posekit.kinematics.dh import DHLink
from posekit.kinematics.results import LIMIT_TOL
from posekit.kinematics.ur import UR

H = math.pi / 2
UR5_ROWS = [(H, 0.0, 0.089159), (0.0, -0.425, 0.0), (0.0, -0.39225, 0.0), (H, 0.0, 0.10915),
            (-H, 0.0, 0.09465), (0.0, 0.0, 0.0823)]  # fmt: skip


compiled = compiled_on()  # both paths compared, whatever POSEKIT_NO_COMPILE says


def ur5(lim):
    return UR([DHLink(al, a, d, qlim=lim) for al, a, d in UR5_ROWS])


def brute_nearest(sol, ref):
    """Every legal turn of every joint (|k| <= 700 covers +-TURN_LIMIT), every valid slot."""
    best, best_d2 = None, math.inf
    lo, hi = sol.qlim[0] - LIMIT_TOL, np.minimum(sol.qlim[1], 4096.0) + LIMIT_TOL
    lo = np.maximum(lo, -4096.0 - LIMIT_TOL)
    k = np.arange(-700, 701) * 2 * math.pi
    for b in range(8):
        if not sol.valid[b]:
            continue
        x = sol.q[b]
        cand = x[:, None] + k
        d = np.where(
            (cand >= lo[:, None]) & (cand <= hi[:, None]), np.abs(cand - ref[:, None]), np.inf
        )
        d2 = float(np.sum(d.min(axis=1) ** 2))
        if d2 < best_d2:
            best_d2 = d2
            best = cand[np.arange(6), d.argmin(axis=1)]
    return best


def paths(sol, ref):
    return both(sol.nearest, ref)


@pytest.mark.parametrize("lim", [None, (-4 * math.pi, 4 * math.pi), (-7.0, 30.0)])
def test_nearest_reaches_the_references_turn_on_wide_limits(lim):
    robot = ur5(lim)
    rng = np.random.default_rng(15)
    q = rng.uniform(-math.pi, math.pi, (40, 6))
    turns = rng.integers(-3, 4, (40, 6))
    if lim is not None:  # a legal turn: the reference is itself an exact, legal solution
        ref = q + 2 * math.pi * turns
        ref = ref - 2 * math.pi * np.ceil((ref - lim[1]) / (2 * math.pi)).clip(0)
        ref = ref + 2 * math.pi * np.ceil((lim[0] - ref) / (2 * math.pi)).clip(0)
    else:
        ref = q + 2 * math.pi * turns
    sol = robot.ik(robot.fk(q))
    (qa, fa), (qb, fb) = paths(sol, ref)
    assert fa.all() and fb.all()
    np.testing.assert_allclose(qa, ref, atol=1e-9)  # before: 2 pi k off (k up to 3)
    np.testing.assert_allclose(qb, ref, atol=1e-9)
    X = robot.fk(q).as_matrix()
    for i in range(5):  # one pose: the float closed form, the numpy kernel of nearest
        qi, fi = robot.ik(X[i]).nearest(ref[i])
        assert fi
        np.testing.assert_allclose(qi, ref[i], atol=1e-9)


def test_nearest_matches_a_brute_force_over_all_turns():
    robot = ur5((-5 * math.pi, 3 * math.pi))
    rng = np.random.default_rng(7)
    q = rng.uniform(-math.pi, math.pi, (30, 6))
    sol = robot.ik(robot.fk(q))
    ref = rng.uniform(-30.0, 30.0, (30, 6))  # anywhere, inside the limits or far outside
    (qa, _), (qb, _) = paths(sol, ref)
    X = robot.fk(q).as_matrix()
    want = np.array([brute_nearest(robot.ik(X[i]), ref[i]) for i in range(30)])
    np.testing.assert_allclose(qa, want, atol=1e-9)
    np.testing.assert_allclose(qb, want, atol=1e-9)


def test_a_huge_reference_on_a_joint_without_limits_takes_the_last_turn():
    robot = ur5(None)
    q = np.array([0.3, -1.0, 1.2, -0.5, 0.7, 0.2])
    sol = robot.ik(robot.fk(q))
    ref = np.array([1e300, -1e300, 0.0, 0.0, 0.0, 0.0])
    for got, found in paths(sol, ref):
        assert found
        assert 4096.0 - 2 * math.pi < got[0] <= 4096.0
        assert -4096.0 <= got[1] < -4096.0 + 2 * math.pi
        assert np.all(np.isfinite(got))
