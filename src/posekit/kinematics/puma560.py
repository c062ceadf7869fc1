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
atan2(d2, r)`` (in one atan2, below) with ``r = +-sqrt(rho^2 - d2^2)``; ``sin theta3 = K =
(|p_w|^2 - d2^2 - a2^2 - d4^2) / (2 a2 d4)``; ``theta2 = atan2(v r - u Z, u r + v Z)`` with
``u = a2 + d4 K``, ``v = d4 cos theta3``; the wrist from ``M = R_03^T R`` in Paul's sequential form (theta5 and
theta6 follow whatever theta4 was chosen). theta4 = atan2(M23, M13) reproduces the pose
exactly for every ``s5 = |(M13, M23)| > 0``, however small; only where ``s5 <= WRIST_TOL``
(round-off level) is theta4 free and taken from ``q_ref`` (else 0), dropping at most
``s5`` of the pose (the part of (M13, M23) orthogonal to the chosen theta4).

Fewer transcendental calls (27 per pose instead of 51; every identity exact in real
arithmetic, the kernels and ``_closed_form.puma_pose`` apply them operation for operation):

- theta1 in one atan2, the angle difference ``atan2(y1, x1) - atan2(y2, x2) = atan2(y1 x2 -
  x1 y2, x1 x2 + y1 y2)`` with ``(x1, y1) = (p_wx, p_wy)``, ``(x2, y2) = (r, d2)``:
  ``theta1 = atan2(p_wy r - p_wx d2, p_wx r + p_wy d2)`` (mod 2 pi; fewer roundings: the
  position round trip on 1e5 random poses -9 % median, -28 % max); cos, sin theta1 stay
  ``cos``, ``sin`` of the rounded angle, so the wrist absorbs theta1's rounding (Paul's
  sequential form): the algebraic ``(p_wx r + p_wy d2, p_wy r - p_wx d2) / rho^2`` is exact
  only for the unrounded angle (rotation round trip measured +3 % median, +9 % max);
- theta3's elbow-up value ``atan2(K, -|c3|) = sign(K) pi - atan2(K, |c3|)``, with pi in two
  parts (``float(pi)`` and ``pi - float(pi)``); where ``c3 = -0.0`` (K = +-1) the down value;
- cos, sin (theta2 + theta3) by the angle sum from the atan2 arguments: ``theta2 = atan2(Y,
  X)``, ``theta3 = atan2(K, c3)`` with ``(c3, K)`` a unit vector, so ``(cos, sin)(theta2 +
  theta3) = (X c3 - Y K, Y c3 + X K) / |.|`` (:func:`_cos_sin`; its norm is ``|(X, Y)|``; it
  falls back to cos, sin of ``theta2 + theta3`` where that squared norm is zero, e.g. the
  wrist centre on the shoulder point with ``a2 = d4``, under/overflows or is NaN);
