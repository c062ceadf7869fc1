"""The Puma 560 and UR closed forms for ONE pose, written once in plain Python floats.

The same source serves two paths: the single-pose path of :meth:`Puma560.ik` / :meth:`UR.ik`
(called as Python, ``math`` only) and the optional compiled batch path (the loops
:func:`puma_rows` / :func:`ur_rows` compiled by numba in :mod:`posekit._fast._closed_form`,
``posekit[fast]``). Each per-pose function performs, float for float, the operations of the
numpy batch kernels in ``puma560.py`` / ``ur.py`` (the reference; derivations there), so the
tests hold the three paths equal to a few ulp with the same masks and flags.

Layout of one pose (what the per-pose functions fill): ``t`` the 16 entries of ``X_06``
row-major; ``q`` 48 angles (slot ``b = 4 S + 2 E + W``, joint ``j`` at ``6 b + j``);
``valid``, ``within``, ``singw`` 8 flags; ``condw`` 8 floats. They return ``(reachable, code,
distance, singular_shoulder, singular_elbow, cond_shoulder, cond_elbow)`` with ``code`` an
index into :data:`REASONS`. Leaf functions only: no calls into posekit, no keywords (what
numba's nopython mode compiles).
"""

from __future__ import annotations

import math
from typing import Any

__all__ = ["REASONS", "puma_pose", "puma_rows", "ur_pose", "ur_rows"]

#: ``reason`` by code (the per-pose functions return the code).
REASONS = ("", "no_branch_within_limits", "inside_shoulder_cylinder", "beyond_reach", "not_finite")
_PI = math.pi
_TWO_PI = 2.0 * math.pi
_NAN = math.nan
_INF = math.inf
# the tolerances of puma560.py / ur.py / results.py (numba freezes module floats as constants)
_PUMA_REACH_TOL2 = 1e-13
_UR_REACH_TOL = 1e-13
_WRIST_TOL = 1e-13
_LIMIT_TOL = 1e-12


def wrap(t: float, lo: float, hi: float, r: float, has_ref: bool) -> float:
    """One angle as ``puma560._assemble`` / ``ur._result`` wrap it: the principal value, then
    :func:`posekit.kinematics.chain.wrap_to_limits` (finite limits ``lo``, ``hi`` widened by
    the limit tolerance, reference ``r`` if ``has_ref``). ``t`` finite."""
    if not -_PI <= t <= _PI:  # |t / 2 pi| <= 1/2 rounds (half to even) to 0: nothing to do
        t = t - _TWO_PI * round(t / _TWO_PI)
    lo, hi = lo - _LIMIT_TOL, hi + _LIMIT_TOL
    if not has_ref:
        if lo <= t <= hi:
            return t + 0.0
        r = t
    c = t + _TWO_PI * round((r - t) / _TWO_PI)
    if c > hi:
        c = c - _TWO_PI * math.ceil((c - hi) / _TWO_PI)
    if c < lo:
        c = c + _TWO_PI * math.ceil((lo - c) / _TWO_PI)
    return c if lo <= c <= hi else t


def nanmax(a: float, b: float) -> float:
    """``np.maximum``: NaN if either is NaN."""
    if a != a or b != b:
        return a + b
    return a if a >= b else b


def clip(x: float, lo: float, hi: float) -> float:
    """``np.clip`` (NaN stays NaN)."""
    if x < lo:
        return lo
    return hi if x > hi else x


def finite16(t: Any) -> bool:  # a loop, not all(): numba compiles it
    for k in range(16):  # noqa: SIM110
        if not math.isfinite(t[k]):
            return False
    return True


