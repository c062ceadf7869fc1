"""The lecture's Puma 560 and its closed-form inverse kinematics (all eight branches).

DH table (lecture, "DH-Parameter für Puma 560"; standard DH, lengths in metres)::

    i  alpha   a     d     limits (deg)
    1  -90     0     0     -160 .. 160
    2    0     0.43  0.15  -225 .. 45
    3   90     0     0      -45 .. 225
    4  -90     0     0.43  -110 .. 170
    5   90     0     0     -100 .. 100
    6    0     0     0.06  -266 .. 266

This is NOT Corke's ``roboticstoolbox.models.DH.Puma560`` (alpha_1 = +90 deg, a3 = 0.0203,
d3 = 0.15005, other lengths): its poses, branch letters and limits differ.

Closed form (derivation: ``shared/reference/puma560-ik.md``; Paul's decoupling for a
spherical wrist): wrist centre ``p_w = p - d6 a``; ``theta1 = atan2(p_wy, p_wx) -
atan2(d2, r)`` with ``r = +-sqrt(rho^2 - d2^2)``; ``sin theta3 = K = (|p_w|^2 - d2^2 - a2^2 -
d4^2) / (2 a2 d4)``; ``theta2 = atan2(v r - u Z, u r + v Z)`` with ``u = a2 + d4 K``,
``v = d4 cos theta3``; the wrist from ``M = R_03^T R`` in Paul's sequential form (theta5 and
theta6 follow whatever theta4 was chosen). theta4 = atan2(M23, M13) reproduces the pose
exactly for every ``s5 = |(M13, M23)| > 0``, however small; only where ``s5 <= WRIST_TOL``
(round-off level) is theta4 free and taken from ``q_ref`` (else 0), dropping at most
``s5`` of the pose (the part of (M13, M23) orthogonal to the chosen theta4).

Branch order ``b = 4 S + 2 E + W`` (0/1 indices):
``S = 0``: ``r > 0`` (wrist centre on +x1); ``E = 0``: elbow up (above the shoulder-wrist
line, ``sign(r) cos theta3 < 0``); ``W = 0``: ``theta5 >= 0`` (no flip).
Lee's ARM indicator, if this is Lee's table, is ``-sign(r)``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from posekit._array import as_array
from posekit.errors import InputError
from posekit.kinematics._puma_one import arm_and_wrist_one
from posekit.kinematics.dh import DHLink, DHRobot, checked_target
from posekit.kinematics.numeric import BoolOut, FloatOut, NumericIKResult, StrOut, unbatch

__all__ = ["BRANCHES", "Puma560", "PumaIKResult", "puma560"]

#: Squared-distance tolerance (m^2) of the reachability tests; inside it the wrist centre is
#: snapped onto the boundary (shoulder cylinder, outer sphere) and flagged singular.
REACH_TOL2 = 1e-13
#: |sin theta5| at or below which the wrist counts as singular: theta4 is free (taken from the
#: reference, else 0) and moving it costs at most this much of the pose. Round-off level: above
#: it theta4 = atan2(M23, M13) is the only exact choice (with its flip partner), however small
#: s5 is. Exactly singular poses (theta5 = 0) come out of the arm solution with s5 below this
#: 99.9 % of the time (measured; the rest lie near the elbow or shoulder singularity, where
#: the arm's round-off reaches the wrist) and are still reproduced exactly either way.
WRIST_TOL = 1e-13
#: Angle tolerance (rad) of the joint-limit tests in the IK.
LIMIT_TOL = 1e-12

_S = np.array([0, 0, 0, 0, 1, 1, 1, 1])
_E = np.array([0, 0, 1, 1, 0, 0, 1, 1])
_W = np.array([0, 1, 0, 1, 0, 1, 0, 1])
#: Branch labels in slot order ``b = 4 S + 2 E + W``.
BRANCHES: tuple[str, ...] = tuple(
    f"{'r+' if s == 0 else 'r-'} {'up' if e == 0 else 'down'} {'noflip' if w == 0 else 'flip'}"
    for s, e, w in zip(_S, _E, _W, strict=True)
)
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class PumaIKResult:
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
        ``"not_finite"`` or, for a reachable pose, ``"no_branch_within_limits"``.
    distance : (...) m, signed distance of the wrist centre outside the workspace (> 0:
        unreachable by that much; <= 0: margin to the nearer boundary).
    singular_shoulder, singular_elbow : (...) bool; singular_wrist : (..., 8) bool: ``|s5| <=
        WRIST_TOL``, theta4 free on the self-motion (taken from ``q_ref`` clipped into the
        limits, else 0; theta4 + theta6 fixed, or theta4 - theta6 where cos theta5 < 0).
    cond_shoulder : (...) ``|r|`` in m; cond_elbow : (...) ``|cos theta3|``;
    cond_wrist : (..., 8) ``|sin theta5|`` (0 at the singularity; ``det J = a2 d4 c3 r s5``).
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
    shoulder = _S
    elbow = _E
    wrist = _W

    def nearest(self, q_ref: Any, *, degrees: bool = False) -> tuple[np.ndarray, Any]:
        """The in-limits solution closest (Euclidean, radians) to ``q_ref (..., 6)``.

        Every joint's 2 pi representatives are considered (theta6 has two legal ones when
        ``|theta6| >= 94 deg``). In wrist-singular slots the solution first moves along the
        self-motion: theta4 := ``q_ref``'s theta4 clipped into its limits, theta6 keeps
        theta4 + theta6 (theta4 - theta6 where cos theta5 < 0). The batch shapes of the
        result and of ``q_ref`` broadcast. Returns ``q (..., 6)`` (NaN where none) and
        ``found (...)`` (an ``np.bool_`` for a single pose). ``degrees=True``: ``q_ref`` in
        degrees and the returned ``q`` in degrees too.
        """
        ref = _reference(q_ref, degrees)
        shape = _broadcast(self.valid.shape[:-1], ref.shape[:-1], "this result", "q_ref")
        q = np.broadcast_to(self.q, (*shape, 8, 6))
        valid = np.broadcast_to(self.valid, (*shape, 8))
        ref = np.broadcast_to(ref, (*shape, 6))
        sing = np.broadcast_to(self.singular_wrist, (*shape, 8))
        if np.any(sing):
            lo, hi = self.qlim[0, 3], self.qlim[1, 3]
            t4 = np.broadcast_to(np.clip(ref[..., None, 3], lo, hi), (*shape, 8))
            sign = np.where(np.cos(q[..., 4]) >= 0.0, 1.0, -1.0)
            t6 = q[..., 5] - sign * (t4 - q[..., 3])
            t6 = t6 - _TWO_PI * np.round(t6 / _TWO_PI)
            q = q.copy()
            q[..., 3] = np.where(sing, t4, q[..., 3])
            q[..., 5] = np.where(sing, t6, q[..., 5])
        cand = q[..., None] + _TWO_PI * np.array([-1.0, 0.0, 1.0])  # (..., 8, 6, 3)
        lo, hi = self.qlim[0][:, None] - LIMIT_TOL, self.qlim[1][:, None] + LIMIT_TOL
        ok = (cand >= lo) & (cand <= hi)
        dist = np.where(ok, np.abs(cand - ref[..., None, :, None]), np.inf)
        j = np.argmin(dist, axis=-1)[..., None]
        best = np.take_along_axis(cand, j, axis=-1)[..., 0]
        d2 = np.sum(np.take_along_axis(dist, j, axis=-1)[..., 0] ** 2, axis=-1)
        d2 = np.where(valid, d2, np.inf)
        b = np.argmin(d2, axis=-1)[..., None]
        found = np.isfinite(np.take_along_axis(d2, b, axis=-1)[..., 0])
        q = np.take_along_axis(best, b[..., None], axis=-2)[..., 0, :]
        q = np.where(found[..., None], q, np.nan)
        return (np.degrees(q) if degrees else q), unbatch(np.asarray(found))


def _reference(q_ref: Any, degrees: bool = False) -> np.ndarray:
    """``q_ref`` as float64 radians ``(..., 6)``, finite (``ValueError`` otherwise)."""
    ref = as_array(q_ref, (6,), "q_ref")
    if not np.all(np.isfinite(ref)):
        unit = "degrees" if degrees else "radians"
        raise InputError(f"expected a finite q_ref ({unit}), got NaN or inf entries")
    return ref * (math.pi / 180.0) if degrees else ref


def _broadcast(a: tuple[int, ...], b: tuple[int, ...], name_a: str, name_b: str) -> tuple[int, ...]:
    """Broadcast two batch shapes (numpy rules) or raise ``ValueError`` naming both."""
    try:
        return tuple(np.broadcast_shapes(a, b))
    except ValueError:
        raise InputError(
            f"expected batch shapes that broadcast, got {a} for {name_a} and {b} for {name_b}"
        ) from None


def _wrap(q: np.ndarray, lo: np.ndarray, hi: np.ndarray, ref: np.ndarray | None) -> np.ndarray:
    """Shift each angle by a multiple of 2 pi into ``[lo, hi]``, the one nearest ``ref``.

    ``ref=None`` prefers the principal value; principal value when none lies in the limits.
    Each joint has at most two representatives in a range narrower than 4 pi.
    """
    w = q - _TWO_PI * np.round(q / _TWO_PI)
    ref = w if ref is None else ref
    first = w + _TWO_PI * np.ceil((lo - LIMIT_TOL - w) / _TWO_PI)  # smallest rep >= lo
    second = first + _TWO_PI
    ok1, ok2 = first <= hi + LIMIT_TOL, second <= hi + LIMIT_TOL
    use2 = ok2 & (np.abs(second - ref) < np.abs(first - ref))
    return np.where(use2, second, np.where(ok1, first, w))


class Puma560(DHRobot):
    """The lecture's Puma 560 (a :class:`DHRobot`) with closed-form :meth:`ik`.

    Named configurations: ``qz`` (zero) and ``qd`` (the drawn pose, theta = (0, 0, 90, 0,
    0, 0) deg, which is elbow- and wrist-singular); both in ``configurations``.
    """

    a2, d2, d4, d6 = 0.43, 0.15, 0.43, 0.06

    def __init__(self, *, base: Any = None, tool: Any = None) -> None:
        rows = [(-90, 0, 0, (-160, 160)), (0, self.a2, self.d2, (-225, 45)),
                (90, 0, 0, (-45, 225)), (-90, 0, self.d4, (-110, 170)),
                (90, 0, 0, (-100, 100)), (0, 0, self.d6, (-266, 266))]  # fmt: skip
        links = [DHLink(al, a, d, qlim=lim, degrees=True) for al, a, d, lim in rows]
        super().__init__(links, name="Puma 560 (lecture)", base=base, tool=tool)
        self.qz = np.zeros(6)
        self.qd = np.radians([0.0, 0.0, 90.0, 0.0, 0.0, 0.0])
        self.configurations = {"qz": self.qz, "qd": self.qd}
        self._lo_tol, self._hi_tol = self.qlim[0] - LIMIT_TOL, self.qlim[1] + LIMIT_TOL

    def _target(self, X: Any) -> np.ndarray:
        """Target as ``X_06 (..., 4, 4)``: checked (as ``SE3.from_matrix``), labels checked,
        base and tool removed."""
        m = checked_target(X, self._frames)
        if self.base is not None:
            m = np.linalg.inv(self.base) @ m
        if self.tool is not None:
            m = m @ np.linalg.inv(self.tool)
        return m

    def ik(self, X: Any, *, q_ref: Any = None, degrees: bool = False) -> PumaIKResult:
        """Closed-form inverse kinematics, all eight branches, batched over poses.

        Parameters
        ----------
        X : SE3 or array_like (..., 4, 4)
            Target tool poses. A raw array is checked as ``SE3.from_matrix`` checks it:
            bottom row (0, 0, 0, 1) and a rotation block within its tolerance, else
            ``ValueError``; small drift is projected onto the nearest rotation.
        q_ref : array_like (..., 6), optional
            Finite reference configuration(s), batch shape broadcast against the poses':
            theta4 at the wrist singularity (clipped into its limits; else 0) and the 2 pi
            representative of every angle (else the principal value, when in limits).
        degrees : bool, keyword-only
            ``q_ref`` in degrees. The result stays in radians (``nearest(..., degrees=True)``
            returns degrees).

        Returns
        -------
        PumaIKResult
            ``q (..., 8, 6)`` in branch order ``b = 4 S + 2 E + W`` plus masks and flags;
            numpy scalars for the ``(...)`` fields of a single pose.
        """
        T = self._target(X)
        ref = None
        if q_ref is not None:
            ref = _reference(q_ref, degrees)
            if T.ndim == 2 and ref.ndim == 1:  # one pose, one reference: no broadcasting
                ref = ref.copy()
                ref[3] = min(max(float(ref[3]), self._lo[3]), self._hi[3])
            else:
                shape = _broadcast(T.shape[:-2], ref.shape[:-1], "target poses X", "q_ref")
                T = np.broadcast_to(T, (*shape, 4, 4))
                ref = np.array(np.broadcast_to(ref, (*shape, 6)))
                ref[..., 3] = np.clip(ref[..., 3], self.qlim[0, 3], self.qlim[1, 3])
        if T.ndim == 2 and np.isfinite(T).all():
            return self._ik_one(T, ref)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            arm = self._arm(T)
            wrist, s5 = self._wrist(T, arm, ref)
            reachable = arm["reachable"]
            q, within = self._assemble([arm["th1"], arm["th2"], arm["th3"], *wrist], reachable, ref)
        valid = np.broadcast_to(reachable[..., None], within.shape)
        reason = np.full(reachable.shape, "", dtype="<U24")
        reason[reachable & ~np.any(within, axis=-1)] = "no_branch_within_limits"
        reason[arm["inside"]] = "inside_shoulder_cylinder"
        reason[arm["beyond"]] = "beyond_reach"  # beyond the sphere wins (as the numeric solver)
        reason[~arm["finite"]] = "not_finite"
        u = unbatch
        return PumaIKResult(
            q=q, valid=valid, within_limits=within, reachable=u(reachable), reason=u(reason),
            distance=u(arm["distance"]), singular_shoulder=u(arm["snap_r"] & reachable),
            singular_elbow=u(arm["snap_k"] & reachable),
            singular_wrist=(s5 <= WRIST_TOL) & valid,
            cond_shoulder=u(arm["cond_r"]), cond_elbow=u(arm["cond_k"]), cond_wrist=s5,
            qlim=self.qlim,
        )  # fmt: skip

    def _ik_one(self, T: np.ndarray, ref: np.ndarray | None) -> PumaIKResult:
        """:meth:`ik` for one pose through the plain-float kernel (same results)."""
        th4_ref = 0.0 if ref is None else float(ref[3])
        info, sols, s5s = arm_and_wrist_one(T.tolist(), self, REACH_TOL2, WRIST_TOL, th4_ref)
        ok = info["reachable"]
        q = _wrap(np.array(sols), self.qlim[0], self.qlim[1], ref)
        in_box = (q >= self._lo_tol) & (q <= self._hi_tol)  # within_limits, no input handling
        within = np.all(in_box, axis=-1) & ok
        s5 = np.array(s5s)
        reason = "" if ok and within.any() else "no_branch_within_limits" if ok else (
            "not_finite" if not info["finite"] else
            "beyond_reach" if info["beyond"] else "inside_shoulder_cylinder"
        )  # fmt: skip
        return PumaIKResult(
            q=q, valid=np.full(8, ok), within_limits=within, reachable=np.bool_(ok),
            reason=reason, distance=np.float64(info["distance"]),
            singular_shoulder=np.bool_(info["snap_r"] and ok),
            singular_elbow=np.bool_(info["snap_k"] and ok),
            singular_wrist=(s5 <= WRIST_TOL) & ok, cond_shoulder=np.float64(info["cond_r"]),
            cond_elbow=np.float64(info["c3_abs"] if info["finite"] else np.nan), cond_wrist=s5,
            qlim=self.qlim,
        )  # fmt: skip

    def _assemble(
        self, angles: list[np.ndarray], reachable: np.ndarray, ref: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Wrap each joint into its limits and pack ``q (..., 8, 6)`` and ``within (..., 8)``.

        ``angles``: theta1..3 of shape ``(..., 4)`` (arm branch), theta4..6 ``(..., 4, 2)``.
        Works joint by joint so no ``(..., 8, 6)`` temporaries are made (large batches).
        """
        shape = angles[3].shape
        q = np.empty((*shape, 6))
        within = np.broadcast_to(reachable[..., None, None], shape)
        for j, t in enumerate(angles):
            t = t[..., None] if j < 3 else t
            lo, hi = self.qlim[0, j], self.qlim[1, j]
            t = _wrap(t, lo, hi, None if ref is None else ref[..., None, None, j])
            within = within & (t >= lo - LIMIT_TOL) & (t <= hi + LIMIT_TOL)
            q[..., j] = t
        q[~reachable] = np.nan
        return q.reshape((*shape[:-2], 8, 6)), within.reshape((*shape[:-2], 8))

    def _arm(self, T: np.ndarray) -> dict[str, np.ndarray]:
        """Wrist centre, reachability and theta1..3 for the four arm branches ``(..., 4)``."""
        a2, d2, d4, d6 = self.a2, self.d2, self.d4, self.d6
        finite = np.all(np.isfinite(T), axis=(-2, -1))
        pw = T[..., :3, 3] - d6 * T[..., :3, 2]
        px, py, pz = pw[..., 0], pw[..., 1], pw[..., 2]
        rho2 = px * px + py * py
        h2 = rho2 - d2 * d2  # r^2
        w2 = rho2 + pz * pz
        reach2 = d2 * d2 + (a2 + d4) ** 2
        inside = finite & (h2 < -REACH_TOL2)
        beyond = finite & (w2 - reach2 > REACH_TOL2)
        reachable = finite & ~inside & ~beyond
        snap_r = np.abs(h2) <= REACH_TOL2
        snap_k = np.abs(w2 - reach2) <= REACH_TOL2
        r_abs = np.where(snap_r | ~reachable, 0.0, np.sqrt(np.maximum(h2, 0.0)))
        K = np.clip((w2 - d2 * d2 - a2 * a2 - d4 * d4) / (2.0 * a2 * d4), -1.0, 1.0)
        K = np.where(snap_k, 1.0, K)
        c3_abs = np.sqrt((1.0 - K) * (1.0 + K))
        rho = np.hypot(px, py)
        distance = np.maximum(abs(d2) - rho, np.hypot(rho, pz) - math.sqrt(reach2))
        S = np.array([1.0, 1.0, -1.0, -1.0])
        up = np.array([True, False, True, False])
        r = S * r_abs[..., None]
        c3 = np.where(up, -S, S) * c3_abs[..., None]
        th1 = np.arctan2(py, px)[..., None] - np.arctan2(d2, r)
        th3 = np.arctan2(K[..., None], c3)
        u, v, Z = a2 + d4 * K[..., None], d4 * c3, pz[..., None]
        th2 = np.arctan2(v * r - u * Z, u * r + v * Z)
        return dict(
            th1=th1, th2=th2, th3=th3, finite=finite, inside=inside, beyond=beyond,
            reachable=reachable, snap_r=snap_r, snap_k=snap_k, distance=distance,
            cond_r=np.sqrt(np.maximum(h2, 0.0)), cond_k=c3_abs,
        )  # fmt: skip

    def _wrist(
        self, T: np.ndarray, arm: dict[str, np.ndarray], ref: np.ndarray | None
    ) -> tuple[list[np.ndarray], np.ndarray]:
        """theta4..6 (Paul's sequential form), each ``(..., 4, 2)``, and ``|s5| (..., 8)``."""
        th1, th2, th3 = arm["th1"], arm["th2"], arm["th3"]
        c1, s1 = np.cos(th1), np.sin(th1)
        c23, s23 = np.cos(th2 + th3), np.sin(th2 + th3)
        cols = [[T[..., k, j, None] for k in range(3)] for j in range(3)]  # n, o, a: (..., 1)
        x3 = (c1 * c23, s1 * c23, -s23)
        z3 = (c1 * s23, s1 * s23, c23)
        M1 = [x3[0] * v[0] + x3[1] * v[1] + x3[2] * v[2] for v in cols]  # row 1 of R03^T R
        M2 = [c1 * v[1] - s1 * v[0] for v in cols]  # row 2 (y3 = (-s1, c1, 0))
        M33 = z3[0] * cols[2][0] + z3[1] * cols[2][1] + z3[2] * cols[2][2]
        s5 = np.hypot(M1[2], M2[2])
        th4_ref = 0.0 if ref is None else ref[..., None, 3]
        th4 = np.where(s5 <= WRIST_TOL, th4_ref, np.arctan2(M2[2], M1[2]))
        th4 = th4[..., None] + np.array([0.0, math.pi])  # (..., 4, 2): W = 0, 1
        c4, s4 = np.cos(th4), np.sin(th4)
        M1 = [m[..., None] for m in M1]
        M2 = [m[..., None] for m in M2]
        th5 = np.arctan2(c4 * M1[2] + s4 * M2[2], M33[..., None])
        th6 = np.arctan2(c4 * M2[0] - s4 * M1[0], c4 * M2[1] - s4 * M1[1])
        return [th4, th5, th6], np.repeat(s5, 2, axis=-1).reshape((*s5.shape[:-1], 8))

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
        """Numeric IK (:func:`posekit.kinematics.numeric.ik_numeric`, same parameters); a
        ``"not_converged"`` failure takes the closed form's reason where it has one
        (``"beyond_reach"``, ``"inside_shoulder_cylinder"``, ``"no_branch_within_limits"``)."""
        res = super().ik_numeric(
            X, q0=q0, tol=tol, max_iter=max_iter, restarts=restarts, rng=rng, degrees=degrees
        )
        redo = np.asarray(res.reason) == "not_converged"
        if not np.any(redo):
            return res
        cf = np.broadcast_to(self.ik(X).reason, redo.shape)
        reason = np.where(redo & (cf != ""), cf, res.reason).astype("<U24")
        return dataclasses.replace(res, reason=unbatch(reason))

    def ik_path(self, X: Any, q_start: Any = None, **kwargs: Any) -> Any:
        """IK along a path of poses: :func:`posekit.kinematics.path.ik_path`."""
        from posekit.kinematics.path import ik_path

        return ik_path(self, X, q_start, **kwargs)


def puma560(*, base: Any = None, tool: Any = None) -> Puma560:
    """The lecture's Puma 560 (not Corke's): DH table and joint limits in the module doc."""
    return Puma560(base=base, tool=tool)
