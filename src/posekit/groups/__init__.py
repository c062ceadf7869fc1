"""Object layer: immutable, batched, optionally frame-labelled group elements."""

from posekit.groups._mean import GeodesicMean
from posekit.groups.points import Points, Vectors
from posekit.groups.se2 import SE2
from posekit.groups.se3 import SE3
from posekit.groups.so2 import SO2
from posekit.groups.so3 import SO3
from posekit.groups.twist import Twist

__all__ = ["SE2", "SE3", "SO2", "SO3", "GeodesicMean", "Points", "Twist", "Vectors"]
