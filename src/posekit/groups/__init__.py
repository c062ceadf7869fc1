"""Object layer: immutable, batched, optionally frame-labelled group elements."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from posekit.groups.points import Points, Vectors
from posekit.groups.se2 import SE2
from posekit.groups.se3 import SE3
from posekit.groups.so2 import SO2
from posekit.groups.so3 import SO3
from posekit.groups.twist import Twist

if TYPE_CHECKING:  # pragma: no cover
    from posekit.groups._mean import GeodesicMean

__all__ = ["SE2", "SE3", "SO2", "SO3", "GeodesicMean", "Points", "Twist", "Vectors"]


def __getattr__(name: str) -> Any:
    """``GeodesicMean`` loads with the means (first use), not with ``import posekit``."""
    if name == "GeodesicMean":
        from posekit.groups._mean import GeodesicMean

        return GeodesicMean
    raise AttributeError(f"module 'posekit.groups' has no attribute {name!r}")
