"""Joint-space trajectories: quintic ``jtraj``, trapezoidal (LSPB) and multi-segment ``mstraj``.

Every function is batched over the ``n`` joints and returns a :class:`JointTrajectory` whose
``q``, ``qd``, ``qdd`` are ``(T, n)`` (a scalar ``q0`` counts as one joint). Times ``t`` are
either a number of samples (over ``[0, 1]``, as roboticstoolbox's ``jtraj``) or an increasing
array ``(T,)``; the motion spans ``t[0] .. t[-1]``. A call whose ``1 + 3 n`` float64 per
sample (``t``, ``q``, ``qd``, ``qdd``) would take more than
:data:`posekit.trajectory.MAX_BYTES` (2 GiB) is an ``InputError``, before any allocation.

Sources: quintic with boundary velocities and zero accelerations (Corke, *Robotics, Vision
and Control*, 3rd ed., sect. 3.3.1); linear segment with parabolic blends (Spong, Hutchinson
and Vidyasagar, *Robot Modeling and Control*, sect. 5.6; Craig, *Introduction to Robotics*,
sect. 7.3 for the via-point blends).
"""

from __future__ import annotations

import math
from contextlib import nullcontext
from dataclasses import dataclass
from typing import Any

import numpy as np

from posekit._array import as_array
from posekit._record import ArrayRecord
from posekit.errors import InputError
from posekit.trajectory._time import sample_count, times

__all__ = ["JointTrajectory", "jtraj", "mstraj", "trapezoidal"]


