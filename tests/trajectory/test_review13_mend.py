"""ik_path from a q_start: the first sample takes the 2π turn nearest q_start among those
within the limits (session 13). Numeric IK now accepts a solution held at a joint limit; the
Panda's joint 3 at its limit -2.8973 lies 3.2 rad from q_start = 0.3, and -2.8973 + 2π 3.1
rad: the turn nearest q_start was out of the limits, and every sample was "joint_limit"."""

import numpy as np

import posekit as pk
from posekit.kinematics import robots
from posekit.kinematics.path import ik_path


def test_a_solution_at_a_limit_far_from_q_start_keeps_its_legal_turn():
    r = robots.panda()
    q = np.full(r.n, 0.3)
    X = pk.SE3.from_matrix(r.fk_matrix(np.linspace(q, q + 0.05, 3)))
    path = ik_path(r, X, q_start=q)
    assert path.success.all(), path.reason
    assert np.all(r.within_limits(path.q))
    np.testing.assert_allclose(r.fk_matrix(path.q), X.as_matrix(), rtol=0, atol=1e-8)
