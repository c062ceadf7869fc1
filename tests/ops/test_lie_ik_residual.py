"""Numeric IK's pose residual uses the ops SO(3) logarithm (issue #11): near π its rotation part
keeps full accuracy, where the trace formula it replaced lost half the digits."""

import numpy as np
import pytest

from posekit.kinematics import puma560
from posekit.kinematics.numeric import _residual as residual_batch
from posekit.ops import se3, so3_lie


@pytest.mark.parametrize("theta", [0.0, 1e-12, 1e-6, 1.0, np.pi - 1e-9, np.pi - 1e-12])
def test_rotation_residual_is_the_log_of_the_error_rotation(theta, rng):
    robot = puma560()
    q = rng.uniform(robot.qlim[0], robot.qlim[1], (8, 6))
    X = robot.fk_matrix(q)
    u = rng.standard_normal((8, 3))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    w = u * theta  # the known answer: R_T = exp(ω) R(q), so log(R_T R(q)ᵀ) = ω
    dp = rng.standard_normal((8, 3)) * 0.01
    T = se3.from_rt(so3_lie.exp(w) @ X[:, :3, :3], X[:, :3, 3] + dp)
    e, _, ep, er = residual_batch(robot, q, T, np.ones(6))  # twist order (omega, v)
    np.testing.assert_allclose(e[:, 3:], dp, atol=1e-15)
    np.testing.assert_allclose(e[:, :3], w, rtol=0, atol=4e-15)  # trace formula: ~1e-8 at π − 1e-9
    np.testing.assert_allclose(er, theta, rtol=0, atol=4e-15)
    np.testing.assert_allclose(ep, np.linalg.norm(dp, axis=-1), rtol=0, atol=1e-16)
    for i in range(8):  # one configuration (the plain-float kernel) gives the same residual
        e1, _, ep1, er1 = residual_batch(robot, q[i : i + 1], T[i : i + 1], np.ones(6))
        np.testing.assert_allclose(e1[0], e[i], rtol=0, atol=1e-15)
        assert abs(er1[0] - er[i]) <= 1e-15 and abs(ep1[0] - ep[i]) <= 1e-16
