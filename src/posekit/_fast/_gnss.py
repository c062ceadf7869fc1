"""Compiled GNSS kernels (numba, ``cache=True``): loops over the formulas of
:mod:`posekit.ops._gnss`, loaded lazily through :func:`posekit._fast.kernel` (the
``gnss_*`` names of :data:`posekit._fast._kernels.KERNELS` import this module on first use).

* ``gnss_satellites``: per (epoch, satellite), the satellite at transmit time (clock iterated,
  Kepler, orbit) and the clock-corrected pseudorange (positioning._satellites);
* ``gnss_model``: per (epoch, satellite), Sagnac, ENU geometry, Klobuchar, Saastamoinen,
  masks and weights at the current fixes (positioning._Model.at; the geodetic position and
  ``R_ECEF_ENU`` of each fix come from the numpy path, per epoch);
* ``gnss_wls_step``: per epoch, one weighted Gauss-Newton step through the closed-form 4x4
  normal equations (gnss.wls.wls_step with _lsq4).

The loops over iterations, RAIM and every mask and failure reason stay in numpy, shared by
both paths, so the verdicts are the numpy path's by construction. ``error_model="numpy"``,
no ``fastmath``: NaN and inf propagate as in numpy.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numba.extending import register_jitable

from posekit._fast._cache import cached_jit, formula_aware_cache
from posekit.ops import _gnss as _f

__all__ = ["KERNELS"]

for _g in (
    _f.wrap_half_week1, _f.nan_to_num1, _f.clock_poly, _f.kepler1, _f.satellite1, _f.sagnac1,
    _f.klobuchar1, _f.saastamoinen_zenith, _f.saastamoinen1, _f.model1, _f.ldl4,
    _f.ldl_solve4, _f.inverse4, _f.lorentz, _f.qmul4, _f.bancroft_roots1,
):  # fmt: skip
    register_jitable(error_model="numpy")(_g)

formula_aware_cache(__file__, _f.__file__)  # an edit of the formulas recompiles
_jit = cached_jit(nogil=True, error_model="numpy")


@_jit
def _satellites(tab: Any, idx: Any, week: Any, tow: Any, P: Any, l1: bool,
                pos: Any, rho: Any) -> None:  # fmt: skip
    last = tab.shape[1] - 1
    for i in range(idx.shape[0]):
        w, t = week[i], tow[i]
        for j in range(idx.shape[1]):
            k = idx[i, j] if idx[i, j] >= 0 else last
            f = (
                tab[0, k], tab[1, k], tab[2, k], tab[3, k], tab[4, k], tab[5, k], tab[6, k],
                tab[7, k], tab[8, k], tab[9, k], tab[10, k], tab[11, k], tab[12, k],
                tab[13, k], tab[14, k], tab[15, k], tab[16, k], tab[17, k], tab[18, k],
                tab[19, k], tab[20, k], tab[21, k], tab[22, k],
            )  # fmt: skip
            x, y, z, r = _f.satellite1(f, w, t, P[i, j], l1)
            pos[i, j, 0], pos[i, j, 1], pos[i, j, 2], rho[i, j] = x, y, z, r


def satellites(
    table: np.ndarray, idx: np.ndarray, week: np.ndarray, tow: np.ndarray, P: np.ndarray,
    l1: bool,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Satellites at transmission ``(T, S, 3)`` and corrected pseudoranges ``(T, S)``;
    ``table (23+, N + 1)``: the fields ``ephemeris.STATE_FIELDS`` of each record, a NaN last column."""
    T, S = idx.shape
    pos, rho = np.empty((T, S, 3)), np.empty((T, S))
    _satellites(
        np.ascontiguousarray(table, dtype=np.float64), np.ascontiguousarray(idx, np.int64),
        _epochs(week, T), _epochs(tow, T), np.ascontiguousarray(P, np.float64),
        l1, pos, rho,
    )  # fmt: skip
    return pos, rho


def _epochs(v: np.ndarray, T: int) -> np.ndarray:
    """A per-epoch ``(T,)`` or ``(T, 1)`` (or broadcast ``(1,)``) array as float64 ``(T,)``."""
    return np.ascontiguousarray(np.broadcast_to(np.asarray(v, np.float64).reshape(-1), (T,)))


