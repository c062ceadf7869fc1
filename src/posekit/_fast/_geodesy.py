"""Compiled geodesy batch kernels (numba): loops over the per-point formulas of
:mod:`posekit.ops._geodetic`, registered in :data:`posekit._fast._kernels.KERNELS`.

Each direction is a few compiled passes over a block (arithmetic and sqrt, vectorised) with
the library calls between them: libm's, in the same compiled loop, for a batch under
:data:`HYBRID_AT` points; numpy's vectorised ufuncs from there (SVML on AVX-512 CPUs, where
libm's scalar calls made the all-compiled inverse slower than the numpy path from 10⁴ points).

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

#: Points per pass of the all-compiled loops: the per-point formula runs as separate loops over
#: a block (loop fission), so the arithmetic and sqrt stages vectorise (SIMD) and only the
#: library calls (tan, cbrt, atan2) stay scalar; 256 points keep the block's temporaries in L1.
#: The operations and their order are those of the one-point formula: the results are bit for
#: bit the same.
_LANES = 256
#: Points from which a batch runs its library calls as numpy's vectorised ufuncs between the
#: same compiled passes (``np.tan``, ``np.cbrt``, ``np.arctan2``: SVML on AVX-512 CPUs, 1.2-2 ns
#: a point against libm's ~15-20), in blocks of :data:`_BLOCK` points: the numpy path's
#: library calls (geodetic <-> ECEF measured bit for bit the numpy path's here; its ENU sums
#: go through BLAS). Below it, the fixed cost of the five calls a block (~5 µs) is not paid
#: back (measured in docs/performance.md).
HYBRID_AT = 1024
_BLOCK = 4096
_HALF_PI = math.pi / 2


@_jit
def _forward_reduce(
    g: Any, degrees: bool, t_lat: Any, k_lat: Any, t_lon: Any, k_lon: Any, bad: Any
) -> None:
    """Pass 1 of the forward over the rows of ``g``: range check and reduction (vectorised;
    NaN-free on left-out points, whose mask goes to ``bad``)."""
    for j in range(g.shape[0]):
        lat, lon = g[j, 0], g[j, 1]
        ok = forward_ok(lat, lon, degrees)
        bad[j] = not ok
        t_lat[j], k_lat[j] = reduce_half(lat if ok else 0.0, degrees)
        t_lon[j], k_lon[j] = reduce_half(lon if ok else 0.0, degrees)


@_jit
def _tan_libm(m: int, t_lat: Any, t_lon: Any) -> None:
    """The forward's library calls, libm's (a small batch)."""
    for j in range(m):
        t_lat[j] = math.tan(t_lat[j])
        t_lon[j] = math.tan(t_lon[j])


@_jit
def _forward_finish(
    g: Any, t_lat: Any, k_lat: Any, t_lon: Any, k_lon: Any, a: float, e2: float, e2m: float,
    degrees: bool, local: bool, m: Any, c: Any, out: Any, bad: Any,
) -> int:  # fmt: skip
    """Pass 2 (vectorised): sin/cos from the tangents, the ellipsoid, NaN on left-out points,
    and with ``local`` the local coordinates ``m (p − c)`` (the difference first: no
    cancellation); returns the number of left-out points."""
    nbad = 0
    for j in range(g.shape[0]):
        sphi, cphi = sincos_from_tan(t_lat[j], k_lat[j], g[j, 0], degrees)
        slam, clam = sincos_from_tan(t_lon[j], k_lon[j], g[j, 1], degrees)
        x, y, z = forward_finish(sphi, cphi, slam, clam, g[j, 2], a, e2, e2m)
        left = bad[j]
        nbad += left
        out[j, 0] = math.nan if left else x
        out[j, 1] = math.nan if left else y
        out[j, 2] = math.nan if left else z
    if local:
        m0, m1, m2, m3, m4, m5, m6, m7, m8 = (
            m[0, 0], m[0, 1], m[0, 2], m[1, 0], m[1, 1], m[1, 2], m[2, 0], m[2, 1], m[2, 2]
        )  # fmt: skip
        c0, c1, c2 = c[0], c[1], c[2]
        for j in range(g.shape[0]):
            dx, dy, dz = out[j, 0] - c0, out[j, 1] - c1, out[j, 2] - c2
            out[j, 0] = m0 * dx + m1 * dy + m2 * dz
            out[j, 1] = m3 * dx + m4 * dy + m5 * dz
            out[j, 2] = m6 * dx + m7 * dy + m8 * dz
    return nbad


@_jit
def _forward(
    g: Any, a: float, e2: float, e2m: float, degrees: bool, local: bool, m: Any, c: Any,
    out: Any, bad: Any,
) -> int:  # fmt: skip
    """ECEF of the points ``g``, or with ``local`` their local coordinates ``m (p − c)``
    (``m = R_ECEF_Lᵀ``, ``c = p0``: ENU/NED of one origin, in the same pass); all compiled,
    libm's tan (a batch under :data:`HYBRID_AT`)."""
    n, nbad = g.shape[0], 0
    t_lat, t_lon = np.empty(_LANES), np.empty(_LANES)
    k_lat, k_lon = np.empty(_LANES, np.int64), np.empty(_LANES, np.int64)
    for i0 in range(0, n, _LANES):
        e = min(i0 + _LANES, n)
        _forward_reduce(g[i0:e], degrees, t_lat, k_lat, t_lon, k_lon, bad[i0:e])
        _tan_libm(e - i0, t_lat, t_lon)
        nbad += _forward_finish(
            g[i0:e], t_lat, k_lat, t_lon, k_lon, a, e2, e2m, degrees, local, m, c, out[i0:e],
            bad[i0:e],
        )  # fmt: skip
    return nbad