- cos, sin theta4 = ``(M13, M23) / s5`` for ``theta4 = atan2(M23, M13)`` where ``s5 >
  WRIST_TOL`` (cos, sin of the reference's theta4 at the singular wrist), and then
  theta5's first argument ``cos theta4 M13 + sin theta4 M23 = s5`` itself;
- ``s5 = sqrt(M13^2 + M23^2)`` (no hypot: ``|M| <= 1``), the distance from ``sqrt(rho^2)``,
  ``sqrt(|p_w|^2)`` (hypot where ``|p_w|^2`` overflows).

Branch order ``b = 4 S + 2 E + W`` (0/1 indices):
``S = 0``: ``r > 0`` (wrist centre on +x1); ``E = 0``: elbow up (above the shoulder-wrist
line, ``sign(r) cos theta3 < 0``); ``W = 0``: ``theta5 >= 0`` (no flip).
Lee's ARM indicator, if this is Lee's table, is ``-sign(r)``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from posekit._options import flag
from posekit.kinematics import _closed_form
from posekit.kinematics._chain_limits import snap_to_limits
from posekit.kinematics._closed_dispatch import limits, solve
from posekit.kinematics._numeric_residual import mask_weights
from posekit.kinematics.chain import wrap_to_limits
from posekit.kinematics.dh import DHLink, DHRobot
from posekit.kinematics.results import (
    BRANCHES,
    LIMIT_TOL,
    NumericIKResult,
    PumaIKResult,
    broadcast_shapes,
    reference,
    unbatch,
)
from posekit.kinematics.targets import checked_target

_TWO_PI = 2.0 * math.pi
#: Arm branch signs: shoulder S (r = S |r|) and, elbow up/down/up/down, the sign of c3.
_S = np.array([1.0, 1.0, -1.0, -1.0])
_C3_SIGN = np.where(np.array([True, False, True, False]), -_S, _S)
_FLIP = np.array([0.0, math.pi])  # theta4 and its wrist-flip partner
_FLIP_SIGN = np.array([1.0, -1.0])  # cos, sin (theta4 + pi) = -cos, -sin theta4 (exact)
_TINY, _HUGE = 1e-200, 1e200  # |(x, y)|^2 between which _cos_sin normalises
_PI_LO = 1.2246467991473532e-16  # pi - float(pi)
_SMALL = 8 * 4096  # branches up to which _assemble wraps all joints at once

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


def _cos_sin(x: np.ndarray, y: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``cos t, sin t`` for ``t = atan2(y, x)`` (up to rounding), elementwise, without a
    transcendental call: ``(x, y) / |(x, y)|``; where ``|(x, y)|^2`` is not a normal float well
    inside the range (zero, under/overflow, NaN) ``cos t, sin t`` themselves
    (inline in :func:`posekit.kinematics._closed_form.puma_pose`, operation for operation)."""
    n2 = x * x
    n2 += y * y  # few temporaries: at 1e4 poses and more they cost as much as the arithmetic
    fine = n2.min(initial=np.inf) > _TINY and n2.max(initial=0.0) < _HUGE  # NaN: not fine
    bad = None if fine else ~((n2 > _TINY) & (n2 < _HUGE))
    n = np.sqrt(n2, out=n2)
    c, s = x / n, y / n
    if bad is not None and np.any(bad):
        c[bad], s[bad] = np.cos(t[bad]), np.sin(t[bad])
    return c, s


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
        a2, d2, d4 = self.a2, self.d2, self.d4
        self._cf = (a2, d2, d4, self.d6, d2 * d2 + (a2 + d4) ** 2)  # as _arm's reach2
        self._cf_lim = limits(self.qlim)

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
        T, degrees = self._target(X), flag(degrees, "degrees")
        ref = None
        if q_ref is not None:
            ref = reference(q_ref, degrees)
            if T.ndim == 2 and ref.ndim == 1:  # one pose, one reference: no broadcasting
                ref = ref.copy()
                ref[3] = min(max(float(ref[3]), float(self.qlim[0, 3])), float(self.qlim[1, 3]))
            else:
                shape = broadcast_shapes(T.shape[:-2], ref.shape[:-1], "target poses X", "q_ref")
                T = np.broadcast_to(T, (*shape, 4, 4))
                ref = np.array(np.broadcast_to(ref, (*shape, 6)))
                ref[..., 3] = np.clip(ref[..., 3], self.qlim[0, 3], self.qlim[1, 3])
        fast = solve(
            _closed_form.puma_pose,
            _closed_form.puma_rows,
            T,
            self._cf,
            self.qlim,
            self._cf_lim,
            ref,
        )
        if fast is not None:  # one pose in floats, or a batch compiled: the same formula
            return fast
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
            cond_shoulder=u(arm["cond_r"]), cond_elbow=u(np.where(reachable, arm["cond_k"], np.nan)),
            cond_wrist=np.where(valid, s5, np.nan),  # NaN without a solution, as the UR's
            qlim=self.qlim,
        )  # fmt: skip

    def _assemble(
        self, angles: list[np.ndarray], reachable: np.ndarray, ref: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Wrap each joint into its limits and pack ``q (..., 8, 6)`` and ``within (..., 8)``.

        ``angles``: theta1..3 of shape ``(..., 4)`` (arm branch), theta4..6 ``(..., 4, 2)``.
        Large batches go joint by joint (no ``(..., 8, 6)`` temporaries); small ones wrap all
        joints in one call (the same rule, fewer numpy calls).
        """
        shape = angles[3].shape
        full = [t[..., None] if j < 3 else t for j, t in enumerate(angles)]
        if math.prod(shape) <= _SMALL:
            q = np.empty((*shape, 6))
            for j, t in enumerate(full):  # broadcast by assignment (cheaper than broadcast_arrays)
                q[..., j] = t
            r = None if ref is None else ref[..., None, None, :]
            q = wrap_to_limits(q - _TWO_PI * np.round(q / _TWO_PI), self.qlim, np.True_, r,
                               tol=LIMIT_TOL)  # fmt: skip
            inside = (q >= self.qlim[0] - LIMIT_TOL) & (q <= self.qlim[1] + LIMIT_TOL)
            within = reachable[..., None, None] & np.all(inside, axis=-1)
            q[~reachable] = np.nan
            q = snap_to_limits(q, self.qlim)
            return q.reshape((*shape[:-2], 8, 6)), within.reshape((*shape[:-2], 8))
        q = np.empty((*shape, 6))
        within = np.broadcast_to(reachable[..., None, None], shape)
        for j, t in enumerate(full):
            lo, hi = self.qlim[0, j], self.qlim[1, j]
            r = None if ref is None else ref[..., None, None, j]
            t = t - _TWO_PI * np.round(t / _TWO_PI)  # principal value where none is legal
            t = wrap_to_limits(t, self.qlim[:, j], np.True_, r, tol=LIMIT_TOL)
            within = within & (t >= lo - LIMIT_TOL) & (t <= hi + LIMIT_TOL)
            q[..., j] = t
        q[~reachable] = np.nan
        snap_to_limits(q, self.qlim)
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
        distance = self._distance(px, py, pz, rho2, w2)
        r = _S * r_abs[..., None]
        c3 = _C3_SIGN * c3_abs[..., None]
        x, y = px[..., None], py[..., None]
        th1 = np.arctan2(y * r - x * d2, x * r + y * d2)  # atan2(py, px) - atan2(d2, r)
        c1, s1 = np.cos(th1), np.sin(th1)
        down = np.arctan2(K, c3_abs)  # atan2(K, -|c3|) = sign(K) pi - atan2(K, |c3|)
        up = (np.copysign(math.pi, K) - down) + np.copysign(_PI_LO, K)
        th3 = np.where(c3 < 0.0, up[..., None], down[..., None])
        Kb = K[..., None]
        u, v, Z = a2 + d4 * Kb, d4 * c3, pz[..., None]
        Y, X = v * r - u * Z, u * r + v * Z
        th2 = np.arctan2(Y, X)
        c23, s23 = _cos_sin(X * c3 - Y * Kb, Y * c3 + X * Kb, th2 + th3)  # (c3, K) unit
        return dict(
            th1=th1, th2=th2, th3=th3, c1=c1, s1=s1, c23=c23, s23=s23, finite=finite,
            inside=inside, beyond=beyond,
            reachable=reachable, snap_r=snap_r, snap_k=snap_k, distance=distance,
            cond_r=np.sqrt(np.maximum(h2, 0.0)), cond_k=c3_abs,
        )  # fmt: skip

    def _distance(
        self, px: np.ndarray, py: np.ndarray, pz: np.ndarray, rho2: np.ndarray, w2: np.ndarray
    ) -> np.ndarray:
        """Distance (m) of the wrist centre outside the reachable shell, negative inside:
        square roots of ``rho^2``, ``|p_w|^2``; hypot where ``|p_w|^2`` overflows (or NaN)."""
        rho, wn = np.sqrt(rho2), np.sqrt(w2)
        bad = ~(w2 < _HUGE)
        if np.any(bad):
            rho = np.where(bad, np.hypot(px, py), rho)
            wn = np.where(bad, np.hypot(rho, pz), wn)
        out: np.ndarray = np.maximum(abs(self.d2) - rho, wn - math.sqrt(self._cf[4]))
        return out

    def _wrist(
        self, T: np.ndarray, arm: dict[str, np.ndarray], ref: np.ndarray | None
    ) -> tuple[list[np.ndarray], np.ndarray]:
        """theta4..6 (Paul's sequential form), each ``(..., 4, 2)``, and ``|s5| (..., 8)``."""
        c1, s1, c23, s23 = arm["c1"], arm["s1"], arm["c23"], arm["s23"]
        cols = [[T[..., k, j, None] for k in range(3)] for j in range(3)]  # n, o, a: (..., 1)
        x3 = (c1 * c23, s1 * c23, -s23)
        z3 = (c1 * s23, s1 * s23, c23)
        M1 = [x3[0] * v[0] + x3[1] * v[1] + x3[2] * v[2] for v in cols]  # row 1 of R03^T R
        M2 = [c1 * v[1] - s1 * v[0] for v in cols]  # row 2 (y3 = (-s1, c1, 0))
        M33 = z3[0] * cols[2][0] + z3[1] * cols[2][1] + z3[2] * cols[2][2]
        s5 = np.sqrt(M1[2] * M1[2] + M2[2] * M2[2])  # |M| <= 1: no overflow
        sing = s5 <= WRIST_TOL
        th4_ref = 0.0 if ref is None else ref[..., None, 3]
        th4 = np.where(sing, th4_ref, np.arctan2(M2[2], M1[2]))
        c4, s4, y5 = M1[2] / s5, M2[2] / s5, s5  # cos, sin atan2(M23, M13); theta5's y = s5
        if np.any(sing):  # theta4 free: the reference's, and theta5's y the part along it
            c4[sing], s4[sing] = np.cos(th4[sing]), np.sin(th4[sing])
            y5 = np.where(sing, c4 * M1[2] + s4 * M2[2], s5)
        # the flip's theta5 = atan2(-y, M33) = -theta5 (atan2 is odd in y): one atan2 per arm
        th5 = np.arctan2(y5, M33)[..., None] * _FLIP_SIGN
        c4, s4 = c4[..., None] * _FLIP_SIGN, s4[..., None] * _FLIP_SIGN
        th4 = th4[..., None] + _FLIP  # (..., 4, 2): W = 0, 1
        M1 = [m[..., None] for m in M1]
        M2 = [m[..., None] for m in M2]
        th6 = np.arctan2(c4 * M2[0] - s4 * M1[0], c4 * M2[1] - s4 * M1[1])
        return [th4, th5, th6], np.repeat(s5, 2, axis=-1).reshape((*s5.shape[:-1], 8))

    def ik_numeric(
        self, X: Any, *, q0: Any = None, q_ref: Any = None, mask: Any = None, tol: float = 1e-10,
        max_iter: int = 30, restarts: int = 50, rng: Any = None, first_index: Any = 0,
        degrees: bool = False,
    ) -> NumericIKResult:  # fmt: skip
        """Numeric IK (:func:`posekit.kinematics.numeric.ik_numeric`, same parameters); a
        ``"not_converged"`` failure takes the closed form's reason where it has one
        (``"beyond_reach"``, ``"inside_shoulder_cylinder"``, ``"no_branch_within_limits"``)
        and the mask keeps the whole pose (``None``, ``"pose"``, six weights > 0)."""
        res = super().ik_numeric(
            X,
            q0=q0,
            q_ref=q_ref,
            mask=mask,
            tol=tol,
            max_iter=max_iter,
            restarts=restarts,
            rng=rng,
            first_index=first_index,
            degrees=degrees,
        )
        if isinstance(res.reason, str) and res.reason != "not_converged":
            return res  # one target with its reason (or solved): nothing to look up
        full = bool(np.all(mask_weights(mask) > 0))  # the whole pose ("pose", any 6 weights)
        redo = (np.asarray(res.reason) == "not_converged") & full
        if not np.any(redo):
            return res
        cf = np.broadcast_to(self.ik(X).reason, redo.shape)
        reason = np.where(redo & (cf != ""), cf, res.reason).astype("<U24")
        return dataclasses.replace(res, reason=unbatch(reason))


def puma560(*, base: Any = None, tool: Any = None) -> Puma560:
    """The lecture's Puma 560 (not Corke's): DH table and joint limits in the module doc."""
    return Puma560(base=base, tool=tool)