@_jit
def _model(
    sat0: Any, x: Any, R: Any, llh: Any, tow: Any, rho: Any, valid: Any, sig: Any, ion: Any,
    iono: int, tropo: bool, sagnac: bool, humidity: float, mask: float, sat: Any, out: Any,
) -> None:  # fmt: skip
    ionc = (ion[0], ion[1], ion[2], ion[3], ion[4], ion[5], ion[6], ion[7])
    for i in range(sat0.shape[0]):
        xi = (x[i, 0], x[i, 1], x[i, 2])
        Ri = (R[i, 0, 0], R[i, 0, 1], R[i, 0, 2], R[i, 1, 0], R[i, 1, 1], R[i, 1, 2],
              R[i, 2, 0], R[i, 2, 1], R[i, 2, 2])  # fmt: skip
        lat, lon = llh[i, 0], llh[i, 1]
        zenith = _f.saastamoinen_zenith(lat, llh[i, 2], humidity) if tropo else 0.0
        for j in range(sat0.shape[1]):
            s = (sat0[i, j, 0], sat0[i, j, 1], sat0[i, j, 2])
            sx, sy, sz, az, el, di, dt, _, w = _f.model1(
                s, xi, Ri, lat, lon, zenith, tow[i], ionc, iono, tropo, sagnac, sig[i, j]
            )
            use = valid[i, j] and el >= mask and math.isfinite(di) and math.isfinite(dt)
            sat[i, j, 0], sat[i, j, 1], sat[i, j, 2] = sx, sy, sz
            out[0, i, j], out[1, i, j], out[2, i, j], out[3, i, j] = az, el, di, dt
            out[4, i, j] = rho[i, j] - di - dt if use else math.nan
            out[5, i, j] = w if use else 0.0


def model(
    sat0: np.ndarray, x: np.ndarray, R: np.ndarray, llh: np.ndarray, tow: np.ndarray,
    rho: np.ndarray, valid: np.ndarray, sig: np.ndarray, ion: np.ndarray, iono: int,
    tropo: bool, sagnac: bool, humidity: float, mask: float,
) -> dict[str, np.ndarray]:  # fmt: skip
    """positioning._Model.at's dictionary from the compiled loop (``R (n, 3, 3)`` and
    ``llh (n, 3)`` of the fixes ``x (n, 3)`` from the numpy path)."""
    n, S = rho.shape
    sat, out = np.empty((n, S, 3)), np.empty((6, n, S))
    c = np.ascontiguousarray
    _model(
        c(sat0, np.float64), c(x, np.float64), c(R, np.float64), c(llh, np.float64),
        c(tow, np.float64), c(rho, np.float64), c(valid, np.bool_), c(sig, np.float64),
        c(ion, np.float64), iono, tropo, sagnac, float(humidity), float(mask), sat, out,
    )  # fmt: skip
    return {
        "sat": sat, "rho": out[4], "w": out[5], "az": out[0], "el": out[1], "iono": out[2],
        "tropo": out[3],
    }  # fmt: skip


@_jit
def _wls_step(S: Any, rho: Any, sw: Any, use: Any, x: Any, b: Any, dx: Any, sing: Any) -> None:
    for i in range(rho.shape[0]):
        n00 = n10 = n20 = n30 = n11 = n21 = n31 = n22 = n32 = n33 = 0.0
        y0 = y1 = y2 = y3 = 0.0
        for j in range(rho.shape[1]):
            d0, d1, d2 = S[i, j, 0] - x[i, 0], S[i, j, 1] - x[i, 1], S[i, j, 2] - x[i, 2]
            r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            s = sw[i, j]
            a0 = a1 = a2 = y = 0.0
            if use[i, j]:
                a0, a1, a2 = -d0 / r * s, -d1 / r * s, -d2 / r * s
                y = (rho[i, j] - r - b[i]) * s
            n00 += a0 * a0
            n10 += a1 * a0
            n20 += a2 * a0
            n30 += s * a0
            n11 += a1 * a1
            n21 += a2 * a1
            n31 += s * a1
            n22 += a2 * a2
            n32 += s * a2
            n33 += s * s
            y0 += a0 * y
            y1 += a1 * y
            y2 += a2 * y
            y3 += s * y
        N = (n00, n10, n20, n30, n11, n21, n31, n22, n32, n33)
        dx[i, 0], dx[i, 1], dx[i, 2], dx[i, 3], sing[i] = _f.ldl_solve4(
            N, (y0, y1, y2, y3), _f.STIFF
        )


