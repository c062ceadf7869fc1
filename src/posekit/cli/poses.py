"""Column names shared by ``posekit fk`` (writes them) and ``posekit ik`` (reads them)."""

from __future__ import annotations

from posekit.kinematics import Robot


def joint_columns(r: Robot) -> list[str]:
    """``q1 .. qn``: fk's input, ik's output."""
    return [f"q{i + 1}" for i in range(r.n)]


def pose_columns(xyzw: bool) -> list[str]:
    """Position then quaternion: the pose row of fk's output and ik's input."""
    return ["x", "y", "z", *(["qx", "qy", "qz", "qw"] if xyzw else ["qw", "qx", "qy", "qz"])]


def pose_aliases(xyzw: bool) -> list[tuple[str, ...]]:
    """Other complete header name sets for :func:`pose_columns` that ik accepts, in order of
    preference: the block names of fk's JSON, ``position.x`` with ``quat.qw`` or ``quat.w``."""
    position = tuple(f"position.{c}" for c in ("x", "y", "z"))
    quat = pose_columns(xyzw)[3:]
    return [
        (*position, *(f"quat.{c}" for c in quat)),
        (*position, *(f"quat.{c[1]}" for c in quat)),
    ]
