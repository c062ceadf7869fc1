"""Robot kinematics: one serial-chain model (DH tables, URDF), numeric IK, closed forms."""

from posekit.kinematics.chain import Robot
from posekit.kinematics.dh import DHLink, DHRobot
from posekit.kinematics.joints import Joint
from posekit.kinematics.numeric import ik_numeric
from posekit.kinematics.puma560 import Puma560, puma560
from posekit.kinematics.results import (
    BRANCHES,
    ClosedFormIKResult,
    NumericIKResult,
    PumaIKResult,
    URIKResult,
)

__all__ = [
    "BRANCHES",
    "ClosedFormIKResult",
    "DHLink",
    "DHRobot",
    "Joint",
    "NumericIKResult",
    "Puma560",
    "PumaIKResult",
    "Robot",
    "URIKResult",
    "ik_numeric",
    "puma560",
]
