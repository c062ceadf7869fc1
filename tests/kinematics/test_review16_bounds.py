"""Review 16 (bounded work): numeric IK's ``max_iter`` and ``restarts`` are bounded by
``posekit.kinematics.numeric.COUNT_LIMIT`` (10⁶ each), so a target's work,
``2 · max_iter · (restarts + 1)`` steps, is bounded and counted exactly on every path.

Before: ``restarts=2**64`` on a numpy batch raised "OverflowError: Python int too large to
convert to C long"; on the compiled path (float64 settings read as int64) ``restarts=2**63``
became no restarts, silently ("not_converged" after 0 restarts), and ``max_iter=2**64`` a
numba TypingError ("non-precise type array(pyobject)"). Any ``max_iter`` was accepted, though an
attempt never needs more than a few dozen steps (it ends at convergence or when its damping
passes 1e6: below, 26 steps even at ``tol=1e-300``).
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit.errors import InputError
from posekit.kinematics import DHRobot, puma560
from posekit.kinematics.numeric import COUNT_LIMIT, ik_numeric

CHAIN = DHRobot(puma560().links)  # the Puma without its closed form: numeric IK
Q = np.array([0.1, -0.5, 0.7, 0.2, 0.4, 0.3])
X = CHAIN.fk_matrix(Q)


@pytest.mark.parametrize("name", ["max_iter", "restarts"])
@pytest.mark.parametrize(
    "value", [COUNT_LIMIT + 1, 10**12, 2**53 + 1, 2**63, 2**64, np.uint64(2**63)]
)
@pytest.mark.parametrize("targets", [X, np.stack([X, X])])
def test_counts_past_the_limit_are_refused_by_name(name, value, targets):
    with pytest.raises(InputError, match=rf"expected {name} <= 1,000,000 .*COUNT_LIMIT"):
        ik_numeric(CHAIN, targets, **{name: value})


def test_the_compiled_path_refuses_them_too():
    """A batch of 130 targets takes the compiled solver where it is loaded; the refusal comes
    first (before: 2**63 restarts ran none, 2**64 steps a numba TypingError)."""
    targets = np.broadcast_to(X, (130, 4, 4))
    for kw in (dict(restarts=2**63, max_iter=1), dict(max_iter=2**64)):
        with pytest.raises(InputError, match="COUNT_LIMIT"):
            ik_numeric(CHAIN, targets, **kw)


@pytest.mark.parametrize("targets", [X, np.stack([X, X])])
def test_the_limit_itself_is_accepted_and_solves_as_before(targets):
    ref = ik_numeric(CHAIN, targets, rng=0)
    got = ik_numeric(CHAIN, targets, max_iter=COUNT_LIMIT, restarts=COUNT_LIMIT, rng=0)
    assert np.all(got.success) and np.array_equal(got.iterations, ref.iterations)
    assert np.allclose(CHAIN.fk_matrix(got.q), targets, atol=1e-9)


def test_an_attempt_that_cannot_converge_still_ends_early():
    """tol = 1e-300 is never met in float64: each attempt stops when its damping blows up,
    long before a large max_iter (the reason a bound of 10⁶ takes nothing a caller needs)."""
    res = ik_numeric(CHAIN, X, tol=1e-300, max_iter=COUNT_LIMIT, restarts=2, rng=0)
    assert not res.success and res.reason == "not_converged" and res.restarts == 2
    assert res.iterations < 3 * 200
