"""Numeric IK for ONE target in plain floats: the algorithm of ``numeric.py`` without the
per-call overhead of small numpy arrays (one step costs ~20 us instead of ~250 us).

Same residual (position; ``so3.log`` of ``R_T R^T``), damping (``lambda + E``), acceptance rule,
restarts and limit handling as the batched solver; the tests hold both to the same results.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from posekit.ops.so3 import rotvec_from_entries

__all__ = ["solve_one"]

_TWO_PI = 2.0 * math.pi


Vec = tuple[float, ...]


def _frames(robot: Any, q: list[float]) -> tuple[list[Vec], tuple[Vec, Vec, Vec, Vec]]:
    """``(z_(i-1), p_(i-1))`` before every joint, and the tool frame ``(x, y, z, p)`` (9+3)."""
    x: Vec
    y: Vec
    z: Vec
    p: Vec
    x, y, z, p = robot._base_cols
    axes = []
    for t, off, ca, sa, a, d in zip(
        q, robot._off, robot._ca, robot._sa, robot._a, robot._d, strict=True
    ):
        axes.append((*z, *p))
        c, s = math.cos(t + off), math.sin(t + off)
        p = (p[0] + d * z[0], p[1] + d * z[1], p[2] + d * z[2])
        x, u = (
            (c * x[0] + s * y[0], c * x[1] + s * y[1], c * x[2] + s * y[2]),
            (c * y[0] - s * x[0], c * y[1] - s * x[1], c * y[2] - s * x[2]),
        )
        y, z = (
            (ca * u[0] + sa * z[0], ca * u[1] + sa * z[1], ca * u[2] + sa * z[2]),
            (ca * z[0] - sa * u[0], ca * z[1] - sa * u[1], ca * z[2] - sa * u[2]),
        )
        p = (p[0] + a * x[0], p[1] + a * x[1], p[2] + a * x[2])
    if robot._tool_list is not None:
        t = robot._tool_list
        x, y, z, p = (
            tuple(t[0][j] * x[k] + t[1][j] * y[k] + t[2][j] * z[k] + (p[k] if j == 3 else 0.0)
                  for k in range(3))
            for j in range(4)
        )  # fmt: skip
    return axes, (x, y, z, p)


def _residual(robot: Any, q: list[float], T: list[tuple[float, ...]]) -> tuple[Any, ...]:
    """``e`` (6), Jacobian columns (n x 6), position error (m), rotation angle (rad).

    The rotation part is ``log(R_T Rᵀ)`` by the SO(3) logarithm of ``posekit.ops.so3``
    (through the quaternion: full accuracy near 0 and near π, unlike the trace formula).
    """
    axes, (x, y, z, p) = _frames(robot, q)
    ep = [T[3][k] - p[k] for k in range(3)]
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = T[0], T[1], T[2]
    (x0, x1, x2), (y0, y1, y2), (z0, z1, z2) = x, y, z
    w = rotvec_from_entries(  # R_T Rᵀ = Σ_k t_k r_kᵀ over the columns r_k of R, t_k of R_T
        a0 * x0 + b0 * y0 + c0 * z0, a0 * x1 + b0 * y1 + c0 * z1, a0 * x2 + b0 * y2 + c0 * z2,
        a1 * x0 + b1 * y0 + c1 * z0, a1 * x1 + b1 * y1 + c1 * z1, a1 * x2 + b1 * y2 + c1 * z2,
        a2 * x0 + b2 * y0 + c2 * z0, a2 * x1 + b2 * y1 + c2 * z1, a2 * x2 + b2 * y2 + c2 * z2,
    )  # fmt: skip
    e = [*ep, *w]
    cols = []
    for z0, z1, z2, p0, p1, p2 in axes:
        r0, r1, r2 = p[0] - p0, p[1] - p1, p[2] - p2
        cols.append((z1 * r2 - z2 * r1, z2 * r0 - z0 * r2, z0 * r1 - z1 * r0, z0, z1, z2))
    return e, cols, math.hypot(ep[0], ep[1], ep[2]), math.hypot(w[0], w[1], w[2])


def _step(cols: list[tuple[float, ...]], e: list[float], damp: float) -> list[float]:
    """Solve ``(J^T J + damp I) dq = J^T e`` (``J`` given by its columns)."""
    C = np.array(cols)
    A = C @ C.T
    A.flat[:: len(cols) + 1] += damp
    dq: list[float] = np.linalg.solve(A, C @ np.array(e)).tolist()
    return dq


def near_one(robot: Any, q: list[float], ref: list[float] | None) -> list[float]:
    """Each angle shifted by 2 pi multiples into its limits, the representative nearest
    ``ref`` (``None``: nearest the angle itself); joints without limits unchanged (the
    plain-float twin of ``numeric._wrap_near``)."""
    out = []
    for j, (t, lo, hi) in enumerate(zip(q, robot._lo, robot._hi, strict=True)):
        if math.isinf(lo) and math.isinf(hi):
            out.append(t)
            continue
        r = t if ref is None else ref[j]
        c = t + _TWO_PI * round((r - t) / _TWO_PI)
        if c > hi:
            c -= _TWO_PI * math.ceil((c - hi) / _TWO_PI)
        if c < lo:
            c += _TWO_PI * math.ceil((lo - c) / _TWO_PI)
        out.append(c)
    return out


def _legal(robot: Any, q: list[float], ref: list[float] | None) -> list[float] | None:
    """``q`` shifted (see :func:`near_one`) if it then lies within the limits, else None."""
    w = near_one(robot, q, ref)
    ok = all(lo <= t <= hi for t, lo, hi in zip(w, robot._lo, robot._hi, strict=True))
    return w if ok else None


def solve_one(
    robot: Any, T: list[tuple[float, ...]], q0: list[float], ref: list[float] | None,
    tol: float, max_iter: int,
    restarts: int, rng: Any, lam0: float, lam_min: float, lam_max: float, w_e: float,
) -> tuple[list[float], bool, int, int]:  # fmt: skip
    """LM with restarts; returns ``q`` (in the limits if solved, else the best attempt,
    2 pi-shifted), solved, steps, restarts used. ``rng`` becomes a Generator on first use."""
    q, gen = q0, None
    e, cols, ep, er = _residual(robot, q, T)
    best, best_err, lam, it, att, rs = q, ep * ep + er * er, lam0, 0, 0, 0
    while True:
        if ep <= tol and er <= tol:
            w = _legal(robot, q, ref)
            if w is not None:
                return w, True, it, rs
            att = max_iter  # a solution, but outside the limits: restart
        if att >= max_iter or lam > lam_max:
            if ep * ep + er * er < best_err:
                best, best_err = q, ep * ep + er * er
            if rs >= restarts or it >= max_iter * (restarts + 1):
                return near_one(robot, best, ref), False, it, rs
            gen = np.random.default_rng(rng) if gen is None else gen
            q = gen.uniform(robot._qlim_box[0], robot._qlim_box[1]).tolist()
            e, cols, ep, er = _residual(robot, q, T)
            lam, att, rs = lam0, 0, rs + 1
            continue
        E = 0.5 * sum(v * v for v in e)
        dq = _step(cols, e, lam + w_e * E)
        q_new = [a + b for a, b in zip(q, dq, strict=True)]
        res = _residual(robot, q_new, T)
        if sum(v * v for v in res[0]) < 2.0 * E:
            q, (e, cols, ep, er), lam = q_new, res, max(lam * 0.1, lam_min)
        else:
            lam *= 10.0
        it, att = it + 1, att + 1
