"""AER (azimuth, elevation, slant range) of local ENU and NED coordinates, and back.

AER is ``(..., 3)`` = (azimuth clockwise from north in [0, 2π), elevation above the local
*ellipsoidal* horizon in [-π/2, π/2], slant range in metres); at the zenith the azimuth is 0.
Small components are never trimmed. ``degrees=True`` applies to every angle in and out.
These functions need no origin; the ones seen from an observer ``llh0`` (``aer_from_ecef``,
``aer_from_geodetic``, ``ecef_from_aer``, ``geodetic_from_aer``) compose them with the local
frames in :mod:`posekit.geodesy.local`, which re-exports everything here.
Reference formulas: the notes' §4.
"""

from __future__ import annotations

import math

import numpy as np

from posekit._array import as_array, first_index, index_text
from posekit._options import flag
from posekit.errors import OutOfRangeError
from posekit.geodesy._latitude import pole, top
from posekit.geodesy.ecef import _sincos, _sincos_one

__all__ = ["aer_from_enu", "aer_from_ned", "enu_from_aer", "ned_from_aer"]

_NED_FROM_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # R_ENU_NED
_ENU_FROM_NED_SIGNS = np.array([1.0, 1.0, -1.0])  # after swapping N and E


def aer_from_enu(p_ENU: object, *, degrees: bool = False) -> np.ndarray:
    """AER ``(..., 3)`` of ENU points: az = atan2(E, N) in [0, 2π), el = atan2(U, √(E²+N²)).

    The zenith (E = N = 0) gets azimuth 0; nothing is trimmed; the input is not modified. A
    point with a NaN or inf component is NaN in all three (as :func:`enu_from_aer`'s; pymap3d
    keeps the azimuth of ``(1, 2, NaN)``, which hides that the point is unknown). Points beyond
    ~1e±150 m, whose squares would overflow or underflow, take ``hypot``.
    """
    if degrees is not True and degrees is not False:
        degrees = flag(degrees, "degrees")
    p = as_array(p_ENU, (3,), "ENU points")
    full = 360.0 if degrees else 2.0 * math.pi
    scale = 180.0 / math.pi if degrees else 1.0
    if p.shape == (3,):  # one point: the same steps in Python floats, ~5x faster
        e, n, u = p.tolist()
        return np.array(_aer_one(e, n, u, full, scale))
    q = p.reshape(-1, 3)
    e, n, u = q[:, 0], q[:, 1], q[:, 2]
    with np.errstate(over="ignore", invalid="ignore"):
        horizontal = np.sqrt(e * e + n * n)
        rho = np.sqrt(horizontal * horizontal + u * u)
    unknown = None
    if q.shape[0] and not (rho.min() >= 2.0**-480 and rho.max() < math.inf):
        odd = ~((rho >= 2.0**-480) & (rho < math.inf))  # squares over/underflowed, 0, NaN, inf
        eo, no, uo = e[odd], n[odd], u[odd]  # on that part only: np.hypot is ~3x slower
        horizontal[odd] = ho = np.hypot(eo, no)
        rho[odd] = np.hypot(ho, uo)
        unknown = np.flatnonzero(odd)[~(np.isfinite(eo) & np.isfinite(no) & np.isfinite(uo))]
    az = np.arctan2(e, n) * scale
    az = np.where(az < 0, az + full, az + 0.0)  # + 0.0: -0 -> +0
    # a tiny negative azimuth rounds up to 2π; straight above or below (E = N = 0, whatever
    # the signs of the zeros: atan2(±0, -0) = ±π) the azimuth is 0 by convention
    az = np.where((az >= full) | ((e == 0) & (n == 0)), 0.0, az)
    out = np.stack([az, np.arctan2(u, horizontal) * scale, rho], -1)
    if unknown is not None:
        out[unknown] = np.nan
    return out.reshape(p.shape)


def _aer_one(e: float, n: float, u: float, full: float, scale: float) -> list[float]:
    """:func:`aer_from_enu` of one point in Python floats (IEEE operations, as numpy's)."""
    if not (math.isfinite(e) and math.isfinite(n) and math.isfinite(u)):
        return [math.nan, math.nan, math.nan]
    horizontal = math.sqrt(e * e + n * n)  # Python floats overflow to inf, silently
    rho = math.sqrt(horizontal * horizontal + u * u)
    if not 2.0**-480 <= rho < math.inf:
        horizontal = math.hypot(e, n)
        rho = math.hypot(horizontal, u)
    az = math.atan2(e, n) * scale
    az = az + full if az < 0 else az + 0.0
    if az >= full or (e == 0 and n == 0):
        az = 0.0
    return [az, math.atan2(u, horizontal) * scale, rho]


