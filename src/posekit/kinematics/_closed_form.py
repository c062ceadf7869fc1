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
from math import acos, atan2, copysign, cos, hypot, sin, sqrt
from typing import Any

__all__ = ["REASONS", "puma_pose", "puma_rows", "ur_pose", "ur_rows"]

#: ``reason`` by code (the per-pose functions return the code).
REASONS = ("", "no_branch_within_limits", "inside_shoulder_cylinder", "beyond_reach", "not_finite",
           "too_close_for_elbow")  # fmt: skip
_PI = math.pi
_TWO_PI = 2.0 * math.pi
_HALF_PI = 0.5 * math.pi
_PI_LO = 1.2246467991473532e-16  # pi - float(pi)
_NAN = math.nan
_INF = math.inf
# the tolerances of puma560.py / ur.py / results.py (numba freezes module floats as constants)
_PUMA_REACH_TOL2 = 1e-13
_UR_REACH_TOL = 1e-13
_WRIST_TOL = 1e-13
# squared norms between which puma_pose normalises (puma560.py's _cos_sin, inline)
_TINY, _HUGE = 1e-200, 1e200


def wrap(t: float, lo: float, hi: float, r: float, has_ref: bool) -> float:
    """One angle as ``puma560._assemble`` / ``ur._result`` wrap it: the principal value, then
    :func:`posekit.kinematics.chain.wrap_to_limits` (finite limits ``lo``, ``hi`` already
    widened by the limit tolerance and cut to +-TURN_LIMIT, ``_closed_dispatch.limits``,
    reference ``r`` if ``has_ref``). ``t`` finite."""
    if not -_PI <= t <= _PI:  # |t / 2 pi| <= 1/2 rounds (half to even) to 0: nothing to do
        t = t - _TWO_PI * round(t / _TWO_PI)
    if not has_ref:
        if lo <= t <= hi:
            return t + 0.0
        c = t  # the reference is t itself: t + 2 pi round(0) (the same value here)
    else:
        # the turns to r, bounded first: round() makes an int (int64 compiled, where 1.6e299
        # turns, q_ref = 1e300, overflowed to the other side of the limits); any count beyond
        # the legal ones (|k| <= ~652 within +-TURN_LIMIT) is cut to them below anyway
        k = float(round(max(min((r - t) / _TWO_PI, 1e15), -1e15)))
        k_hi, k_lo = float(math.floor((hi - t) / _TWO_PI)), float(math.ceil((lo - t) / _TWO_PI))
        if k > k_hi + 1:  # a reference turns beyond the limits: the nearest legal turn at
            k = k_hi  # once, never through t + 2π k far out (no digits of t kept there)
        elif k < k_lo - 1:
            k = k_lo
        c = t + _TWO_PI * k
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
    t: Any, c: Any, lo: Any, hi: Any, flo: Any, fhi: Any, ref: Any, has_ref: bool,
    q: Any, valid: Any, within: Any, singw: Any, condw: Any,
) -> tuple[bool, int, float, bool, bool, float, float]:  # fmt: skip
    """The lecture's Puma 560, all eight branches of one pose (``Puma560._arm``, ``_wrist``,
    ``_assemble``); ``c = (a2, d2, d4, d6, reach2)``; ``lo``, ``hi`` the joint limits widened
    by the limit tolerance, ``flo``, ``fhi`` those cut to [-pi, pi] (where an angle needs no
    wrapping); ``ref[3]`` already clipped into its limits."""
    a2, d2, d4, d6, reach2 = c[0], c[1], c[2], c[3], c[4]
    finite = finite16(t)
    n0, o0, a0, n1, o1, a1, n2, o2, a2_ = t[0], t[1], t[2], t[4], t[5], t[6], t[8], t[9], t[10]
    px, py, pz = t[3] - d6 * a0, t[7] - d6 * a1, t[11] - d6 * a2_
    rho2 = px * px + py * py
    h2 = rho2 - d2 * d2
    w2 = rho2 + pz * pz
    inside = finite and h2 < -_PUMA_REACH_TOL2
    beyond = finite and w2 - reach2 > _PUMA_REACH_TOL2
    reachable = finite and not inside and not beyond
    snap_r = abs(h2) <= _PUMA_REACH_TOL2
    snap_k = abs(w2 - reach2) <= _PUMA_REACH_TOL2
    r_abs = 0.0 if snap_r or not reachable else sqrt(clip(h2, 0.0, _INF))
    K = (w2 - d2 * d2 - a2 * a2 - d4 * d4) / (2.0 * a2 * d4)
    K = 1.0 if snap_k else clip(K, -1.0, 1.0)
    c3_abs = sqrt((1.0 - K) * (1.0 + K))
    if w2 < _HUGE:  # |p_w|^2 finite, no overflow: square roots
        rho, wn = sqrt(rho2), sqrt(w2)
    else:
        rho = hypot(px, py)
        wn = hypot(rho, pz)
    distance = nanmax(abs(d2) - rho, wn - sqrt(reach2))
    th3_down = atan2(K, c3_abs)  # atan2(K, -|c3|) = sign(K) pi - atan2(K, |c3|)
    th3_up = (copysign(_PI, K) - th3_down) + copysign(_PI_LO, K)
    th4_ref = ref[3] if has_ref else 0.0
    any_within = False
    th1, c1, s1 = 0.0, 1.0, 0.0
    f0, f1, f2, f3, f4, f5 = flo[0], flo[1], flo[2], flo[3], flo[4], flo[5]
    g0, g1, g2, g3, g4, g5 = fhi[0], fhi[1], fhi[2], fhi[3], fhi[4], fhi[5]
    arm, arm_in = (0.0, 0.0, 0.0), False
    for i in range(4):  # arm branch 2 S + E: r = S |r|, c3 = -S |c3| (up), +S |c3| (down)
        S = 1.0 if i < 2 else -1.0
        r = S * r_abs
        c3 = (-S if i % 2 == 0 else S) * c3_abs
        if i % 2 == 0:  # theta1 = atan2(py, px) - atan2(d2, r) in one atan2; on S only
            th1 = atan2(py * r - px * d2, px * r + py * d2)
            c1, s1 = cos(th1), sin(th1)
        th3 = th3_up if c3 < 0.0 else th3_down  # c3 = -|c3| (up, S = 1) or +|c3|
        u, v = a2 + d4 * K, d4 * c3
        Y, X = v * r - u * pz, u * r + v * pz
        th2 = atan2(Y, X)
        xc, ys = X * c3 - Y * K, Y * c3 + X * K  # puma560._cos_sin inline (a call costs)
        nn = xc * xc + ys * ys
        if _TINY < nn < _HUGE:
            n = sqrt(nn)
            c23, s23 = xc / n, ys / n
        else:
            c23, s23 = cos(th2 + th3), sin(th2 + th3)
        x0, x1, x2 = c1 * c23, s1 * c23, -s23
        m10 = x0 * n0 + x1 * n1 + x2 * n2  # row 1 of R03^T R (columns n, o, a of R)
        m11 = x0 * o0 + x1 * o1 + x2 * o2
        m12 = x0 * a0 + x1 * a1 + x2 * a2_
        m20, m21, m22 = c1 * n1 - s1 * n0, c1 * o1 - s1 * o0, c1 * a1 - s1 * a0  # row 2
        m33 = c1 * s23 * a0 + s1 * s23 * a1 + c23 * a2_
        s5 = sqrt(m12 * m12 + m22 * m22)  # |m| <= 1: no overflow
        sw = s5 <= _WRIST_TOL
        if sw:  # theta4 free: the reference's, and the part of row 1 along it
            th4 = th4_ref
            c4, s4 = cos(th4), sin(th4)
            y5 = c4 * m12 + s4 * m22
        else:  # theta4 = atan2(m22, m12): cos, sin = m12 / s5, m22 / s5; y5 = s5
            th4, c4, s4, y5 = atan2(m22, m12), m12 / s5, m22 / s5, s5
        th5 = atan2(y5, m33)
        th6 = atan2(c4 * m20 - s4 * m10, c4 * m21 - s4 * m11)
        for w in range(2):
            b, o = 2 * i + w, 12 * i + 6 * w
            valid[b], condw[b], singw[b] = reachable, s5 if reachable else _NAN, sw and reachable
            if not reachable:
                within[b] = False
                for j in range(6):
                    q[o + j] = _NAN
                continue
            if w == 0:  # the arm joints, wrapped once for both wrist branches
                x0, x1, x2 = th1, th2, th3
                arm_in = True
                if has_ref or not f0 <= x0 <= g0:
                    x0 = wrap(x0, lo[0], hi[0], ref[0] if has_ref else 0.0, has_ref)
                    arm_in = lo[0] <= x0 <= hi[0]
                if has_ref or not f1 <= x1 <= g1:
                    x1 = wrap(x1, lo[1], hi[1], ref[1] if has_ref else 0.0, has_ref)
                    arm_in = arm_in and lo[1] <= x1 <= hi[1]
                if has_ref or not f2 <= x2 <= g2:
                    x2 = wrap(x2, lo[2], hi[2], ref[2] if has_ref else 0.0, has_ref)
                    arm_in = arm_in and lo[2] <= x2 <= hi[2]
                arm = (x0 + 0.0, x1 + 0.0, x2 + 0.0)
                x3, x4, x5 = th4, th5, th6
            else:  # the flip theta4 + pi: cos, sin -> -cos, -sin (exact); atan2 odd in y
                c4, s4 = -c4, -s4  # (not -y, -x for theta6: a zero difference stays +0)
                x3, x4 = th4 + _PI, -th5
                x5 = atan2(c4 * m20 - s4 * m10, c4 * m21 - s4 * m11)
            ok = arm_in
            if has_ref or not f3 <= x3 <= g3:
                x3 = wrap(x3, lo[3], hi[3], ref[3] if has_ref else 0.0, has_ref)
                ok = ok and lo[3] <= x3 <= hi[3]
            if has_ref or not f4 <= x4 <= g4:
                x4 = wrap(x4, lo[4], hi[4], ref[4] if has_ref else 0.0, has_ref)
                ok = ok and lo[4] <= x4 <= hi[4]
            if has_ref or not f5 <= x5 <= g5:
                x5 = wrap(x5, lo[5], hi[5], ref[5] if has_ref else 0.0, has_ref)
                ok = ok and lo[5] <= x5 <= hi[5]
            q[o], q[o + 1], q[o + 2] = arm
            q[o + 3], q[o + 4], q[o + 5] = x3 + 0.0, x4 + 0.0, x5 + 0.0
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
            sqrt(clip(h2, 0.0, _INF)), c3_abs if reachable else _NAN)  # fmt: skip