def _forward_hybrid(
    g: Any, a: float, e2: float, e2m: float, degrees: bool, local: bool, m: Any, c: Any,
    out: Any, bad: Any,
) -> int:  # fmt: skip
    """:func:`_forward` with numpy's vectorised ``tan`` between the compiled passes (a batch of
    :data:`HYBRID_AT` points or more), in blocks of :data:`_BLOCK` points."""
    b = min(_BLOCK, g.shape[0])
    t_lat, t_lon = np.empty(b), np.empty(b)
    k_lat, k_lon = np.empty(b, np.int64), np.empty(b, np.int64)
    nbad = 0
    for i0 in range(0, g.shape[0], _BLOCK):
        e = min(i0 + _BLOCK, g.shape[0])
        gb, bb, k = g[i0:e], bad[i0:e], e - i0
        _forward_reduce(gb, degrees, t_lat, k_lat, t_lon, k_lon, bb)
        np.tan(t_lat[:k], out=t_lat[:k])
        np.tan(t_lon[:k], out=t_lon[:k])
        nbad += _forward_finish(
            gb, t_lat, k_lat, t_lon, k_lon, a, e2, e2m, degrees, local, m, c, out[i0:e], bb
        )
    return nbad


@_jit
def _inverse_start(
    c: Any, a: float, e2: float, e2m: float, near: float, prolate: bool, cu: Any, rs: Any,
    pps: Any, zzs: Any, zs: Any, bad: Any,
) -> None:  # fmt: skip
    """Pass 1 of the inverse over the rows of ``c`` (vectorised): up to the cube root's
    argument (``cu``), the left-out points' mask into ``bad``."""
    for j in range(c.shape[0]):
        cc, r, pp, zz, z, ok = inverse_start(c[j, 0], c[j, 1], c[j, 2], a, e2, e2m, near, prolate)
        cu[j], rs[j], pps[j], zzs[j], zs[j] = cc, r, pp, zz, z
        bad[j] = not ok


@_jit
def _inverse_finish(
    m: int, cu: Any, rs: Any, pps: Any, zzs: Any, zs: Any, e2: float, e2m: float, prolate: bool
) -> None:
    """Pass 2 (vectorised): from the cube roots ``cu`` to atan2's arguments (into ``cu``,
    ``rs``) and h/a (into ``pps``)."""
    for j in range(m):
        zk, rr, h = inverse_finish(cu[j], rs[j], pps[j], zzs[j], zs[j], e2, e2m, prolate)
        cu[j], rs[j], pps[j] = zk, rr, h


@_jit
def _inverse_store(
    c: Any, lat: Any, lon: Any, h: Any, scale: float, a: float, out: Any, bad: Any
) -> int:
    """Pass 3 (vectorised): the angles held to [−π/2, π/2] and [−π, π] (numpy's SIMD atan2
    may round 1 ulp past them, libm's does not: as the numpy path), scaled; NaN on left-out
    points; returns their number."""
    nbad = 0
    for j in range(c.shape[0]):
        left = bad[j]
        nbad += left
        la, lo = min(max(lat[j], -_HALF_PI), _HALF_PI), min(max(lon[j], -math.pi), math.pi)
        out[j, 0] = math.nan if left else la * scale
        out[j, 1] = math.nan if left else lo * scale
        out[j, 2] = math.nan if left else h[j] * a
    return nbad


