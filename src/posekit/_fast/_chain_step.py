"""The damped step and the 2 pi wrap of the compiled LM solver (:mod:`posekit._fast._chain`):
``_step`` solves ``(J^T J + damp I) dq = J^T e`` by Cholesky, ``_wrap`` is
:func:`posekit.kinematics._chain_limits.wrap_to_limits` of one configuration. Imported only by
``_chain`` (numba loads with it), whose cache stamp includes this file.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from posekit._fast._cache import cached_jit

__all__ = ["TURN_LIMIT"]

_jit = cached_jit(nogil=True, error_model="numpy")
_TWO_PI = 2.0 * math.pi
#: posekit.kinematics._chain_limits.TURN_LIMIT, the 2 pi rule's (a test holds them equal).
TURN_LIMIT = 2.0**12


@_jit
def _step(J: Any, e: Any, damp: float, q: Any, out: Any, A: Any, g: Any) -> None:
    """``out[0] = q[0] + (J^T J + damp I)^-1 J^T e`` (``J = J[0]``) by Cholesky (``damp > 0``:
    positive definite); ``A (n, n)``, ``g (n,)``: scratch."""
    n = J.shape[2]
    for i in range(n):
        s = 0.0
        for k in range(6):
            s += J[0, k, i] * e[k]
        g[i] = s
        for j in range(i + 1):
            s = 0.0
            for k in range(6):
                s += J[0, k, i] * J[0, k, j]
            A[i, j] = s + damp if i == j else s
    for j in range(n):  # lower Cholesky factor in place
        s = A[j, j]
        for k in range(j):
            s -= A[j, k] * A[j, k]
        d = math.sqrt(s)
        A[j, j] = d
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s / d
    for i in range(n):  # L y = g
        s = g[i]
        for k in range(i):
            s -= A[i, k] * g[k]
        g[i] = s / A[i, i]
    for i in range(n - 1, -1, -1):  # L^T x = y
        s = g[i]
        for k in range(i + 1, n):
            s -= A[k, i] * g[k]
        g[i] = s / A[i, i]
    for i in range(n):
        out[0, i] = q[0, i] + g[i]


@_jit
def _round_even(x: float) -> float:
    """``np.round``: nearest integer, halves to even."""
    r = np.floor(x + 0.5)  # a float (math.floor gives an integer in numba)
    if r - x == 0.5 and r % 2.0 != 0.0:
        r -= 1.0
    return r


@_jit
def _wrap(q: Any, ref: Any, has_ref: bool, lim: Any, out: Any, tol: float) -> bool:
    """:func:`posekit.kinematics.chain.wrap_to_limits` of one ``q`` into ``out`` (limits widened
    by ``tol``); returns whether ``out`` lies within them."""
    inside = True
    for i in range(q.shape[0]):
        lo, hi, x = lim[0, i] - tol, lim[1, i] + tol, q[i]
        out[i] = x
        bounded = math.isfinite(lo) or math.isfinite(hi)
        if lim[2, i] > 0 and (has_ref or bounded):
            a = max(lo, -TURN_LIMIT)  # the turns within +-TURN_LIMIT (wrap_to_limits)
            b = min(hi, TURN_LIMIT)
            r = ref[i] if has_ref else x
            stays = x >= lo and x <= hi and abs(r - x) <= math.pi  # k = 0, exactly: x
            big = abs(x) > TURN_LIMIT and not stays
            y = math.atan2(math.sin(x), math.cos(x)) if big else x
            k = _round_even((r - y) / _TWO_PI)
            k_hi, k_lo = np.floor((b - y) / _TWO_PI), np.ceil((a - y) / _TWO_PI)
            if k > k_hi + 1:  # the nearest legal turn at once (wrap_to_limits' rule)
                k = k_hi
            elif k < k_lo - 1:
                k = k_lo
            c = y + _TWO_PI * k
            if c > b:
                c = c - _TWO_PI * np.ceil((c - b) / _TWO_PI)
            if c < a:
                c = c + _TWO_PI * np.ceil((a - c) / _TWO_PI)
            if c >= a and c <= b and not stays:
                out[i] = c
        if not (out[i] >= lo and out[i] <= hi):
            inside = False
    return inside
