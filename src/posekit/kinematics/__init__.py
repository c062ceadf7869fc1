"""Robot kinematics: standard DH chains, the lecture's Puma 560, numeric inverse kinematics."""

from posekit.kinematics.dh import DHLink, DHRobot
from posekit.kinematics.numeric import NumericIKResult, ik_numeric
from posekit.kinematics.puma560 import BRANCHES, Puma560, PumaIKResult, puma560

__all__ = [
    "BRANCHES",
    "DHLink",
    "DHRobot",
    "NumericIKResult",
    "Puma560",
    "PumaIKResult",
    "ik_numeric",
    "puma560",
]