def ur_pose(
    t: Any, c: Any, lo: Any, hi: Any, flo: Any, fhi: Any, ref: Any, has_ref: bool,
    q: Any, valid: Any, within: Any, singw: Any, condw: Any,
) -> tuple[bool, int, float, bool, bool, float, float]:  # fmt: skip
    """A UR arm, all eight branches of one pose (``UR._solve``, ``_theta234``, ``_result``);
    ``c = (a2, a3, d1, d4, d5, d6)``; ``lo``, ``hi`` as for :func:`puma_pose`."""
    a2, a3, d1, d4, d5, d6 = c[0], c[1], c[2], c[3], c[4], c[5]
    finite = finite16(t)
    R = (t[0], t[1], t[2], t[4], t[5], t[6], t[8], t[9], t[10]) if finite else (
        1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)  # fmt: skip
    ox, oy, oz = (t[3], t[7], t[11]) if finite else (0.0, 0.0, 0.0)
    ox, oy, oz = ox - d6 * R[2], oy - d6 * R[5], oz - d6 * R[8]
    h2 = ox * ox + oy * oy - d4 * d4
    inside = finite and h2 < -_UR_REACH_TOL
    snap_s = abs(h2) <= _UR_REACH_TOL
    r = sqrt(0.0 if snap_s else clip(h2, 0.0, _INF))
    phi = atan2(oy, ox)
    t6_ref = ref[5] if has_ref else 0.0
    excess, cond_e, any_valid, any_within, sing_e = _INF, _INF, False, False, False
    outer, inner, close = abs(a2) + abs(a3), abs(abs(a2) - abs(a3)), False
    for s in range(2):
        th1 = phi + atan2(d4, r * (1.0 if s == 0 else -1.0))
        c1, s1 = cos(th1), sin(th1)
        c5 = R[2] * s1 - R[5] * c1
        s5 = hypot(R[2] * c1 + R[5] * s1, R[8])
        m00, m01, m02 = R[0] * c1 + R[3] * s1, R[1] * c1 + R[4] * s1, R[2] * c1 + R[5] * s1
        m10, m11, m12 = R[6], R[7], R[8]  # y1 = z0
        m20, m21 = R[0] * s1 - R[3] * c1, R[1] * s1 - R[4] * c1
        x5 = (ox - 0.0) * c1 + (oy - 0.0) * s1
        y5 = oz - d1
        K1 = d5 * hypot(x5, y5) / (a2 * a3)  # cos theta3 = K0 + K1 cos beta (ur_free_theta6)
        for w in range(2):
            W = 1.0 if w == 0 else -1.0
            th5 = atan2(s5 * W, c5)
            th6 = t6_ref if s5 <= _WRIST_TOL else atan2(-W * m21, W * m20)
            c6, s6, cc5, ss5 = cos(th6), sin(th6), cos(th5), sin(th5)
            n00 = (m00 * c6 - m01 * s6) * cc5 - m02 * ss5  # N = M Rz(-theta6) Ry(theta5)
            n10 = (m10 * c6 - m11 * s6) * cc5 - m12 * ss5
            th234 = atan2(n10, n00)
            x, y = x5 - d5 * sin(th234), y5 + d5 * cos(th234)
            K = (x * x + y * y - a2 * a2 - a3 * a3) / (2.0 * a2 * a3)
            if abs(K) > 1.0 + _UR_REACH_TOL and (  # a (near-)singular wrist: a theta6 that
                s5 <= _WRIST_TOL or s5 * (abs(K) - 1.0) <= 2.0 * _WRIST_TOL * abs(K1)  # reaches?
            ):
                t6 = ur_free_theta6(th6, th234, K, K1, x5, y5, c5, s5, a2, a3, d5)
                if t6 != th6:
                    th6, c6, s6 = t6, cos(t6), sin(t6)
                    n00 = (m00 * c6 - m01 * s6) * cc5 - m02 * ss5
                    n10 = (m10 * c6 - m11 * s6) * cc5 - m12 * ss5
                    th234 = atan2(n10, n00)
                    x, y = x5 - d5 * sin(th234), y5 + d5 * cos(th234)
                    K = (x * x + y * y - a2 * a2 - a3 * a3) / (2.0 * a2 * a3)
            bad = abs(K) > 1.0 + _UR_REACH_TOL
            snap_e = abs(K) >= 1.0 - _UR_REACH_TOL and not bad
            if snap_e:
                K = 1.0 if K > 0.0 else -1.0
            K = clip(K, -1.0, 1.0)
            hh = hypot(x, y)  # the planar arm's reach: the annulus [inner, outer]
            e = nanmax(hh - outer, inner - hh)  # signed distance outside it
            if e < excess:  # the first least (numpy's argmin): which side it misses on
                close = inner - hh > hh - outer
            excess = nanmin(excess, e)
            ok_sw = finite and not inside and not bad
            s3 = sqrt((1.0 - K) * (1.0 + K))
            t3, g, h = atan2(s3, K), atan2(y, x), atan2(a3 * s3, a2 + a3 * K)
            for e in range(2):  # E = 1: s3 -> -s3, so theta3 and h -> -theta3, -h (odd atan2)
                b = 4 * s + 2 * e + w
                th3 = t3 if e == 0 else -t3
                th2 = g - (h if e == 0 else -h)
                th4 = th234 - th2 - th3
                angles = (th1, th2, th3, th4, th5, th6)
                ok = ok_sw
                for j in range(6):
                    a = _NAN
                    if ok_sw:
                        a = angles[j]
                        if has_ref or not flo[j] <= a <= fhi[j]:
                            a = wrap(a, lo[j], hi[j], ref[j] if has_ref else 0.0, has_ref)
                            ok = ok and lo[j] <= a <= hi[j]
                        a += 0.0
                    q[6 * b + j] = a
                valid[b], within[b] = ok_sw, ok
                singw[b] = s5 <= _WRIST_TOL and ok_sw
                condw[b] = s5 if ok_sw else _NAN
                if ok_sw:
                    cond_e = nanmin(cond_e, s3)
                any_valid = any_valid or ok_sw
                any_within = any_within or ok
                sing_e = sing_e or (snap_e and ok_sw)
    margin = abs(d4) - sqrt(h2 + d4 * d4)  # > 0 inside the shoulder cylinder
    distance = margin if inside else nanmax(excess, margin)
    code = 0 if any_within or not any_valid else 1
    if finite and not any_valid:
        code = 5 if close else 3
    if inside:
        code = 2
    if not finite:
        code = 4
    return (any_valid, code, distance if finite else _NAN, snap_s and any_valid, sing_e,
            r if finite else _NAN, cond_e if any_valid else _NAN)  # fmt: skip