def puma_pose(
    t: Any, c: Any, lo: Any, hi: Any, ref: Any, has_ref: bool,
    q: Any, valid: Any, within: Any, singw: Any, condw: Any,
) -> tuple[bool, int, float, bool, bool, float, float]:  # fmt: skip
    """The lecture's Puma 560, all eight branches of one pose (``Puma560._arm``, ``_wrist``,
    ``_assemble``); ``c = (a2, d2, d4, d6, reach2)``; ``ref[3]`` already clipped into its limits."""
    a2, d2, d4, d6, reach2 = c[0], c[1], c[2], c[3], c[4]
    finite = finite16(t)
    px, py, pz = t[3] - d6 * t[2], t[7] - d6 * t[6], t[11] - d6 * t[10]
    rho2 = px * px + py * py
    h2 = rho2 - d2 * d2
    w2 = rho2 + pz * pz
    inside = finite and h2 < -_PUMA_REACH_TOL2
    beyond = finite and w2 - reach2 > _PUMA_REACH_TOL2
    reachable = finite and not inside and not beyond
    snap_r = abs(h2) <= _PUMA_REACH_TOL2
    snap_k = abs(w2 - reach2) <= _PUMA_REACH_TOL2
    r_abs = 0.0 if snap_r or not reachable else math.sqrt(clip(h2, 0.0, _INF))
    K = (w2 - d2 * d2 - a2 * a2 - d4 * d4) / (2.0 * a2 * d4)
    K = 1.0 if snap_k else clip(K, -1.0, 1.0)
    c3_abs = math.sqrt((1.0 - K) * (1.0 + K))
    rho = math.hypot(px, py)
    distance = nanmax(abs(d2) - rho, math.hypot(rho, pz) - math.sqrt(reach2))
    phi = math.atan2(py, px)
    th4_ref = ref[3] if has_ref else 0.0
    any_within = False
    for i in range(4):  # arm branch 2 S + E: r = S |r|, c3 = -S |c3| (up), +S |c3| (down)
        S = 1.0 if i < 2 else -1.0
        r = S * r_abs
        c3 = (-S if i % 2 == 0 else S) * c3_abs
        th1 = phi - math.atan2(d2, r)
        th3 = math.atan2(K, c3)
        u, v = a2 + d4 * K, d4 * c3
        th2 = math.atan2(v * r - u * pz, u * r + v * pz)
        c1, s1 = math.cos(th1), math.sin(th1)
        c23, s23 = math.cos(th2 + th3), math.sin(th2 + th3)
        x0, x1, x2 = c1 * c23, s1 * c23, -s23
        m10 = x0 * t[0] + x1 * t[4] + x2 * t[8]  # row 1 of R03^T R
        m11 = x0 * t[1] + x1 * t[5] + x2 * t[9]
        m12 = x0 * t[2] + x1 * t[6] + x2 * t[10]
        m20, m21, m22 = c1 * t[4] - s1 * t[0], c1 * t[5] - s1 * t[1], c1 * t[6] - s1 * t[2]
        m33 = c1 * s23 * t[2] + s1 * s23 * t[6] + c23 * t[10]
        s5 = math.hypot(m12, m22)
        th4 = th4_ref if s5 <= _WRIST_TOL else math.atan2(m22, m12)
        arm = (th1, th2, th3)
        if reachable:
            arm = (wrap(th1, lo[0], hi[0], ref[0] if has_ref else 0.0, has_ref),
                   wrap(th2, lo[1], hi[1], ref[1] if has_ref else 0.0, has_ref),
                   wrap(th3, lo[2], hi[2], ref[2] if has_ref else 0.0, has_ref))  # fmt: skip
        arm_in = True
        for j in range(3):
            arm_in = arm_in and lo[j] - _LIMIT_TOL <= arm[j] <= hi[j] + _LIMIT_TOL
        for w in range(2):
            b = 2 * i + w
            t4 = th4 + (0.0 if w == 0 else _PI)
            c4, s4 = math.cos(t4), math.sin(t4)
            th5 = math.atan2(c4 * m12 + s4 * m22, m33)
            th6 = math.atan2(c4 * m20 - s4 * m10, c4 * m21 - s4 * m11)
            valid[b] = reachable
            condw[b] = s5
            singw[b] = s5 <= _WRIST_TOL and reachable
            ok = reachable and arm_in
            wr = (t4, th5, th6)
            for j in range(3):
                a = _NAN
                if reachable:
                    a = wrap(wr[j], lo[3 + j], hi[3 + j], ref[3 + j] if has_ref else 0.0, has_ref)
                    ok = ok and lo[3 + j] - _LIMIT_TOL <= a <= hi[3 + j] + _LIMIT_TOL
                q[6 * b + 3 + j] = a
            for j in range(3):
                q[6 * b + j] = arm[j] if reachable else _NAN
            within[b] = ok
            any_within = any_within or ok
    code = 0 if any_within or not reachable else 1
    if inside:
        code = 2
    if beyond:
        code = 3
    if not finite:
        code = 4
    return (reachable, code, distance, snap_r and reachable, snap_k and reachable,
            math.sqrt(clip(h2, 0.0, _INF)), c3_abs)  # fmt: skip


