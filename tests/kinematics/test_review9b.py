"""Review 9b: ``ik_numeric`` refuses a bad ``rng`` by name, as ``random_q`` and ``ik_path`` do.

Decided: an ``rng`` that is neither None, a Generator nor an integer seed >= 0 is handed to
``np.random.default_rng``; what that refuses (-1, "x", 1.5) and a bool (numpy's seed 1 for
``True``, a mistaken flag) is posekit's InputError naming ``rng`` and what came, before any
solving. Before, numpy's bare ValueError ("expected non-negative integer") or TypeError
(SeedSequence's) came through, and ``True`` was silently the seed 1.
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit import InputError
from posekit.kinematics import DHRobot, puma560

CHAIN = DHRobot(puma560().links, name="Puma without closed form")  # numeric IK only
Q = np.array([0.3, -0.4, 0.5, 0.2, 0.6, -0.1])


@pytest.mark.parametrize("bad", [-1, np.int64(-2), "x", 1.5, True, False, [-3]], ids=repr)
@pytest.mark.parametrize("batch", [False, True])
def test_ik_numeric_refuses_a_bad_rng_by_name(bad, batch):
    X = CHAIN.fk_matrix(np.stack([Q, -Q]) if batch else Q)
    with pytest.raises(InputError, match="expected rng as None, a seed >= 0 or a numpy") as e:
        CHAIN.ik_numeric(X, rng=bad)
    assert repr(bad) in str(e.value)


def test_ik_numeric_takes_every_good_rng_and_the_seeded_answers_repeat():
    X = CHAIN.fk_matrix(np.stack([Q, -Q, 2 * Q]))
    q0 = np.full(6, 2.5)  # far: restarts are needed
    a = CHAIN.ik_numeric(X, q0=q0, rng=3)
    np.testing.assert_array_equal(a.q, CHAIN.ik_numeric(X, q0=q0, rng=np.int64(3)).q)
    assert np.all(a.success)
    np.testing.assert_allclose(CHAIN.fk_matrix(a.q), X, atol=1e-9)
    for good in (None, np.random.default_rng(3), np.random.SeedSequence(3), [1, 2]):
        r = CHAIN.ik_numeric(X, q0=q0, rng=good)
        assert np.all(r.success)
        np.testing.assert_allclose(CHAIN.fk_matrix(r.q), X, atol=1e-9)
