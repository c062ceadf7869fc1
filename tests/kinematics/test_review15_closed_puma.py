"""Session 15 review, closed forms: the Puma 560's conditioning fields where no solution
exists. An unreachable pose read ``cond_elbow = 0.0`` (the value of an exactly singular,
stretched elbow) and ``cond_wrist`` 0.78 / 0.95 (|sin theta5| of a wrist solved on a clipped
arm that does not exist), where the UR family, the same result type, says NaN. Now NaN on all
three paths; reachable poses keep their values."""

from __future__ import annotations

import numpy as np

from fast_helpers import compiled_on, on_path
from posekit.kinematics import robots

compiled = compiled_on()  # both paths compared, whatever POSEKIT_NO_COMPILE says


def three_paths(robot, X):
    a = on_path("numpy", robot.ik, X)
    b = robot.ik(np.concatenate([X] * 100))  # a batch the compiled loop takes
    one = [robot.ik(x) for x in X]
    return [
        (np.asarray(a.cond_elbow), a.cond_wrist, a.reachable, a.q),
        (np.asarray(b.cond_elbow)[: len(X)], b.cond_wrist[: len(X)], b.reachable[: len(X)],
         b.q[: len(X)]),
        (np.array([float(r.cond_elbow) for r in one]), np.stack([r.cond_wrist for r in one]),
         np.array([bool(r.reachable) for r in one]), np.stack([r.q for r in one])),
    ]  # fmt: skip


def test_no_conditioning_where_there_is_no_solution():
    robot = robots.puma560()
    q = np.random.default_rng(4).uniform(-1.0, 1.0, (6, 6))
    X = robot.fk(q).as_matrix()
    X[:2, :3, 3] *= 3.0  # beyond reach
    X[2:4, :3, 3] = [0.0, 0.0, 0.36]  # the wrist centre on the axis of joint 1
    X[2:4, :3, :3] = np.eye(3)
    for cond_e, cond_w, reachable, Q in three_paths(robot, X):
        np.testing.assert_array_equal(reachable, [False] * 4 + [True] * 2)
        assert np.isnan(cond_e[:4]).all()  # before: 0.0 beyond reach
        assert np.isnan(cond_w[:4]).all()  # before: finite
        # reachable: |cos theta3| and |sin theta5| of the solutions themselves
        np.testing.assert_allclose(cond_e[4:], np.abs(np.cos(Q[4:, 0, 2])), atol=1e-12)
        np.testing.assert_allclose(cond_w[4:], np.abs(np.sin(Q[4:, :, 4])), atol=1e-12)
