"""Rotation representations on the command line: parsing, column names, batched conversions.

A representation is written ``NAME`` or, for Euler angles, ``euler:SEQ[:CONVENTION]``:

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
unless ``--radians``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from posekit.cli.errors import UsageError
from posekit.cli.grammar import is_number
from posekit.cli.messages import cli_terms
from posekit.groups import SO3
from posekit.ops import euler

NAMES = ("matrix", "quat", "axis-angle", "rotvec", "ypr", "euler")
_ALIASES = {"quaternion": "quat", "axisangle": "axis-angle", "rotation-vector": "rotvec"}


@dataclass(frozen=True)
class RotRep:
    """A parsed representation: ``name`` from :data:`NAMES`; Euler ``seq`` and ``convention``
    (intrinsic sequences primed with no convention, ``zy'x''``; extrinsic ``zyx`` with
    ``"extrinsic"``), so that one convention has one key."""

    name: str
    seq: str | None = None
    convention: str | None = None

    @property
    def key(self) -> str:
        """The spelling used in JSON and prefixed column names (``euler:zy'x''``)."""
        if self.name != "euler":
            return self.name
        conv = f":{self.convention}" if self.convention else ""
        return f"euler:{self.seq}{conv}"

    @property
    def size(self) -> int:
        return {"matrix": 9, "quat": 4, "axis-angle": 4}.get(self.name, 3)

    def columns(self, xyzw: bool) -> list[str]:
        if self.name == "matrix":
            return [f"r{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)]
        if self.name == "quat":
            return ["x", "y", "z", "w"] if xyzw else ["w", "x", "y", "z"]
        if self.name == "axis-angle":
            return ["ax", "ay", "az", "angle"]
        if self.name == "rotvec":
            return ["rx", "ry", "rz"]
        if self.name == "ypr":
            return ["yaw", "pitch", "roll"]
        sq = euler.parse_sequence(str(self.seq), self.convention)
        if not sq.extrinsic:
            return [sq.axes[0], sq.axes[1] + "'", sq.axes[2] + "''"]
        # fixed axes: not the bare letters x, y, z, which are a position's columns (posekit fk
        # writes x,y,z,qw,...) and would be read as angles without a word
        return ["angle1", "angle2", "angle3"]

    def aliases(self, xyzw: bool) -> list[tuple[str, ...]]:
        """Other complete header name sets for :meth:`columns`, in order of preference: the
        prefixed names another command writes on a clash (``quat.w``), ``qw qx qy qz`` (the
        pose ``posekit fk`` writes) and ``angle1..3`` for any Euler sequence."""
        cols = self.columns(xyzw)
        out = [tuple(f"{self.key}.{c}" for c in cols)]
        if self.name == "quat":
            out += [tuple(f"q{c}" for c in cols), tuple(f"{self.key}.q{c}" for c in cols)]
        if self.name == "euler":
            generic = [f"angle{i + 1}" for i in range(3)]
            out += [tuple(generic), tuple(f"{self.key}.{c}" for c in generic)]
        return list(dict.fromkeys(f for f in out if f != tuple(cols)))

    def label(self, xyzw: bool, unit: str) -> str:
        if self.name == "quat":
            return "quat"
        if self.name == "matrix":
            return "matrix"
        if self.name == "axis-angle":
            return f"axis-angle [angle in {unit}]"
        if self.name == "euler":
            label = euler.parse_sequence(str(self.seq), self.convention).label
            return f"euler {label} [{unit}]"
        return f"{self.name} [{unit}]"


def width(token: str, next_token: str | None) -> int:
    """How many command-line tokens the representation starting at ``token`` takes: 0 (none),
    1, or 2 for a bare ``euler`` followed by its sequence."""
    name, _, rest = token.partition(":")
    name = _ALIASES.get(name.lower(), name.lower())
    if name not in NAMES:
        return 0
    return 2 if name == "euler" and not rest and _is_sequence(next_token) else 1


def _is_sequence(token: str | None) -> bool:
    """Whether ``token`` may be a bare ``euler``'s sequence: not missing, an option or a number."""
    return token is not None and not token.startswith("-") and not is_number(token)


def parse(spec: str, next_token: str | None, default_convention: str | None) -> tuple[RotRep, int]:
    """``spec`` (and, for a bare ``euler``, the sequence in ``next_token``) as a :class:`RotRep`.

    Returns the representation and how many tokens it used (1 or 2). ``default_convention``
    (``--intrinsic``/``--extrinsic``) applies to unprimed Euler sequences written without one.
    """
    name, _, rest = spec.partition(":")
    name = _ALIASES.get(name.lower(), name.lower())
    if name not in NAMES:
        raise UsageError(
            f"unknown rotation representation {spec!r}; expected one of "
            "matrix, quat, axis-angle, rotvec, ypr, euler:SEQ (e.g. euler:zy'x'' or euler:zyx)"
        )
    if name != "euler":
        if rest:
            raise UsageError(f"{name!r} takes no ':...' suffix, got {spec!r}")
        return RotRep(name), 1
    used = 1
    if not rest:
        if not _is_sequence(next_token):
            raise UsageError("euler needs a sequence, e.g. euler \"zy'x''\" or euler:zyx:extrinsic")
        rest, used = str(next_token), 2
    seq, _, conv = rest.partition(":")
    convention = conv.lower() or None
    primed = is_primed(seq)
    if convention is None and not primed:
        convention = default_convention
    try:
        sq = euler.parse_sequence(seq, convention)
    except ValueError as exc:
        raise UsageError(cli_terms(str(exc))) from None
    if sq.extrinsic:
        return RotRep("euler", sq.axes, "extrinsic"), used
    # one key per convention: an intrinsic sequence is written primed, zy'x'' (ASCII primes,
    # no spaces), whether given as "zy′x″", "z y' x''" or zyx:intrinsic
    a, b, c = sq.axes[0], sq.axes[1], sq.axes[2]
    return RotRep("euler", f"{a}{b}'{c}''"), used


def is_primed(seq: str) -> bool:
    """Whether an Euler sequence carries primes (any mark besides its letters and spaces:
    ``'`` ``"`` and the typographic ``′ ″ ’``), i.e. names rotated axes."""
    return any(not (ch.isalpha() or ch.isspace()) for ch in seq)


def to_so3(rep: RotRep, a: np.ndarray, *, degrees: bool, xyzw: bool, atol: float) -> SO3:
    """Rotations from rows ``a (n, rep.size)``; ``ValueError`` for values the library refuses."""
    if rep.name == "matrix":
        M = a.reshape(-1, 3, 3)
        one = len(M) == 1  # one matrix alone, so that a refusal names no batch index
        return SO3.from_matrix(M[0] if one else M, atol=atol).reshape(len(M))
    if rep.name == "quat":
        return SO3.from_xyzw(a) if xyzw else SO3.from_quat(a)
    if rep.name == "axis-angle":
        return SO3.from_axis_angle(a[:, :3], a[:, 3], degrees=degrees)
    if rep.name == "rotvec":
        return SO3.from_rotvec(a, degrees=degrees)
    if rep.name == "ypr":
        return SO3.from_ypr(a, degrees=degrees)
    return SO3.from_euler(a, str(rep.seq), convention=rep.convention, degrees=degrees)


def from_so3(rep: RotRep, R: SO3, *, degrees: bool, xyzw: bool) -> np.ndarray:
    """Rows ``(n, rep.size)`` of the batch ``R``."""
    n = len(R)
    if rep.name == "matrix":
        return R.as_matrix().reshape(n, 9)
    if rep.name == "quat":
        return R.as_xyzw() if xyzw else R.as_quat()
    if rep.name == "axis-angle":
        axis, angle = R.as_axis_angle(degrees=degrees)
        return np.concatenate([axis, np.reshape(angle, (n, 1))], axis=-1)
    if rep.name == "rotvec":
        return R.as_rotvec(degrees=degrees)
    if rep.name == "ypr":
        return R.as_ypr(degrees=degrees)
    return R.as_euler(str(rep.seq), convention=rep.convention, degrees=degrees)


def gimbal_lock(rep: RotRep, R: SO3) -> np.ndarray | None:
    """``(n,)`` bool for Euler and yaw-pitch-roll outputs, else ``None``."""
    if rep.name == "ypr":
        return np.atleast_1d(R.gimbal_lock("zy'x''"))
    if rep.name == "euler":
        return np.atleast_1d(R.gimbal_lock(str(rep.seq), convention=rep.convention))
    return None
