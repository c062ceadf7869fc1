"""posekit: position and orientation for robotics.

Rotations and rigid transforms (SO2, SO3, SE2, SE3), named frames, Denavit-Hartenberg
kinematics with the lecture's Puma 560, and geodetic frames. ``import posekit`` loads numpy
and nothing else. Conventions: ``docs/conventions.md``.
"""

from posekit.errors import FrameError
from posekit.frames import FrameGraph
from posekit.groups import SE2, SE3, SO2, SO3, Points, Vectors

__version__ = "0.1.0"

__all__ = [
    "SE2",
    "SE3",
    "SO2",
    "SO3",
    "FrameError",
    "FrameGraph",
    "Points",
    "Vectors",
    "__version__",
]
