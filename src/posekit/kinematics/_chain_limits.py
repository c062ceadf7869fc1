"""Joint limits of a chain: the one 2 pi rule (:func:`wrap_to_limits`), and the box that random
configurations (:meth:`posekit.kinematics.chain.Robot.random_q`, numeric IK's restarts) are
drawn from."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = [
    "LIMIT_TOL", "PRISMATIC_BOX", "TURN_LIMIT", "sample_box", "snap_to_limits", "wrap_to_limits",
]  # fmt: skip

_TWO_PI = 2.0 * math.pi
#: Half-width (m) of the box that restarts draw unbounded prismatic joints from.
PRISMATIC_BOX = 1.0
#: Limit tolerance (rad or m) of every IK in posekit.kinematics: the closed forms' legal
#: branches and numeric IK's acceptance lie in ``[low - LIMIT_TOL, high + LIMIT_TOL]`` (and
#: are clipped into the limits where they are returned).
LIMIT_TOL = 1e-12
#: The 2 pi rule works within ``[-TURN_LIMIT, TURN_LIMIT]`` (rad): there ``q + 2 pi k`` keeps
#: the angle to ~6e-13 (ulp 9e-13, and the rounding of 2 pi times k 2e-13), beyond it a sum
#: keeps ever fewer digits (at 1e6 ~1e-10 rad, enough to fail numeric IK's verification; at
#: 1e20 none). So an angle beyond it that must move is first reduced to its principal value
#: by ``atan2(sin q, cos q)`` (libm's exact argument reduction), and an unbounded side of a
#: revolute joint's limits (or one beyond it, as pinocchio's +-1.8e308 "no limit") counts as
#: here: a reference beyond gets the nearest turn within, as one beyond finite limits does.
TURN_LIMIT = 2.0**12


def wrap_to_limits(
    q: np.ndarray, qlim: np.ndarray, revolute: Any, ref: np.ndarray | None = None,
    tol: float = 0.0,
) -> np.ndarray:  # fmt: skip
    """Shift revolute angles by multiples of 2 pi into their limits, nearest ``ref``.

    ``q (..., n)``, ``qlim (2, n)``, ``revolute (n,)`` bool. ``ref=None`` keeps an angle that is
    already inside (else the first legal representative). Prismatic joints are never shifted,
    nor revolute joints without any finite limit unless a ``ref`` is given (then they take the
    representative nearest it); the turns stay within ``+-TURN_LIMIT``; where no
    representative is legal the angle is returned unshifted (outside); ``tol`` widens the
    limits. An angle beyond ``TURN_LIMIT`` that must move is shifted from its principal value
    (exactly reduced), so the result is the same configuration to round-off for any finite
    ``q`` (before: ``wrap(1e20)`` gave 0.0). The one 2 pi rule of
    posekit.kinematics.
    """
    has_lo, has_hi = np.isfinite(qlim[0]), np.isfinite(qlim[1])
    bounded = has_lo | has_hi
    # the turns stay within +-TURN_LIMIT (unbounded sides; pinocchio's +-1.8e308 "no limit")
    lo = np.maximum(np.where(has_lo, qlim[0] - tol, -TURN_LIMIT), -TURN_LIMIT)
    hi = np.minimum(np.where(has_hi, qlim[1] + tol, TURN_LIMIT), TURN_LIMIT)
    r = q if ref is None else ref
    with np.errstate(invalid="ignore", over="ignore"):
        inside = (q >= qlim[0] - tol) & (q <= qlim[1] + tol)
        stays = inside & (np.abs(r - q) <= math.pi)  # k = 0, exactly: q itself
        big = (np.abs(q) > TURN_LIMIT) & ~stays & np.isfinite(q)
        x = q
        if np.any(big):  # 1e20 + 2 pi k is no representative of 1e20 (before: 0.0)
            x = np.array(q, dtype=np.float64)  # libm's atan2 (numpy's may be SVML's), as compiled
            x[big] = [math.atan2(math.sin(v), math.cos(v)) for v in x[big].tolist()]
        k = np.round((r - x) / _TWO_PI)
        # a reference turns beyond the limits: the nearest legal turn at once, never through
        # q + 2π k far out (at |ref| ~ 1e15 that sum keeps no digits of q)
        k_hi, k_lo = np.floor((hi - x) / _TWO_PI), np.ceil((lo - x) / _TWO_PI)
        k = np.where(k > k_hi + 1, k_hi, np.where(k < k_lo - 1, k_lo, k))
        c = x + _TWO_PI * k
        c = np.where(c > hi, c - _TWO_PI * np.ceil((c - hi) / _TWO_PI), c)
        c = np.where(c < lo, c + _TWO_PI * np.ceil((lo - c) / _TWO_PI), c)
        legal = (c >= lo) & (c <= hi)
    shift = revolute & (bounded | (ref is not None)) & legal & ~stays
    return np.where(shift, c, q)


def snap_to_limits(q: np.ndarray, qlim: np.ndarray) -> np.ndarray:
    """``q (..., n)`` (a writable array, modified and returned) with every entry that lies
    outside its limit ``qlim (2, n)`` by at most ``LIMIT_TOL`` set onto that limit: what the
    closed forms count as within the limits then is within them (``Robot.within_limits``
    says so too; 790 of 12,815 Puma branches at a limit were 1e-13 outside). Entries farther
    out and NaN stay."""
    lo, hi = qlim[0], qlim[1]
    with np.errstate(invalid="ignore"):
        np.copyto(q, lo, where=(q < lo) & (q >= lo - LIMIT_TOL))
        np.copyto(q, hi, where=(q > hi) & (q <= hi + LIMIT_TOL))
    return q


def sample_box(revolute: np.ndarray, qlim: np.ndarray) -> np.ndarray:
    """``(2, n)``: lower bound and width of the box random configurations are drawn from, for
    joints ``revolute (n,)`` bool with limits ``qlim (2, n)``: the limits; unbounded revolute
    joints ``[-pi, pi]``, unbounded prismatic ones ``[-PRISMATIC_BOX, PRISMATIC_BOX]`` (also
    limits so wide that their width overflows, such as pinocchio's +-1.8e308 "no limit"); a
    joint bounded on one side only takes that width from its bound; revolute limits reaching
    beyond ``+-TURN_LIMIT`` are cut to it where a whole turn remains."""
    box = np.where(revolute, math.pi, PRISMATIC_BOX)
    has_lo, has_hi = np.isfinite(qlim[0]), np.isfinite(qlim[1])
    with np.errstate(over="ignore"):
        wide = has_lo & has_hi & ~np.isfinite(qlim[1] - qlim[0])
    has_lo, has_hi = has_lo & ~wide, has_hi & ~wide  # sampled as unbounded (inside them)
    # one bound: the default width from it (before: the default box cut at the bound,
    # zero wide, or outside the limit, where the bound lay outside that box)
    lo = np.where(has_lo, qlim[0], np.where(has_hi, qlim[1] - 2.0 * box, -box))
    hi = np.where(has_hi, qlim[1], np.where(has_lo, qlim[0] + 2.0 * box, box))
    # revolute limits far beyond +-TURN_LIMIT (+-1e8 rad): the box within +-TURN_LIMIT, where
    # it still holds a whole turn (every pose); at 1e8 rad an angle keeps only ~1e-8 rad, so
    # restarts drawn there never met tol = 1e-10 (Puma: 1.7 restarts per target, 3 % failed)
    a, b = np.maximum(lo, -TURN_LIMIT), np.minimum(hi, TURN_LIMIT)
    cut = revolute & (b - a >= 2.0 * math.pi) & ((a > lo) | (b < hi))
    lo, hi = np.where(cut, a, lo), np.where(cut, b, hi)
    return np.array([lo, hi - lo])
