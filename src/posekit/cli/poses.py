"""Column names shared by ``posekit fk`` (writes them) and ``posekit ik`` (reads them)."""

from __future__ import annotations

from posekit.kinematics import Robot


def joint_columns(r: Robot) -> list[str]:
    """``q1 .. qn``: fk's input, ik's output."""
    return [f"q{i + 1}" for i in range(r.n)]


def joint_units(r: Robot, angle: str) -> list[str]:
    """The unit of each joint column: ``angle`` ("deg" or "rad") for a revolute joint, "m"
    for a prismatic one."""
    return [angle if rev else "m" for rev in r.revolute.tolist()]


def joint_title(r: Robot, angle: str) -> str:
    """The text output's title of the joint block: "joint angles [deg]" for an arm of
    revolute joints; a prismatic joint's column is named with its unit, metres."""
    metres = [c for c, u in zip(joint_columns(r), joint_units(r, angle), strict=True) if u == "m"]
    if not metres:
        return f"joint angles [{angle}]"
    if len(metres) == r.n:
        return "joint values [m]"
    return f"joint values [{angle}; {', '.join(metres)} in m]"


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
