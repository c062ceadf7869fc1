"""One model for every serial chain: joints, limits, base and tool; FK, Jacobians, limits.

``fk(q) = X_WB @ J_1(q_1) @ ... @ J_n(q_n) @ X_nT`` with ``J_i = pre_i @ motion_i(q_i) @ post_i``
(:class:`posekit.kinematics.joints.Joint`), ``base = X_WB`` and ``tool = X_nT`` (identity by
default). Fixed joints are folded into their neighbours' constant transforms, so ``q`` has one
entry per revolute or prismatic joint. One kernel computes every frame: a batch runs it on
arrays, one configuration on Python floats (the same code; see ``joints.py``).

:class:`Robot` holds the chain and its thin methods; the parts live beside it: ``_chain_build``
(folding fixed joints, frame labels, :func:`chain_reach`), ``_chain_limits``
(:func:`wrap_to_limits`, the random-configuration box, :data:`PRISMATIC_BOX`), ``_chain_fk``
(the FK kernel, packing, the compiled path) and ``_chain_jacobian`` (Jacobian columns,
singular values, manipulability). Their public names are re-exported here.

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

from posekit._array import as_array, generator
from posekit._options import choice, flag
from posekit.errors import InputError
from posekit.groups import SE3
from posekit.groups._base import batch_shape
from posekit.kinematics import _chain_jacobian as jac
from posekit.kinematics import joints as jt
from posekit.kinematics._chain_build import chain_reach as chain_reach
from posekit.kinematics._chain_build import fold, label
from posekit.kinematics._chain_fk import _ready as _ready
from posekit.kinematics._chain_fk import compiled_fk, forward, pack, packed_arrays
from posekit.kinematics._chain_jacobian import FRAME_CODE, JACOBIAN_FRAMES, MANIPULABILITY
from posekit.kinematics._chain_limits import PRISMATIC_BOX as PRISMATIC_BOX
from posekit.kinematics._chain_limits import sample_box, wrap_to_limits
from posekit.kinematics.joints import Frame, Joint
from posekit.kinematics.results import broadcast_shapes

if TYPE_CHECKING:
    from posekit.kinematics.results import NumericIKResult

__all__ = ["JACOBIAN_FRAMES", "MANIPULABILITY", "Robot", "wrap_to_limits"]

_RAD = math.pi / 180.0


def _finite_tol(tol: Any) -> float:
    """``tol`` of :meth:`Robot.within_limits` as a float (``InputError`` unless one finite
    real number)."""
    try:
        t = math.nan if isinstance(tol, bool | np.bool_ | str | bytes) else float(tol)
    except (TypeError, ValueError):
        t = math.nan
    if not math.isfinite(t):
        raise InputError(f"expected tol as one finite number (the unit of q), got {tol!r}")
    return t


#: What a robot is built from: once set, never re-bound (the kernels, the closed forms and
#: the caches hold copies; ``robot.tool = X`` was accepted and ignored by ``fk``).
_BUILT_FROM = frozenset(
    ("joints", "n", "base", "tool", "qlim", "revolute", "offset", "joint_names", "link_names",
     "root", "links", "convention", "a2", "a3", "d1", "d2", "d4", "d5", "d6")
)  # fmt: skip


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
        moving, tail, last = fold(tuple(joints), tool_m)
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
        for arr in (self.revolute, self.qlim, self.offset, self.base, self.tool):
            if arr is not None:  # immutable: the kernels' copies of base and tool stay in step
                arr.flags.writeable = False
        self._frames = (
            label(base, 0, "world") if base is not None else root,
            label(tool, 1, "tool") if tool is not None else last or self.link_names[-1],
        )
        #: Label of the chain's first frame (``"S0"`` for DH, the URDF's base link).
        self.root = root
        #: Mesh file names per link (from a URDF; for drawing only).
        self.meshes: dict[str, tuple[str, ...]] = {}
        #: Named configurations (``qz``, ``qr``, ...) where the robot has them.
        self.configurations: dict[str, np.ndarray] = {}

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, n={self.n})"

    def __setattr__(self, name: str, value: Any) -> None:
        if name in _BUILT_FROM and hasattr(self, name):
            raise AttributeError(
                f"cannot set {type(self).__name__}.{name}: a robot is immutable (fk, ik and "
                "the caches hold its chain); build a new one, e.g. with base=/tool= "
                "(posekit.puma560(tool=X), DHRobot(links, tool=X))"
            )
        object.__setattr__(self, name, value)

    def __delattr__(self, name: str) -> None:
        if name in _BUILT_FROM:
            raise AttributeError(
                f"cannot delete {type(self).__name__}.{name}: a robot is immutable"
            )
        object.__delattr__(self, name)

    @property
    def frames(self) -> tuple[str, str]:
        """Labels of :meth:`fk`'s pose: (reference, tool)."""
        return self._frames

    # ------------------------------------------------------------------ inputs
    def joint_array(self, q: Any, degrees: bool = False, name: str | None = None) -> np.ndarray:
        """``q`` as float64 ``(..., n)`` (``InputError`` naming the expected shape; a new
        array, never the caller's); ``degrees=True`` converts the revolute joints only."""
        if degrees is not True and degrees is not False:
            degrees = flag(degrees, "degrees")
        q = as_array(q, (self.n,), self._q_name if name is None else name)
        return np.where(self.revolute, q * _RAD, q) if degrees else q

    def within_limits(self, q: Any, *, tol: float = 0.0, degrees: bool = False) -> np.ndarray:
        """``(...)`` bool: every joint of ``q (..., n)`` lies in ``[low - tol, high + tol]``
        (NaN is outside). ``degrees=True``: revolute ``q`` and ``tol`` in degrees."""
        q = self.joint_array(q, degrees)
        tol = _finite_tol(tol)
        t = np.where(self.revolute, tol * _RAD, tol) if degrees else tol
        return np.all((q >= self.qlim[0] - t) & (q <= self.qlim[1] + t), axis=-1)

    def wrap(self, q: Any, *, ref: Any = None) -> np.ndarray:
        """Revolute angles of ``q (..., n)`` shifted by 2 pi into the limits (nearest a finite
        ``ref``); prismatic joints never. See :func:`wrap_to_limits`."""
        q = self.joint_array(q)
        r = None if ref is None else self.joint_array(ref, name="ref")
        if r is not None and not np.all(np.isfinite(r)):  # NaN would leave q unshifted
            raise InputError(f"expected a finite ref, got NaN or inf entries: {r.tolist()}")
        if r is not None and q.shape != r.shape:
            broadcast_shapes(q.shape[:-1], r.shape[:-1], "q", "ref")  # InputError naming both
        return wrap_to_limits(q, self.qlim, self.revolute, r)

    def random_q(self, rng: Any = None, size: int | tuple[int, ...] = ()) -> np.ndarray:
        """Uniform configurations ``(*size, n)`` in the limits; unbounded revolute joints in
        ``[-pi, pi]``, unbounded prismatic ones in ``[-PRISMATIC_BOX, PRISMATIC_BOX]`` (so are
        limits whose width overflows, e.g. +-1.8e308); a joint
        bounded on one side only takes that width from its bound (one turn ``[lo, lo + 2π]``
        or ``[hi − 2π, hi]`` for a revolute one: every pose it can reach, once); revolute
        limits beyond +-TURN_LIMIT (4096 rad) are cut to it where a whole turn remains."""
        shape = batch_shape(size)  # an int (numpy's too) or a tuple of ints
        if any(k < 0 for k in shape):  # numpy's "negative dimensions are not allowed"
            raise InputError(f"expected a batch shape of sizes >= 0, got {size!r}")
        gen = rng if isinstance(rng, np.random.Generator) else generator(rng)
        # = gen.uniform(lo, hi, size), bit for bit (numpy computes low + (high - low) * u), 4x
        # faster than its broadcasting of array bounds
        lo, width = self._sample_box()
        return lo + width * gen.random((*shape, self.n))

    def _sample_box(self) -> np.ndarray:
        """``(2, n)``: lower bound and width of :meth:`random_q`'s box (numeric IK's restarts
        draw from it; not to be modified)."""
        if self._box is None:  # immutable robot: the box is computed once
            self._box = sample_box(self.revolute, self.qlim)
        return self._box

    # ------------------------------------------------------------------ kernel
    def _packed(self) -> tuple[np.ndarray, ...]:
        """The chain as the compiled kernels' three arrays (computed once; see
        :func:`posekit.kinematics._chain_fk.packed_arrays`)."""
        if self._packed_arrays is None:
            self._packed_arrays = packed_arrays(
                self.joints, self.base, self.tool, self.qlim, self.revolute
            )
        return self._packed_arrays

    def _one(self, q: np.ndarray) -> list[float] | None:
        """``q (n,)`` as floats for the plain-float path, ``None`` if not all finite."""
        v: list[float] = q.tolist()
        return v if math.isfinite(sum(v)) else None  # a finite sum: every entry finite

    # ------------------------------------------------------------------ forward
    def fk_matrix(self, q: Any, *, degrees: bool = False) -> np.ndarray:
        """Tool pose ``X_WT`` as plain ``(..., 4, 4)`` matrices for ``q (..., n)``."""
        q = self.joint_array(q, degrees)
        one = self._one(q) if q.ndim == 1 else None
        fast = compiled_fk(self, q, -1, one is not None) if one or q.ndim > 1 else None
        if fast is not None:
            return np.asarray(fast[0])
        if one is not None:  # plain floats: no warnings to silence
            return pack(forward(self.joints, self._base_frame, self._tool_terms, one)[2], (), True)
        with np.errstate(invalid="ignore"):
            return pack(
                forward(self.joints, self._base_frame, self._tool_terms, q)[2], q.shape[:-1]
            )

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
            links = forward(
                self.joints, self._base_frame, self._tool_terms, q if one is None else one, True
            )[0]
            ref = self._frames[0]
            return [
                SE3._unchecked(pack(F, q.shape[:-1], one is not None), frames=(ref, name))
                for F, name in zip(links, self.link_names, strict=True)
            ]

    # ------------------------------------------------------------------ Jacobians
    def jacobian(self, q: Any, *, frame: str = "base", degrees: bool = False) -> np.ndarray:
        """Jacobian ``(..., 6, n)`` of the tool twist, rows ``(omega, v)``.

        ``frame``: ``"base"`` (pinocchio WORLD), ``"base_aligned"`` (LOCAL_WORLD_ALIGNED,
        the geometric Jacobian at the tool point) or ``"tool"`` (LOCAL); see the module
        doc. Units: rad/s and m/s per unit joint rate, whatever ``degrees`` is.
        """
        frame = choice(frame, "frame", JACOBIAN_FRAMES)
        q = self.joint_array(q, degrees)
        one = self._one(q) if q.ndim == 1 else None
        fast = (
            compiled_fk(self, q, FRAME_CODE[frame], one is not None) if one or q.ndim > 1 else None
        )
        if fast is not None:
            return np.asarray(fast[1])
        with np.errstate(invalid="ignore"):
            _, axes, T = forward(
                self.joints, self._base_frame, self._tool_terms, q if one is None else one
            )
            return jac.jacobian(self._revolute, axes, T, frame, q.shape[:-1], one is not None)

    def pose_and_jacobian(
        self, q: Any, *, frame: str = "base", degrees: bool = False
    ) -> tuple[np.ndarray, np.ndarray]:
        """Tool pose ``(..., 4, 4)`` and :meth:`jacobian` ``(..., 6, n)`` from one FK pass."""
        frame = choice(frame, "frame", JACOBIAN_FRAMES)
        q = self.joint_array(q, degrees)
        one = self._one(q.reshape(-1)) if q.size == self.n else None  # (n,) or (1, ..., n)
        fast = (
            compiled_fk(self, q, FRAME_CODE[frame], one is not None) if one or q.ndim > 1 else None
        )
        if fast is not None:
            return fast[0], fast[1]
        with np.errstate(invalid="ignore"):
            _, axes, T = forward(
                self.joints, self._base_frame, self._tool_terms, q if one is None else one
            )
            if one is not None:  # plain floats, reshaped to the batch shape of q
                X, J = pack(T, (), True), jac.jacobian(self._revolute, axes, T, frame, (), True)
                return X.reshape((*q.shape[:-1], 4, 4)), J.reshape((*q.shape[:-1], 6, self.n))
            return pack(T, q.shape[:-1]), jac.jacobian(self._revolute, axes, T, frame, q.shape[:-1])

    def manipulability(
        self, q: Any, *, method: str = "yoshikawa", part: str = "all", degrees: bool = False
    ) -> np.ndarray:
        """``(...)`` manipulability of the ``base_aligned`` Jacobian.

        ``method``: ``"yoshikawa"`` ``sqrt(det(J J^T))`` (Yoshikawa 1985), ``"condition"``
        ``s_max / s_min`` (inf where ``s_min`` is exactly 0; ~1e16 at a singularity, where
        ``s_min`` is round-off), ``"min_singular"`` ``s_min``; NaN for a non-finite ``q``.
        ``part``: ``"all"`` (6 rows, mixed units), ``"angular"`` or ``"linear"`` (3 rows).
        """
        rows = jac.manipulability_rows(method, part)
        J = self.jacobian(q, frame="base_aligned", degrees=degrees)[..., rows, :]
        return jac.manipulability(J, method)

    # ------------------------------------------------------------------ numeric IK
    def reach(self) -> float:
        """An upper bound (m) of the tool origin's distance from the chain's base origin
        (``inf`` with an unbounded prismatic joint); see :func:`chain_reach`."""
        if self._reach is None:  # immutable robot: computed once
            self._reach = chain_reach(self)
        return self._reach

    def ik_numeric(
        self, X: Any, *, q0: Any = None, q_ref: Any = None, mask: Any = None, tol: float = 1e-10,
        max_iter: int = 30, restarts: int = 50, rng: Any = None, first_index: Any = 0,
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
