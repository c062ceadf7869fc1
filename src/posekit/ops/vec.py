"""Vector kernels shared by the other ops: robust norms and unit vectors, ``(..., k)``."""

from __future__ import annotations

import math

import numpy as np

from posekit._array import floats
from posekit._fast import kernel

__all__ = ["norm", "unit", "unit_one"]


def _scaled(v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    big = np.max(np.abs(v), axis=-1, initial=0.0)  # (k = 0: a norm 0, not numpy's ValueError)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = v / np.where(big == 0, 1.0, big)[..., None]
        return big, s, np.sqrt(np.einsum("...i,...i->...", s, s))


def norm(v: np.ndarray) -> np.ndarray:
    """Euclidean norm over the last axis without overflow or underflow (scaled by ``max |vᵢ|``).

    ``(1e200, 0, 0)`` -> 1e200 and ``(1e-200, 0, 0)`` -> 1e-200, where ``sqrt(Σ vᵢ²)`` gives inf
    and 0. NaN propagates; inf (or a norm beyond the float range) gives inf.
    """
    try:
        if v.ndim == 1:
            c = v.tolist()
            if any(x != x for x in c):  # NaN wins over inf, as in the batch path
                return np.float64(math.nan)
            return np.float64(math.hypot(*c))  # scaled internally, correctly rounded
    except AttributeError:  # a list: float64 (was "'list' object has no attribute 'ndim'")
        return norm(floats(v, "v"))
    with np.errstate(over="ignore", invalid="ignore"):
        n = np.sqrt(np.einsum("...i,...i->...", v, v))
        # the plain sum of squares is exact enough in [1e-146, 1e146]; outside it (or at 0, inf,
        # NaN) the scaled form decides, on that part of the batch only
        bad = ~((n > 1e-146) & (n < 1e146))
        if bad.any():
            big, _, m = _scaled(v[bad])
            n[bad] = np.where(np.isinf(big), np.inf, big * m)
    return n


def unit_one(c: list[float]) -> tuple[list[float] | None, float]:
    """One vector's ``(v / |v|, |v|)`` in Python floats (``math.hypot`` scales internally; the
    direction from the vector scaled by its largest entry); the direction is None (NaN) where
    the norm is 0 or an entry is NaN or inf (the norm NaN where one is NaN: NaN wins over inf)."""
    n = math.nan if any(x != x for x in c) else math.hypot(*c)
    if n == 0 or not all(math.isfinite(x) for x in c):
        return None, n
    big = max(abs(x) for x in c)
    s1 = [x / big for x in c]
    m = math.hypot(*s1)
    return [x / m for x in s1], n


def unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(v / |v|, |v|)``; the direction comes from the scaled vector, so it is right even where
    ``|v|`` overflows. Zero vectors give a NaN direction and norm 0 (callers refuse them by name)."""
    try:
        one = v.ndim == 1
    except AttributeError:  # a list: float64 (was "'list' object has no attribute 'ndim'")
        v = floats(v, "v")
        one = v.ndim == 1
    if one:  # one vector in Python floats
        d, n = unit_one(v.tolist())
        return (np.full(v.size, math.nan) if d is None else np.array(d)), np.float64(n)
    fast = kernel("unit", v.size)
    if fast is not None and (out := fast(v)) is not None:
        return out
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        n = np.sqrt(np.einsum("...i,...i->...", v, v))
        d = v / n[..., None]
        # the plain norm is exact enough in [1e-146, 1e146] (as in norm); the scaled form
        # serves the rest (0, inf, NaN, huge or tiny vectors), on that part of the batch only
        bad = ~((n > 1e-146) & (n < 1e146))
        if bad.any():
            big_b, s_b, n_b = _scaled(v[bad])
            d[bad] = s_b / n_b[..., None]
            n[bad] = np.where(np.isinf(big_b), np.inf, big_b * n_b)
    return d, n
