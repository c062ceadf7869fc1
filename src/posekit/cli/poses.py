"""Column names shared by ``posekit fk`` (writes them) and ``posekit ik`` (reads them)."""

from __future__ import annotations

from posekit.kinematics import DHRobot


def joint_columns(r: DHRobot) -> list[str]:
    """``q1 .. qn``: fk's input, ik's output."""
    return [f"q{i + 1}" for i in range(r.n)]


def pose_columns(xyzw: bool) -> list[str]:
    """Position then quaternion: the pose row of fk's output and ik's input."""
    return ["x", "y", "z", *(["qx", "qy", "qz", "qw"] if xyzw else ["qw", "qx", "qy", "qz"])]


def pose_aliases(xyzw: bool) -> list[tuple[str, ...]]:
    """Per pose column the header names ik accepts, canonical first: ``position.x`` and
    ``quat.qw`` / ``quat.w`` (the block names of fk's JSON)."""
    out: list[tuple[str, ...]] = [(c, f"position.{c}") for c in ("x", "y", "z")]
    for c in pose_columns(xyzw)[3:]:
        out.append((c, f"quat.{c}", f"quat.{c[1]}"))
    return out
