"""Time vectors and scalar time scalings ``s(t) ∈ [0, 1]`` shared by joint and Cartesian paths,
and the one bound on what a trajectory call builds (:data:`MAX_BYTES`, :func:`sample_count`)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from posekit._array import as_array
from posekit.errors import InputError, digits

__all__ = ["MAX_BYTES", "quintic", "sample_count", "times"]

#: The most bytes of float64 arrays one trajectory call returns (2 GiB): the number of samples
#: times the numbers per sample (``jtraj``/``trapezoidal``/``mstraj``: ``1 + 3 n`` for ``t``,
#: ``q``, ``qd``, ``qdd`` of ``n`` joints; ``ctraj``: 16; ``time_scaling``: 3) times 8. A
#: count over it (``mstraj(dt=1e-9)``, ``jtraj(q0, q1, 10**9)``) is refused before anything is
#: allocated. 10⁷ samples of a 6-joint trajectory (1.5 GB, the CLI's most) pass. The peak
#: while building is 1.4x the output (jtraj) to 4x (ctraj on the screw), measured.
MAX_BYTES = 2**31


def _size(b: float) -> str:
    if not math.isfinite(b):
        return f"{b} bytes"
    for unit, power in (("EiB", 60), ("PiB", 50), ("TiB", 40), ("GiB", 30), ("MiB", 20)):
        if b >= 2**power:
            return f"{b / 2**power:.3g} {unit}"
    return f"{b:.0f} bytes"


def _count(x: float | int | np.integer[Any]) -> str:
    """A count for a message: digits grouped up to 10¹⁵, then 4 significant digits."""
    if isinstance(x, float | np.floating):
        return f"{x:.4g}"
    x = int(x)
    e = len(str(x)) - 1
    return f"{x:,}" if x < 10**15 else f"{x / 10**e:.3f}e{e}"


def sample_count(
    count: float | int | np.integer[Any],
    numbers: int,
    call: str | Callable[[], str],
    fix: str | Callable[[int], str],
) -> int:
    """``count`` (samples about to be built, ``numbers`` float64 each) as an int, or
    ``InputError`` when they would take more than :data:`MAX_BYTES` (NaN and inf counts
    included): naming ``call`` (the function and its parameter values; a callable is called
    only then), the count, the bytes and ``fix`` (what to change; a callable gets the most
    samples allowed)."""
    most = MAX_BYTES // (8 * max(numbers, 1))
    if count <= most:  # False for NaN
        return int(count)
    try:
        need = 8.0 * numbers * float(count)  # NaN: NaN bytes, inf: inf
    except OverflowError:  # an int past float range (10**400 samples)
        need = math.inf
    who = call() if callable(call) else call
    raise InputError(
        f"{who} would build {_count(count)} samples × {numbers:,} float64 ({_size(need)}), more than "
        f"posekit.trajectory.MAX_BYTES = {_size(MAX_BYTES)} allows ({most:,} samples here): "
        f"{fix(most) if callable(fix) else fix}"
    )


def times(t: Any, name: str = "t", numbers: int = 1, call: str = "times") -> np.ndarray:
    """``t`` as float64 times ``(T,)``: an int ``T ≥ 2`` gives ``T`` samples over ``[0, 1]``,
    an array must be finite and non-decreasing with ``t[-1] > t[0]``. Always a new array
    (a trajectory's ``t`` is never the caller's: writing to one leaves the other). ``T``
    samples of ``numbers`` float64 each must fit :data:`MAX_BYTES` (``call`` names the caller
    in the refusal)."""
    if isinstance(t, int | np.integer) and not isinstance(t, bool):
        if t < 2:
            raise InputError(f"expected at least 2 samples for {name}, got {int(t)}")
        n = sample_count(t, numbers, lambda: f"{call}({name}={_count(t)})", "pass fewer samples")
        return np.linspace(0.0, 1.0, n)
    arr = as_array(t, (), name)
    if arr.ndim != 1 or arr.size < 2:
        raise InputError(
            f"expected {name} as a number of samples or times of shape (T,) with T ≥ 2, "
            f"got shape {arr.shape}"
        )
    sample_count(
        len(arr), numbers, lambda: f"{call} at {len(arr):,} times {name}", "pass fewer times"
    )
    if not np.all(np.isfinite(arr)):
        raise InputError(f"expected finite times {name}, got NaN or inf entries")
    back = arr[1:] < arr[:-1]  # compared, not subtracted: a difference may overflow
    if back.any():
        k = int(np.flatnonzero(back)[0])
        raise InputError(
            f"expected non-decreasing times {name}, got {name}[{k + 1}] = {digits(arr[k + 1])} "
            f"< {name}[{k}] = {digits(arr[k])} (sort them first)"
        )
    first, last = float(arr[0]), float(arr[-1])
    if last <= first:
        raise InputError(f"expected {name}[-1] > {name}[0], got a zero duration")
    if last - first == math.inf:  # Python floats: inf, no warning
        raise InputError(
            f"expected a duration {name}[-1] − {name}[0] within float range, got "
            f"{digits(last)} − {digits(first)}"
        )
    return arr.copy()


def quintic(u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rest-to-rest quintic ``s(u) = 10u³ − 15u⁴ + 6u⁵`` on ``u ∈ [0, 1]`` and its first two
    derivatives with respect to ``u`` (zero velocity and acceleration at both ends)."""
    s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
    ds = 30.0 * u * u * (1.0 + u * (-2.0 + u))
    dds = 60.0 * u * (1.0 + u * (-3.0 + 2.0 * u))
    return s, ds, dds