@_jit
def _inverse(
    c: Any, a: float, e2: float, e2m: float, near: float, scale: float, prolate: bool,
    out: Any, bad: Any,
) -> int:  # fmt: skip
    """Geodetic of the ECEF points ``c``, all compiled, libm's cbrt and atan2 (a batch under
    :data:`HYBRID_AT`)."""
    n, nbad = c.shape[0], 0
    cu, rs, pps = np.empty(_LANES), np.empty(_LANES), np.empty(_LANES)
    zzs, zs, lon = np.empty(_LANES), np.empty(_LANES), np.empty(_LANES)
    for i0 in range(0, n, _LANES):
        e = min(i0 + _LANES, n)
        cb = c[i0:e]
        _inverse_start(cb, a, e2, e2m, near, prolate, cu, rs, pps, zzs, zs, bad[i0:e])
        for j in range(e - i0):
            cu[j] = cbrt(cu[j])
        _inverse_finish(e - i0, cu, rs, pps, zzs, zs, e2, e2m, prolate)
        for j in range(e - i0):  # the library calls
            cu[j] = math.atan2(cu[j], rs[j])
            lon[j] = math.atan2(cb[j, 1], cb[j, 0])
        nbad += _inverse_store(cb, cu, lon, pps, scale, a, out[i0:e], bad[i0:e])
    return nbad


def _inverse_hybrid(
    c: Any, a: float, e2: float, e2m: float, near: float, scale: float, prolate: bool,
    out: Any, bad: Any,
) -> int:  # fmt: skip
    """:func:`_inverse` with numpy's vectorised ``cbrt`` and ``arctan2`` between the compiled
    passes (a batch of :data:`HYBRID_AT` points or more), in blocks of :data:`_BLOCK` points."""
    b = min(_BLOCK, c.shape[0])
    cu, rs, pps, zzs, zs, lat, lon = (np.empty(b) for _ in range(7))
    nbad = 0
    for i0 in range(0, c.shape[0], _BLOCK):
        e = min(i0 + _BLOCK, c.shape[0])
        cb, bb, k = c[i0:e], bad[i0:e], e - i0
        _inverse_start(cb, a, e2, e2m, near, prolate, cu, rs, pps, zzs, zs, bb)
        np.cbrt(cu[:k], out=cu[:k])
        _inverse_finish(k, cu, rs, pps, zzs, zs, e2, e2m, prolate)
        np.arctan2(cu[:k], rs[:k], out=lat[:k])
        np.arctan2(cb[:, 1], cb[:, 0], out=lon[:k])
        nbad += _inverse_store(cb, lat, lon, pps, scale, a, out[i0:e], bb)
    return nbad


def _run(
    kern: Any, hybrid: Any, x: np.ndarray, *consts: Any
) -> tuple[np.ndarray, np.ndarray | None]:
    rows = np.ascontiguousarray(x, dtype=np.float64).reshape(-1, 3)
    out = np.empty(x.shape)
    bad = np.empty(rows.shape[0], dtype=np.bool_)
    if rows.shape[0] < HYBRID_AT:
        nbad = kern(rows, *consts, out.reshape(-1, 3), bad)
    else:
        with np.errstate(all="ignore"):  # left-out points (NaN, inf, 0) pass through the ufuncs
            nbad = hybrid(rows, *consts, out.reshape(-1, 3), bad)
    return out, (bad.reshape(x.shape[:-1]) if nbad else None)


_EYE, _ZERO = np.eye(3), np.zeros(3)


def ecef_from_geodetic(
    g: np.ndarray, a: float, e2: float, e2m: float, degrees: bool
) -> tuple[np.ndarray, np.ndarray | None]:
    """ECEF of geodetic ``g (..., 3)`` and the mask of points left to the numpy path."""
    return _run(
        _forward, _forward_hybrid, g, a, e2, e2m, bool(degrees), False, _EYE, _ZERO
    )  # bool: no new
    # specialisation (a ~3-5 s compile) for degrees=1, None or np.True_


def local_from_geodetic(
    g: np.ndarray, a: float, e2: float, e2m: float, degrees: bool, m: np.ndarray, p0: np.ndarray
) -> tuple[np.ndarray, np.ndarray | None]:
    """``m (ecef(g) − p0)`` for geodetic ``g (..., 3)``, ``m (3, 3)`` (``R_ECEF_Lᵀ`` of one
    origin), ``p0 (3,)``, and the mask of points left to the numpy path; one pass, no ECEF
    temporaries. The sums in ``m``'s row order, as the numpy path's product."""
    return _run(_forward, _forward_hybrid, g, a, e2, e2m, bool(degrees), True, m, p0)


def geodetic_from_ecef(
    c: np.ndarray, a: float, e2: float, e2m: float, near: float, scale: float, prolate: bool
) -> tuple[np.ndarray, np.ndarray | None]:
    """Geodetic of ECEF ``c (..., 3)`` and the mask of points left to the numpy path."""
    return _run(_inverse, _inverse_hybrid, c, a, e2, e2m, near, scale, prolate)


KERNELS: dict[str, Callable[..., Any]] = {
    "ecef_from_geodetic": ecef_from_geodetic,
    "geodetic_from_ecef": geodetic_from_ecef,
    "local_from_geodetic": local_from_geodetic,
}