def ur_free_theta6(
    t6: float, t234: float, K: float, K1: float, x5: float, y5: float, c5: float, s5: float,
    a2: float, a3: float, d5: float,
) -> float:  # fmt: skip
    """theta6 of a (near-)singular UR wrist whose planar arm misses (``|K| > 1``), as
    ``UR._free_theta6`` (see there): the nearest theta6 whose arm reaches the annulus
    boundary, where that move is allowed, else ``t6`` itself; ``t234`` theta234 for ``t6``,
    ``(x5, y5)`` the circle's centre in frame 1, ``c5``, ``s5`` cos and ``|sin|`` theta5."""
    K0 = (x5 * x5 + y5 * y5 + d5 * d5 - a2 * a2 - a3 * a3) / (2.0 * a2 * a3)
    edge = 1.0 if K > 0.0 else -1.0
    if K1 == 0.0 or K0 - abs(K1) > 1.0 + _UR_REACH_TOL or K0 + abs(K1) < -1.0 - _UR_REACH_TOL:
        return t6
    b = acos(clip((edge - K0) / K1, -1.0, 1.0))
    beta = t234 + _HALF_PI - atan2(y5, x5)
    dp, dm = b - beta, -b - beta
    dp = dp - _TWO_PI * round(dp / _TWO_PI)
    dm = dm - _TWO_PI * round(dm / _TWO_PI)
    d = dp if abs(dp) <= abs(dm) else dm
    if s5 > _WRIST_TOL and s5 * abs(d) > _WRIST_TOL:
        return t6
    return t6 - d if c5 > 0.0 else t6 + d


