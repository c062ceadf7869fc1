"""Time vectors and scalar time scalings ``s(t) ∈ [0, 1]`` shared by joint and Cartesian paths."""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit._array import as_array
from posekit.errors import InputError, digits

__all__ = ["quintic", "times"]


def times(t: Any, name: str = "t") -> np.ndarray:
    """``t`` as float64 times ``(T,)``: an int ``T ≥ 2`` gives ``T`` samples over ``[0, 1]``,
    an array must be finite and non-decreasing with ``t[-1] > t[0]``. Always a new array
    (a trajectory's ``t`` is never the caller's: writing to one leaves the other)."""
    if isinstance(t, int | np.integer) and not isinstance(t, bool):
        if t < 2:
            raise InputError(f"expected at least 2 samples for {name}, got {int(t)}")
        return np.linspace(0.0, 1.0, int(t))
    arr = as_array(t, (), name)
    if arr.ndim != 1 or arr.size < 2:
        raise InputError(
            f"expected {name} as a number of samples or times of shape (T,) with T ≥ 2, "
            f"got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise InputError(f"expected finite times {name}, got NaN or inf entries")
    step = np.diff(arr)
    if np.any(step < 0):
        k = int(np.flatnonzero(step < 0)[0])
        raise InputError(
            f"expected non-decreasing times {name}, got {name}[{k + 1}] = {digits(arr[k + 1])} "
            f"< {name}[{k}] = {digits(arr[k])} (sort them first)"
        )
    if arr[-1] <= arr[0]:
        raise InputError(f"expected {name}[-1] > {name}[0], got a zero duration")
    return arr.copy()


def quintic(u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rest-to-rest quintic ``s(u) = 10u³ − 15u⁴ + 6u⁵`` on ``u ∈ [0, 1]`` and its first two
    derivatives with respect to ``u`` (zero velocity and acceleration at both ends)."""
    s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
    ds = 30.0 * u * u * (1.0 + u * (-2.0 + u))
    dds = 60.0 * u * (1.0 + u * (-3.0 + 2.0 * u))
    return s, ds, dds
