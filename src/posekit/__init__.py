"""posekit: position and orientation for robotics.

Rotations and rigid transforms (SO2, SO3, SE2, SE3), named frames (Points, Vectors,
FrameGraph), Denavit-Hartenberg kinematics with the lecture's Puma 560, and geodetic frames
(``posekit.geodesy``). ``import posekit`` loads numpy and nothing else; the kinematics and
geodesy names load on first use (PEP 562), so the import stays within numpy's + ~25 ms.
Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from posekit.errors import ExtrapolationError, FrameError, InputError
from posekit.frames import FrameGraph
from posekit.groups import SE2, SE3, SO2, SO3, Points, Twist, Vectors

if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs only
    from posekit import geodesy, gnss, kinematics, trajectory
    from posekit.geodesy import WGS84, Ellipsoid, enu_frame, ned_frame
    from posekit.gnss import solve_position
    from posekit.kinematics import (
        DHLink,
        DHRobot,
        NumericIKResult,
        Puma560,
        PumaIKResult,
        Robot,
        ik_numeric,
        puma560,
        robots,
    )

__version__ = "0.1.0"

_LAZY = {
    "geodesy": ("posekit.geodesy", None),
    "trajectory": ("posekit.trajectory", None),
    "kinematics": ("posekit.kinematics", None),
    "gnss": ("posekit.gnss", None),
    "solve_position": ("posekit.gnss", "solve_position"),
    **{n: ("posekit.geodesy", n) for n in ("WGS84", "Ellipsoid", "enu_frame", "ned_frame")},
    "robots": ("posekit.kinematics.robots", None),
    "Robot": ("posekit.kinematics", "Robot"),
    "dask": ("posekit.dask", None),  # needs posekit[dask]; imports dask when first used
    **{
        n: ("posekit.kinematics", n)
        for n in (
            "DHLink",
            "DHRobot",
            "NumericIKResult",
            "Puma560",
            "PumaIKResult",
            "ik_numeric",
            "puma560",
        )
    },
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module_name, attr = _LAZY[name]
        module = importlib.import_module(module_name)
        value = module if attr is None else getattr(module, attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'posekit' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "SE2",
    "SE3",
    "SO2",
    "SO3",
    "WGS84",
    "DHLink",
    "DHRobot",
    "Ellipsoid",
    "ExtrapolationError",
    "FrameError",
    "FrameGraph",
    "InputError",
    "NumericIKResult",
    "Points",
    "Puma560",
    "PumaIKResult",
    "Robot",
    "Twist",
    "Vectors",
    "__version__",
    "enu_frame",
    "geodesy",
    "gnss",
    "ik_numeric",
    "kinematics",
    "ned_frame",
    "puma560",
    "robots",
    "solve_position",
    "trajectory",
]
