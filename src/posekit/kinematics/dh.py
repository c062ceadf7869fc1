"""Standard Denavit-Hartenberg chains: links, forward kinematics, geometric Jacobian.

Convention (the lecture, "Denavit-Hartenberg-Konvention (3)")::

    T_i^{i-1} = Tl(0, 0, d_i) * R(z, theta_i) * Tl(a_i, 0, 0) * R(x, alpha_i)

written ``X_(i-1)i`` in code, with ``theta_i = q_i + offset_i``. All joints are revolute.
Frames are named as in the lecture: ``S0`` is the fixed base frame, ``Si`` is fixed to link
``i``. Angles are radians unless ``degrees=True``; lengths are metres.

Forward kinematics never multiplies generic 4x4 matrices: each link rotates the previous
frame's x and y axes by ``theta_i`` about its z axis, then its new y and z axes by the
constant ``alpha_i`` (whose cosine and sine are precomputed, and exactly 0 or +-1 for
multiples of 90 degrees, which skips the products), and moves the origin by ``d_i z + a_i x``.
A single configuration takes a plain-float path (no small-array overhead).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit._array import as_array
from posekit.errors import FrameError, InputError
from posekit.groups import SE3
from posekit.ops import so3

if TYPE_CHECKING:
    from posekit.kinematics.numeric import NumericIKResult

__all__ = ["DHLink", "DHRobot"]

_RAD = math.pi / 180.0
_SNAP = 1e-15  # |cos alpha| or |sin alpha| below this is exactly 0 (alpha a multiple of 90 deg)


@dataclass(frozen=True)
class DHLink:
    """One revolute link in standard DH form (the lecture's table row).

    Parameters
    ----------
    alpha, a, d : float
        Twist angle (rad), common-normal length (m) and offset along z (m).
    offset : float, optional, keyword-only
        Constant added to the joint variable: ``theta = q + offset``.
    qlim : (float, float), optional, keyword-only
        Joint limits ``(low, high)`` for ``q``; ``None`` means unlimited.
    degrees : bool, keyword-only
        ``alpha``, ``offset`` and ``qlim`` are given in degrees (stored in radians).

    Examples
    --------
    The lecture's Puma row 2: ``DHLink(0, 0.43, 0.15, qlim=(-225, 45), degrees=True)``.
    """

    alpha: float
    a: float
    d: float
    offset: float = field(default=0.0, kw_only=True)
    qlim: tuple[float, float] | None = field(default=None, kw_only=True)
    degrees: bool = field(default=False, kw_only=True, repr=False, compare=False)

    def __post_init__(self) -> None:
        k = math.pi / 180.0 if self.degrees else 1.0
        for name in ("alpha", "a", "d", "offset"):
            value = getattr(self, name)
            if not isinstance(value, (int, float, np.integer, np.floating)) or not math.isfinite(
                value
            ):
                raise InputError(f"expected DHLink.{name} as a finite real number, got {value!r}")
        object.__setattr__(self, "alpha", float(self.alpha) * k)
        object.__setattr__(self, "a", float(self.a))
        object.__setattr__(self, "d", float(self.d))
        object.__setattr__(self, "offset", float(self.offset) * k)
        if self.qlim is not None:
            lo, hi = (float(v) * k for v in self.qlim)
            if not lo <= hi:
                raise InputError(
                    f"expected qlim as (low, high) with low <= high, got {self.qlim!r}"
                )
            object.__setattr__(self, "qlim", (lo, hi))
        object.__setattr__(self, "degrees", False)


def _as_matrix(x: Any, name: str) -> np.ndarray | None:
    """Base or tool as one float64 (4, 4) matrix (SE3 or array); ``None`` stays ``None``."""
    if x is None:
        return None
    m = x.as_matrix() if isinstance(x, SE3) else as_array(x, (4, 4), name)
    if m.shape != (4, 4):
        raise InputError(f"expected {name} as a single transform of shape (4, 4), got {m.shape}")
    return np.array(m, dtype=np.float64)


def checked_target(X: Any, frames: tuple[str, str]) -> np.ndarray:
    """Target poses as float64 ``(..., 4, 4)``, checked as :meth:`SE3.from_matrix` checks them.

    An ``SE3`` is already valid (its labels must be ``frames`` when it has any). A raw array
    must have the bottom row ``(0, 0, 0, 1)`` and a rotation block within ``SE3.from_matrix``'s
    tolerance (``ValueError`` otherwise; small drift is projected onto the nearest rotation).
    Poses with NaN or inf entries pass unchanged (the solvers report them as ``"not_finite"``).
    A plain-float / componentwise pre-check lets exact transforms skip the full check.
    """
    if isinstance(X, SE3):
        if X.frames is not None and tuple(X.frames) != frames:
            raise FrameError(f"expected a target labelled {frames}, got {X.frames}")
        return X.as_matrix()
    m = as_array(X, (4, 4), "target poses X")
    if m.ndim == 2:
        r0, r1, r2, r3 = m.tolist()
        if r3 == [0.0, 0.0, 0.0, 1.0]:
            err, det = so3.orthonormality_error_and_det_one([r0[:3], r1[:3], r2[:3]])
            if err <= 1e-14 and det > 0:  # NaN compares False
                return m
        if not all(math.isfinite(v) for row in (r0, r1, r2, r3) for v in row):
            return m
        return SE3.from_matrix(m).as_matrix()  # raises, or projects the drift
    with np.errstate(invalid="ignore", over="ignore"):
        (a, b, c), (d, e, f), (g, h, i) = (tuple(m[..., k, j] for j in range(3)) for k in range(3))
        err = np.abs(a * a + d * d + g * g - 1.0)
        for t in (
            np.abs(b * b + e * e + h * h - 1.0),
            np.abs(c * c + f * f + i * i - 1.0),
            np.abs(a * b + d * e + g * h),
            np.abs(a * c + d * f + g * i),
            np.abs(b * c + e * f + h * i),
        ):
            np.maximum(err, t, out=err)
        det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
        exact = (err <= 1e-14) & (det > 0)
        exact &= (m[..., 3, 0] == 0.0) & (m[..., 3, 1] == 0.0) & (m[..., 3, 2] == 0.0)
        exact &= m[..., 3, 3] == 1.0
    if np.all(exact):
        return m
    finite = np.all(np.isfinite(m), axis=(-2, -1))
    if np.all(exact | ~finite):
        return m
    checked = SE3.from_matrix(np.where(finite[..., None, None], m, np.eye(4))).as_matrix()
    return np.where(finite[..., None, None], checked, m)


def _label(x: Any, index: int, default: str) -> str:
    """The frame name a labelled SE3 base (reference) or tool (body) brings, else ``default``."""
    frames = getattr(x, "frames", None)
    return str(frames[index]) if frames else default


_ROW_FORMS = (
    "expected a row (alpha, a, d), (alpha, a, d, (low, high)) or a mapping with the keys "
    "alpha, a, d and optionally offset, qlim"
)
_TABLE_HEAD = "  i  alpha [deg]     a [m]     d [m]  offset [deg]  limits [deg]"


def _link_from_row(row: Any, degrees: bool) -> DHLink:
    """One :meth:`DHRobot.from_table` row as a :class:`DHLink` (``ValueError`` if unsupported)."""
    if isinstance(row, Mapping):
        keys = set(row)
        if not {"alpha", "a", "d"} <= keys or not keys <= {"alpha", "a", "d", "offset", "qlim"}:
            raise InputError(f"{_ROW_FORMS}, got {dict(row)!r}")
        qlim = row.get("qlim")
        return DHLink(
            row["alpha"], row["a"], row["d"], offset=row.get("offset", 0.0),
            qlim=None if qlim is None else _qlim(qlim, row), degrees=degrees,
        )  # fmt: skip
    if isinstance(row, (str, bytes)) or not hasattr(row, "__len__") or len(row) not in (3, 4):
        raise InputError(f"{_ROW_FORMS}, got {row!r}")
    qlim = _qlim(row[3], row) if len(row) == 4 and row[3] is not None else None
    return DHLink(row[0], row[1], row[2], qlim=qlim, degrees=degrees)


def _qlim(value: Any, row: Any) -> tuple[float, float]:
    """A row's limits as ``(low, high)`` (``ValueError`` naming the row otherwise)."""
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise InputError(
            f"expected qlim as (low, high), got {value!r} in the row {row!r}"
        ) from None
    return lo, hi


class DHRobot:
    """A serial chain of revolute standard-DH links, with optional base and tool transforms.

    ``fk(q) = X_W0 @ X_01(q1) @ ... @ X_(n-1)n(qn) @ X_nT`` where ``base = X_W0`` and
    ``tool = X_nT`` default to the identity. Without base and tool the result is labelled
    ``("S0", "Sn")``; a labelled SE3 base/tool lends its outer frame name (else ``"world"`` /
    ``"tool"``). Instances are immutable. ``print(robot)`` shows the DH table (angles in
    degrees); ``repr`` stays one line. Joint-angle entry points take ``degrees=True``.

    Parameters
    ----------
    links : sequence of DHLink
    name : str, optional
    base, tool : SE3 or array_like (4, 4), optional
    """

    def __init__(
        self,
        links: Sequence[DHLink],
        *,
        name: str | None = None,
        base: Any = None,
        tool: Any = None,
    ) -> None:
        links = tuple(links)
        if not links or not all(isinstance(link, DHLink) for link in links):
            raise TypeError("expected links as a non-empty sequence of DHLink")
        self.links: tuple[DHLink, ...] = links
        self.name = name
        self.n = len(links)
        self.base = _as_matrix(base, "base")
        self.tool = _as_matrix(tool, "tool")
        n = self.n
        self._frames = (
            _label(base, 0, "world") if base is not None else "S0",
            _label(tool, 1, "tool") if tool is not None else f"S{n}",
        )
        alpha = np.array([link.alpha for link in links])
        ca, sa = np.cos(alpha), np.sin(alpha)
        ca[np.abs(ca) < _SNAP] = 0.0
        sa[np.abs(sa) < _SNAP] = 0.0
        self._ca, self._sa = ca.tolist(), sa.tolist()
        self._a = [link.a for link in links]
        self._d = [link.d for link in links]
        self.offset = np.array([link.offset for link in links])
        self._has_offset = bool(np.any(self.offset != 0.0))
        lim = [link.qlim if link.qlim is not None else (-np.inf, np.inf) for link in links]
        self.qlim = np.array(lim, dtype=np.float64).T  # (2, n): row 0 low, row 1 high
        self._qlim_box = np.where(np.isfinite(self.qlim), self.qlim, [[-np.pi], [np.pi]])
        for arr in (self.offset, self.qlim, self._qlim_box):
            arr.flags.writeable = False
        # plain-float copies for the single-configuration paths
        B = np.eye(4) if self.base is None else self.base
        self._base_cols = tuple(tuple(B[:3, j].tolist()) for j in range(4))
        self._tool_list = None if self.tool is None else self.tool.tolist()
        self._off = self.offset.tolist()
        self._lo, self._hi = self.qlim[0].tolist(), self.qlim[1].tolist()

    @classmethod
    def from_table(cls, rows: Sequence[Any], *, degrees: bool = False, **kwargs: Any) -> DHRobot:
        """A chain from table rows, one per link, as printed in a DH table.

        A row is a sequence ``(alpha, a, d)`` or ``(alpha, a, d, (low, high))`` (limits, or
        ``None``), or a mapping with the keys ``alpha``, ``a``, ``d`` and optionally
        ``offset`` and ``qlim`` (the :class:`DHLink` keywords). Anything else raises
        ``ValueError`` naming the accepted forms. ``degrees=True`` reads the angles (alpha,
        offset, limits) in degrees, as the lecture prints them; ``kwargs`` go to the
        constructor (``name``, ``base``, ``tool``).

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
        links = "link" if self.n == 1 else "links"
        lines = [head + f"{self.n} revolute {links}, standard DH", _TABLE_HEAD]
        for i, link in enumerate(self.links, 1):
            lim = (
                "none" if link.qlim is None else f"{link.qlim[0] * deg:g} .. {link.qlim[1] * deg:g}"
            )
            lines.append(
                f"{i:>3}  {link.alpha * deg:>11.6g}  {link.a:>8.6g}  {link.d:>8.6g}  "
                f"{link.offset * deg:>12.6g}  {lim}"
            )
        for label, m in (("base", self.base), ("tool", self.tool)):
            if m is not None:
                rows = np.array2string(m, precision=6, suppress_small=True, prefix="  ")
                lines.append(f"{label} X_{'W0' if label == 'base' else 'nT'} =\n  {rows}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"DHRobot(name={self.name!r}, n={self.n})"

    # ------------------------------------------------------------------ inputs
    def _q(self, q: Any, degrees: bool = False, name: str = "joint angles q") -> np.ndarray:
        """Joint angles as float64 radians ``(..., n)`` (raises naming the expected shape);
        ``degrees=True`` converts (a new array: the input is never modified)."""
        q = as_array(q, (self.n,), name)
        return q * _RAD if degrees else q

    def within_limits(self, q: Any, *, tol: float = 0.0, degrees: bool = False) -> np.ndarray:
        """``(...)`` bool: every joint of ``q (..., n)`` lies in ``[low - tol, high + tol]``.

        ``degrees=True``: ``q`` and ``tol`` in degrees (the limits are compared in radians).
        """
        q = self._q(q, degrees)
        if degrees:
            tol = tol * _RAD
        return np.all((q >= self.qlim[0] - tol) & (q <= self.qlim[1] + tol), axis=-1)

    # ------------------------------------------------------------------ kernels
    def _chain(self, q: np.ndarray, keep: bool = False) -> list[tuple[np.ndarray, ...]]:
        """Frames as component-first axes ``(x, y, z, p)``, each ``(3, ...)``.

        Returns ``[X_W0, X_W1, ..., X_Wn]`` if ``keep`` else ``[X_Wn]`` (tool not applied).
        """
        theta = q + self.offset if self._has_offset else q
        theta = np.moveaxis(theta, -1, 0)
        c, s = np.cos(theta), np.sin(theta)
        one = (1,) * (q.ndim - 1)
        B = np.eye(4) if self.base is None else self.base
        x, y, z, p = (np.asarray(B[:3, j].reshape((3, *one))) for j in range(4))
        out: list[tuple[np.ndarray, ...]] = [(x, y, z, p)] if keep else []
        for i in range(self.n):
            ci, si, ca, sa, a, d = c[i], s[i], self._ca[i], self._sa[i], self._a[i], self._d[i]
            if d:
                p = p + d * z
            x, y1 = ci * x + si * y, ci * y - si * x
            if sa == 0.0:
                y, z = (y1, z) if ca > 0 else (-y1, -z)
            elif ca == 0.0:
                y, z = (z, -y1) if sa > 0 else (-z, y1)
            else:
                y, z = ca * y1 + sa * z, ca * z - sa * y1
            if a:
                p = p + a * x
            if keep:
                out.append((x, y, z, p))
        return out if keep else [(x, y, z, p)]

    def _apply_tool(self, F: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
        """``X_WT = X_Wn @ tool`` on component-first axes."""
        if self.tool is None:
            return F
        x, y, z, p = F
        t = self.tool
        cols = [t[0, j] * x + t[1, j] * y + t[2, j] * z for j in range(4)]
        return cols[0], cols[1], cols[2], cols[3] + p

    @staticmethod
    def _pack(F: tuple[np.ndarray, ...]) -> np.ndarray:
        """Component-first axes -> ``(..., 4, 4)`` homogeneous matrices."""
        x, y, z, p = np.broadcast_arrays(*F)
        sh = x.shape[1:]
        m = np.zeros((*sh, 4, 4))
        m[..., :3, :] = np.moveaxis(np.stack([x, y, z, p]), (0, 1), (-1, -2))
        m[..., 3, 3] = 1.0
        return m

    def _fk_one(self, q: np.ndarray) -> np.ndarray:
        """FK of one configuration ``(n,)`` in plain floats -> ``(4, 4)`` (tool included)."""
        theta = (q + self.offset) if self._has_offset else q
        x0, x1, x2, y0, y1, y2, z0, z1, z2 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
        p0 = p1 = p2 = 0.0
        cos, sin = math.cos, math.sin
        for t, ca, sa, a, d in zip(
            theta.tolist(), self._ca, self._sa, self._a, self._d, strict=True
        ):
            c, s = cos(t), sin(t)
            p0, p1, p2 = p0 + d * z0, p1 + d * z1, p2 + d * z2
            x0, x1, x2, u0, u1, u2 = (
                c * x0 + s * y0, c * x1 + s * y1, c * x2 + s * y2,
                c * y0 - s * x0, c * y1 - s * x1, c * y2 - s * x2,
            )  # fmt: skip
            y0, y1, y2, z0, z1, z2 = (
                ca * u0 + sa * z0, ca * u1 + sa * z1, ca * u2 + sa * z2,
                ca * z0 - sa * u0, ca * z1 - sa * u1, ca * z2 - sa * u2,
            )  # fmt: skip
            p0, p1, p2 = p0 + a * x0, p1 + a * x1, p2 + a * x2
        m = np.array([[x0, y0, z0, p0], [x1, y1, z1, p1], [x2, y2, z2, p2], [0.0, 0.0, 0.0, 1.0]])
        if self.base is not None:
            m = self.base @ m
        return m if self.tool is None else m @ self.tool

    def fk_matrix(self, q: Any, *, degrees: bool = False) -> np.ndarray:
        """Tool pose as plain ``(..., 4, 4)`` matrices (the array kernel behind :meth:`fk`);
        ``degrees=True``: ``q`` in degrees."""
        q = self._q(q, degrees)
        if q.ndim == 1:
            try:
                return self._fk_one(q)
            except ValueError:  # math.cos(inf): fall through to numpy (NaN out)
                pass
        with np.errstate(invalid="ignore"):
            return self._pack(self._apply_tool(self._chain(q)[0]))

    # ------------------------------------------------------------------ public
    def fk(self, q: Any, *, degrees: bool = False) -> SE3:
        """Forward kinematics: tool pose ``X_0n`` for joint angles ``q (..., n)``.

        Returns an SE3 of batch shape ``(...)`` labelled ``("S0", "Sn")`` (see class doc
        for base/tool). ``degrees=True``: ``q`` in degrees. Source: the lecture's
        ``T_6^0 = T_1^0 T_2^1 ... T_6^5``.
        """
        return SE3._unchecked(self.fk_matrix(q, degrees=degrees), frames=self._frames)

    @property
    def frames(self) -> tuple[str, str]:
        """The labels of ``fk``'s pose: (reference, tool), e.g. ``("S0", "S6")``; the base's
        and tool's own labels when given as labelled SE3s."""
        return self._frames

    def fk_all(self, q: Any, *, degrees: bool = False) -> list[SE3]:
        """Every link frame: ``[X_01, X_02, ..., X_0n]`` for ``q (..., n)``.

        A list of ``n`` SE3 batches of shape ``(...)``, the i-th labelled ``("S0", "Si")``
        (reference ``"world"`` or the base's label when a base is set). The tool is not
        applied (it is :meth:`fk`'s last step). ``degrees=True``: ``q`` in degrees.
        """
        q = self._q(q, degrees)
        with np.errstate(invalid="ignore"):
            frames = self._chain(q, keep=True)[1:]
        ref = self._frames[0]
        return [
            SE3._unchecked(self._pack(F), frames=(ref, f"S{i + 1}")) for i, F in enumerate(frames)
        ]

    def jacobian(self, q: Any, *, degrees: bool = False) -> np.ndarray:
        """Geometric Jacobian ``(..., 6, n)`` in the base frame at the tool point.

        Rows ``0:3`` are linear velocity, ``3:6`` angular velocity (the order of
        roboticstoolbox's ``jacob0``): column ``i`` is ``[z_(i-1) x (p_T - p_(i-1)); z_(i-1)]``.
        ``degrees=True`` reads ``q`` in degrees; the Jacobian itself stays in SI units
        (m/s and rad/s per rad/s of joint rate), whatever ``degrees`` is.
        """
        q = self._q(q, degrees)
        with np.errstate(invalid="ignore"):
            J = self._jacobian_cf(self._chain(q, keep=True))[0]
        return np.moveaxis(J, (0, 1), (-2, -1))

    def _jacobian_cf(
        self, frames: list[tuple[np.ndarray, ...]]
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """Jacobian as ``(6, n, ...)`` plus the tool frame, from ``_chain(q, keep=True)``."""
        F_T = self._apply_tool(frames[-1])
        p_T = F_T[3]
        sh = np.broadcast_shapes(*(f[0].shape for f in frames[1:]))
        J = np.empty((6, self.n, *sh[1:]))
        for i in range(self.n):
            z, p = frames[i][2], frames[i][3]
            r = p_T - p
            J[0, i] = z[1] * r[2] - z[2] * r[1]
            J[1, i] = z[2] * r[0] - z[0] * r[2]
            J[2, i] = z[0] * r[1] - z[1] * r[0]
            J[3:, i] = z
        return J, F_T

    def ik_numeric(
        self,
        X: Any,
        *,
        q0: Any = None,
        tol: float = 1e-10,
        max_iter: int = 30,
        restarts: int = 50,
        rng: Any = None,
        degrees: bool = False,
    ) -> NumericIKResult:
        """Numeric inverse kinematics; see :func:`posekit.kinematics.numeric.ik_numeric`
        (the same parameters and defaults, the robot being ``self``)."""
        from posekit.kinematics.numeric import ik_numeric

        return ik_numeric(
            self, X, q0=q0, tol=tol, max_iter=max_iter, restarts=restarts, rng=rng,
            degrees=degrees,
        )  # fmt: skip
