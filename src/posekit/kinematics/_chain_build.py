"""Building a chain: fixed joints folded into their neighbours, frame labels, and the chain's
reach (a configuration-free bound used by numeric IK)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.errors import InputError
from posekit.kinematics.joints import Joint

if TYPE_CHECKING:
    from posekit.kinematics.chain import Robot

__all__ = ["chain_reach", "fold", "label"]


def fold(joints: Sequence[Joint], tool: np.ndarray) -> tuple[list[Joint], np.ndarray, str]:
    """Fixed joints merged into the next moving joint's ``pre`` (or into the tool); returns
    the moving joints, the tool and the name of the last link (``""`` if unnamed)."""
    out: list[Joint] = []
    carry = np.eye(4)
    last = ""
    for j in joints:
        if not isinstance(j, Joint):
            raise InputError(f"expected joints as a sequence of Joint, got {j!r}")
        last = j.child
        if j.kind == "fixed":
            carry = carry @ j.pre @ j.post
            continue
        if not np.array_equal(carry, np.eye(4)):
            j = Joint(j.kind, j.axis, carry @ j.pre, j.post, j.name, j.child, j.qlim, j.offset)
        carry = np.eye(4)
        out.append(j)
    return out, carry @ tool, last


def label(x: Any, index: int, default: str) -> str:
    """Frame label ``index`` (0 outer, 1 inner) of a labelled SE3 ``x``, else ``default``."""
    frames = getattr(x, "frames", None)
    return str(frames[index]) if frames else default


def chain_reach(robot: Robot) -> float:
    """Sum of the constant distances between successive joint points (plus prismatic travel).

    A revolute joint fixes every point on its axis, so the translation of ``pre`` along the
    axis is moved past the motion; the distance from one joint point to the next is then
    the same in every configuration, and the triangle inequality bounds the chain.
    """
    total = 0.0
    seg = np.zeros(3)  # from the previous joint point, in the frame after its motion
    R = np.eye(3)  # the current frame's axes in that frame
    for j in robot.joints:
        t = j.pre[:3, 3]
        t_par = np.zeros(3)
        if j.kind == "revolute":
            a = j.pre[:3, :3] @ j.axis
            t_par = a * float(a @ t)
        seg = seg + R @ (t - t_par)
        total += float(np.linalg.norm(seg))
        if j.kind == "prismatic":
            lo, hi = j.limits
            total += max(abs(lo + j.offset), abs(hi + j.offset))
        seg = j.pre[:3, :3].T @ t_par + j.post[:3, 3]  # now in the joint frame after motion
        R = j.post[:3, :3]
    if robot.tool is not None:
        seg = seg + R @ robot.tool[:3, 3]
    return (total + float(np.linalg.norm(seg))) * (1.0 + 1e-12)
