"""Robots by name for ``posekit fk`` / ``posekit ik`` (a small registry; add an entry to extend)."""

from __future__ import annotations

from collections.abc import Callable

from posekit.cli.errors import UsageError
from posekit.kinematics import DHRobot, Puma560, Robot
from posekit.kinematics.robots import NAMED, UR

#: name -> factory (``posekit.robots``). ``ik`` lists the eight branches of a robot with a
#: closed-form ``ik`` method (the Puma 560 and the UR arms, one result type) and solves the
#: others numerically (:mod:`posekit.cli.ik_numeric`).
ROBOTS: dict[str, Callable[[], DHRobot]] = dict(NAMED)
#: A robot with the closed-form 8-branch IK.
ClosedForm = Puma560 | UR
#: The names of the robots with it (tests hold it to ROBOTS).
CLOSED_FORM_NAMES: tuple[str, ...] = ("puma560", "ur10", "ur5")


def urdf_robot(path: str | None, tip: str | None) -> Robot | None:
    """The chain of a URDF file (root to ``tip``, default its single leaf); None without a
    file (a :class:`UsageError` if ``tip`` is given then: it would be ignored)."""
    if path is None:
        if tip is not None:
            raise UsageError("--tip names the last link of a --urdf chain; give --urdf FILE too")
        return None
    return Robot.from_urdf(path, tip=tip)


def robot(name: str | None) -> DHRobot:
    """The robot called ``name`` (a :class:`UsageError` listing the known ones otherwise)."""
    if name is None:
        raise UsageError(f"expected a robot name ({', '.join(sorted(ROBOTS))}) or --urdf FILE")
    try:
        return ROBOTS[name.lower()]()
    except KeyError:
        raise UsageError(
            f"unknown robot {name!r}; known robots: {', '.join(sorted(ROBOTS))}"
        ) from None
