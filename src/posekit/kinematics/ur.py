"""Closed-form inverse kinematics of the Universal Robots family (UR3/5/10...), 8 branches.

Standard DH with ``alpha = (pi/2, 0, 0, pi/2, -pi/2, 0)``, ``a = (0, a2, a3, 0, 0, 0)``,
``d = (d1, 0, 0, d4, d5, d6)``: joints 2, 3, 4 are parallel (after Hawkins 2013, "Analytic
inverse kinematics for the Universal Robots UR-5/UR-10 arms"; derived again here with frame 1's
axes ``x1 = (c1, s1, 0)``, ``y1 = z0``, ``z1 = (s1, -c1, 0)``):

* shoulder: ``o5 = p - d6 a`` satisfies ``o5 . z1 = d4``, so with ``rho = |o5_xy|``,
  ``theta1 = atan2(o5y, o5x) + atan2(d4, +-sqrt(rho^2 - d4^2))`` (none if ``rho < |d4|``);
* wrist: ``M = R01^T R = Rz(theta234) Ry(-theta5) Rz(theta6)``, so ``cos theta5 = M22 = a . z1``,
  ``|sin theta5| = |(a . x1, a . z0)|``, ``theta6 = atan2(-W M21, W M20)`` (``W = sign s5``; free
  where ``s5 = 0``: see below), then sequentially ``theta234`` from
  ``N = M Rz(-theta6) Ry(theta5) = Rz(theta234)``, exact for whatever theta6 was chosen;
* elbow: the planar arm in frame 1, ``o4 = o5 - d5 z4`` with ``z4 = R01 (s234, -c234, 0)``:
  ``cos theta3 = (x^2 + y^2 - a2^2 - a3^2) / (2 a2 a3)``, ``theta3 = atan2(+-s3, c3)``,
  ``theta2 = atan2(y, x) - atan2(a3 s3, a2 + a3 c3)``, ``theta4 = theta234 - theta2 - theta3``;
  the elbow's two signs of ``s3`` share their atan2 calls (atan2 is odd in its first
  argument: ``-theta3`` and ``-atan2(a3 s3, ...)``, bit for bit), 12 calls of 75 per pose fewer.

At the singular wrist (``s5 = 0``) axes 2, 3, 4, 6 are parallel: ``theta234 = phi -+ theta6``
(``c5 = +-1``) and the planar arm's end runs on a circle of radius ``d5`` as theta6 varies.
theta6 is the reference's (``q_ref``, else 0; clipped into limits narrower than a turn that
hold no turn of it) where that arm reaches (``|cos theta3| <= 1`` with the reach tolerance);
else the theta6 nearest to it whose end lies on the annulus ``[||a2| - |a3||, |a2| + |a3|]``
(its boundary: the elbow is then singular); only where the circle misses the annulus is the
branch unreachable. Just off the singularity (theta6 from atan2 good to ~1e-16 / s5 rad) the
same move is made where it costs ``s5 |delta theta6| <= WRIST_TOL`` rad of orientation.

Branch slot ``b = 4 S + 2 E + W`` (0/1): ``S = 0`` the ``+sqrt`` shoulder root, ``E = 0``
``sin theta3 >= 0``, ``W = 0`` ``theta5 >= 0``. Every branch is verified by the tests through FK.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from posekit._options import flag
from posekit.errors import InputError
from posekit.kinematics import _closed_form
from posekit.kinematics._chain_limits import snap_to_limits
from posekit.kinematics._closed_dispatch import limits, solve
from posekit.kinematics.chain import wrap_to_limits
from posekit.kinematics.dh import DHRobot
from posekit.kinematics.results import (
    LIMIT_TOL,
    ClosedFormIKResult,
    URIKResult,
    broadcast_shapes,
    reference,
    unbatch,
)
from posekit.kinematics.targets import checked_target

__all__ = ["UR"]

#: Tolerance of the reachability tests (squared lengths, m^2, and cos theta3); inside it the
#: pose is snapped onto the boundary and flagged singular.
REACH_TOL = 1e-13
#: rad: how far a table's alpha may lie from (90, 0, 0, 90, -90, 0) deg (absolute): the closed
#: form takes them as exact, so a branch is off its target by about this much (m, rad).
ALPHA_TOL = 1e-12
#: |sin theta5| at or below which the wrist is singular (theta6 free).
WRIST_TOL = 1e-13
_TWO_PI = 2.0 * math.pi
_HALF_PI = 0.5 * math.pi


class UR(DHRobot):
    """A Universal Robots arm (standard DH, see the module doc) with closed-form :meth:`ik`."""

    def __init__(self, links: Any, **kwargs: Any) -> None:
        super().__init__(links, **kwargs)
        al = [lk.alpha for lk in self.links]
        a = [lk.a for lk in self.links]
        d = [lk.d for lk in self.links]
        h = math.pi / 2
        ok = self.n == 6 and self.convention == "standard" and bool(self.revolute.all())
        # absolute: np.allclose's default rtol (1e-5) let alpha = 90.0009 deg through, solved as
        # 90 deg with every "valid" branch 1.5e-5 m off its target (ALPHA_TOL: ~1e-12 m)
        ok = ok and np.allclose(al, [h, 0, 0, h, -h, 0], rtol=0.0, atol=ALPHA_TOL)
        ok = ok and a[0] == a[3] == a[4] == a[5] == 0 and d[1] == d[2] == 0
        if not ok or np.any(self.offset != 0):
            raise InputError(
                f"expected a UR-type standard DH table (got {self.n} {self.convention} rows; "
                f"6 revolute rows, alpha = (90, 0, 0, 90, -90, 0) deg to {ALPHA_TOL:g} rad, "
                "a = (0, a2, a3, 0, 0, 0), d = (d1, 0, 0, d4, d5, d6), no offsets; "
                f"see posekit.kinematics.ur), got alpha = {np.round(np.degrees(al), 6).tolist()} "
                f"deg, a = {a}, d = {d}, offsets = {self.offset.tolist()}"
            )
        if a[1] == 0 or a[2] == 0:  # (before: NaN angles in "valid" slots, ZeroDivisionError)
            raise InputError(
                "expected a UR-type table with nonzero a2 and a3 (the planar elbow's two links: "
                f"its closed form solves cos theta3 over 2 a2 a3), got a2 = {a[1]}, a3 = {a[2]}"
            )
        self.a2, self.a3 = a[1], a[2]
        self.d1, self.d4, self.d5, self.d6 = d[0], d[3], d[4], d[5]
        self._cf = (self.a2, self.a3, self.d1, self.d4, self.d5, self.d6)
        self._cf_lim = limits(self.qlim)
        lo6, hi6 = float(self.qlim[0, 5]), float(self.qlim[1, 5])
        #: theta6's limits where narrower than a turn (else None: a turn always fits)
        self._t6_narrow = (lo6, hi6) if hi6 - lo6 < _TWO_PI else None

    @staticmethod
    def _legal_theta6(ref: np.ndarray, lo: float, hi: float) -> np.ndarray:
        """``ref`` with theta6 clipped into ``[lo, hi]`` where no 2 pi turn of it lies there
        (the free theta6 of a singular wrist: before, such a reference left every slot of the
        singular branches outside the limits)."""
        t = ref[..., 5]
        fits = t + _TWO_PI * np.ceil((lo - t) / _TWO_PI) <= hi  # its lowest turn >= lo
        out = np.array(ref)
        out[..., 5] = np.where(fits, t, np.clip(t, lo, hi))
        return out

    def _target(self, X: Any) -> np.ndarray:
        m = checked_target(X, self.frames)
        if self.base is not None:
            m = np.linalg.inv(self.base) @ m
        if self.tool is not None:
            m = m @ np.linalg.inv(self.tool)
        return m

    def ik(self, X: Any, *, q_ref: Any = None, degrees: bool = False) -> ClosedFormIKResult:
        """All eight closed-form solutions ``q (..., 8, 6)`` for poses ``X (..., 4, 4)``.

        ``q_ref (..., 6)``: theta6 at the wrist singularity and the 2 pi representative of
        every angle (else the principal value); where theta6's limits are narrower than 2 pi
        and no turn of the reference's theta6 lies within them, it is clipped into them
        first (as the Puma's theta4), so the singular slots stay legal. Same result type as
        :meth:`Puma560.ik`.
        """
        T, degrees = self._target(X), flag(degrees, "degrees")
        ref = None
        if q_ref is not None:
            ref = reference(q_ref, degrees)
            shape = broadcast_shapes(T.shape[:-2], ref.shape[:-1], "target poses X", "q_ref")
            T = np.broadcast_to(T, (*shape, 4, 4))
            ref = np.broadcast_to(ref, (*shape, 6))
            if self._t6_narrow is not None:
                ref = self._legal_theta6(ref, *self._t6_narrow)
        fast = solve(
            _closed_form.ur_pose,
            _closed_form.ur_rows,
            T,
            self._cf,
            self.qlim,
            self._cf_lim,
            ref,
            URIKResult,
        )
        if fast is not None:  # one pose in floats, or a batch compiled: the same formula
            return fast
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            return self._solve(T, ref)

    def _solve(self, T: np.ndarray, ref: np.ndarray | None) -> ClosedFormIKResult:
        a2, a3, d1, d4, d5, d6 = self.a2, self.a3, self.d1, self.d4, self.d5, self.d6
        finite = np.all(np.isfinite(T), axis=(-2, -1))
        T = np.where(finite[..., None, None], T, np.eye(4))
        R, p = T[..., :3, :3], T[..., :3, 3]
        o5 = p - d6 * R[..., :, 2]
        h2 = o5[..., 0] ** 2 + o5[..., 1] ** 2 - d4 * d4
        inside = finite & (h2 < -REACH_TOL)
        snap_s = np.abs(h2) <= REACH_TOL
        r = np.sqrt(np.where(snap_s, 0.0, np.maximum(h2, 0.0)))
        th1 = np.arctan2(o5[..., 1], o5[..., 0])[..., None] + np.arctan2(d4, r[..., None] * [1, -1])
        c1, s1 = np.cos(th1), np.sin(th1)  # (..., 2): S
        a = R[..., None, :, 2]
        c5 = a[..., 0] * s1 - a[..., 1] * c1
        s5 = np.hypot(a[..., 0] * c1 + a[..., 1] * s1, a[..., 2])
        W = np.array([1.0, -1.0])
        th5 = np.arctan2(s5[..., None] * W, c5[..., None])  # (..., 2, 2): S, W
        # M = R01^T R, rows x1, y1 = z0, z1 (each (..., 2, 3) over the columns of R)
        cols = [R[..., None, :, j] for j in range(3)]
        M0 = [v[..., 0] * c1 + v[..., 1] * s1 for v in cols]
        M2 = [v[..., 0] * s1 - v[..., 1] * c1 for v in cols]
        sing = s5 <= WRIST_TOL
        t6_ref = 0.0 if ref is None else ref[..., None, None, 5]
        th6 = np.arctan2(-W * M2[1][..., None], W * M2[0][..., None])
        th6 = np.where(sing[..., None], t6_ref, th6)
        M1 = [v[..., 2] for v in cols]  # y1 = z0
        th234 = self._theta234(M0, M1, M2, th5, th6)
        # o4 - o1 in frame 1: (x, y, d4); z4 in frame 1 = (s234, -c234, 0)
        q_o5 = o5[..., None, None, :] - [0.0, 0.0, d1]
        x5 = q_o5[..., 0] * c1[..., None] + q_o5[..., 1] * s1[..., None]
        y5 = q_o5[..., 2]
        c234, s234 = np.cos(th234), np.sin(th234)
        x, y = x5 - d5 * s234, y5 + d5 * c234
        K = (x * x + y * y - a2 * a2 - a3 * a3) / (2.0 * a2 * a3)
        fixed = self._free_theta6(th6, th234, K, x5, y5, c5[..., None], s5[..., None])
        if fixed is not None:  # a (near-)singular wrist whose theta6 leaves the arm short
            changed, th6 = fixed
            th234 = np.where(changed, self._theta234(M0, M1, M2, th5, th6), th234)
            x = np.where(changed, x5 - d5 * np.sin(th234), x)
            y = np.where(changed, y5 + d5 * np.cos(th234), y)
            K = np.where(changed, (x * x + y * y - a2 * a2 - a3 * a3) / (2.0 * a2 * a3), K)
        bad = np.abs(K) > 1.0 + REACH_TOL
        snap_e = (np.abs(K) >= 1.0 - REACH_TOL) & ~bad
        K = np.clip(np.where(snap_e, np.sign(K), K), -1.0, 1.0)
        s3 = np.sqrt((1.0 - K) * (1.0 + K))  # E = 1: -s3, so -theta3 and -h (atan2 is odd)
        E = np.array([1.0, -1.0])[:, None]
        th3 = np.arctan2(s3, K)[..., None, :] * E  # (..., S, E, W)
        h = np.arctan2(a3 * s3, a2 + a3 * K)[..., None, :] * E
        th2 = np.arctan2(y, x)[..., None, :] - h
        th4 = th234[..., None, :] - th2 - th3
        s3 = s3[..., None, :] * E
        shape = th3.shape
        angles = [np.broadcast_to(t, shape) for t in (
            th1[..., None, None], th2, th3, th4, th5[..., None, :], th6[..., None, :]
        )]  # fmt: skip
        valid = np.broadcast_to(
            (finite & ~inside)[..., None, None, None] & ~bad[..., None, :], shape
        )
        # the signed distance outside the planar arm's annulus [inner, outer], per (S, W): a
        # wrist too close for the folded elbow misses too (|a2| != |a3|; before: reported as
        # "beyond_reach" with a negative distance, as if reachable)
        outer, inner = abs(a2) + abs(a3), abs(abs(a2) - abs(a3))
        h = np.hypot(x, y)
        e = np.maximum(h - outer, inner - h)
        margin = abs(d4) - np.sqrt(h2 + d4 * d4)  # > 0 inside the shoulder cylinder
        distance = np.where(inside, margin, np.maximum(np.min(e, axis=(-2, -1)), margin))
        b = np.argmin(e.reshape((*e.shape[:-2], 4)), axis=-1)[..., None]  # the least miss
        hb = np.take_along_axis(h.reshape((*h.shape[:-2], 4)), b, axis=-1)[..., 0]
        close = inner - hb > hb - outer
        return self._result(
            angles, valid, ref, finite, inside, snap_s, snap_e, s5, s3, r, distance, close
        )

    def _free_theta6(
        self, th6: Any, th234: Any, K: Any, x5: Any, y5: Any, c5: Any, s5: Any
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """theta6 of a (near-)singular wrist whose planar arm misses (``|K| > 1``).

        At ``s5 = 0`` theta234 = phi -+ theta6 (``c5 = +-1``), so the arm's end ``(x, y) =
        (x5, y5) + d5 (-sin theta234, cos theta234)`` runs on a circle of radius d5, on which
        ``K = K0 + K1 cos beta``, ``beta = theta234 + pi/2 - atan2(y5, x5)``. The nearest
        ``beta`` (so theta6, moved by ``delta``) with ``K = +-1`` (the annulus boundary first
        met) replaces it where the circle meets the annulus and the move costs at most
        ``s5 |delta| <= WRIST_TOL`` rad of orientation (any move where ``s5 <= WRIST_TOL``).
        Returns ``(changed, theta6)``, or None where nothing changes.
        """
        a2, a3, d5 = self.a2, self.a3, self.d5
        fix = np.abs(K) > 1.0 + REACH_TOL
        if not fix.any():
            return None
        K1 = d5 * np.hypot(x5, y5) / (a2 * a3)
        # |delta| >= (|K| - 1) / |K1| (|dK / dbeta| <= |K1|): the moves too costly, ruled out first
        fix &= (s5 <= WRIST_TOL) | (s5 * (np.abs(K) - 1.0) <= 2.0 * WRIST_TOL * np.abs(K1))
        if not fix.any():
            return None
        K0 = (x5 * x5 + y5 * y5 + d5 * d5 - a2 * a2 - a3 * a3) / (2.0 * a2 * a3)
        edge = np.where(K > 0.0, 1.0, -1.0)
        fix &= (K1 != 0.0) & (K0 - np.abs(K1) <= 1.0 + REACH_TOL)
        fix &= K0 + np.abs(K1) >= -1.0 - REACH_TOL
        b = np.arccos(np.clip((edge - K0) / np.where(K1 != 0.0, K1, 1.0), -1.0, 1.0))
        beta = th234 + _HALF_PI - np.arctan2(y5, x5)
        dp, dm = b - beta, -b - beta
        dp = dp - _TWO_PI * np.round(dp / _TWO_PI)
        dm = dm - _TWO_PI * np.round(dm / _TWO_PI)
        d = np.where(np.abs(dp) <= np.abs(dm), dp, dm)
        fix &= (s5 <= WRIST_TOL) | (s5 * np.abs(d) <= WRIST_TOL)
        if not fix.any():
            return None
        return fix, np.where(fix, np.where(c5 > 0.0, th6 - d, th6 + d), th6)

    @staticmethod
    def _theta234(M0: list[Any], M1: list[Any], M2: list[Any], th5: Any, th6: Any) -> Any:
        """``theta234`` from ``N = M Rz(-theta6) Ry(theta5)``: ``atan2(N10, N00)``."""
        c6, s6, c5, s5 = np.cos(th6), np.sin(th6), np.cos(th5), np.sin(th5)
        rows = [[m[..., None] for m in row] for row in (M0, M1)]
        n0 = [row[0] * c6 - row[1] * s6 for row in rows]  # column 0 of M Rz(-theta6)
        n2 = [row[2] for row in rows]  # column 2
        # Ry(theta5) column 0 = (c5, 0, -s5): N[:, 0] = n0 c5 - n2 s5
        N00, N10 = (n0[k] * c5 - n2[k] * s5 for k in range(2))
        return np.arctan2(N10, N00)

    def _result(
        self, angles: list[np.ndarray], valid: np.ndarray, ref: np.ndarray | None,
        finite: np.ndarray, inside: np.ndarray, snap_s: np.ndarray, snap_e: np.ndarray,
        s5: np.ndarray, s3: np.ndarray, r: np.ndarray, distance: np.ndarray, close: np.ndarray,
    ) -> ClosedFormIKResult:  # fmt: skip
        lead = valid.shape[:-3]
        q = np.empty((*lead, 8, 6))
        within = valid.reshape((*lead, 8)).copy()
        for j, t in enumerate(angles):
            t = t - _TWO_PI * np.round(t / _TWO_PI)
            t = t.reshape((*lead, 8))
            rj = None if ref is None else ref[..., None, j]
            t = wrap_to_limits(t, self.qlim[:, j], np.True_, rj, tol=LIMIT_TOL)
            within &= (t >= self.qlim[0, j] - LIMIT_TOL) & (t <= self.qlim[1, j] + LIMIT_TOL)
            q[..., j] = t
        v8 = valid.reshape((*lead, 8))
        q[~v8] = np.nan
        snap_to_limits(q, self.qlim)
        reachable = np.any(v8, axis=-1)
        reason = np.full(lead, "", dtype="<U24")
        reason[reachable & ~np.any(within, axis=-1)] = "no_branch_within_limits"
        reason[finite & ~reachable] = "beyond_reach"
        reason[finite & ~reachable & close] = "too_close_for_elbow"
        reason[inside] = "inside_shoulder_cylinder"
        reason[~finite] = "not_finite"
        sw = np.broadcast_to(s5[..., :, None, None], (*lead, 2, 2, 2)).reshape((*lead, 8))
        cond_e = np.where(valid, np.abs(s3), np.inf).reshape((*lead, 8)).min(axis=-1)
        u = unbatch
        return URIKResult(
            q=q, valid=v8, within_limits=within, reachable=u(reachable), reason=u(reason),
            distance=u(np.where(finite, distance, np.nan)),
            singular_shoulder=u(snap_s & reachable),
            singular_elbow=u(np.any(snap_e[..., None, :] & valid, axis=(-3, -2, -1))),
            singular_wrist=(sw <= WRIST_TOL) & v8, cond_shoulder=u(np.where(finite, r, np.nan)),
            cond_elbow=u(np.where(reachable, cond_e, np.nan)), cond_wrist=np.where(v8, sw, np.nan),
            qlim=self.qlim,
        )  # fmt: skip