def nanmin(a: float, b: float) -> float:
    """``np.minimum``: NaN if either is NaN."""
    if a != a or b != b:
        return a + b
    return a if a <= b else b


def puma_rows(
    T: Any, c: Any, lo: Any, hi: Any, flo: Any, fhi: Any, ref: Any, has_ref: bool, q: Any, valid: Any,
    within: Any, singw: Any, condw: Any, code: Any, flags: Any, vals: Any,
) -> None:  # fmt: skip
    """:func:`puma_pose` over rows ``T (n, 16)``, ``ref (n | 1, 6)``; per pose ``flags`` =
    (reachable, singular shoulder, singular elbow), ``vals`` = (distance, cond shoulder, cond
    elbow), ``code`` the reason's index. The loop the compiled path runs."""
    one = ref.shape[0] == 1
    for i in range(T.shape[0]):
        out = puma_pose(T[i], c, lo, hi, flo, fhi, ref[0 if one else i], has_ref, q[i],
                        valid[i], within[i], singw[i], condw[i])  # fmt: skip
        flags[i, 0], code[i], vals[i, 0], flags[i, 1], flags[i, 2] = out[:5]
        vals[i, 1], vals[i, 2] = out[5], out[6]


def ur_rows(
    T: Any, c: Any, lo: Any, hi: Any, flo: Any, fhi: Any, ref: Any, has_ref: bool, q: Any, valid: Any,
    within: Any, singw: Any, condw: Any, code: Any, flags: Any, vals: Any,
) -> None:  # fmt: skip
    """:func:`ur_pose` over rows, as :func:`puma_rows`."""
    one = ref.shape[0] == 1
    for i in range(T.shape[0]):
        out = ur_pose(T[i], c, lo, hi, flo, fhi, ref[0 if one else i], has_ref, q[i],
                      valid[i], within[i], singw[i], condw[i])  # fmt: skip
        flags[i, 0], code[i], vals[i, 0], flags[i, 1], flags[i, 2] = out[:5]
        vals[i, 1], vals[i, 2] = out[5], out[6]


#: The functions the compiled loops call (compiled with them).
LEAVES = (wrap, nanmax, nanmin, clip, finite16, puma_pose, ur_free_theta6, ur_pose)
