"""Shared fixtures: the lecture's Puma, seeded random configurations, a naive FK."""

from __future__ import annotations

import numpy as np
import pytest

from posekit.kinematics import DHRobot, Joint, Robot, puma560

# The lecture's table, typed again here independently of the library (deg, m, m, deg limits).
TABLE = [
    (-90.0, 0.0, 0.0, (-160, 160)),
    (0.0, 0.43, 0.15, (-225, 45)),
    (90.0, 0.0, 0.0, (-45, 225)),
    (-90.0, 0.0, 0.43, (-110, 170)),
    (90.0, 0.0, 0.0, (-100, 100)),
    (0.0, 0.0, 0.06, (-266, 266)),
]


def naive_link(theta: float, alpha: float, a: float, d: float) -> np.ndarray:
    """The lecture's formula literally: Tl(0,0,d) R(z,theta) Tl(a,0,0) R(x,alpha), 4x4 products."""
    c, s, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    Tz = np.eye(4)
    Tz[2, 3] = d
    Rz = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    Tx = np.eye(4)
    Tx[0, 3] = a
    Rx = np.array([[1, 0, 0, 0], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1.0]])
    return Tz @ Rz @ Tx @ Rx


def naive_fk(q: np.ndarray, table=TABLE) -> np.ndarray:
    """Per-configuration loop (slow, obviously right): X_06 for q of shape (n,)."""
    X = np.eye(4)
    for qi, (alpha, a, d, _) in zip(q, table, strict=True):
        X = X @ naive_link(qi, np.radians(alpha), a, d)
    return X


@pytest.fixture(scope="session")
def robot() -> DHRobot:
    return puma560()


@pytest.fixture(scope="session")
def q_random(robot) -> np.ndarray:
    """10,000 uniform configurations inside the joint limits (seeded)."""
    rng = np.random.default_rng(20261213)
    return rng.uniform(robot.qlim[0], robot.qlim[1], size=(10_000, 6))


def mixed_chain() -> Robot:
    """Revolute about +z, -y and a general axis, prismatic along a general axis, a fixed joint."""
    Tx = np.eye(4)
    Tx[:3, 3] = (0.3, 0.0, 0.1)
    Rx = np.eye(4)
    Rx[1:3, 1:3] = [[0.0, -1.0], [1.0, 0.0]]
    return Robot(
        [
            Joint("revolute", (0, 0, 1), post=Tx),
            Joint("revolute", (0, -1, 0), pre=Rx, post=Tx, qlim=(-2.0, 2.0)),
            Joint("fixed", pre=Tx),
            Joint("revolute", (1, 1, 0.5), post=Tx, offset=0.3),
            Joint("prismatic", (0.2, 0.0, 1.0), qlim=(-0.5, 0.5)),
        ],
        tool=Tx,
    )
