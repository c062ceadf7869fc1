"""The result types of posekit's solvers: numeric IK, closed-form IK (all branches).

One style for every solver (GNSS's fix too): arrays of batch shape ``(...)``, numpy scalars
(``np.bool_``, ``np.int64``, ``np.float64``) and a Python ``str`` ``reason`` for a single
problem, ``reason`` ``""`` on success else a snake_case identifier.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from posekit._array import as_array
from posekit._fast import kernel
from posekit._options import flag
from posekit._record import ArrayRecord
from posekit.errors import InputError
from posekit.kinematics import _chain_limits, _nearest

__all__ = [
    "BRANCHES",
    "UR_BRANCHES",
    "ClosedFormIKResult",
    "NumericIKResult",
    "PumaIKResult",
    "URIKResult",
    "broadcast_shapes",
    "reference",
    "unbatch",
]  # fmt: skip

#: Angle tolerance (rad) of the joint-limit tests of the closed forms: the one constant of
#: every IK in posekit.kinematics (numeric IK's acceptance too), kept in ``_chain_limits``.
LIMIT_TOL = _chain_limits.LIMIT_TOL
_TWO_PI = 2.0 * math.pi
_TURN = _chain_limits.TURN_LIMIT
_TURNS = np.array([-1.0, 0.0, 1.0])
_S = np.array([0, 0, 0, 0, 1, 1, 1, 1])
_E = np.array([0, 0, 1, 1, 0, 0, 1, 1])
_W = np.array([0, 1, 0, 1, 0, 1, 0, 1])
#: Branch labels of the 8-branch closed forms in slot order ``b = 4 S + 2 E + W``.
BRANCHES: tuple[str, ...] = tuple(
    f"{'r+' if s == 0 else 'r-'} {'up' if e == 0 else 'down'} {'noflip' if w == 0 else 'flip'}"
    for s, e, w in zip(_S, _E, _W, strict=True)
)
#: The UR family's labels of the same slots (:mod:`posekit.kinematics.ur`): ``S`` the
#: shoulder equation's ``+``/``-`` root, ``E`` the sign of ``sin theta3``, ``W`` of
#: ``sin theta5`` (the wrist flip).
UR_BRANCHES: tuple[str, ...] = tuple(
    f"{'root+' if s == 0 else 'root-'} {'sin3+' if e == 0 else 'sin3-'} {'sin5+' if w == 0 else 'sin5-'}"
    for s, e, w in zip(_S, _E, _W, strict=True)
)

#: A ``(...)`` result field: an array for a batch, a numpy scalar (``str``) for one target.
BoolOut = np.ndarray | np.bool_
IntOut = np.ndarray | np.int64
FloatOut = np.ndarray | np.float64
StrOut = np.ndarray | str


@dataclass(frozen=True, eq=False)
class NumericIKResult(ArrayRecord):
    """Numeric IK outcome for targets of batch shape ``(...)``.

    Attributes
    ----------
    q : (..., n) the solution, within the joint limits (each angle the legal 2 pi
        representative nearest ``q0``, or nearest the unshifted value without ``q0``); on
        failure the best attempt, clipped into the limits (its errors are those of the
        clipped configuration); for ``"beyond_reach"`` targets ``q0`` shifted and clipped.
    success : (...) FK of ``q`` is within ``tol`` of the target in m and rad.
    iterations : (...) Newton/LM steps taken, restarts included.
    restarts : (...) random restarts used.
    pos_error : (...) m, ``|p_T - p(q)|``; rot_error : (...) rad, angle of ``R_T R(q)^T``.
    reason : (...) str: ``""`` on success, else a snake_case identifier: ``"beyond_reach"``
        (farther from the base than the chain reaches, in the masked-in position axes; not
        iterated), ``"not_converged"`` (steps and restarts used up: unreachable, or outside
        the limits), ``"not_finite"`` (NaN or inf in the target or
        q0). :meth:`Puma560.ik_numeric` refines ``"not_converged"`` with the closed form's
        reason (``"inside_shoulder_cylinder"``, ``"beyond_reach"``,
        ``"no_branch_within_limits"``) where it has one.
    tol : float used.

    For a single target (batch shape ``()``) the ``(...)`` fields are numpy scalars
    (``np.bool_``, ``np.int64``, ``np.float64``) and ``reason`` a Python ``str``; ``q`` is
    ``(n,)``. Batches hold arrays. Angles are radians, whatever ``degrees`` was.
    """

    q: np.ndarray
    success: BoolOut
    iterations: IntOut
    restarts: IntOut
    pos_error: FloatOut
    rot_error: FloatOut
    reason: StrOut
    tol: float


_REASON = "<U24"


def unbatch(x: np.ndarray) -> Any:
    """A 0-d array as its numpy scalar (a ``str`` for strings); other arrays unchanged."""
    if x.ndim:
        return x
    return str(x) if x.dtype.kind == "U" else x[()]


@dataclass(frozen=True, eq=False)
class ClosedFormIKResult(ArrayRecord):
    """All eight closed-form solutions for poses of batch shape ``(...)``.

    Attributes
    ----------
    q : (..., 8, 6) joint angles, slot ``b = 4 S + 2 E + W`` (see ``BRANCHES``); each angle
        shifted by 2 pi into its limits where possible (nearest ``q_ref`` if given). NaN where
        the pose is unreachable.
    valid : (..., 8) the slot holds an exact solution (the pose is reachable).
    within_limits : (..., 8) valid and inside the joint limits.
    reachable : (...) the wrist centre is inside the workspace.
    reason : (...) str: ``""``, ``"inside_shoulder_cylinder"``, ``"beyond_reach"``,
        ``"too_close_for_elbow"`` (UR-type arms with ``|a2| != |a3|``: the wrist too close to
        the shoulder for the folded elbow), ``"not_finite"`` or, for a reachable pose,
        ``"no_branch_within_limits"``.
    distance : (...) m, signed distance of the wrist centre outside the workspace (> 0:
        unreachable by that much; <= 0: margin to the nearer boundary; the UR family: of the
        best branch's planar elbow point outside its annulus, or of the wrist point inside
        the shoulder cylinder).
    singular_shoulder, singular_elbow : (...) bool; singular_wrist : (..., 8) bool: ``|s5| <=
        WRIST_TOL``, theta4 free on the self-motion (taken from ``q_ref`` clipped into the
        limits, else 0; theta4 + theta6 fixed, or theta4 - theta6 where cos theta5 < 0).
    cond_shoulder : (...) ``|r|`` in m; cond_elbow : (...) ``|cos theta3|`` (NaN where
        unreachable); cond_wrist : (..., 8) ``|sin theta5|`` (0 at the singularity, NaN
        where the slot is not valid; ``det J = -a2 d4 c3 r s5`` with the rows (omega, v)).
    qlim : (2, 6) joint limits used.

    Angles are radians. For a single pose (batch shape ``()``) the ``(...)`` fields are numpy
    scalars (``np.bool_``, ``np.float64``) and ``reason`` a Python ``str``; batches hold
    arrays. ``reason`` is ``""`` for a pose with an in-limits solution, else a snake_case
    identifier (the same style as :class:`NumericIKResult` and the GNSS fix).
    """

    q: np.ndarray
    valid: np.ndarray
    within_limits: np.ndarray
    reachable: BoolOut
    reason: StrOut
    distance: FloatOut
    singular_shoulder: BoolOut
    singular_elbow: BoolOut
    singular_wrist: np.ndarray
    cond_shoulder: FloatOut
    cond_elbow: FloatOut
    cond_wrist: np.ndarray
    qlim: np.ndarray

    branches = BRANCHES
    #: ``nearest`` moves wrist-singular slots along the wrist's self-motion (theta4 free,
    #: theta6 compensating: the Puma's spherical wrist); False where that is not a self-motion.
    wrist_self_motion = True
    shoulder = _S
    elbow = _E
    wrist = _W

    @classmethod
    def of(cls, **values: Any) -> ClosedFormIKResult:
        """The result from all its fields, without the frozen ``__init__``'s per-field
        ``object.__setattr__`` (a few us for one pose); the solvers' constructor."""
        if values.keys() != _CF_FIELDS:
            raise TypeError(f"expected the fields {sorted(_CF_FIELDS)}, got {sorted(values)}")
        obj = object.__new__(cls)
        obj.__dict__.update(values)
        return obj

    def nearest(self, q_ref: Any, *, degrees: bool = False) -> tuple[np.ndarray, Any]:
        """The in-limits solution closest (Euclidean, radians) to ``q_ref (..., 6)``.

        Every joint's 2 pi representatives within its limits are considered (theta6 has two
        legal ones when ``|theta6| >= 94 deg``; a joint with limits wider than 4 pi, or none,
        many: the turn nearest the reference is taken; a reference beyond +-TURN_LIMIT
        counts as that bound, as for ``wrap``). In wrist-singular slots of the Puma the solution first moves
        along the self-motion: theta4 := ``q_ref``'s theta4 clipped into its limits, theta6
        keeps theta4 + theta6 (theta4 - theta6 where cos theta5 < 0); the UR family has no
        such self-motion (``wrist_self_motion``): its slots are taken as solved (give
        ``q_ref`` to :meth:`UR.ik` to choose theta6). The batch shapes of the
        result and of ``q_ref`` broadcast. Returns ``q (..., 6)`` (NaN where none) and
        ``found (...)`` (an ``np.bool_`` for a single pose). ``degrees=True``: ``q_ref`` in
        degrees and the returned ``q`` in degrees too. A batch runs the compiled loop of
        :mod:`posekit.kinematics._nearest` where ``posekit[fast]`` is in use (the numpy kernel
        otherwise, and for one pose).
        """
        ref = reference(q_ref, degrees)
        shape = broadcast_shapes(self.valid.shape[:-1], ref.shape[:-1], "this result", "q_ref")
        q, found = _nearest_compiled(self, ref, shape) or _nearest_numpy(self, ref, shape)
        q = _chain_limits.snap_to_limits(np.array(q), self.qlim)  # a candidate's 2 pi turn
        return (np.degrees(q) if degrees else q), unbatch(np.asarray(found))


