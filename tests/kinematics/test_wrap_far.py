"""The 2π rule with a reference far beyond the limits: the nearest legal turn, exactly the
solution (a reference of ~1e15 rad went through q + 2πk far out, which keeps no digits of q)."""

import numpy as np
import pytest

import posekit as pk
from posekit.kinematics import robots
from posekit.kinematics._chain_limits import wrap_to_limits


@pytest.mark.parametrize("far", [1e12, 1e15, 1e17, -1e16])
def test_wrap_to_limits_takes_the_nearest_legal_turn_exactly(far):
    q = np.array([0.3, -1.2, 2.0])
    lim = np.array([[-np.pi, -2 * np.pi, -np.pi], [np.pi, 2 * np.pi, np.pi]])
    out = wrap_to_limits(q, lim, np.array([True, True, True]), np.full(3, far))
    # each a whole number of turns from q, inside the limits, at the limit side nearest far
    turns = (out - q) / (2 * np.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-15)
    assert np.all((out >= lim[0]) & (out <= lim[1]))
    np.testing.assert_array_equal(out[[0, 2]], q[[0, 2]])  # one legal turn only: q itself
    assert out[1] == (q[1] + 2 * np.pi if far > 0 else q[1])  # the turn nearer far


@pytest.mark.parametrize("make", [pk.puma560, robots.ur5])
@pytest.mark.parametrize("n", [1, 5000])  # one pose (float path) and a batch (compiled)
def test_closed_form_with_a_far_reference_is_still_a_solution(make, n):
    robot = make()
    rng = np.random.default_rng(3)
    q = rng.uniform(robot.qlim[0] * 0.5, robot.qlim[1] * 0.5, (n, robot.n))
    X = robot.fk(q[0] if n == 1 else q)
    sol = robot.ik(X, q_ref=np.full(robot.n, 1e15))
    ok = np.asarray(sol.valid)
    err = np.abs(
        robot.fk_matrix(sol.q[ok])
        - np.broadcast_to(X.as_matrix()[..., None, :, :], sol.q.shape[:-1] + (4, 4))[ok]
    )
    assert ok.any() and err.max() < 1e-9  # 7 cm off before
