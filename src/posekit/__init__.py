"""posekit: position and orientation for robotics.

Rotations and rigid transforms (SO2, SO3, SE2, SE3), named frames, Denavit-Hartenberg
kinematics with the lecture's Puma 560, and geodetic frames. ``import posekit`` loads numpy
and nothing else. Conventions: ``docs/conventions.md``.
"""

from posekit.errors import FrameError

__version__ = "0.1.0"

__all__ = ["FrameError", "__version__"]
