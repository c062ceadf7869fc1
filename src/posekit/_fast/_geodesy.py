"""Compiled geodesy batch kernels (numba): loops over the per-point formulas of
:mod:`posekit.ops._geodetic`, registered in :data:`posekit._fast._kernels.KERNELS`.

Each wrapper takes the checked float64 ``(..., 3)`` input and returns the result and a boolean
mask of the points the lean formula left out (``None`` when there are none); the caller redoes
those on the numpy path (which also refuses a latitude beyond ±90° with its message).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba
import numpy as np
from numba.extending import overload, register_jitable

from posekit._fast._cache import formula_aware_cache
from posekit.ops import _geodetic as _scalar
from posekit.ops._geodetic import ecef_from_geodetic3, geodetic_from_ecef3

__all__ = ["KERNELS"]

formula_aware_cache(__file__, _scalar.__file__)


@overload(_scalar.cbrt)
def _cbrt(v: Any) -> Any:
    def impl(v: Any) -> Any:
        return np.cbrt(v)  # libm's cbrt, as numpy's

    return impl


for _f in (_scalar.sincos_reduced, ecef_from_geodetic3, geodetic_from_ecef3):
    register_jitable(error_model="numpy")(_f)

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def _forward(g: Any, a: float, e2: float, e2m: float, degrees: bool, out: Any, bad: Any) -> int:
    nbad = 0
    for i in range(g.shape[0]):
        x, y, z, ok = ecef_from_geodetic3(g[i, 0], g[i, 1], g[i, 2], a, e2, e2m, degrees)
        out[i, 0], out[i, 1], out[i, 2] = x, y, z
        bad[i] = not ok
        nbad += not ok
    return nbad


@_jit
def _inverse(
    c: Any, a: float, e2: float, e2m: float, near: float, scale: float, prolate: bool,
    out: Any, bad: Any,
) -> int:  # fmt: skip
    nbad = 0
    for i in range(c.shape[0]):
        x, y, z = c[i, 0], c[i, 1], c[i, 2]
        lat, lon, h, ok = geodetic_from_ecef3(x, y, z, a, e2, e2m, near, scale, prolate)
        out[i, 0], out[i, 1], out[i, 2] = lat, lon, h
        bad[i] = not ok
        nbad += not ok
    return nbad


def _run(kern: Any, x: np.ndarray, *consts: Any) -> tuple[np.ndarray, np.ndarray | None]:
    rows = np.ascontiguousarray(x, dtype=np.float64).reshape(-1, 3)
    out = np.empty(x.shape)
    bad = np.empty(rows.shape[0], dtype=np.bool_)
    nbad = kern(rows, *consts, out.reshape(-1, 3), bad)
    return out, (bad.reshape(x.shape[:-1]) if nbad else None)


def ecef_from_geodetic(
    g: np.ndarray, a: float, e2: float, e2m: float, degrees: bool
) -> tuple[np.ndarray, np.ndarray | None]:
    """ECEF of geodetic ``g (..., 3)`` and the mask of points left to the numpy path."""
    return _run(_forward, g, a, e2, e2m, degrees)


def geodetic_from_ecef(
    c: np.ndarray, a: float, e2: float, e2m: float, near: float, scale: float, prolate: bool
) -> tuple[np.ndarray, np.ndarray | None]:
    """Geodetic of ECEF ``c (..., 3)`` and the mask of points left to the numpy path."""
    return _run(_inverse, c, a, e2, e2m, near, scale, prolate)


KERNELS: dict[str, Callable[..., Any]] = {
    "ecef_from_geodetic": ecef_from_geodetic,
    "geodetic_from_ecef": geodetic_from_ecef,
}