@dataclass(frozen=True, eq=False)
class JointTrajectory(ArrayRecord):
    """Samples of a joint motion: ``t (T,)`` and ``q``, ``qd``, ``qdd`` ``(T, n)`` (rad, rad/s,
    rad/s² for revolute joints)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])

    @property
    def duration(self) -> float:
        """``t[-1] − t[0]`` in seconds."""
        return float(self.t[-1] - self.t[0])

    def __len__(self) -> int:
        return len(self.t)


def _joints(x: Any, name: str, n: int | None = None) -> np.ndarray:
    a = as_array(x, (), name)
    a = a.reshape(1) if a.ndim == 0 else a
    if a.ndim != 1 or (n is not None and a.shape[0] not in (1, n)):
        want = "(n,)" if n is None else f"() or ({n},)"
        raise InputError(f"expected {name} of shape {want}, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"expected finite {name}, got NaN or inf entries")
    return a if n is None else np.broadcast_to(a, (n,))


def _limit(x: Any, name: str, n: int) -> np.ndarray | None:
    if x is None:
        return None
    a = _joints(x, name, n)
    if np.any(a <= 0):
        raise InputError(f"expected {name} > 0 (per joint), got {a.tolist()}")
    return a


def jtraj(q0: Any, q1: Any, t: Any, qd0: Any = None, qd1: Any = None) -> JointTrajectory:
    """Quintic from ``q0`` to ``q1`` ``(n,)``: boundary velocities ``qd0``, ``qd1`` (default 0,
    per second of ``t``) and zero boundary accelerations.

    With ``u = (t − t₀)/T`` and ``Δ = q1 − q0``: ``q = q0 + E u + C u³ + B u⁴ + A u⁵`` where
    ``E = T qd0``, ``C = 10Δ − (6 qd0 + 4 qd1) T``, ``B = −15Δ + (8 qd0 + 7 qd1) T``,
    ``A = 6Δ − 3 (qd0 + qd1) T`` (Corke, RVC 3rd ed., sect. 3.3.1).
    """
    q0 = _joints(q0, "q0")
    n = q0.shape[0]
    q1 = _joints(q1, "q1", n)
    v0 = np.zeros(n) if qd0 is None else _joints(qd0, "qd0", n)
    v1 = np.zeros(n) if qd1 is None else _joints(qd1, "qd1", n)
    tv = times(t, numbers=1 + 3 * n, call="jtraj")
    T = tv[-1] - tv[0]
    u = (tv - tv[0]) / T
    d = q1 - q0
    E, C = T * v0, 10.0 * d - (6.0 * v0 + 4.0 * v1) * T
    B, A = -15.0 * d + (8.0 * v0 + 7.0 * v1) * T, 6.0 * d - 3.0 * (v0 + v1) * T
    # powers of u times the coefficient rows: one small matmul per derivative
    P = np.stack([np.ones_like(u), u, u * u, u**3, u**4, u**5], axis=1)  # (T, 6)
    zero = np.zeros_like(q0)
    q = P @ np.stack([q0, E, zero, C, B, A])
    qd = P[:, :5] @ np.stack([E, zero, 3.0 * C, 4.0 * B, 5.0 * A]) / T
    qdd = P[:, :4] @ np.stack([zero, 6.0 * C, 12.0 * B, 20.0 * A]) / T / T  # T² underflows
    return JointTrajectory(tv, q, qd, qdd)


def _fastest(D: np.ndarray, vmax: np.ndarray, amax: np.ndarray) -> np.ndarray:
    """Shortest rest-to-rest duration per joint for distance ``D`` under ``vmax``, ``amax``
    (inf where it overflows: a vmax or amax of 1e-310 warned, then gave NaN times; the
    caller, :func:`lspb`, ignores the overflow, which only a tiny ``amax`` can cause)."""
    triangle = vmax * vmax / amax >= D
    return np.where(triangle, 2.0 * np.sqrt(D / amax), D / vmax + vmax / amax)


def _cruise(
    D: np.ndarray, T: float, vmax: np.ndarray | None, amax: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    """Cruise speed ``V`` and blend time ``t_b`` per joint for distance ``D ≥ 0`` over
    duration ``T``: ``V`` 1.5 D/T (as roboticstoolbox's default) moved into the interval the
    limits allow, or InputError; ``t_b = T − D/V``, never below ``V/amax`` (equal where
    amax binds, and there ``T − D/V`` cancels: a blend of 1e-12 T came out 1e-4 short, the
    acceleration over amax by as much). Called under :func:`lspb`'s ``np.errstate`` where
    ``amax`` is given (a tiny one overflows ``D / amax``: refused here, by name)."""
    hi = 2.0 * D / T  # a triangle: the lowest acceleration for this duration
    if vmax is not None and amax is not None:  # feasible: need ≤ T (then vmax T > D)
        need = _fastest(D, vmax, amax)
        if np.any(bad := need > T * (1.0 + 1e-12)):
            j = int(np.flatnonzero(bad)[0])
            raise InputError(
                f"duration {T:g} s is too short for vmax and amax: joint {j} moves {D[j]:g} "
                f"and needs at least {need[j]:g} s (vmax = {vmax[j]:g}, amax = {amax[j]:g})"
            )
    elif vmax is not None and np.any(bad := vmax * T <= D * (1.0 + 1e-12)):
        j = int(np.flatnonzero(bad & (D > 0))[0])
        raise InputError(
            f"duration {T:g} s is too short for vmax: joint {j} moves {D[j]:g} and needs "
            f"more than {float(D[j]) / float(vmax[j]):g} s at vmax = {vmax[j]:g}"  # inf: no warning
        )
    if vmax is not None:
        hi = np.minimum(hi, vmax)
    lo = D / T
    if amax is not None:
        disc = T * T - 4.0 * D / amax  # (of V² − amax T V + amax D, over amax²)
        if np.any(bad := ~(disc >= -1e-12 * T * T)):  # NaN (inf − inf) too: D / amax is inf
            j = int(np.flatnonzero(bad)[0])
            least = 2.0 * math.sqrt(float(D[j]) / float(amax[j]))  # Python floats: no warning
            raise InputError(
                f"duration {T:g} s is too short for amax: joint {j} moves {D[j]:g} and needs "
                f"at least {least:g} s at amax = {amax[j]:g}"
            )
        # the smaller root of V² − amax T V + amax D (a(V) = amax), without cancellation
        lo = 2.0 * D / (T + np.sqrt(np.maximum(disc, 0.0)))
    V = np.clip(1.5 * D / T, lo, hi)
    moving = D > 0
    tb = np.where(moving, T - np.divide(D, V, out=np.zeros(len(D)), where=moving), 0.5 * T)
    if amax is not None:  # V ≥ lo: T − D/V ≥ V/amax, equal at lo, where T − D/V cancels
        tb = np.where(moving, np.maximum(tb, V / amax), tb)
    return V, tb


def trapezoidal(q0: Any, q1: Any, t: Any, *, vmax: Any = None, amax: Any = None) -> JointTrajectory:
    """Linear segment with parabolic blends from rest ``q0`` to rest ``q1`` ``(n,)``.

    ``t`` an array of times: each joint takes the whole duration at cruise speed
    ``V = 1.5 |Δ|/T`` (roboticstoolbox's default), moved into what ``vmax``/``amax`` allow;
    ``InputError`` naming the shortest feasible duration when none does. ``t`` an int and
    both limits given: the time-optimal duration (the slowest joint at its limits, the
    others synchronised to it), sampled at ``t`` points. Limits are per joint or scalar.
    Blend time ``t_b = T − |Δ|/V``, acceleration ``V/t_b``.
    """
    return lspb(q0, q1, t, vmax, amax, 0, "trapezoidal")


def lspb(
    q0: Any, q1: Any, t: Any, vmax: Any, amax: Any, numbers: int, call: str
) -> JointTrajectory:
    """:func:`trapezoidal`, its times sized (:func:`~posekit.trajectory._time.times`) for
    ``numbers`` float64 per sample in the refusal of ``call`` (0: the trajectory's own
    ``1 + 3 n``; :func:`posekit.trajectory.cartesian.ctraj` builds 16 per sample)."""
    q0 = _joints(q0, "q0")
    n = q0.shape[0]
    q1 = _joints(q1, "q1", n)
    vm, am = _limit(vmax, "vmax", n), _limit(amax, "amax", n)
    D = np.abs(q1 - q0)
    # a tiny amax (1e-310) overflows durations to inf (refused by name, no warning), and
    # 4 D / amax to inf beside an inf T²: NaN (refused too); without amax nothing overflows
    with np.errstate(over="ignore", invalid="ignore") if am is not None else nullcontext():
        if isinstance(t, int | np.integer) and vm is not None and am is not None:
            T = float(np.max(_fastest(D, vm, am), initial=0.0))  # n = 0: no joint, no duration
            if T == 0:
                raise InputError("q0 equals q1: no time-optimal duration; give t as times")
            if not math.isfinite(T):
                j = int(np.argmax(_fastest(D, vm, am)))
                raise InputError(
                    f"the time-optimal duration overflows: joint {j} moves {D[j]:g} at vmax = "
                    f"{vm[j]:g}, amax = {am[j]:g} (larger limits, or give t as times)"
                )
            tv = times(t, numbers=numbers or 1 + 3 * n, call=call) * T
        else:
            tv = times(t, numbers=numbers or 1 + 3 * n, call=call)
        T = float(tv[-1] - tv[0])
        V, tb = _cruise(D, T, vm, am)
    moving = D > 0
    a = np.where(moving, np.divide(V, tb, out=np.zeros(n), where=moving), 0.0)
    sgn = np.sign(q1 - q0)
    tau = (tv - tv[0])[:, None]
    rest = T - tau
    first, last = tau <= tb, tau >= T - tb
    s = np.where(first, 0.5 * a * tau * tau, 0.5 * a * tb * tb + V * (tau - tb))
    sd = np.where(first, a * tau, np.where(last, a * rest, V))
    sdd = np.where(first, a, np.where(last, -a, 0.0))
    q = np.where(last & ~first, q1 - sgn * 0.5 * a * rest * rest, q0 + sgn * s)
    return JointTrajectory(tv, q, sgn * sd, sgn * sdd)


def _steps(x: np.ndarray, dt: float) -> np.ndarray:
    """Round durations ``x > 0`` up to whole steps of ``dt`` (never down: limits stay
    honoured), at least one (a ``tacc`` under 1e-9 ``dt`` rounded to 0, and the blends
    divided by it)."""
    return np.maximum(np.ceil(x / dt - 1e-9), 1.0) * dt


def mstraj(
    via: Any, dt: float, tacc: float, *, qdmax: Any = None, tsegment: Any = None,
    q0: Any = None,
) -> JointTrajectory:  # fmt: skip
    """Multi-segment path through via points ``(m, n)`` with parabolic blends of ``tacc`` s.

    Straight joint-space segments at constant velocity, each lasting ``tsegment[k]`` or the
    time the slowest joint needs at ``qdmax`` (per joint), at least ``tacc``; around every via
    point the velocity changes linearly over ``tacc`` (Craig, sect. 7.3), so the path starts
    and ends at rest and passes *near* interior via points (it cuts the corner by
    ``|Δv| tacc / 8``). Durations and ``tacc`` are rounded up to whole ``dt``; samples every
    ``dt`` from 0 (at least one step each). ``q0`` (optional) is prepended to the via points.
    More samples than :data:`posekit.trajectory.MAX_BYTES` allows (a tiny ``dt``, a tiny
    ``qdmax``, huge ``tsegment``): ``InputError`` naming the smallest ``dt`` that fits.
    """
    pts = as_array(via, (), "via points")
    if pts.ndim == 1:
        pts = pts[:, None]
    if q0 is not None:
        pts = np.vstack([_joints(q0, "q0", pts.shape[1])[None], pts])
    if pts.ndim != 2 or len(pts) < 2 or not np.all(np.isfinite(pts)):
        raise InputError(f"expected at least two finite via points (m, n), got shape {pts.shape}")
    try:
        if isinstance(dt, bool | np.bool_ | str) or isinstance(tacc, bool | np.bool_ | str):
            raise TypeError  # float(True) made dt one second, float("0.1") read text
        dt, tacc = float(dt), float(tacc)
    except (TypeError, ValueError):
        raise InputError(
            f"expected dt and tacc as seconds (numbers), got {dt!r}, {tacc!r}"
        ) from None
    if not (dt > 0 and tacc > 0 and np.isfinite(dt) and np.isfinite(tacc)):
        raise InputError(f"expected dt > 0 and tacc > 0, got dt = {dt:g}, tacc = {tacc:g}")
    step = np.diff(pts, axis=0)
    if (qdmax is None) == (tsegment is None):
        raise InputError("give exactly one of qdmax= (per-joint speed) or tsegment= (durations)")
    with np.errstate(over="ignore"):  # a duration or count past float range: inf, refused
        tacc_s = float(_steps(np.array(tacc), dt))
        if tsegment is not None:
            Tk = need = _joints(tsegment, "tsegment")
            if Tk.shape[0] != len(step) or np.any(Tk < tacc_s - 1e-12):
                raise InputError(
                    f"expected {len(step)} segment durations ≥ tacc = {tacc_s:g}, got {Tk.tolist()}"
                )
        else:
            vm = _limit(qdmax, "qdmax", pts.shape[1])
            need = np.max(np.abs(step) / vm, axis=1, initial=0.0)
            Tk = np.maximum(need, tacc_s)
        span = float(np.sum(np.maximum(need, tacc))) + tacc  # seconds, before the rounding
        Tk = _steps(Tk, dt)
        h = 0.5 * tacc_s
        knots = h + np.concatenate([[0.0], np.cumsum(Tk)])
        total = float(knots[-1] + h)
        count = sample_count(
            round(total / dt) + 1 if total / dt < 2**62 else total / dt,
            1 + 3 * pts.shape[1],
            lambda: f"mstraj(dt={dt:g}, tacc={tacc:g}) over {span:g} s",
            lambda most: (
                f"pass a larger dt (at least {span / (most - 1):.3g} s for this path)"
                if math.isfinite(span)
                else "its duration overflows: pass a larger qdmax or shorter tsegment"
            ),
        )
    tacc = tacc_s
    v = np.vstack([np.zeros((1, pts.shape[1])), step / Tk[:, None], np.zeros((1, pts.shape[1]))])
    tv = np.arange(count) * dt
    k = np.clip(np.searchsorted(knots, tv, side="left"), 1, len(knots) - 1)
    k = np.where(tv - knots[k - 1] < knots[k] - tv, k - 1, k)  # the nearest via point
    r = (tv - knots[k])[:, None]
    in_blend = np.abs(r) < h
    vin, vout = v[k], v[k + 1]
    # linear: p_k + v_out r after the knot, p_k + v_in r before; blend: the tangent parabola
    lin = pts[k] + np.where(r >= 0, vout, vin) * r
    acc = (vout - vin) / tacc
    x = r + h
    blend = pts[k] - vin * h + vin * x + 0.5 * acc * x * x
    q = np.where(in_blend, blend, lin)
    qd = np.where(in_blend, vin + acc * x, np.where(r >= 0, vout, vin))
    qdd = np.where(in_blend, acc, 0.0)
    return JointTrajectory(tv, q, qd, qdd)