def _nearest_numpy(
    sol: ClosedFormIKResult, ref: np.ndarray, shape: tuple[int, ...]
) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`ClosedFormIKResult.nearest` in numpy (the reference): ``q (*shape, 6)`` radians,
    ``found (*shape)``; the squared distances summed joint 1 to 6 in that order."""
    q = np.broadcast_to(sol.q, (*shape, 8, 6))
    valid = np.broadcast_to(sol.valid, (*shape, 8))
    ref = np.broadcast_to(ref, (*shape, 6))
    sing = np.broadcast_to(sol.singular_wrist & sol.wrist_self_motion, (*shape, 8))
    if np.any(sing):
        lo, hi = sol.qlim[0, 3], sol.qlim[1, 3]
        t4 = np.broadcast_to(np.clip(ref[..., None, 3], lo, hi), (*shape, 8))
        sign = np.where(np.cos(q[..., 4]) >= 0.0, 1.0, -1.0)
        t6 = q[..., 5] - sign * (t4 - q[..., 3])
        t6 = t6 - _TWO_PI * np.round(t6 / _TWO_PI)
        q = q.copy()
        q[..., 3] = np.where(sing, t4, q[..., 3])
        q[..., 5] = np.where(sing, t6, q[..., 5])
    lo, hi, wide, any_wide = _limits(sol.qlim)
    lo, hi = lo[:, None], hi[:, None]
    # candidates x + 2 pi (m - 1, m, m + 1): m = 0 (x - 2 pi, x, x + 2 pi: every legal turn of
    # limits narrower than 4 pi), on a wide joint the turn nearest the reference clipped into
    # the limits where that is more than pi away (before: m = 0 always, and limits wider than
    # 4 pi, or none, lost the reference's turn)
    far = None
    if any_wide:
        turns = np.minimum(np.maximum(ref[..., None, :], lo[:, 0]), hi[:, 0]) - q  # np.clip
        far = wide & (np.abs(turns) > math.pi)  # NaN (a slot not valid): False, m = 0
    if far is not None and far.any():  # x + 2 pi m, then the window about it
        q = q + _TWO_PI * np.round(np.where(far, turns, 0.0) / _TWO_PI)
    cand = q[..., None] + _TWO_PI * _TURNS  # (..., 8, 6, 3)
    ok = (cand >= lo) & (cand <= hi)
    dist = np.where(ok, np.abs(cand - ref[..., None, :, None]), np.inf)
    j = np.argmin(dist, axis=-1)[..., None]
    best = np.take_along_axis(cand, j, axis=-1)[..., 0]
    dd = np.take_along_axis(dist, j, axis=-1)[..., 0] ** 2
    d2 = dd[..., 0]
    for k in range(1, 6):  # in joint order, as the compiled loop (no reduction's own order)
        d2 = d2 + dd[..., k]
    d2 = np.where(valid, d2, np.inf)
    b = np.argmin(d2, axis=-1)[..., None]
    found = np.isfinite(np.take_along_axis(d2, b, axis=-1)[..., 0])
    q = np.take_along_axis(best, b[..., None], axis=-2)[..., 0, :]
    return np.where(found[..., None], q, np.nan), found


def _limits(qlim: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """The limits ``nearest`` takes: ``lo, hi`` widened by ``LIMIT_TOL`` and cut to
    +-TURN_LIMIT, as the closed forms' own (``_closed_dispatch.limits``), and ``wide``, the
    joints where a legal turn may lie beyond ``x +- 2 pi`` of an angle ``x`` within the limits
    or within [-pi, pi] (limits more than 4 pi wide, or reaching beyond +-3 pi), and whether
    any is (cached per table: a single pose pays no numpy call for it). The UR's +-2 pi
    (4 pi and the tolerance) counts as narrow: its angles keep the cheap window, which misses
    only ``x + 4 pi`` for an ``x`` within the tolerance of -2 pi (and ``x - 4 pi`` at 2 pi)."""
    return _limits_of(np.ascontiguousarray(qlim, dtype=np.float64).tobytes())


@functools.lru_cache(maxsize=64)
def _limits_of(key: bytes) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    qlim = np.frombuffer(key).reshape(2, -1)
    lo = np.ascontiguousarray(np.maximum(qlim[0] - LIMIT_TOL, -_TURN))
    hi = np.ascontiguousarray(np.minimum(qlim[1] + LIMIT_TOL, _TURN))
    wide = (hi - lo > 4 * math.pi + 4 * LIMIT_TOL) | (lo < -3 * math.pi) | (hi > 3 * math.pi)
    wide = np.ascontiguousarray(wide)
    for a in (lo, hi, wide):
        a.flags.writeable = False
    return lo, hi, wide, bool(wide.any())


def _nearest_compiled(
    sol: ClosedFormIKResult, ref: np.ndarray, shape: tuple[int, ...]
) -> tuple[np.ndarray, np.ndarray] | None:
    """:func:`_nearest_numpy` through the compiled loop of :mod:`posekit.kinematics._nearest`
    for a batch (None: one pose, or the compiled extra not in use)."""
    if not shape:
        return None
    n = math.prod(shape)
    loop = kernel("closed_form", 48 * n)
    if loop is None:
        return None
    q = np.ascontiguousarray(np.broadcast_to(sol.q, (*shape, 8, 6)), dtype=np.float64)
    valid = np.ascontiguousarray(np.broadcast_to(sol.valid, (*shape, 8)), dtype=np.bool_)
    sing = np.ascontiguousarray(
        np.broadcast_to(sol.singular_wrist & sol.wrist_self_motion, (*shape, 8)), dtype=np.bool_
    )
    one = ref.ndim == 1 or math.prod(ref.shape[:-1]) == 1
    r = np.ascontiguousarray(ref.reshape(1, 6) if one else np.broadcast_to(ref, (*shape, 6)))
    lo, hi, wide, _ = _limits(sol.qlim)
    out, found = np.empty((n, 6)), np.empty(n, dtype=np.bool_)
    loop(_nearest.nearest_rows, _nearest.LEAVES)(
        q.reshape(n, 48), valid.reshape(n, 8), sing.reshape(n, 8), r.reshape(-1, 6), lo, hi, wide,
        float(sol.qlim[0, 3]), float(sol.qlim[1, 3]), out, found,
    )  # fmt: skip
    return out.reshape((*shape, 6)), found.reshape(shape)


_CF_FIELDS = {f.name for f in fields(ClosedFormIKResult)}


@dataclass(frozen=True, eq=False)
class URIKResult(ClosedFormIKResult):
    """:class:`ClosedFormIKResult` of the UR family: the same fields and slots, labelled
    :data:`UR_BRANCHES`; at a singular wrist theta6 (not theta4) is the free joint, taken
    nearest ``q_ref`` among those whose planar arm reaches."""

    branches = UR_BRANCHES
    #: theta4 and theta6 are not a self-motion of the UR wrist (moving theta4 moves the tool):
    #: ``nearest`` takes the slots as solved; ``UR.ik(X, q_ref=...)`` chooses theta6.
    wrist_self_motion = False


def reference(q_ref: Any, degrees: bool = False) -> np.ndarray:
    """``q_ref`` as float64 radians ``(..., 6)``, finite (``ValueError`` otherwise), cut to
    +-TURN_LIMIT (the 2 pi rule's box, as ``wrap``'s: the turn nearest a reference of 1e300
    is the one nearest 4096 rad; ``nearest``'s squared distance to 1e300 overflowed, and no
    slot was found)."""
    ref, degrees = as_array(q_ref, (6,), "q_ref"), flag(degrees, "degrees")
    if degrees:
        ref = ref * (math.pi / 180.0)
    if not np.all(np.abs(ref) <= _TURN):  # NaN, inf, or beyond the box: the slow branch
        if not np.all(np.isfinite(ref)):
            unit = "degrees" if degrees else "radians"
            raise InputError(f"expected a finite q_ref ({unit}), got NaN or inf entries")
        ref = np.clip(ref, -_TURN, _TURN)
    return ref


def broadcast_shapes(
    a: tuple[int, ...], b: tuple[int, ...], name_a: str, name_b: str
) -> tuple[int, ...]:
    """Broadcast two batch shapes (numpy rules) or raise ``ValueError`` naming both."""
    try:
        return tuple(np.broadcast_shapes(a, b))
    except ValueError:
        raise InputError(
            f"expected batch shapes that broadcast, got {a} for {name_a} and {b} for {name_b}"
        ) from None


#: The Puma 560's (and every 8-branch arm's) closed-form result.
PumaIKResult = ClosedFormIKResult
