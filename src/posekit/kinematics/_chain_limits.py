"""Joint limits of a chain: the one 2 pi rule (:func:`wrap_to_limits`), and the box that random
configurations (:meth:`posekit.kinematics.chain.Robot.random_q`, numeric IK's restarts) are
drawn from."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["PRISMATIC_BOX", "sample_box", "wrap_to_limits"]

_TWO_PI = 2.0 * math.pi
#: Half-width (m) of the box that restarts draw unbounded prismatic joints from.
PRISMATIC_BOX = 1.0


def wrap_to_limits(
    q: np.ndarray, qlim: np.ndarray, revolute: Any, ref: np.ndarray | None = None,
    tol: float = 0.0,
) -> np.ndarray:  # fmt: skip
    """Shift revolute angles by multiples of 2 pi into their limits, nearest ``ref``.

    ``q (..., n)``, ``qlim (2, n)``, ``revolute (n,)`` bool. ``ref=None`` keeps an angle that is
    already inside (else the first legal representative). Prismatic joints are never shifted,
    nor revolute joints without any finite limit unless a ``ref`` is given (then they take the
    representative nearest it); where no representative is legal the angle is returned
    unshifted (outside); ``tol`` widens the limits. The one 2 pi rule of posekit.kinematics.
    """
    lo, hi = qlim[0] - tol, qlim[1] + tol
    r = q if ref is None else ref
    with np.errstate(invalid="ignore", over="ignore"):
        k = np.round((r - q) / _TWO_PI)
        # a reference turns beyond the limits: the nearest legal turn at once, never through
        # q + 2π k far out (at |ref| ~ 1e15 that sum keeps no digits of q)
        k_hi, k_lo = np.floor((hi - q) / _TWO_PI), np.ceil((lo - q) / _TWO_PI)
        k = np.where(k > k_hi + 1, k_hi, np.where(k < k_lo - 1, k_lo, k))
        c = q + _TWO_PI * k
        c = np.where(c > hi, c - _TWO_PI * np.ceil((c - hi) / _TWO_PI), c)
        c = np.where(c < lo, c + _TWO_PI * np.ceil((lo - c) / _TWO_PI), c)
        legal = (c >= lo) & (c <= hi)
    shift = revolute & (np.isfinite(lo) | np.isfinite(hi) | (ref is not None)) & legal
    return np.where(shift, c, q)


def sample_box(revolute: np.ndarray, qlim: np.ndarray) -> np.ndarray:
    """``(2, n)``: lower bound and width of the box random configurations are drawn from, for
    joints ``revolute (n,)`` bool with limits ``qlim (2, n)``: the limits; unbounded revolute
    joints ``[-pi, pi]``, unbounded prismatic ones ``[-PRISMATIC_BOX, PRISMATIC_BOX]`` (also
    limits so wide that their width overflows, such as pinocchio's +-1.8e308 "no limit"); a
    joint bounded on one side only takes that width from its bound."""
    box = np.where(revolute, math.pi, PRISMATIC_BOX)
    has_lo, has_hi = np.isfinite(qlim[0]), np.isfinite(qlim[1])
    with np.errstate(over="ignore"):
        wide = has_lo & has_hi & ~np.isfinite(qlim[1] - qlim[0])
    has_lo, has_hi = has_lo & ~wide, has_hi & ~wide  # sampled as unbounded (inside them)
    # one bound: the default width from it (before: the default box cut at the bound,
    # zero wide, or outside the limit, where the bound lay outside that box)
    lo = np.where(has_lo, qlim[0], np.where(has_hi, qlim[1] - 2.0 * box, -box))
    hi = np.where(has_hi, qlim[1], np.where(has_lo, qlim[0] + 2.0 * box, box))
    return np.array([lo, hi - lo])
