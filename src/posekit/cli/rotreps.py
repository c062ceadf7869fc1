"""Rotation representations on the command line (the :data:`ROTATIONS` registry of ``rot``).

A representation is written ``NAME`` or, for Euler angles, ``euler SEQ`` / ``euler:SEQ[:CONV]``:

==============  ==============================  ==================================================
name            columns                         meaning
==============  ==============================  ==================================================
``matrix``      ``r11 r12 ... r33``             rotation matrix, row-major
``quat``        ``w x y z`` (``x y z w``)       unit quaternion, scalar first (``--xyzw``: last)
``axis-angle``  ``ax ay az angle``              axis (normalised) and angle
``rotvec``      ``rx ry rz``                    rotation vector = axis × angle
``ypr``         ``yaw pitch roll``              the lecture's yaw-pitch-roll = ``zy'x''``
``euler:SEQ``   ``z y' x''`` / ``angle1..3``    any of the 24 conventions (primes = rotated axes)
==============  ==============================  ==================================================

Angles (Euler, yaw-pitch-roll, the axis-angle angle, the rotation vector's length) are in degrees
unless ``--radians``. Every representation converts through an :class:`~posekit.SO3` batch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from posekit.cli.errors import UsageError
from posekit.cli.grammar import is_number
from posekit.cli.messages import cli_message
from posekit.cli.reps import Entry, Registry, Rep
from posekit.errors import EulerSequenceError
from posekit.groups import SO3
from posekit.ops import euler
from posekit.ops.so3 import DEFAULT_ATOL


@dataclass(frozen=True)
class RotSettings:
    """What the command line says about every rotation representation."""

    degrees: bool = True
    xyzw: bool = False
    atol: float = DEFAULT_ATOL
    convention: str | None = None  # --intrinsic / --extrinsic for unprimed Euler sequences

    @property
    def unit(self) -> str:
        return "deg" if self.degrees else "rad"


def _matrix(_: str, s: RotSettings) -> Rep:
    def to_so3(a: np.ndarray) -> SO3:
        M = a.reshape(-1, 3, 3)
        one = len(M) == 1  # one matrix alone, so that a refusal names no batch index
        return SO3.from_matrix(M[0] if one else M, atol=s.atol).reshape(len(M))

    cols = tuple(f"r{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3))
    return Rep("matrix", "matrix", cols, "matrix", to_so3,
               lambda R: R.as_matrix().reshape(len(R), 9), _prefixed("matrix", cols), shape=(3, 3))  # fmt: skip


def _quat(_: str, s: RotSettings) -> Rep:
    cols = ("x", "y", "z", "w") if s.xyzw else ("w", "x", "y", "z")
    aliases = (
        *_prefixed("quat", cols),
        tuple(f"q{c}" for c in cols),  # the pose posekit fk writes: x,y,z,qw,qx,qy,qz
        tuple(f"quat.q{c}" for c in cols),
    )
    if s.xyzw:
        return Rep("quat", "quat", cols, "quat", SO3.from_xyzw, lambda R: R.as_xyzw(), aliases)
    return Rep("quat", "quat", cols, "quat", SO3.from_quat, lambda R: R.as_quat(), aliases)


def _axis_angle(_: str, s: RotSettings) -> Rep:
    def from_so3(R: SO3) -> np.ndarray:
        axis, angle = R.as_axis_angle(degrees=s.degrees)
        return np.concatenate([axis, np.reshape(angle, (len(R), 1))], axis=-1)

    cols = ("ax", "ay", "az", "angle")
    return Rep("axis-angle", "axis-angle", cols, f"axis-angle [angle in {s.unit}]",
               lambda a: SO3.from_axis_angle(a[:, :3], a[:, 3], degrees=s.degrees), from_so3,
               _prefixed("axis-angle", cols))  # fmt: skip


def _rotvec(_: str, s: RotSettings) -> Rep:
    cols = ("rx", "ry", "rz")
    return Rep("rotvec", "rotvec", cols, f"rotvec [{s.unit}]",
               lambda a: SO3.from_rotvec(a, degrees=s.degrees),
               lambda R: R.as_rotvec(degrees=s.degrees), _prefixed("rotvec", cols))  # fmt: skip


def _ypr(_: str, s: RotSettings) -> Rep:
    cols = ("yaw", "pitch", "roll")
    return Rep("ypr", "ypr", cols, f"ypr [{s.unit}]",
               lambda a: SO3.from_ypr(a, degrees=s.degrees),
               lambda R: R.as_ypr(degrees=s.degrees), _prefixed("ypr", cols),
               flags=lambda R: {"gimbal_lock": np.atleast_1d(R.gimbal_lock("zy'x''"))})  # fmt: skip


def _euler(argument: str, s: RotSettings) -> Rep:
    if not argument:
        raise UsageError("euler needs a sequence, e.g. euler \"zy'x''\" or euler:zyx:extrinsic")
    seq, _, conv = argument.partition(":")
    convention = conv.lower() or (None if is_primed(seq) else s.convention)
    try:
        sq = euler.parse_sequence(seq, convention)
    except EulerSequenceError as exc:
        raise UsageError(cli_message(exc)) from None
    if sq.extrinsic:
        # fixed axes: not the bare letters x, y, z, which are a position's columns (posekit fk
        # writes x,y,z,qw,...) and would be read as angles without a word
        seq, convention, key = sq.axes, "extrinsic", f"euler:{sq.axes}:extrinsic"
        cols: tuple[str, ...] = ("angle1", "angle2", "angle3")
    else:  # one key per convention: intrinsic is written primed, zy'x'' (ASCII, no spaces)
        a, b, c = sq.axes[0], sq.axes[1], sq.axes[2]
        seq, convention, key = f"{a}{b}'{c}''", None, f"euler:{a}{b}'{c}''"
        cols = (a, b + "'", c + "''")
    generic = ("angle1", "angle2", "angle3")
    aliases = (*_prefixed(key, cols), generic, *_prefixed(key, generic))
    return Rep(key, "euler", cols, f"euler {sq.label} [{s.unit}]",
               lambda a: SO3.from_euler(a, seq, convention=convention, degrees=s.degrees),
               lambda R: R.as_euler(seq, convention=convention, degrees=s.degrees),
               tuple(dict.fromkeys(f for f in aliases if f != cols)),
               flags=lambda R: {"gimbal_lock": np.atleast_1d(R.gimbal_lock(seq, convention=convention))})  # fmt: skip


def _prefixed(key: str, cols: tuple[str, ...]) -> tuple[tuple[str, ...]]:
    """The column names another command writes on a clash: ``quat.w ...``."""
    return (tuple(f"{key}.{c}" for c in cols),)


def _is_sequence(token: str) -> bool:
    """Whether ``token`` may be a bare ``euler``'s sequence: not an option or a number."""
    return not token.startswith("-") and not is_number(token)


def is_primed(seq: str) -> bool:
    """Whether an Euler sequence carries primes (any mark besides its letters and spaces:
    ``'`` ``"`` and the typographic ``′ ″ ’``), i.e. names rotated axes."""
    return any(not (ch.isalpha() or ch.isspace()) for ch in seq)


ROTATIONS = Registry(
    "rotation",
    [
        Entry("matrix", _matrix),
        Entry("quat", _quat, ("quaternion",)),
        Entry("axis-angle", _axis_angle, ("axisangle",)),
        Entry("rotvec", _rotvec, ("rotation-vector",)),
        Entry("ypr", _ypr),
        Entry("euler", _euler, argument="SEQ", is_argument=_is_sequence),
    ],
)