def ur_pose(
    t: Any, c: Any, lo: Any, hi: Any, ref: Any, has_ref: bool,
    q: Any, valid: Any, within: Any, singw: Any, condw: Any,
) -> tuple[bool, int, float, bool, bool, float, float]:  # fmt: skip
    """A UR arm, all eight branches of one pose (``UR._solve``, ``_theta234``, ``_result``);
    ``c = (a2, a3, d1, d4, d5, d6)``."""
    a2, a3, d1, d4, d5, d6 = c[0], c[1], c[2], c[3], c[4], c[5]
    finite = finite16(t)
    R = (t[0], t[1], t[2], t[4], t[5], t[6], t[8], t[9], t[10]) if finite else (
        1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)  # fmt: skip
    ox, oy, oz = (t[3], t[7], t[11]) if finite else (0.0, 0.0, 0.0)
    ox, oy, oz = ox - d6 * R[2], oy - d6 * R[5], oz - d6 * R[8]
    h2 = ox * ox + oy * oy - d4 * d4
    inside = finite and h2 < -_UR_REACH_TOL
    snap_s = abs(h2) <= _UR_REACH_TOL
    r = math.sqrt(0.0 if snap_s else clip(h2, 0.0, _INF))
    phi = math.atan2(oy, ox)
    t6_ref = ref[5] if has_ref else 0.0
    excess, cond_e, any_valid, any_within, sing_e = _INF, _INF, False, False, False
    for s in range(2):
        th1 = phi + math.atan2(d4, r * (1.0 if s == 0 else -1.0))
        c1, s1 = math.cos(th1), math.sin(th1)
        c5 = R[2] * s1 - R[5] * c1
        s5 = math.hypot(R[2] * c1 + R[5] * s1, R[8])
        m00, m01, m02 = R[0] * c1 + R[3] * s1, R[1] * c1 + R[4] * s1, R[2] * c1 + R[5] * s1
        m10, m11, m12 = R[6], R[7], R[8]  # y1 = z0
        m20, m21 = R[0] * s1 - R[3] * c1, R[1] * s1 - R[4] * c1
        x5 = (ox - 0.0) * c1 + (oy - 0.0) * s1
        y5 = oz - d1
        for w in range(2):
            W = 1.0 if w == 0 else -1.0
            th5 = math.atan2(s5 * W, c5)
            th6 = t6_ref if s5 <= _WRIST_TOL else math.atan2(-W * m21, W * m20)
            c6, s6, cc5, ss5 = math.cos(th6), math.sin(th6), math.cos(th5), math.sin(th5)
            n00 = (m00 * c6 - m01 * s6) * cc5 - m02 * ss5  # N = M Rz(-theta6) Ry(theta5)
            n10 = (m10 * c6 - m11 * s6) * cc5 - m12 * ss5
            th234 = math.atan2(n10, n00)
            x, y = x5 - d5 * math.sin(th234), y5 + d5 * math.cos(th234)
            K = (x * x + y * y - a2 * a2 - a3 * a3) / (2.0 * a2 * a3)
            bad = abs(K) > 1.0 + _UR_REACH_TOL
            snap_e = abs(K) >= 1.0 - _UR_REACH_TOL and not bad
            if snap_e:
                K = 1.0 if K > 0.0 else -1.0
            K = clip(K, -1.0, 1.0)
            excess = nanmin(excess, math.hypot(x, y))
            ok_sw = finite and not inside and not bad
            for e in range(2):
                b = 4 * s + 2 * e + w
                s3 = math.sqrt((1.0 - K) * (1.0 + K)) * (1.0 if e == 0 else -1.0)
                th3 = math.atan2(s3, K)
                th2 = math.atan2(y, x) - math.atan2(a3 * s3, a2 + a3 * K)
                th4 = th234 - th2 - th3
                angles = (th1, th2, th3, th4, th5, th6)
                ok = ok_sw
                for j in range(6):
                    a = _NAN
                    if ok_sw:
                        a = wrap(angles[j], lo[j], hi[j], ref[j] if has_ref else 0.0, has_ref)
                        ok = ok and lo[j] - _LIMIT_TOL <= a <= hi[j] + _LIMIT_TOL
                    q[6 * b + j] = a
                valid[b], within[b] = ok_sw, ok
                singw[b] = s5 <= _WRIST_TOL and ok_sw
                condw[b] = s5 if ok_sw else _NAN
                if ok_sw:
                    cond_e = nanmin(cond_e, abs(s3))
                any_valid = any_valid or ok_sw
                any_within = any_within or ok
                sing_e = sing_e or (snap_e and ok_sw)
    excess = excess - (abs(a2) + abs(a3))
    distance = abs(d4) - math.sqrt(h2 + d4 * d4) if inside else excess
    code = 0 if any_within or not any_valid else 1
    if finite and not any_valid:
        code = 3
    if inside:
        code = 2
    if not finite:
        code = 4
    return (any_valid, code, distance if finite else _NAN, snap_s and any_valid, sing_e,
            r if finite else _NAN, cond_e if any_valid else _NAN)  # fmt: skip


