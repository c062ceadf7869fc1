"""Robots by name for ``posekit fk`` / ``posekit ik`` (a small registry; add an entry to extend)."""

from __future__ import annotations

from collections.abc import Callable

from posekit.cli.errors import UsageError
from posekit.kinematics import DHRobot, Puma560, puma560

#: name -> factory. ``ik`` needs a closed-form ``ik`` method (the Puma 560 has one).
ROBOTS: dict[str, Callable[[], DHRobot]] = {"puma560": puma560}


def robot(name: str) -> DHRobot:
    """The robot called ``name`` (a :class:`UsageError` listing the known ones otherwise)."""
    try:
        return ROBOTS[name.lower()]()
    except KeyError:
        raise UsageError(
            f"unknown robot {name!r}; known robots: {', '.join(sorted(ROBOTS))}"
        ) from None


def puma(name: str) -> Puma560:
    """A robot with the closed-form 8-branch IK (only the Puma 560 today)."""
    r = robot(name)
    if not isinstance(r, Puma560):  # pragma: no cover - every registered robot is a Puma today
        raise UsageError(f"robot {name!r} has no closed-form inverse kinematics")
    return r