def wls_step(
    S: np.ndarray, rho: np.ndarray, sw: np.ndarray, use: np.ndarray, x: np.ndarray,
    b: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """gnss.wls.wls_step compiled: the step ``(n, 4)`` and the singular screen ``(n,)``."""
    n = rho.shape[0]
    dx, sing = np.empty((n, 4)), np.empty(n, dtype=np.bool_)
    c = np.ascontiguousarray
    _wls_step(
        c(S, np.float64), c(rho, np.float64), c(sw, np.float64), c(use, np.bool_),
        c(x, np.float64), c(b, np.float64), dx, sing,
    )  # fmt: skip
    return dx, sing


@_jit
def _bancroft(S: Any, rho: Any, W: Any, c: Any, x: Any, b: Any, sing: Any) -> None:
    for i in range(rho.shape[0]):
        n00 = n10 = n20 = n30 = n11 = n21 = n31 = n22 = n32 = n33 = 0.0
        g0 = g1 = g2 = g3 = h0 = h1 = h2 = h3 = 0.0
        for j in range(rho.shape[1]):
            B0, B1, B2 = S[i, j, 0] - c[i, 0], S[i, j, 1] - c[i, 1], S[i, j, 2] - c[i, 2]
            B3, w = rho[i, j], W[i, j]
            sw = math.sqrt(w)
            a0, a1, a2, a3 = B0 * sw, B1 * sw, B2 * sw, B3 * sw
            n00 += a0 * a0
            n10 += a1 * a0
            n20 += a2 * a0
            n30 += a3 * a0
            n11 += a1 * a1
            n21 += a2 * a1
            n31 += a3 * a1
            n22 += a2 * a2
            n32 += a3 * a2
            n33 += a3 * a3
            alpha = 0.5 * (B0 * B0 + B1 * B1 + B2 * B2 - B3 * B3)
            e0, e1, e2, e3 = B0 * w, B1 * w, B2 * w, B3 * w
            g0 += e0 * alpha
            g1 += e1 * alpha
            g2 += e2 * alpha
            g3 += e3 * alpha
            h0 += e0
            h1 += e1
            h2 += e2
            h3 += e3
        q, singular = _f.inverse4((n00, n10, n20, n30, n11, n21, n31, n22, n32, n33), 1e10)
        r = _f.bancroft_roots1(q, (g0, g1, g2, g3), (h0, h1, h2, h3))
        for k in range(2):
            x[i, k, 0] = r[4 * k] + c[i, 0]
            x[i, k, 1] = r[4 * k + 1] + c[i, 1]
            x[i, k, 2] = r[4 * k + 2] + c[i, 2]
            b[i, k] = -r[4 * k + 3]
        sing[i] = singular


def bancroft_roots(
    S: np.ndarray, rho: np.ndarray, W: np.ndarray, c: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """gnss.bancroft.bancroft_roots compiled: ``x (n, 2, 3)``, ``b (n, 2)``, ``singular (n,)``."""
    n = rho.shape[0]
    x, b, sing = np.empty((n, 2, 3)), np.empty((n, 2)), np.empty(n, dtype=np.bool_)
    k = np.ascontiguousarray
    _bancroft(k(S, np.float64), k(rho, np.float64), k(W, np.float64), k(c, np.float64), x, b,
              sing)  # fmt: skip
    return x, b, sing


@_jit
def _dop(S: Any, x: Any, usable: Any, R: Any, out: Any, sing: Any) -> None:
    for i in range(S.shape[0]):
        n00 = n10 = n20 = n30 = n11 = n21 = n31 = n22 = n32 = n33 = 0.0
        for j in range(S.shape[1]):
            if not usable[i, j]:
                continue
            d0, d1, d2 = S[i, j, 0] - x[i, 0], S[i, j, 1] - x[i, 1], S[i, j, 2] - x[i, 2]
            r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            a0, a1, a2 = -d0 / r, -d1 / r, -d2 / r
            n00 += a0 * a0
            n10 += a1 * a0
            n20 += a2 * a0
            n30 += a0
            n11 += a1 * a1
            n21 += a2 * a1
            n31 += a1
            n22 += a2 * a2
            n32 += a2
            n33 += 1.0
        q, singular = _f.inverse4((n00, n10, n20, n30, n11, n21, n31, n22, n32, n33), 1e10)
        sing[i] = singular
        if singular:
            for k in range(5):
                out[k, i] = math.inf
            continue
        q00, q10, q20, _, q11, q21, _, q22, _, q33 = q
        Q = ((q00, q10, q20), (q10, q11, q21), (q20, q21, q22))
        enu = [0.0, 0.0, 0.0]
        for k in range(3):  # (R^T Q R)[k, k], in matmul's order: (R^T Q) first
            t0 = R[i, 0, k] * Q[0][0] + R[i, 1, k] * Q[1][0] + R[i, 2, k] * Q[2][0]
            t1 = R[i, 0, k] * Q[0][1] + R[i, 1, k] * Q[1][1] + R[i, 2, k] * Q[2][1]
            t2 = R[i, 0, k] * Q[0][2] + R[i, 1, k] * Q[1][2] + R[i, 2, k] * Q[2][2]
            enu[k] = t0 * R[i, 0, k] + t1 * R[i, 1, k] + t2 * R[i, 2, k]
        out[0, i] = math.sqrt(q00 + q11 + q22 + q33)
        out[1, i] = math.sqrt(q00 + q11 + q22)
        out[2, i] = math.sqrt(enu[0] + enu[1])
        out[3, i] = math.sqrt(enu[2])
        out[4, i] = math.sqrt(q33)


def dop(
    S: np.ndarray, x: np.ndarray, usable: np.ndarray, R: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """solve._dop compiled: GDOP, PDOP, HDOP, VDOP, TDOP ``(5, n)`` and ``singular (n,)``;
    ``R (n, 3, 3)``: ``R_ECEF_ENU`` at each fix (numpy path)."""
    n = x.shape[0]
    out, sing = np.empty((5, n)), np.empty(n, dtype=np.bool_)
    k = np.ascontiguousarray
    _dop(k(S, np.float64), k(x, np.float64), k(usable, np.bool_), k(R, np.float64), out, sing)
    return out, sing


KERNELS: dict[str, Callable[..., Any]] = {
    "gnss_satellites": satellites,
    "gnss_model": model,
    "gnss_wls_step": wls_step,
    "gnss_bancroft_roots": bancroft_roots,
    "gnss_dop": dop,
}