def _check_aer(a: np.ndarray, degrees: bool) -> tuple[np.ndarray, np.ndarray]:
    """Refuse a finite negative slant range or an elevation beyond ±90° (as latitudes are
    refused, with the value and its index, and with their slack: within 2^-23 rad beyond,
    e.g. float32's π/2, it is ±90°); return the mask of points with a non-finite component,
    which come out NaN, and the elevations held to ±90°."""
    el, rho = a[..., 1], a[..., 2]
    with np.errstate(invalid="ignore"):
        beyond = np.abs(el) > pole(degrees)  # ±inf too (NaN: False)
        steep = beyond & np.isfinite(el) & (np.abs(el) > top(degrees)) if beyond.any() else None
        behind = np.isfinite(rho) & (rho < 0)
    if behind.any():
        bad, index = float(rho[behind].flat[0]), first_index(behind) if behind.ndim else None
        raise OutOfRangeError(
            f"expected slant ranges ≥ 0, got {bad!r}{index_text(index)} (a negative range would "
            "mirror the point through the observer)",
            quantity="slant range",
            value=bad,
            allowed="≥ 0",
            index=index,
        )
    if steep is not None and steep.any():
        bad, index = float(el[steep].flat[0]), first_index(steep) if steep.ndim else None
        unit = "degrees" if degrees else "radians"
        msg = f"expected elevations in [-90°, 90°], got {bad!r} ({unit}){index_text(index)}"
        if not degrees and abs(bad) <= 90.0:
            msg += f"; if {bad!r} is in degrees, pass degrees=True"
        raise OutOfRangeError(
            msg + "; non-finite ones give NaN",
            quantity="elevation",
            value=bad,
            allowed="[-90°, 90°]",
            degrees=degrees,
            index=index,
        )
    if steep is not None:  # the slack's elevations are ±90° (inf: NaN points, below)
        el = np.clip(el, -pole(degrees), pole(degrees))
    return ~np.isfinite(a).all(axis=-1), el


def enu_from_aer(aer: object, *, degrees: bool = False) -> np.ndarray:
    """ENU ``(..., 3)`` of AER: E = ρ cos el sin az, N = ρ cos el cos az, U = ρ sin el.

    A negative range or an elevation beyond ±90° raises ``InputError`` (with the value and its
    index; within 2^-23 rad beyond, e.g. float32's π/2, it is ±90°); a point with a non-finite
    component is NaN.
    """
    if degrees is not True and degrees is not False:
        degrees = flag(degrees, "degrees")
    a = as_array(aer, (3,), "aer")
    if a.shape == (3,):  # one point in Python floats: ~20x faster, within 4 ulp of the batch
        az, el, rho = a.tolist()
        zenith = 90.0 if degrees else 0.5 * math.pi
        if math.isfinite(az + el + rho) and rho >= 0.0 and abs(el) <= zenith:
            sa, ca = _sincos_one(az, degrees)
            se, ce = _sincos_one(el, degrees)
            return np.array([rho * ce * sa, rho * ce * ca, rho * se])
    nonfinite, el = _check_aer(a, degrees)  # refusals, NaN points: the batch path
    s_az, c_az = _sincos(a[..., 0], degrees)
    s_el, c_el = _sincos(el, degrees)
    rho = a[..., 2]
    with np.errstate(invalid="ignore"):
        horizontal = rho * c_el
        out = np.stack([horizontal * s_az, horizontal * c_az, rho * s_el], -1)
    if nonfinite.any():
        out[nonfinite] = np.nan
    return out


def aer_from_ned(p_NED: object, *, degrees: bool = False) -> np.ndarray:
    """AER ``(..., 3)`` of NED points (el = atan2(-D, √(N²+E²)))."""
    p = as_array(p_NED, (3,), "NED points")  # (E, N, U) = (E, N, -D): exact, no 0 * inf
    return aer_from_enu(p[..., [1, 0, 2]] * _ENU_FROM_NED_SIGNS, degrees=degrees)


def ned_from_aer(aer: object, *, degrees: bool = False) -> np.ndarray:
    """NED ``(..., 3)`` of AER."""
    return enu_from_aer(aer, degrees=degrees) @ _NED_FROM_ENU
