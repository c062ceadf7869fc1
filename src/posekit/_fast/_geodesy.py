"""Compiled geodesy batch kernels (numba): loops over the per-point formulas of
:mod:`posekit.ops._geodetic`, registered in :data:`posekit._fast._kernels.KERNELS`.

The forward loop also serves ENU/NED of one origin (``local_from_geodetic``: ``R_ECEF_Lᵀ (p −
p0)`` in the same pass, no ECEF temporaries). Each wrapper takes the checked float64
``(..., 3)`` input and returns the result and a boolean
mask of the points the lean formula left out (``None`` when there are none); the caller redoes
those on the numpy path (which also refuses a latitude beyond ±90° with its message).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numba.extending import overload, register_jitable

from posekit._fast._cache import cached_jit, formula_aware_cache
from posekit.ops import _geodetic as _scalar
from posekit.ops._geodetic import (
    cbrt,
    ecef_from_geodetic3,
    forward_finish,
    forward_ok,
    geodetic_from_ecef3,
    inverse_finish,
    inverse_start,
    reduce_half,
    sincos_from_tan,
)

__all__ = ["KERNELS"]

formula_aware_cache(__file__, _scalar.__file__)


@overload(_scalar.cbrt)
def _cbrt(v: Any) -> Any:
    def impl(v: Any) -> Any:
        return np.cbrt(v)  # libm's cbrt (numpy's too, except its SVML code on AVX-512 CPUs)

    return impl


for _f in (
    _scalar.reduce_half,
    _scalar.sincos_from_tan,
    _scalar.sincos_reduced,
    _scalar.forward_ok,
    _scalar.forward_finish,
    _scalar.inverse_start,
    _scalar.inverse_finish,
    ecef_from_geodetic3,
    geodetic_from_ecef3,
):
    register_jitable(error_model="numpy")(_f)

_jit = cached_jit(nogil=True, error_model="numpy")

#: Points per pass: the per-point formula runs as separate loops over a block (loop fission),
#: so the arithmetic and sqrt stages vectorise (SIMD) and only the library calls (tan, cbrt,
#: atan2) stay scalar; 256 points keep the block's temporaries in L1. The operations and their
#: order are those of the one-point formula: the results are bit for bit the same.
_LANES = 256


@_jit
def _forward(
    g: Any, a: float, e2: float, e2m: float, degrees: bool, local: bool, m: Any, c: Any,
    out: Any, bad: Any,
) -> int:  # fmt: skip
    """ECEF of the points ``g``, or with ``local`` their local coordinates ``m (p − c)``
    (``m = R_ECEF_Lᵀ``, ``c = p0``: ENU/NED of one origin, in the same pass)."""
    n, nbad = g.shape[0], 0
    m0, m1, m2, m3, m4, m5, m6, m7, m8 = (
        m[0, 0], m[0, 1], m[0, 2], m[1, 0], m[1, 1], m[1, 2], m[2, 0], m[2, 1], m[2, 2]
    )  # fmt: skip
    c0, c1, c2 = c[0], c[1], c[2]
    t_lat, t_lon = np.empty(_LANES), np.empty(_LANES)
    k_lat, k_lon = np.empty(_LANES, np.int64), np.empty(_LANES, np.int64)
    for i0 in range(0, n, _LANES):
        m = min(_LANES, n - i0)
        for j in range(m):  # vectorised: range check and reduction (NaN-free on left-out points)
            lat, lon = g[i0 + j, 0], g[i0 + j, 1]
            ok = forward_ok(lat, lon, degrees)
            bad[i0 + j] = not ok
            t_lat[j], k_lat[j] = reduce_half(lat if ok else 0.0, degrees)
            t_lon[j], k_lon[j] = reduce_half(lon if ok else 0.0, degrees)
        for j in range(m):  # the library calls
            t_lat[j] = math.tan(t_lat[j])
            t_lon[j] = math.tan(t_lon[j])
        for j in range(m):  # vectorised: sin/cos from the tangents, the ellipsoid
            i = i0 + j
            sphi, cphi = sincos_from_tan(t_lat[j], k_lat[j], g[i, 0], degrees)
            slam, clam = sincos_from_tan(t_lon[j], k_lon[j], g[i, 1], degrees)
            x, y, z = forward_finish(sphi, cphi, slam, clam, g[i, 2], a, e2, e2m)
            left = bad[i]
            nbad += left
            out[i, 0] = math.nan if left else x
            out[i, 1] = math.nan if left else y
            out[i, 2] = math.nan if left else z
        for j in range(m if local else 0):  # m (p − p0), the difference first (no cancellation)
            i = i0 + j
            dx, dy, dz = out[i, 0] - c0, out[i, 1] - c1, out[i, 2] - c2
            out[i, 0] = m0 * dx + m1 * dy + m2 * dz
            out[i, 1] = m3 * dx + m4 * dy + m5 * dz
            out[i, 2] = m6 * dx + m7 * dy + m8 * dz
    return nbad


@_jit
def _inverse(
    c: Any, a: float, e2: float, e2m: float, near: float, scale: float, prolate: bool,
    out: Any, bad: Any,
) -> int:  # fmt: skip
    n, nbad = c.shape[0], 0
    cu, rs, pps = np.empty(_LANES), np.empty(_LANES), np.empty(_LANES)
    zzs, zs = np.empty(_LANES), np.empty(_LANES)
    for i0 in range(0, n, _LANES):
        m = min(_LANES, n - i0)
        for j in range(m):  # vectorised: up to the cube root's argument
            i = i0 + j
            cc, r, pp, zz, z, ok = inverse_start(
                c[i, 0], c[i, 1], c[i, 2], a, e2, e2m, near, prolate
            )
            cu[j], rs[j], pps[j], zzs[j], zs[j] = cc, r, pp, zz, z
            bad[i] = not ok
        for j in range(m):
            cu[j] = cbrt(cu[j])
        for j in range(m):  # vectorised: from the cube root to atan2's arguments and h
            zk, rr, h = inverse_finish(cu[j], rs[j], pps[j], zzs[j], zs[j], e2, e2m, prolate)
            cu[j], rs[j], pps[j] = zk, rr, h
        for j in range(m):  # the library calls; left-out points NaN
            i = i0 + j
            left = bad[i]
            nbad += left
            out[i, 0] = math.nan if left else math.atan2(cu[j], rs[j]) * scale
            out[i, 1] = math.nan if left else math.atan2(c[i, 1], c[i, 0]) * scale
            out[i, 2] = math.nan if left else pps[j] * a
    return nbad


def _run(kern: Any, x: np.ndarray, *consts: Any) -> tuple[np.ndarray, np.ndarray | None]:
    rows = np.ascontiguousarray(x, dtype=np.float64).reshape(-1, 3)
    out = np.empty(x.shape)
    bad = np.empty(rows.shape[0], dtype=np.bool_)
    nbad = kern(rows, *consts, out.reshape(-1, 3), bad)
    return out, (bad.reshape(x.shape[:-1]) if nbad else None)


_EYE, _ZERO = np.eye(3), np.zeros(3)


def ecef_from_geodetic(
    g: np.ndarray, a: float, e2: float, e2m: float, degrees: bool
) -> tuple[np.ndarray, np.ndarray | None]:
    """ECEF of geodetic ``g (..., 3)`` and the mask of points left to the numpy path."""
    return _run(_forward, g, a, e2, e2m, bool(degrees), False, _EYE, _ZERO)  # bool: no new
    # specialisation (a ~3-5 s compile) for degrees=1, None or np.True_


def local_from_geodetic(
    g: np.ndarray, a: float, e2: float, e2m: float, degrees: bool, m: np.ndarray, p0: np.ndarray
) -> tuple[np.ndarray, np.ndarray | None]:
    """``m (ecef(g) − p0)`` for geodetic ``g (..., 3)``, ``m (3, 3)`` (``R_ECEF_Lᵀ`` of one
    origin), ``p0 (3,)``, and the mask of points left to the numpy path; one pass, no ECEF
    temporaries. The sums in ``m``'s row order, as the numpy path's product."""
    return _run(_forward, g, a, e2, e2m, bool(degrees), True, m, p0)


def geodetic_from_ecef(
    c: np.ndarray, a: float, e2: float, e2m: float, near: float, scale: float, prolate: bool
) -> tuple[np.ndarray, np.ndarray | None]:
    """Geodetic of ECEF ``c (..., 3)`` and the mask of points left to the numpy path."""
    return _run(_inverse, c, a, e2, e2m, near, scale, prolate)


KERNELS: dict[str, Callable[..., Any]] = {
    "ecef_from_geodetic": ecef_from_geodetic,
    "geodetic_from_ecef": geodetic_from_ecef,
    "local_from_geodetic": local_from_geodetic,
}
