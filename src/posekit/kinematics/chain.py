"""One model for every serial chain: joints, limits, base and tool; FK, Jacobians, limits.

``fk(q) = X_WB @ J_1(q_1) @ ... @ J_n(q_n) @ X_nT`` with ``J_i = pre_i @ motion_i(q_i) @ post_i``
(:class:`posekit.kinematics.joints.Joint`), ``base = X_WB`` and ``tool = X_nT`` (identity by
default). Fixed joints are folded into their neighbours' constant transforms, so ``q`` has one
entry per revolute or prismatic joint. One kernel computes every frame: a batch runs it on
arrays, one configuration on Python floats (the same code; see ``joints.py``).

Jacobians (twist order ``(omega, v)`` as ``posekit.ops.se3_lie``, rows 0:3 angular, 3:6
linear; pinocchio orders ``(v, omega)``)::

    frame="base"          spatial twist in the base frame at its origin (pinocchio WORLD):
                          revolute column (w, o x w), prismatic (0, w)
    frame="base_aligned"  velocity of the tool origin, base axes (LOCAL_WORLD_ALIGNED; the
                          classical geometric Jacobian, roboticstoolbox's jacob0 reordered):
                          revolute (w, w x (p_T - o)), prismatic (0, w)
    frame="tool"          body twist in the tool frame (LOCAL): R_T^T applied to both halves

with ``w`` the joint axis and ``o`` a point on it, in the base frame (Murray, Li & Sastry
1994, ch. 3.4; Lynch & Park 2017, ch. 5.1).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit._array import as_array
from posekit._fast import kernel
from posekit.errors import InputError
from posekit.groups import SE3
from posekit.groups._base import batch_shape
from posekit.kinematics import joints as jt
from posekit.kinematics.joints import Frame, Joint
from posekit.kinematics.results import broadcast_shapes

if TYPE_CHECKING:
    from posekit.kinematics.results import NumericIKResult

__all__ = ["JACOBIAN_FRAMES", "MANIPULABILITY", "Robot", "wrap_to_limits"]

JACOBIAN_FRAMES = ("base", "base_aligned", "tool")
_FRAME_CODE = {"base": 0, "base_aligned": 1, "tool": 2}  # the compiled kernel's frame codes
MANIPULABILITY = ("yoshikawa", "condition", "min_singular")
_RAD = math.pi / 180.0
_TWO_PI = 2.0 * math.pi
#: Half-width (m) of the box that restarts draw unbounded prismatic joints from.
PRISMATIC_BOX = 1.0


def wrap_to_limits(
    q: np.ndarray, qlim: np.ndarray, revolute: Any, ref: np.ndarray | None = None,
    tol: float = 0.0,
) -> np.ndarray:  # fmt: skip
    """Shift revolute angles by multiples of 2 pi into their limits, nearest ``ref``.

    ``q (..., n)``, ``qlim (2, n)``, ``revolute (n,)`` bool. ``ref=None`` keeps an angle that is
    already inside (else the first legal representative). Prismatic joints and revolute
    joints without any finite limit are never shifted; where no representative is legal the
    angle is returned unshifted (outside); ``tol`` widens the limits. The one 2 pi rule of
    posekit.kinematics.
    """
    lo, hi = qlim[0] - tol, qlim[1] + tol
    r = q if ref is None else ref
    with np.errstate(invalid="ignore", over="ignore"):
        c = q + _TWO_PI * np.round((r - q) / _TWO_PI)
        c = np.where(c > hi, c - _TWO_PI * np.ceil((c - hi) / _TWO_PI), c)
        c = np.where(c < lo, c + _TWO_PI * np.ceil((lo - c) / _TWO_PI), c)
        legal = (c >= lo) & (c <= hi)
    shift = revolute & (np.isfinite(lo) | np.isfinite(hi)) & legal
    return np.where(shift, c, q)


def _fold(joints: Sequence[Joint], tool: np.ndarray) -> tuple[list[Joint], np.ndarray, str]:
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


class Robot:
    """A serial chain of revolute and prismatic joints with a base and a tool (immutable).

    Parameters
    ----------
    joints : sequence of Joint
        From the base outwards; fixed joints are folded away.
    name : str, optional
    base, tool : SE3 or array_like (4, 4), optional
        ``X_WB`` and ``X_nT``. A labelled SE3 lends its outer frame name.
    root : str
        Label of the chain's first frame (``fk``'s reference when there is no base).

    Attributes
    ----------
    n : number of joint variables; ``qlim (2, n)`` (``-inf``/``inf`` unbounded);
    ``joint_names``, ``link_names`` (n,), ``revolute (n,)`` bool; ``frames`` (reference, tool).
    """

    def __init__(
        self, joints: Sequence[Joint], *, name: str | None = None, base: Any = None,
        tool: Any = None, root: str = "S0",
    ) -> None:  # fmt: skip
        self.name = name
        self.base = None if base is None else np.array(jt._matrix(base, "base"))
        tool_m = np.array(jt._matrix(tool, "tool"))
        moving, tail, last = _fold(tuple(joints), tool_m)
        if not moving:
            raise InputError("expected a chain with at least one revolute or prismatic joint")
        self.joints: tuple[Joint, ...] = tuple(moving)
        self.n = len(moving)
        self.tool = None if np.array_equal(tail, np.eye(4)) else tail
        self._tool_terms = None if self.tool is None else jt.constant_terms(self.tool)
        B = np.eye(4) if self.base is None else self.base
        self._base_frame: Frame = tuple(tuple(B[:3, j].tolist()) for j in range(4))  # type: ignore[assignment]
        self.joint_names = tuple(j.name or f"q{i + 1}" for i, j in enumerate(moving))
        self.link_names = tuple(j.child or f"S{i + 1}" for i, j in enumerate(moving))
        self.revolute = np.array([j.kind == "revolute" for j in moving])
        self._revolute = tuple(j.kind == "revolute" for j in moving)
        self.qlim = np.array([j.limits for j in moving], dtype=np.float64).T
        self.offset = np.array([j.offset for j in moving])
        self._q_name = "joint angles q" if self.revolute.all() else "joint values q"
        self._reach: float | None = None
        self._packed_arrays: tuple[np.ndarray, ...] | None = None
        self._box: np.ndarray | None = None
        for arr in (self.revolute, self.qlim, self.offset):
            arr.flags.writeable = False
        self._frames = (
            _label(base, 0, "world") if base is not None else root,
            _label(tool, 1, "tool") if tool is not None else last or self.link_names[-1],
        )
        #: Label of the chain's first frame (``"S0"`` for DH, the URDF's base link).
        self.root = root
        #: Mesh file names per link (from a URDF; for drawing only).
        self.meshes: dict[str, tuple[str, ...]] = {}
        #: Named configurations (``qz``, ``qr``, ...) where the robot has them.
        self.configurations: dict[str, np.ndarray] = {}

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, n={self.n})"

    @property
    def frames(self) -> tuple[str, str]:
        """Labels of :meth:`fk`'s pose: (reference, tool)."""
        return self._frames

    # ------------------------------------------------------------------ inputs
    def joint_array(self, q: Any, degrees: bool = False, name: str | None = None) -> np.ndarray:
        """``q`` as float64 ``(..., n)`` (``InputError`` naming the expected shape; a new
        array, never the caller's); ``degrees=True`` converts the revolute joints only."""
        q = as_array(q, (self.n,), self._q_name if name is None else name)
        return np.where(self.revolute, q * _RAD, q) if degrees else q

    def within_limits(self, q: Any, *, tol: float = 0.0, degrees: bool = False) -> np.ndarray:
        """``(...)`` bool: every joint of ``q (..., n)`` lies in ``[low - tol, high + tol]``
        (NaN is outside). ``degrees=True``: revolute ``q`` and ``tol`` in degrees."""
        q = self.joint_array(q, degrees)
        t = np.where(self.revolute, tol * _RAD, tol) if degrees else tol
        return np.all((q >= self.qlim[0] - t) & (q <= self.qlim[1] + t), axis=-1)

    def wrap(self, q: Any, *, ref: Any = None) -> np.ndarray:
        """Revolute angles of ``q (..., n)`` shifted by 2 pi into the limits (nearest ``ref``);
        prismatic joints never. See :func:`wrap_to_limits`."""
        q = self.joint_array(q)
        r = None if ref is None else self.joint_array(ref, name="ref")
        if r is not None and q.shape != r.shape:
            broadcast_shapes(q.shape[:-1], r.shape[:-1], "q", "ref")  # InputError naming both
        return wrap_to_limits(q, self.qlim, self.revolute, r)

    def random_q(self, rng: Any = None, size: int | tuple[int, ...] = ()) -> np.ndarray:
        """Uniform configurations ``(*size, n)`` in the limits; unbounded revolute joints in
        ``[-pi, pi]``, unbounded prismatic ones in ``[-PRISMATIC_BOX, PRISMATIC_BOX]``; a joint
        bounded on one side only takes that width from its bound (one turn ``[lo, lo + 2π]``
        or ``[hi − 2π, hi]`` for a revolute one: every pose it can reach, once)."""
        shape = batch_shape(size)  # an int (numpy's too) or a tuple of ints
        if any(k < 0 for k in shape):  # numpy's "negative dimensions are not allowed"
            raise InputError(f"expected a batch shape of sizes >= 0, got {size!r}")
        gen = rng if isinstance(rng, np.random.Generator) else _generator(rng)
        # = gen.uniform(lo, hi, size), bit for bit (numpy computes low + (high - low) * u), 4x
        # faster than its broadcasting of array bounds
        lo, width = self._sample_box()
        return lo + width * gen.random((*shape, self.n))

    def _sample_box(self) -> np.ndarray:
        """``(2, n)``: lower bound and width of :meth:`random_q`'s box (numeric IK's restarts
        draw from it; not to be modified)."""
        if self._box is None:  # immutable robot: the box is computed once
            box = np.where(self.revolute, math.pi, PRISMATIC_BOX)
            has_lo, has_hi = np.isfinite(self.qlim[0]), np.isfinite(self.qlim[1])
            # one bound: the default width from it (before: the default box cut at the bound,
            # zero wide, or outside the limit, where the bound lay outside that box)
            lo = np.where(has_lo, self.qlim[0], np.where(has_hi, self.qlim[1] - 2.0 * box, -box))
            hi = np.where(has_hi, self.qlim[1], np.where(has_lo, self.qlim[0] + 2.0 * box, box))
            self._box = np.array([lo, hi - lo])
        return self._box

    # ------------------------------------------------------------------ kernel
    def _kernel(
        self, q: Any, keep: bool = False
    ) -> tuple[list[Frame], list[tuple[Any, Any]], Frame]:
        """Link frames (if ``keep``), joint ``(axis, point)`` pairs and the tool frame.

        ``q``: a list of ``n`` floats or an array ``(..., n)``; components follow.
        """
        cos: Any
        sin: Any
        if isinstance(q, np.ndarray):
            qs: list[Any] = [q[..., i] for i in range(self.n)]
            cos, sin = np.cos, np.sin
        else:
            qs, cos, sin = q, math.cos, math.sin
        F = self._base_frame
        links: list[Frame] = []
        axes: list[tuple[Any, Any]] = []
        for joint, qi in zip(self.joints, qs, strict=True):
            pre, post = joint.terms
            F = jt.apply_constant(F, pre)
            o = F[3]
            F, w = jt.apply_motion(F, joint, qi, cos, sin)
            axes.append((w, o))
            F = jt.apply_constant(F, post)
            if keep:
                links.append(F)
        T = F if self._tool_terms is None else jt.apply_constant(F, self._tool_terms)
        return links, axes, T

    @staticmethod
    def _pack(F: Frame, shape: tuple[int, ...], one: bool = False) -> np.ndarray:
        """Component columns -> ``(*shape, 4, 4)`` homogeneous matrices (``one``: the
        components are plain floats, ``shape == ()``)."""
        if one:
            (x0, x1, x2), (y0, y1, y2), (z0, z1, z2), (p0, p1, p2) = F
            return np.array(
                [[x0, y0, z0, p0], [x1, y1, z1, p1], [x2, y2, z2, p2], [0.0, 0.0, 0.0, 1.0]]
            )
        m = np.zeros((*shape, 4, 4))
        for j, col in enumerate(F):
            for k in range(3):
                m[..., k, j] = col[k]
        m[..., 3, 3] = 1.0
        return m

    def _packed(self) -> tuple[np.ndarray, ...]:
        """The chain as the compiled kernels' three arrays (see :mod:`posekit._fast._chain`):
        ``mats (2 n + 2, 4, 4)`` base, ``pre_i``, ``post_i``, tool (row 3: the kind); ``jp (n, 7)``;
        ``lim (3, n)``."""
        if self._packed_arrays is None:
            tool = np.eye(4) if self.tool is None else self.tool
            mats = [np.eye(4) if self.base is None else self.base]
            jp = np.zeros((self.n, 7))
            for i, j in enumerate(self.joints):
                mats += [j.pre, j.post]
                _, coord, sign, u, _, prismatic = j.motion
                jp[i] = (*u, j.offset, float(prismatic), float(coord), sign)
            lim = np.vstack([self.qlim, self.revolute.astype(np.float64)])
            M = np.zeros((2 * self.n + 2, 4, 4))
            for k, m in enumerate([*mats, tool]):
                M[k, :3] = m[:3]
                eye = np.array_equal(m[:3, :3], np.eye(3))
                M[k, 3, 0] = (1.0 if not m[:3, 3].any() else 2.0) if eye else 0.0
            packed = (M, jp, lim)
            self._packed_arrays = tuple(np.ascontiguousarray(a) for a in packed)
        return self._packed_arrays

    def _compiled_fk(self, q: np.ndarray, frame: int, one: bool) -> Any:
        """``(X, J)`` from the compiled kernel (``J`` None for ``frame = -1``), or None where
        the numpy path serves: not loaded (a batch of at least :data:`posekit._fast.LOAD_AT`
        floats loads it), not yet run by a batch (one configuration), switched off, or a
        non-finite ``q``."""
        fast = kernel("chain_fk", 0 if one else q.size)
        if fast is None or not (one or np.isfinite(q).all()) or (one and not _ready("chain_fk")):
            return None
        X, J = fast(self._packed(), q.reshape(-1, self.n), frame)
        shape = q.shape[:-1]
        return X.reshape((*shape, 4, 4)), None if J is None else J.reshape((*shape, 6, self.n))

    def _one(self, q: np.ndarray) -> list[float] | None:
        """``q (n,)`` as floats for the plain-float path, ``None`` if not all finite."""
        v: list[float] = q.tolist()
        return v if math.isfinite(sum(v)) else None  # a finite sum: every entry finite

    # ------------------------------------------------------------------ forward
    def fk_matrix(self, q: Any, *, degrees: bool = False) -> np.ndarray:
        """Tool pose ``X_WT`` as plain ``(..., 4, 4)`` matrices for ``q (..., n)``."""
        q = self.joint_array(q, degrees)
        one = self._one(q) if q.ndim == 1 else None
        fast = self._compiled_fk(q, -1, one is not None) if one or q.ndim > 1 else None
        if fast is not None:
            return np.asarray(fast[0])
        if one is not None:  # plain floats: no warnings to silence
            return self._pack(self._kernel(one)[2], (), True)
        with np.errstate(invalid="ignore"):
            return self._pack(self._kernel(q)[2], q.shape[:-1])

    def fk(self, q: Any, *, degrees: bool = False) -> SE3:
        """Forward kinematics: the tool pose, an SE3 of batch shape ``(...)`` labelled
        :attr:`frames`. ``degrees=True``: revolute joints of ``q`` in degrees."""
        return SE3._unchecked(self.fk_matrix(q, degrees=degrees), frames=self._frames)

    def fk_all(self, q: Any, *, degrees: bool = False) -> list[SE3]:
        """Every link frame ``[X_W1, ..., X_Wn]`` (tool not applied), the i-th labelled
        ``(reference, link_names[i])``; each an SE3 of batch shape ``(...)``."""
        q = self.joint_array(q, degrees)
        one = self._one(q) if q.ndim == 1 else None
        with np.errstate(invalid="ignore"):
            links = self._kernel(q if one is None else one, keep=True)[0]
            ref = self._frames[0]
            return [
                SE3._unchecked(self._pack(F, q.shape[:-1], one is not None), frames=(ref, name))
                for F, name in zip(links, self.link_names, strict=True)
            ]

    # ------------------------------------------------------------------ Jacobians
    def jacobian(self, q: Any, *, frame: str = "base", degrees: bool = False) -> np.ndarray:
        """Jacobian ``(..., 6, n)`` of the tool twist, rows ``(omega, v)``.

        ``frame``: ``"base"`` (pinocchio WORLD), ``"base_aligned"`` (LOCAL_WORLD_ALIGNED,
        the geometric Jacobian at the tool point) or ``"tool"`` (LOCAL); see the module
        doc. Units: rad/s and m/s per unit joint rate, whatever ``degrees`` is.
        """
        if frame not in JACOBIAN_FRAMES:
            raise InputError(f"expected frame in {JACOBIAN_FRAMES}, got {frame!r}")
        q = self.joint_array(q, degrees)
        one = self._one(q) if q.ndim == 1 else None
        fast = (
            self._compiled_fk(q, _FRAME_CODE[frame], one is not None) if one or q.ndim > 1 else None
        )
        if fast is not None:
            return np.asarray(fast[1])
        with np.errstate(invalid="ignore"):
            _, axes, T = self._kernel(q if one is None else one)
            return self._jacobian(axes, T, frame, q.shape[:-1], one is not None)

    def _columns(self, axes: list[tuple[Any, Any]], T: Frame, frame: str) -> list[tuple[Any, ...]]:
        """The Jacobian's ``n`` columns ``(omega, v)`` as 6-tuples of components."""
        cols: list[tuple[Any, ...]] = []
        pT = T[3]
        for rev, ((w0, w1, w2), o) in zip(self._revolute, axes, strict=True):
            if not rev:
                cols.append((0.0, 0.0, 0.0, w0, w1, w2))
                continue
            r = o if frame == "base" else (pT[0] - o[0], pT[1] - o[1], pT[2] - o[2])
            a, b = (r, (w0, w1, w2)) if frame == "base" else ((w0, w1, w2), r)
            v = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
            cols.append((w0, w1, w2, *v))
        return cols

    def _jacobian(
        self, axes: list[tuple[Any, Any]], T: Frame, frame: str, shape: tuple[int, ...],
        one: bool = False,
    ) -> np.ndarray:  # fmt: skip
        cols = self._columns(axes, T, frame)
        if one:  # plain floats: one array from nested lists
            J = np.array(cols).T
        else:
            J = np.zeros((*shape, 6, self.n))
            for i, col in enumerate(cols):
                for k in range(6):
                    J[..., k, i] = col[k]
        if frame == "tool":
            R = self._pack(T, shape, one)[..., :3, :3]
            Rt = np.swapaxes(R, -1, -2)
            J = np.concatenate([Rt @ J[..., :3, :], Rt @ J[..., 3:, :]], axis=-2)
        return J

    def pose_and_jacobian(
        self, q: Any, *, frame: str = "base", degrees: bool = False
    ) -> tuple[np.ndarray, np.ndarray]:
        """Tool pose ``(..., 4, 4)`` and :meth:`jacobian` ``(..., 6, n)`` from one FK pass."""
        if frame not in JACOBIAN_FRAMES:
            raise InputError(f"expected frame in {JACOBIAN_FRAMES}, got {frame!r}")
        q = self.joint_array(q, degrees)
        one = self._one(q.reshape(-1)) if q.size == self.n else None  # (n,) or (1, ..., n)
        fast = (
            self._compiled_fk(q, _FRAME_CODE[frame], one is not None) if one or q.ndim > 1 else None
        )
        if fast is not None:
            return fast[0], fast[1]
        with np.errstate(invalid="ignore"):
            _, axes, T = self._kernel(q if one is None else one)
            if one is not None:  # plain floats, reshaped to the batch shape of q
                X, J = self._pack(T, (), True), self._jacobian(axes, T, frame, (), True)
                return X.reshape((*q.shape[:-1], 4, 4)), J.reshape((*q.shape[:-1], 6, self.n))
            return self._pack(T, q.shape[:-1]), self._jacobian(axes, T, frame, q.shape[:-1])

    def manipulability(
        self, q: Any, *, method: str = "yoshikawa", part: str = "all", degrees: bool = False
    ) -> np.ndarray:
        """``(...)`` manipulability of the ``base_aligned`` Jacobian.

        ``method``: ``"yoshikawa"`` ``sqrt(det(J J^T))`` (Yoshikawa 1985), ``"condition"``
        ``s_max / s_min`` (inf where ``s_min`` is exactly 0; ~1e16 at a singularity, where
        ``s_min`` is round-off), ``"min_singular"`` ``s_min``. ``part``:
        ``"all"`` (6 rows, mixed units), ``"angular"`` or ``"linear"`` (3 rows).
        """
        if method not in MANIPULABILITY:
            raise InputError(f"expected method in {MANIPULABILITY}, got {method!r}")
        rows = {"all": slice(0, 6), "angular": slice(0, 3), "linear": slice(3, 6)}
        if part not in rows:
            raise InputError(f"expected part in {tuple(rows)}, got {part!r}")
        J = self.jacobian(q, frame="base_aligned", degrees=degrees)[..., rows[part], :]
        with np.errstate(invalid="ignore", divide="ignore"):
            s = _singular_values(J)
            if method == "yoshikawa":  # sqrt(det(J J^T)) = prod(s); 0 with more rows than joints
                full = J.shape[-2] <= J.shape[-1]
                return np.asarray(np.prod(s, axis=-1) if full else 0.0 * s[..., 0])
            if method == "min_singular":
                return np.asarray(s[..., -1])
            return np.asarray(np.where(s[..., -1] > 0, s[..., 0] / s[..., -1], np.inf))

    # ------------------------------------------------------------------ numeric IK
    def reach(self) -> float:
        """An upper bound (m) of the tool origin's distance from the chain's base origin
        (``inf`` with an unbounded prismatic joint); see :func:`chain_reach`."""
        if self._reach is None:  # immutable robot: computed once
            self._reach = chain_reach(self)
        return self._reach

    def ik_numeric(
        self, X: Any, *, q0: Any = None, q_ref: Any = None, mask: Any = None, tol: float = 1e-10,
        max_iter: int = 30, restarts: int = 50, rng: Any = None, first_index: int = 0,
        degrees: bool = False,
    ) -> NumericIKResult:  # fmt: skip
        """Numeric inverse kinematics; see :func:`posekit.kinematics.numeric.ik_numeric`
        (the same parameters and defaults, the robot being ``self``)."""
        from posekit.kinematics.numeric import ik_numeric

        return ik_numeric(
            self, X, q0=q0, q_ref=q_ref, mask=mask, tol=tol, max_iter=max_iter, restarts=restarts, rng=rng,
            first_index=first_index, degrees=degrees,
        )  # fmt: skip

    def ik_path(self, X: Any, q_start: Any = None, **kwargs: Any) -> Any:
        """IK along a path of poses ``X (T, 4, 4)``: the continuous branch of a closed form
        (``self.ik`` with all branches: the Puma, the UR family), else numeric IK warm-started
        sample by sample; see :func:`posekit.kinematics.path.ik_path`."""
        from posekit.kinematics.path import ik_path

        return ik_path(self, X, q_start, **kwargs)

    @classmethod
    def from_urdf(cls, source: Any, *, base: str | None = None, tip: str | None = None) -> Robot:
        """The chain from ``base`` to ``tip`` of a URDF (path or XML text); see
        :func:`posekit.kinematics.urdf.robot_from_urdf`."""
        from posekit.kinematics.urdf import robot_from_urdf

        return robot_from_urdf(source, base=base, tip=tip)


def _generator(rng: Any) -> np.random.Generator:
    """``np.random.default_rng(rng)``, its refusals (a seed -1, "x", True) as InputError."""
    try:
        if isinstance(rng, bool):
            raise TypeError
        return np.random.default_rng(rng)
    except (TypeError, ValueError):
        raise InputError(
            f"expected rng as None, a seed >= 0 or a numpy Generator, got {rng!r}"
        ) from None


def _ready(name: str) -> bool:
    """The compiled kernel ``name`` has already run in this process (a batch compiled or
    loaded it): only then does one element use it (see :func:`posekit._fast._chain.ready`)."""
    ready = kernel("chain_ready", 0)
    return ready is not None and bool(ready(name))


def _singular_values(J: np.ndarray) -> np.ndarray:
    """Singular values ``(..., min(6, n))`` descending; NaN rows give NaN (no LAPACK error)."""
    finite = np.all(np.isfinite(J), axis=(-2, -1))
    s = np.linalg.svd(np.where(finite[..., None, None], J, 0.0), compute_uv=False)
    return np.where(finite[..., None], s, np.nan)


def _label(x: Any, index: int, default: str) -> str:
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
