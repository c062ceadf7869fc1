"""The Puma 560 closed form for ONE pose in plain floats (no small-array overhead).

The same formulas, tolerances and branch order as the batched kernels in ``puma560.py``
(``Puma560._arm`` and ``Puma560._wrist``); the tests hold the two paths equal.
"""

from __future__ import annotations

import math
from typing import Any

__all__ = ["arm_and_wrist_one"]


def _reach(pw: tuple[float, float, float], g: Any, tol2: float) -> dict[str, Any]:
    """Reachability, snapping and conditioning of one wrist centre (``g``: the robot)."""
    px, py, pz = pw
    a2, d2, d4 = g.a2, g.d2, g.d4
    rho2 = px * px + py * py
    h2, w2 = rho2 - d2 * d2, rho2 + pz * pz
    reach2 = d2 * d2 + (a2 + d4) ** 2
    finite = all(math.isfinite(v) for v in pw)  # h2, w2 may overflow to inf: beyond reach
    inside = finite and h2 < -tol2
    beyond = finite and w2 - reach2 > tol2
    reachable = finite and not inside and not beyond
    snap_r, snap_k = finite and abs(h2) <= tol2, finite and abs(w2 - reach2) <= tol2
    cond_r = math.sqrt(max(h2, 0.0)) if finite else math.nan
    K = (w2 - d2 * d2 - a2 * a2 - d4 * d4) / (2.0 * a2 * d4) if finite else 0.0
    K = 1.0 if snap_k else min(max(K, -1.0), 1.0)
    rho = math.hypot(px, py)
    dist = max(abs(d2) - rho, math.hypot(rho, pz) - math.sqrt(reach2)) if finite else math.nan
    return dict(
        finite=finite, inside=inside, beyond=beyond, reachable=reachable, snap_r=snap_r,
        snap_k=snap_k, r_abs=0.0 if (snap_r or not reachable) else cond_r, K=K,
        c3_abs=math.sqrt((1.0 - K) * (1.0 + K)), cond_r=cond_r, distance=dist,
    )  # fmt: skip


def arm_and_wrist_one(
    T: list[list[float]], g: Any, tol2: float, wrist_tol: float, th4_ref: float
) -> tuple[dict[str, Any], list[list[float]], list[float]]:
    """Reach info, the 8 raw solutions (slot ``4 S + 2 E + W``) and ``|s5|`` per slot."""
    (nx, ox, ax, px), (ny, oy, ay, py), (nz, oz, az, pz) = T[0], T[1], T[2]
    d6 = g.d6
    info = _reach((px - d6 * ax, py - d6 * ay, pz - d6 * az), g, tol2)
    if not info["reachable"]:
        return info, [[math.nan] * 6 for _ in range(8)], [math.nan] * 8
    a2, d2, d4, K, Z = g.a2, g.d2, g.d4, info["K"], pz - d6 * az
    phi = math.atan2(py - d6 * ay, px - d6 * ax)
    sols, s5s = [], []
    cos, sin, atan2 = math.cos, math.sin, math.atan2
    for S in (1.0, -1.0):
        for up in (True, False):
            r = S * info["r_abs"]
            c3 = (-S if up else S) * info["c3_abs"]
            th1, th3 = phi - atan2(d2, r), atan2(K, c3)
            u, v = a2 + d4 * K, d4 * c3
            th2 = atan2(v * r - u * Z, u * r + v * Z)
            c1, s1, c23, s23 = cos(th1), sin(th1), cos(th2 + th3), sin(th2 + th3)
            M11 = c1 * c23 * nx + s1 * c23 * ny - s23 * nz
            M12 = c1 * c23 * ox + s1 * c23 * oy - s23 * oz
            M13 = c1 * c23 * ax + s1 * c23 * ay - s23 * az
            M21, M22, M23 = c1 * ny - s1 * nx, c1 * oy - s1 * ox, c1 * ay - s1 * ax
            M33 = c1 * s23 * ax + s1 * s23 * ay + c23 * az
            s5 = math.hypot(M13, M23)
            th4 = th4_ref if s5 <= wrist_tol else atan2(M23, M13)
            for t4 in (th4, th4 + math.pi):
                c4, s4 = cos(t4), sin(t4)
                th5 = atan2(c4 * M13 + s4 * M23, M33)
                th6 = atan2(c4 * M21 - s4 * M11, c4 * M22 - s4 * M12)
                sols.append([th1, th2, th3, t4, th5, th6])
                s5s.append(s5)
    return info, sols, s5s
