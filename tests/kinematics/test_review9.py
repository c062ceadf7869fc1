"""Review 9: ik_path's numeric fallback is seeded; random_q's box for half-bounded joints.

Decided: (1) ``ik_path`` of a robot without a closed form draws its numeric restarts from
``rng`` (default 0), so a path comes out the same on every run (before: fresh entropy each
call, so a path that needed restarts could differ run to run); sample ``k`` uses the restarts
of target ``k`` (``first_index``). (2) A joint bounded on one side gets the default width from
its bound: one turn for a revolute joint (every pose it can reach, once), ``2 PRISMATIC_BOX``
for a prismatic one. Before, the default box was cut at the bound: zero wide for a lower bound
above π (every sample at the bound) and *outside* the limit for an upper bound below -π.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from posekit import InputError
from posekit.kinematics import DHRobot, Joint, Robot, puma560
from posekit.kinematics.chain import PRISMATIC_BOX
from posekit.kinematics.path import ik_path

CHAIN = DHRobot(puma560().links, name="Puma without closed form")  # numeric IK only


def _path(seed: int, n: int = 10):
    """Poses of random configurations: far apart, so warm starts fail and restarts decide."""
    q = CHAIN.random_q(np.random.default_rng(seed), n)
    return q, CHAIN.fk_matrix(q)


@pytest.mark.parametrize("seed", range(3))
def test_numeric_ik_path_is_the_same_on_every_run(seed):
    q, X = _path(seed)
    a, b = ik_path(CHAIN, X, q[0]), ik_path(CHAIN, X, q[0])
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.reason, b.reason)
    np.testing.assert_array_equal(a.q, ik_path(CHAIN, X, q[0], rng=0).q)  # the default is 0
    np.testing.assert_array_equal(a.q, CHAIN.ik_path(X, q[0]).q)  # the method passes it on
    c = [ik_path(CHAIN, X, q[0], rng=np.random.default_rng(5)).q for _ in range(2)]
    np.testing.assert_array_equal(c[0], c[1])  # a Generator in the same state: the same
    found = ~np.isnan(a.q).any(axis=1)
    assert found.sum() >= len(q) - 1  # restarts were needed and found the far poses
    np.testing.assert_allclose(CHAIN.fk_matrix(a.q[found]), X[found], atol=1e-9)


def test_ik_path_rng_is_checked_before_solving():
    q, X = _path(0, 3)
    for bad in (-1, True, "seed", 1.5):
        with pytest.raises(InputError, match="expected rng as None, a seed >= 0"):
            ik_path(CHAIN, X, q[0], rng=bad)
    assert ik_path(CHAIN, X, q[0], rng=None).q.shape == (3, 6)  # fresh entropy still allowed


def _robot(*limits: tuple[str, tuple[float, float] | None]) -> Robot:
    return Robot([Joint(kind, (0, 0, 1), name=f"j{i}", qlim=lim)
                  for i, (kind, lim) in enumerate(limits)])  # fmt: skip


def test_random_q_of_half_bounded_joints_spans_the_default_width_from_the_bound():
    two_pi, B = 2.0 * math.pi, PRISMATIC_BOX
    r = _robot(
        ("revolute", (4.0, math.inf)),  # before: every sample 4.0 (zero width)
        ("revolute", (-math.inf, -5.0)),  # before: every sample -pi, outside the limit
        ("revolute", (-1.0, math.inf)),  # before: [-1, pi], missing the turns beyond pi
        ("prismatic", (2.0, math.inf)),  # before: every sample 2.0
        ("prismatic", (-math.inf, -0.5)),
        ("revolute", None),  # unbounded: [-pi, pi] as before
        ("prismatic", (-0.2, 0.3)),  # bounded: its limits as before
    )
    q = r.random_q(np.random.default_rng(1), 20000)
    assert r.within_limits(q).all()
    lo = np.array([4.0, -5.0 - two_pi, -1.0, 2.0, -0.5 - 2 * B, -math.pi, -0.2])
    hi = np.array([4.0 + two_pi, -5.0, -1.0 + two_pi, 2.0 + 2 * B, -0.5, math.pi, 0.3])
    assert (q >= lo).all() and (q < hi).all()
    # uniform over the box: the sample mean and spread of U(lo, hi) (5 standard errors)
    mid, width = (lo + hi) / 2, hi - lo
    assert (np.abs(q.mean(axis=0) - mid) <= 5 * width / math.sqrt(12 * 20000)).all()
    np.testing.assert_allclose(q.std(axis=0), width / math.sqrt(12), rtol=0.02)


def test_random_q_and_numeric_restarts_share_the_box():
    r = _robot(("revolute", (4.0, math.inf)), ("prismatic", (-math.inf, -0.5)))
    lo, width = r._sample_box()
    np.testing.assert_array_equal(lo, [4.0, -0.5 - 2 * PRISMATIC_BOX])
    np.testing.assert_array_equal(width, [2.0 * math.pi, 2 * PRISMATIC_BOX])
    g = np.random.default_rng(2)
    np.testing.assert_array_equal(r.random_q(np.random.default_rng(2), 5),
                                  lo + width * g.random((5, 2)))  # fmt: skip


def test_ik_path_names_non_numeric_settings():
    # before: max_step="1" was Python's bare "'>' not supported" and q_start="abc" numpy's
    # "could not convert string to float"; True passed as max_step 1
    q, X = _path(0, 3)
    puma = puma560()
    for robot in (puma, CHAIN):
        for kw in ({"max_step": "1"}, {"max_step": True}, {"singular_tol": None}):
            with pytest.raises(TypeError, match=f"expected {next(iter(kw))} as a number"):
                ik_path(robot, X, q[0], **kw)
        with pytest.raises(TypeError, match="expected q_start as real numbers"):
            ik_path(robot, X, "abc")
        with pytest.raises(InputError, match=r"q_start of shape \(6,\)"):
            ik_path(robot, X, [0.0, 1.0])
    assert ik_path(puma, X, q[0], max_step=np.float64(np.inf)).jumps.size == 0  # never a jump


def test_random_q_refuses_a_bad_rng_or_a_negative_size_by_name():
    # before: numpy's ValueError "expected non-negative integer" (seed -1), "negative
    # dimensions are not allowed" (size -1), SeedSequence's TypeError ("x"); True was seed 1
    for bad in (-1, "x", 1.5, True):
        with pytest.raises(InputError, match="expected rng as None, a seed >= 0 or a numpy"):
            CHAIN.random_q(bad)
    for size in (-1, (2, -1)):
        with pytest.raises(InputError, match="expected a batch shape of sizes >= 0"):
            CHAIN.random_q(0, size)
    assert CHAIN.random_q(0, (3, 0)).shape == (3, 0, 6)
    np.testing.assert_array_equal(CHAIN.random_q(4), CHAIN.random_q(np.random.default_rng(4)))
