"""Motion over time: joint and Cartesian trajectories, splines on SO(3)/SE(3) (docs/motion.md).

IK along a Cartesian path is :func:`posekit.kinematics.path.ik_path` (kinematics layer);
stamped frames are :class:`posekit.frames.FrameGraph` with ``stamps=``.
"""

from posekit.trajectory._time import MAX_BYTES
from posekit.trajectory.cartesian import ctraj, time_scaling
from posekit.trajectory.joint import JointTrajectory, jtraj, mstraj, trapezoidal
from posekit.trajectory.spline import RotationSpline, SE3Spline, Slerp

__all__ = [
    "MAX_BYTES",
    "JointTrajectory",
    "RotationSpline",
    "SE3Spline",
    "Slerp",
    "ctraj",
    "jtraj",
    "mstraj",
    "time_scaling",
    "trapezoidal",
]
