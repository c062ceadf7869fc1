"""Named robots from their manufacturers' published kinematic parameters (``posekit.robots``).

* :func:`puma560` -- the lecture's table and limits (not Corke's Puma).
* :func:`panda` -- Franka Emika Panda, Craig's modified DH as Franka publishes it ("Robot and
  interface specifications", FCI documentation), flange ``d = 0.107`` m, limits in rad.
* :func:`ur5`, :func:`ur10` -- Universal Robots' published standard DH ("DH parameters for
  calculations of kinematics and dynamics", universal-robots.com), base frame ``base`` and
  flange ``tool0`` as in ROS-Industrial's ``ur_description``; limits +-2 pi.
* :func:`iiwa14` -- KUKA LBR iiwa 14 R820 (KUKA's data sheet lengths 0.36, 0.42, 0.40,
  0.126 m; limits +-170/120/170/120/170/120/175 deg) in standard DH.

Each has ``qz`` (zeros) and, where a common ready pose exists, ``qr``; both in
``configurations``. The tests hold these tables equal to example-robot-data's URDFs through
pinocchio (Panda, UR5, UR10) to 1e-12 m (3e-11 for the UR files' rounded pi); example-robot-data
ships no iiwa, so iiwa14 is held to ROS-Industrial's URDF (in roboticstoolbox's rtb-data): equal
to 1e-12 m once that file's 0.436 mm offsets at joints 2 and 4 are removed, within them else.
"""

from __future__ import annotations

import math
from typing import Any, TypeVar

import numpy as np

from posekit.groups import SE3
from posekit.kinematics.dh import DHLink, DHRobot
from posekit.kinematics.puma560 import Puma560, puma560
from posekit.kinematics.ur import UR

__all__ = ["iiwa14", "panda", "puma560", "ur5", "ur10"]

_H = math.pi / 2


_R = TypeVar("_R", bound=DHRobot)


def _named(robot: _R, **configurations: Any) -> _R:
    robot.configurations = {"qz": np.zeros(robot.n)}
    robot.configurations.update({k: np.array(v, dtype=float) for k, v in configurations.items()})
    for name, q in robot.configurations.items():
        q.flags.writeable = False
        setattr(robot, name, q)
    return robot


def panda(*, base: Any = None, tool: Any = None) -> DHRobot:
    """Franka Emika Panda (7 joints), modified DH, flange as ``panda_link8``.

    ``qr = (0, -0.3, 0, -2.2, 0, 2, pi/4)`` is a ready pose inside the limits (``qz`` is not:
    joint 4 lies in [-3.0718, -0.0698]).
    """
    rows = [  # alpha_(i-1), a_(i-1), d_i, limits (rad)
        (0.0, 0.0, 0.333, (-2.8973, 2.8973)),
        (-_H, 0.0, 0.0, (-1.7628, 1.7628)),
        (_H, 0.0, 0.316, (-2.8973, 2.8973)),
        (_H, 0.0825, 0.0, (-3.0718, -0.0698)),
        (-_H, -0.0825, 0.384, (-2.8973, 2.8973)),
        (_H, 0.0, 0.0, (-0.0175, 3.7525)),
        (_H, 0.088, 0.0, (-2.8973, 2.8973)),
    ]
    links = [DHLink(al, a, d, qlim=lim) for al, a, d, lim in rows]
    flange = np.eye(4)
    flange[2, 3] = 0.107
    X: Any = flange if tool is None else flange @ _matrix(tool)
    frames = getattr(tool, "frames", None)
    if frames:  # a labelled tool lends its outer frame name, as for every other robot
        X = SE3.from_matrix(X, frames=("panda_link8", frames[1]))
    r = DHRobot(links, name="Franka Panda", base=base, tool=X, convention="modified")
    return _named(r, qr=[0.0, -0.3, 0.0, -2.2, 0.0, 2.0, math.pi / 4])


def _matrix(x: Any) -> np.ndarray:
    return np.asarray(x.as_matrix() if hasattr(x, "as_matrix") else x, dtype=float)


def _ur(name: str, d1: float, a2: float, a3: float, d4: float, d5: float, d6: float,
        base: Any, tool: Any) -> UR:  # fmt: skip
    rows = [(_H, 0.0, d1), (0.0, a2, 0.0), (0.0, a3, 0.0), (_H, 0.0, d4), (-_H, 0.0, d5),
            (0.0, 0.0, d6)]  # fmt: skip
    lim = (-2 * math.pi, 2 * math.pi)
    links = [DHLink(al, a, d, qlim=lim) for al, a, d in rows]
    r = UR(links, name=name, base=base, tool=tool)
    return _named(r, qr=[0.0, -_H, _H, -_H, -_H, 0.0])


def ur5(*, base: Any = None, tool: Any = None) -> UR:
    """Universal Robots UR5 (CB series), standard DH, ``base`` to ``tool0``."""
    return _ur("UR5", 0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823, base, tool)


def ur10(*, base: Any = None, tool: Any = None) -> UR:
    """Universal Robots UR10 (CB series), standard DH, ``base`` to ``tool0``."""
    return _ur("UR10", 0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922, base, tool)


def iiwa14(*, base: Any = None, tool: Any = None) -> DHRobot:
    """KUKA LBR iiwa 14 R820 (7 joints), standard DH, flange at ``d7 = 0.126`` m."""
    alpha = [-_H, _H, _H, -_H, -_H, _H, 0.0]
    d = [0.36, 0.0, 0.42, 0.0, 0.40, 0.0, 0.126]
    lim = [170, 120, 170, 120, 170, 120, 175]
    links = [
        DHLink(al, 0.0, di, qlim=(-math.radians(m), math.radians(m)))
        for al, di, m in zip(alpha, d, lim, strict=True)
    ]
    r = DHRobot(links, name="KUKA LBR iiwa 14 R820", base=base, tool=tool)
    return _named(r, qr=[0.0, 0.5, 0.0, -1.2, 0.0, 0.9, 0.0])


#: The named robots by name (the command line's list).
NAMED = {"puma560": puma560, "panda": panda, "ur5": ur5, "ur10": ur10, "iiwa14": iiwa14}
__all__ += ["NAMED", "UR", "Puma560"]
