"""The nearest in-limits solution of an 8-branch closed form, ONE pose in plain Python floats.

:meth:`ClosedFormIKResult.nearest <posekit.kinematics.results.ClosedFormIKResult.nearest>`
has a numpy batch kernel (the reference) and, with ``posekit[fast]``, the loop
:func:`nearest_rows` compiled by numba (through ``posekit._fast.kernel("closed_form")``, as
the closed forms themselves). :func:`nearest_pose` performs, float for float, the numpy
kernel's operations for one pose: the self-motion of the wrist-singular slots, each joint's
2 pi representative in its limits nearest the reference (of the three turns ``m - 1, m, m + 1``
about the turn ``m`` nearest the reference clipped into the limits, the first on a tie), the
squared distance summed joint 1 to 6 in that order, the first branch of least distance. Leaf
functions only (numba's nopython mode).
"""

from __future__ import annotations

import math
from typing import Any

__all__ = ["LEAVES", "nearest_pose", "nearest_rows"]

_TWO_PI = 2.0 * math.pi
_PI = math.pi
_INF = math.inf


def nearest_pose(
    q: Any, valid: Any, sing: Any, r: Any, lo: Any, hi: Any, wide: Any, t4lo: float,
    t4hi: float, out: Any,
) -> bool:  # fmt: skip
    """One pose: ``q`` its 48 angles (slot ``b``, joint ``j`` at ``6 b + j``), ``valid`` and
    ``sing`` its 8 slot flags, ``r`` the 6 reference angles (finite), ``lo``/``hi`` the 6 limits
    widened by the limit tolerance (and cut to +-TURN_LIMIT), ``wide`` the 6 joints whose
    limits may hold a turn beyond ``x +- 2 pi`` (``results._limits``), ``t4lo``/``t4hi``
    theta4's own limits. Writes the nearest
    solution into ``out`` (6; NaN when none) and returns whether one was found."""
    best_d2, best_b = _INF, -1
    t4 = min(max(r[3], t4lo), t4hi)  # np.clip (r finite)
    for b in range(8):
        if not valid[b]:
            continue
        d2 = 0.0
        for j in range(6):
            d = _nearest_turn(_slot_angle(q, b, j, sing[b], t4), lo[j], hi[j], r[j], wide[j])[1]
            d2 = d * d if j == 0 else d2 + d * d
        if d2 < best_d2:
            best_d2, best_b = d2, b
    if best_b < 0:
        for j in range(6):
            out[j] = math.nan
        return False
    for j in range(6):
        x = _slot_angle(q, best_b, j, sing[best_b], t4)
        out[j] = _nearest_turn(x, lo[j], hi[j], r[j], wide[j])[0]
    return True


def _slot_angle(q: Any, b: int, j: int, singular: bool, t4: float) -> float:
    """Joint ``j`` of slot ``b``; in a wrist-singular slot theta4 is ``t4`` and theta6 moves
    with it along the self-motion (wrapped to one turn)."""
    x = q[6 * b + j]
    if singular and j == 3:
        x = t4
    elif singular and j == 5:
        sign = 1.0 if math.cos(q[6 * b + 4]) >= 0.0 else -1.0
        x = x - sign * (t4 - q[6 * b + 3])
        x = x - _TWO_PI * round(x / _TWO_PI)
    return x


def _nearest_turn(x: float, lo: float, hi: float, r: float, wide: bool) -> tuple[float, float]:
    """Of ``x + 2 pi (m - 1), x + 2 pi m, x + 2 pi (m + 1)`` (in that order) the one in
    ``[lo, hi]`` nearest ``r`` and its distance (the first and inf when none: numpy's argmin
    of all-inf is 0). ``m = 0`` unless the joint is ``wide`` and ``r`` clipped into the limits
    lies more than pi from ``x``: then the turn of ``x`` nearest it, so the window holds the
    nearest legal turn whatever the limits' width."""
    if wide:
        d = min(max(r, lo), hi) - x  # np.clip (r finite)
        if abs(d) > _PI:
            x = x + _TWO_PI * float(round(d / _TWO_PI))  # np.round (half to even)
    best, dist = x + -_TWO_PI, _INF
    for k in range(3):
        c = x + _TWO_PI * (k - 1.0)
        if c >= lo and c <= hi:
            d = abs(c - r)
            if d < dist:
                best, dist = c, d
    return best, dist


def nearest_rows(
    q: Any, valid: Any, sing: Any, ref: Any, lo: Any, hi: Any, wide: Any, t4lo: float,
    t4hi: float, out: Any, found: Any,
) -> None:  # fmt: skip
    """Every pose ``i`` of ``q (n, 48)``, ``valid``/``sing (n, 8)``, ``ref (n, 6)`` or
    ``(1, 6)`` (one for all) into ``out (n, 6)`` and ``found (n,)``."""
    shared = ref.shape[0] == 1
    for i in range(q.shape[0]):
        found[i] = nearest_pose(
            q[i], valid[i], sing[i], ref[0 if shared else i], lo, hi, wide, t4lo, t4hi, out[i]
        )


#: The functions :func:`nearest_rows` calls (compiled with it).
LEAVES = (_slot_angle, _nearest_turn, nearest_pose)
