"""Denavit-Hartenberg tables (standard and Craig's modified) as builders of a :class:`Robot`.

Standard DH (the lecture, "Denavit-Hartenberg-Konvention (3)")::

    T_i^{i-1} = Tl(0, 0, d_i) * R(z, theta_i) * Tl(a_i, 0, 0) * R(x, alpha_i)

Modified DH (Craig 2005, ch. 3.4; a row holds ``alpha_(i-1), a_(i-1), d_i, theta_i``)::

    T_i^{i-1} = R(x, alpha_(i-1)) * Tl(a_(i-1), 0, 0) * R(z, theta_i) * Tl(0, 0, d_i)

A revolute link's variable is ``theta_i = q_i + offset_i`` (``d_i`` constant); a prismatic
link's is ``d_i = q_i + offset_i`` (``theta_i`` the constant ``theta``). Frames are named as in
the lecture: ``S0`` is the base frame, ``Si`` is fixed to link ``i``. Angles are radians unless
``degrees=True``; lengths are metres. Each row becomes a :class:`Joint` (``pre``, motion about
``z``, ``post``), so FK, Jacobians and numeric IK are the chain's.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from posekit._options import flag
from posekit.errors import InputError
from posekit.kinematics.chain import Robot
from posekit.kinematics.joints import Joint, checked_limits, limit_pair

__all__ = ["CONVENTIONS", "DHLink", "DHRobot"]

CONVENTIONS = ("standard", "modified")
_JOINTS = ("revolute", "prismatic")
_SNAP = 1e-15  # |cos| or |sin| below this is exactly 0 (an angle a multiple of 90 deg)


def _finite(value: Any, name: str) -> float:
    if not isinstance(value, (int, float, np.integer, np.floating)) or not math.isfinite(value):
        raise InputError(f"expected DHLink.{name} as a finite real number, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class DHLink:
    """One DH table row (a link and its joint).

    Parameters
    ----------
    alpha, a, d : float
        Twist angle (rad), common-normal length (m) and offset along z (m); for a prismatic
        link ``d`` is the constant part (added to ``offset``) of the joint variable.
    theta : float, keyword-only
        The constant joint angle of a prismatic link (ignored for a revolute one).
    offset : float, keyword-only
        Constant added to the joint variable: ``theta = q + offset`` (revolute) or
        ``d = q + offset`` (prismatic, metres).
    qlim : (float, float), optional, keyword-only
        Joint limits ``(low, high)`` for ``q`` (rad or m); ``None`` means unlimited.
    joint : {"revolute", "prismatic"}, keyword-only
    degrees : bool, keyword-only
        Angles (``alpha``, ``theta`` and a revolute link's ``offset``, ``qlim``) in degrees.

    Examples
    --------
    The lecture's Puma row 2: ``DHLink(0, 0.43, 0.15, qlim=(-225, 45), degrees=True)``.
    """

    alpha: float
    a: float
    d: float
    theta: float = field(default=0.0, kw_only=True)
    offset: float = field(default=0.0, kw_only=True)
    qlim: tuple[float, float] | None = field(default=None, kw_only=True)
    joint: str = field(default="revolute", kw_only=True)
    degrees: bool = field(default=False, kw_only=True, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.joint not in _JOINTS:
            raise InputError(f"expected DHLink.joint in {_JOINTS}, got {self.joint!r}")
        k = math.pi / 180.0 if flag(self.degrees, "degrees") else 1.0
        kq = k if self.joint == "revolute" else 1.0  # a prismatic offset/limit is a length
        set_ = object.__setattr__
        for name in ("alpha", "a", "d", "theta", "offset"):
            _finite(getattr(self, name), name)
        set_(self, "alpha", float(self.alpha) * k)
        set_(self, "a", float(self.a))
        set_(self, "d", float(self.d))
        set_(self, "theta", float(self.theta) * k)
        set_(self, "offset", float(self.offset) * kq)
        if self.qlim is not None:
            lo, hi = (v * kq for v in limit_pair(self.qlim, "DHLink.qlim"))
            set_(self, "qlim", checked_limits(lo, hi, "DHLink.qlim"))
        set_(self, "degrees", False)


def _rx(alpha: float) -> np.ndarray:
    c, s = math.cos(alpha), math.sin(alpha)
    c, s = (0.0 if abs(c) < _SNAP else c), (0.0 if abs(s) < _SNAP else s)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _rz(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    c, s = (0.0 if abs(c) < _SNAP else c), (0.0 if abs(s) < _SNAP else s)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _tl(x: float, z: float) -> np.ndarray:
    m = np.eye(4)
    m[0, 3], m[2, 3] = x, z
    return m


def _joint(link: DHLink, i: int, convention: str) -> Joint:
    """Row ``i`` (1-based) as a :class:`Joint` about ``z``."""
    # Tz(d) and Rz(theta) commute, so the constant one goes before the motion about z
    fixed = (_rz(link.theta) if link.joint == "prismatic" else np.eye(4)) @ _tl(0.0, link.d)
    if convention == "standard":
        pre, post = fixed, _tl(link.a, 0.0) @ _rx(link.alpha)
    else:
        pre, post = _rx(link.alpha) @ _tl(link.a, 0.0) @ fixed, None
    return Joint(
        link.joint, (0.0, 0.0, 1.0), pre, post, name=f"q{i}", child=f"S{i}",
        qlim=link.qlim, offset=link.offset,
    )  # fmt: skip


_ROW_KEYS = {"alpha", "a", "d", "offset", "qlim", "theta", "joint"}
_ROW_FORMS = (
    "expected a row (alpha, a, d), (alpha, a, d, (low, high)) or a mapping with the keys "
    "alpha, a, d and optionally offset, qlim, theta, joint"
)
_TABLE_HEAD = "  i  alpha [deg]     a [m]     d [m]  offset [deg]  limits [deg]"


def _link_from_row(row: Any, degrees: bool) -> DHLink:
    """One :meth:`DHRobot.from_table` row as a :class:`DHLink` (``InputError`` if unsupported)."""
    if isinstance(row, Mapping):
        keys = set(row)
        if not {"alpha", "a", "d"} <= keys or not keys <= _ROW_KEYS:
            raise InputError(f"{_ROW_FORMS}, got {dict(row)!r}")
        qlim = row.get("qlim")
        return DHLink(
            row["alpha"], row["a"], row["d"], offset=row.get("offset", 0.0),
            theta=row.get("theta", 0.0), joint=row.get("joint", "revolute"),
            qlim=None if qlim is None else _qlim(qlim, row), degrees=degrees,
        )  # fmt: skip
    if isinstance(row, (str, bytes)) or not hasattr(row, "__len__") or len(row) not in (3, 4):
        raise InputError(f"{_ROW_FORMS}, got {row!r}")
    qlim = _qlim(row[3], row) if len(row) == 4 and row[3] is not None else None
    return DHLink(row[0], row[1], row[2], qlim=qlim, degrees=degrees)


def _qlim(value: Any, row: Any) -> tuple[float, float]:
    """A row's limits as ``(low, high)`` (``InputError`` naming the row otherwise)."""
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise InputError(
            f"expected qlim as (low, high), got {value!r} in the row {row!r}"
        ) from None
    return lo, hi


class DHRobot(Robot):
    """A serial chain given by a DH table (standard or modified; revolute or prismatic rows).

    ``fk(q) = X_W0 @ X_01(q1) @ ... @ X_(n-1)n(qn) @ X_nT`` where ``base = X_W0`` and
    ``tool = X_nT`` default to the identity. Without base and tool the result is labelled
    ``("S0", "Sn")``; a labelled SE3 base/tool lends its outer frame name (else ``"world"`` /
    ``"tool"``). ``print(robot)`` shows the table (angles in degrees).

    Parameters
    ----------
    links : sequence of DHLink
    name : str, optional
    base, tool : SE3 or array_like (4, 4), optional
    convention : {"standard", "modified"}
    """

    def __init__(
        self, links: Sequence[DHLink], *, name: str | None = None, base: Any = None,
        tool: Any = None, convention: str = "standard",
    ) -> None:  # fmt: skip
        links = tuple(links)
        if not links or not all(isinstance(link, DHLink) for link in links):
            raise TypeError("expected links as a non-empty sequence of DHLink")
        if convention not in CONVENTIONS:
            raise InputError(f"expected convention in {CONVENTIONS}, got {convention!r}")
        self.links: tuple[DHLink, ...] = links
        self.convention = convention
        joints = [_joint(link, i, convention) for i, link in enumerate(links, 1)]
        super().__init__(joints, name=name, base=base, tool=tool, root="S0")

    @classmethod
    def from_table(cls, rows: Sequence[Any], *, degrees: bool = False, **kwargs: Any) -> DHRobot:
        """A chain from table rows, one per link, as printed in a DH table.

        A row is ``(alpha, a, d)`` or ``(alpha, a, d, (low, high))`` (limits, or ``None``), or
        a mapping with the keys ``alpha``, ``a``, ``d`` and optionally ``offset``, ``qlim``,
        ``theta``, ``joint`` (the :class:`DHLink` keywords). ``degrees=True`` reads the
        angles in degrees; ``kwargs`` go to the constructor (``name``, ``base``, ``tool``,
        ``convention``).

        Examples
        --------
        >>> DHRobot.from_table([(-90, 0, 0, (-160, 160)), dict(alpha=0, a=0.43, d=0.15)],
        ...                    degrees=True).n
        2
        """
        return cls([_link_from_row(row, degrees) for row in rows], **kwargs)

    def __str__(self) -> str:
        """The DH table (angles in degrees, lengths in metres), plus base and tool if set."""
        deg = 180.0 / math.pi
        head = f"{type(self).__name__} {self.name!r}: " if self.name else f"{type(self).__name__}: "
        kinds = sorted({link.joint for link in self.links})
        noun = "link" if self.n == 1 else "links"
        lines = [head + f"{self.n} {'/'.join(kinds)} {noun}, {self.convention} DH", _TABLE_HEAD]
        for i, link in enumerate(self.links, 1):
            k = deg if link.joint == "revolute" else 1.0
            lim = "none" if link.qlim is None else f"{link.qlim[0] * k:g} .. {link.qlim[1] * k:g}"
            mark = (
                ""
                if link.joint == "revolute"
                else f"  prismatic (offset, limits in m), theta {link.theta * deg:g} deg"
            )
            lines.append(
                f"{i:>3}  {link.alpha * deg:>11.6g}  {link.a:>8.6g}  {link.d:>8.6g}  "
                f"{link.offset * k:>12.6g}  {lim}{mark}"
            )
        for label, m in (("base", self.base), ("tool", self.tool)):
            if m is not None:
                rows = np.array2string(m, precision=6, suppress_small=True, prefix="  ")
                lines.append(f"{label} X_{'W0' if label == 'base' else 'nT'} =\n  {rows}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"DHRobot(name={self.name!r}, n={self.n})"
