"""Joints of a serial chain and the component algebra of its forward-kinematics kernel.

A joint carries a constant transform ``pre`` (parent link frame -> joint frame), a motion
about or along a unit ``axis`` of the joint frame (revolute: rotation by ``q + offset``;
prismatic: translation by ``q + offset``; fixed: none) and a constant transform ``post``
(joint frame after the motion -> child link frame). URDF joints have ``post = I``; a standard
DH link is ``pre = Tz(d)``, motion ``Rz``, ``post = Tx(a) Rx(alpha)``; Craig's modified DH is
``pre = Rx(alpha) Tx(a)`` (then ``Tz(d)``), motion ``Rz``, ``post = I``.

The kernel works on a frame held as four columns ``(x, y, z, p)`` in the base frame, each a
triple of components that are Python floats (one configuration) or arrays (a batch): the
same code, the same formula, for both. Constant transforms are applied sparsely (entries that
are exactly 0 or +-1 cost nothing), which is what makes DH tables with multiples of 90 degrees
and URDFs with ``rpy`` of +-pi/2 cheap.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from posekit._array import as_array
from posekit.errors import InputError
from posekit.ops import so3

__all__ = [
    "KINDS", "Joint", "apply_constant", "apply_motion", "checked_limits", "constant_terms",
    "limit_pair",
]  # fmt: skip

#: The joint kinds of a chain.
KINDS = ("revolute", "prismatic", "fixed")
_SNAP = 1e-15  # entries of constant rotations below this are exactly 0 (multiples of 90 deg)

Col = tuple[Any, Any, Any]
Frame = tuple[Col, Col, Col, Col]
#: A sparse constant transform: for each rotation column j the nonzero ``(k, R[k, j])``, and
#: the nonzero ``(k, t[k])`` of the translation.
Terms = tuple[tuple[tuple[tuple[int, float], ...], ...], tuple[tuple[int, float], ...]]


def _matrix(x: Any, name: str) -> np.ndarray:
    """A constant transform as a read-only float64 (4, 4) (SE3, array or ``None`` = I)."""
    if x is None:
        m = np.eye(4)
    else:
        m = x.as_matrix() if hasattr(x, "as_matrix") else as_array(x, (4, 4), name)
        if m.shape != (4, 4):
            raise InputError(f"expected {name} as one transform of shape (4, 4), got {m.shape}")
        if not np.all(np.isfinite(m)):
            raise InputError(f"expected {name} with finite entries, got {m.tolist()}")
        err, det = so3.orthonormality_error_and_det_one(m[:3, :3].tolist())
        if err > 1e-9 or det <= 0 or m[3].tolist() != [0.0, 0.0, 0.0, 1.0]:
            raise InputError(f"expected {name} as a rigid transform, got {m.tolist()}")
        m = np.array(m, dtype=np.float64)
        m[:3, :3][np.abs(m[:3, :3]) < _SNAP] = 0.0
    m.flags.writeable = False
    return m


def limit_pair(qlim: Any, name: str) -> tuple[float, float]:
    """``qlim`` as two floats ``(low, high)`` (InputError naming ``name`` otherwise)."""
    try:
        lo, hi = qlim
        return float(lo), float(hi)
    except (TypeError, ValueError):
        raise InputError(f"expected {name} as (low, high), two numbers, got {qlim!r}") from None


def checked_limits(lo: float, hi: float, what: str) -> tuple[float, float] | None:
    """Joint limits ``(lo, hi)`` as a chain keeps them: ``-inf`` / ``inf`` mean no limit on
    that side, both at once is ``None`` (unbounded, as ``qlim=None``); ``InputError`` naming
    ``what`` for NaN, ``lo > hi`` and a bound of ``inf`` below or ``-inf`` above (no joint
    value lies within those: they were accepted, and IK then answered inf)."""
    if math.isnan(lo) or math.isnan(hi) or not lo <= hi or lo == math.inf or hi == -math.inf:
        raise InputError(
            f"expected {what} as (low, high) with low <= high, low < inf and high > -inf "
            f"(-inf / inf: no limit on that side), got ({lo!r}, {hi!r})"
        )
    return None if (lo, hi) == (-math.inf, math.inf) else (lo, hi)


def _axis(axis: Any, name: str) -> np.ndarray:
    u = as_array(axis, (3,), f"joint {name!r} axis")
    big = float(np.max(np.abs(u))) if u.ndim == 1 else math.nan
    if u.ndim != 1 or not math.isfinite(big) or big == 0.0:
        raise InputError(f"expected joint {name!r} axis as a nonzero finite 3-vector, got {axis!r}")
    u = u / big  # scaled first: the norm of a tiny (1e-200) or huge (1e300) axis is no 0 or inf
    u = u / float(np.linalg.norm(u))
    u[np.abs(u) < _SNAP] = 0.0
    u.flags.writeable = False
    return u


@dataclass(frozen=True, eq=False)
class Joint:
    """One joint of a serial chain (immutable).

    Parameters
    ----------
    kind : {"revolute", "prismatic", "fixed"}
    axis : array_like (3,)
        Motion axis in the joint frame (normalised); default ``z``.
    pre, post : SE3 or array_like (4, 4), optional
        Constant transforms before and after the motion (default identity).
    name : str
        Joint name; ``child``: the name of the link frame after ``post``.
    qlim : (low, high), optional
        Limits of ``q`` (rad or m); ``None`` means unbounded, ``-inf`` / ``inf`` no limit on
        that side (``(-inf, inf)`` is stored as ``None``); ``low = inf`` or ``high = -inf``
        is refused.
    offset : float
        Constant added to ``q`` before the motion (``theta = q + offset``).
    """

    kind: str
    axis: Any = (0.0, 0.0, 1.0)
    pre: Any = None
    post: Any = None
    name: str = ""
    child: str = ""
    qlim: tuple[float, float] | None = None
    offset: float = 0.0
    terms: tuple[Terms, Terms] = field(init=False, repr=False)
    motion: tuple[Any, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InputError(f"expected a joint kind in {KINDS}, got {self.kind!r}")
        set_ = object.__setattr__
        set_(self, "axis", _axis(self.axis, self.name))
        set_(self, "pre", _matrix(self.pre, f"joint {self.name!r} pre"))
        set_(self, "post", _matrix(self.post, f"joint {self.name!r} post"))
        if not isinstance(self.offset, (int, float, np.number)) or not math.isfinite(self.offset):
            raise InputError(f"expected joint {self.name!r} offset finite, got {self.offset!r}")
        set_(self, "offset", float(self.offset))
        if self.qlim is not None:
            lo, hi = limit_pair(self.qlim, f"joint {self.name!r} qlim")
            set_(self, "qlim", checked_limits(lo, hi, f"joint {self.name!r} qlim"))
        set_(self, "terms", (constant_terms(self.pre), constant_terms(self.post)))
        u = [float(v) for v in self.axis]
        nz = [k for k in range(3) if u[k] != 0.0]
        # (axis terms, index of the coordinate axis or -1, its sign, the axis as floats,
        #  the two columns a coordinate rotation turns, prismatic?)
        coord = nz[0] if len(nz) == 1 else -1
        sign = 1.0 if u[nz[0]] > 0 else -1.0
        turned = ((coord + 1) % 3, (coord + 2) % 3)
        terms = tuple((k, u[k]) for k in nz)
        set_(self, "motion", (terms, coord, sign, u, turned, self.kind == "prismatic"))

    @property
    def limits(self) -> tuple[float, float]:
        """``(low, high)``, ``-inf``/``inf`` where unbounded."""
        return (-math.inf, math.inf) if self.qlim is None else self.qlim


_ROT_ID: tuple[tuple[tuple[int, float], ...], ...] = (((0, 1.0),), ((1, 1.0),), ((2, 1.0),))
_ID: Terms = (_ROT_ID, ())


def constant_terms(m: np.ndarray) -> Terms:
    """The sparse form of a constant transform ``m (4, 4)`` (see :data:`Terms`); an identity
    rotation (and transform) is the shared object ``_ROT_ID`` (``_ID``), tested by ``is``."""
    rot = tuple(tuple((k, float(m[k, j])) for k in range(3) if m[k, j] != 0.0) for j in range(3))
    trans = tuple((k, float(m[k, 3])) for k in range(3) if m[k, 3] != 0.0)
    if rot == _ROT_ID:
        return _ID if not trans else (_ROT_ID, trans)
    return rot, trans


def _combine(terms: Sequence[tuple[int, float]], cols: Sequence[Col]) -> Col:
    """``sum_k c_k cols[k]`` componentwise (``c = +-1`` without products)."""
    out: Col | None = None
    for k, c in terms:
        v = cols[k]
        t = (
            v
            if c == 1.0
            else (-v[0], -v[1], -v[2])
            if c == -1.0
            else (c * v[0], c * v[1], c * v[2])
        )
        out = t if out is None else (out[0] + t[0], out[1] + t[1], out[2] + t[2])
    return (0.0, 0.0, 0.0) if out is None else out


def apply_constant(F: Frame, terms: Terms) -> Frame:
    """``F @ M`` for a constant transform ``M`` given by :func:`constant_terms`."""
    if terms is _ID:
        return F
    rot, trans = terms
    x, y, z, p = F
    cols = (x, y, z)
    R = (
        cols
        if rot is _ROT_ID
        else (_combine(rot[0], cols), _combine(rot[1], cols), _combine(rot[2], cols))
    )
    if trans:
        d = _combine(trans, cols)
        p = (p[0] + d[0], p[1] + d[1], p[2] + d[2])
    return R[0], R[1], R[2], p


def apply_motion(F: Frame, joint: Joint, q: Any, cos: Any, sin: Any) -> tuple[Frame, Col]:
    """``F @ motion(q)`` and the joint axis in the base frame (``F``'s axes times ``axis``).

    Revolute about a coordinate axis rotates two columns; about a general axis
    ``R = c I + s [u]x + (1 - c) u u^T`` (Rodrigues); prismatic moves ``p`` along the axis.
    """
    terms, a, sign, (u0, u1, u2), (b, e), prismatic = joint.motion
    x, y, z, p = F
    cols = [x, y, z]
    w = cols[a] if a >= 0 and sign > 0 else _combine(terms, cols)
    t = q + joint.offset if joint.offset else q
    if prismatic:
        return (x, y, z, (p[0] + t * w[0], p[1] + t * w[1], p[2] + t * w[2])), w
    c, s = cos(t), sin(t)
    if a >= 0:
        s = s if sign > 0 else -s
        vb, ve = cols[b], cols[e]
        cols[b] = (c * vb[0] + s * ve[0], c * vb[1] + s * ve[1], c * vb[2] + s * ve[2])
        cols[e] = (c * ve[0] - s * vb[0], c * ve[1] - s * vb[1], c * ve[2] - s * vb[2])
        return (cols[0], cols[1], cols[2], p), w
    v = 1.0 - c
    R = (
        (c + v * u0 * u0, v * u0 * u1 - s * u2, v * u0 * u2 + s * u1),
        (v * u1 * u0 + s * u2, c + v * u1 * u1, v * u1 * u2 - s * u0),
        (v * u2 * u0 - s * u1, v * u2 * u1 + s * u0, c + v * u2 * u2),
    )
    out = [
        (
            R[0][j] * x[0] + R[1][j] * y[0] + R[2][j] * z[0],
            R[0][j] * x[1] + R[1][j] * y[1] + R[2][j] * z[1],
            R[0][j] * x[2] + R[1][j] * y[2] + R[2][j] * z[2],
        )
        for j in range(3)
    ]
    return (out[0], out[1], out[2], p), w