def nanmin(a: float, b: float) -> float:
    """``np.minimum``: NaN if either is NaN."""
    if a != a or b != b:
        return a + b
    return a if a <= b else b


def puma_rows(
    T: Any, c: Any, lo: Any, hi: Any, ref: Any, has_ref: bool, q: Any, valid: Any,
    within: Any, singw: Any, condw: Any, code: Any, flags: Any, vals: Any,
) -> None:  # fmt: skip
    """:func:`puma_pose` over rows ``T (n, 16)``, ``ref (n | 1, 6)``; per pose ``flags`` =
    (reachable, singular shoulder, singular elbow), ``vals`` = (distance, cond shoulder, cond
    elbow), ``code`` the reason's index. The loop the compiled path runs."""
    one = ref.shape[0] == 1
    for i in range(T.shape[0]):
        out = puma_pose(T[i], c, lo, hi, ref[0 if one else i], has_ref, q[i], valid[i],
                        within[i], singw[i], condw[i])  # fmt: skip
        flags[i, 0], code[i], vals[i, 0], flags[i, 1], flags[i, 2] = out[:5]
        vals[i, 1], vals[i, 2] = out[5], out[6]


def ur_rows(
    T: Any, c: Any, lo: Any, hi: Any, ref: Any, has_ref: bool, q: Any, valid: Any,
    within: Any, singw: Any, condw: Any, code: Any, flags: Any, vals: Any,
) -> None:  # fmt: skip
    """:func:`ur_pose` over rows, as :func:`puma_rows`."""
    one = ref.shape[0] == 1
    for i in range(T.shape[0]):
        out = ur_pose(T[i], c, lo, hi, ref[0 if one else i], has_ref, q[i], valid[i],
                      within[i], singw[i], condw[i])  # fmt: skip
        flags[i, 0], code[i], vals[i, 0], flags[i, 1], flags[i, 2] = out[:5]
        vals[i, 1], vals[i, 2] = out[5], out[6]


#: The functions the compiled loops call (compiled with them).
LEAVES = (wrap, nanmax, nanmin, clip, finite16, puma_pose, ur_pose)
