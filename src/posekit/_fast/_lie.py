"""The compiled SE(3) exp and log (numba, ``cache=True``): plain loops over the per-element
formulas of :mod:`posekit.ops._scalar_lie`, the source the single-element path runs as Python.

Loaded by :mod:`posekit._fast._kernels` and merged into its ``KERNELS`` (the ``_scalar`` leaf
formulas are registered with numba by :mod:`posekit._fast._shared`, imported first); reached
only through :func:`posekit._fast.kernel`.
The disk cache is stamped with the formula files as well as this one, so an edit of
``_scalar_lie.py`` or ``_scalar.py`` recompiles (numba alone stamps only this file).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numba.extending import register_jitable

from posekit._fast import _shared  # noqa: F401  (registers the _scalar formulas first)
from posekit._fast._cache import cached_jit, formula_aware_cache
from posekit.ops import _scalar, _scalar_lie
from posekit.ops._scalar import HALF_ANGLE_POLY_MAX, half_angle_poly
from posekit.ops._scalar_lie import se3_exp12, se3_exp12_half, se3_log6

__all__ = ["KERNELS"]

for _f in (se3_exp12_half, se3_exp12, se3_log6):
    register_jitable(error_model="numpy")(_f)


formula_aware_cache(__file__, _scalar.__file__ or "", _scalar_lie.__file__ or "")
_jit = cached_jit(nogil=True, error_model="numpy")


@_jit
def _se3_exp(xi: Any, out: Any) -> None:
    for i in range(xi.shape[0]):
        e = xi[i]
        x, y, z = e[0], e[1], e[2]
        s = x * x + y * y + z * z
        if s <= HALF_ANGLE_POLY_MAX and np.isfinite(e[3] + e[4] + e[5]):
            ch, k = half_angle_poly(s)  # no libm call (as the SO(3) loop)
            m = se3_exp12_half(x, y, z, e[3], e[4], e[5], s, np.sqrt(s), ch, k)
        else:  # large angles, NaN, inf: libm, as the one-element path
            m = se3_exp12(x, y, z, e[3], e[4], e[5])
        o = out[i]
        for j in range(12):
            o[j] = m[j]
        if m[0] != m[0]:  # a non-finite twist: the whole element NaN, as the numpy path
            o[12], o[13], o[14], o[15] = m[0], m[0], m[0], m[0]
        else:
            o[12], o[13], o[14], o[15] = 0.0, 0.0, 0.0, 1.0


@_jit
def _se3_log(X: Any, out: Any) -> None:
    for i in range(X.shape[0]):
        m = X[i]
        v = se3_log6(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9], m[10], m[11])
        o = out[i]
        for j in range(6):
            o[j] = v[j]


def se3_exp(xi: np.ndarray) -> np.ndarray | None:
    """``exp`` of twists ``(..., 6)`` -> ``(..., 4, 4)``; None for another shape (numpy serves)."""
    if xi.shape[-1:] != (6,):
        return None
    out = np.empty(xi.shape[:-1] + (4, 4))
    _se3_exp(np.ascontiguousarray(xi, dtype=np.float64).reshape(-1, 6), out.reshape(-1, 16))
    return out


def se3_log(X: np.ndarray) -> np.ndarray | None:
    """``log`` of transforms ``(..., 4, 4)`` -> twists ``(..., 6)``; None for another shape."""
    if X.shape[-2:] != (4, 4):
        return None
    out = np.empty(X.shape[:-2] + (6,))
    _se3_log(np.ascontiguousarray(X, dtype=np.float64).reshape(-1, 16), out.reshape(-1, 6))
    return out


KERNELS: dict[str, Callable[..., Any]] = {"se3_exp": se3_exp, "se3_log": se3_log}
