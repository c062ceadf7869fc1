"""Local tangent frames ENU and NED as posekit ``SE3`` frames; AER seen from an observer.

``enu_frame(llh0)`` is ``X_ECEF_ENU`` labelled ``("ECEF", "ENU")``: its rotation ``R_ECEF_ENU``
has the unit east, north and up vectors in ECEF as columns, its translation is the ECEF position
of the origin *including* ``h0``. Up is the ellipsoid normal at the **geodetic** latitude (not
the geocentric one). So a point's local coordinates read as composition:

    p_ENU = enu_frame(llh0).inv().apply(p_ECEF)        # = R_ECEF_ENUᵀ (p_ECEF - p0)

and the conversion functions below are those one-liners (with a fused kernel underneath that is
tested equal). NED = (north, east, down). Free vectors (velocities, baselines, covariance
axes) use the rotation only: ``*_vector`` functions, or ``rotation_ecef_enu``.

AER ``(..., 3)`` = (azimuth, elevation, slant range) of local coordinates is
:mod:`posekit.geodesy.aer` (re-exported here); the observer functions below compose it with
the ENU frame. Reference formulas: the notes' §4, GeographicLib ``LocalCartesian``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from posekit._array import as_array, blocked
from posekit._fast import kernel
from posekit._options import flag
from posekit.errors import InputError, LatitudeError
from posekit.geodesy._latitude import latitude_error, of_origins, to_poles
from posekit.geodesy.aer import (
    _NED_FROM_ENU,
    aer_from_enu,
    aer_from_ned,
    enu_from_aer,
    ned_from_aer,
)
from posekit.geodesy.ecef import (
    _BLOCK,
    _check_ellipsoid,
    _sincos,
    _sincos_one,
    ecef_from_geodetic,
    ecef_of_sincos,
    geodetic_from_ecef,
)
from posekit.geodesy.ellipsoid import WGS84, Ellipsoid
from posekit.groups import SE3
from posekit.ops import se3, so3

__all__ = [
    "aer_from_ecef",
    "aer_from_enu",
    "aer_from_geodetic",
    "aer_from_ned",
    "ecef_from_aer",
    "ecef_from_enu",
    "ecef_from_enu_vector",
    "ecef_from_ned",
    "ecef_from_ned_vector",
    "enu_frame",
    "enu_from_aer",
    "enu_from_ecef",
    "enu_from_ecef_vector",
    "enu_from_geodetic",
    "geodetic_from_aer",
    "geodetic_from_enu",
    "geodetic_from_ned",
    "ned_frame",
    "ned_from_aer",
    "ned_from_ecef",
    "ned_from_ecef_vector",
    "ned_from_geodetic",
    "rotation_ecef_enu",
    "rotation_ecef_ned",
]


def rotation_ecef_enu(
    llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """``R_ECEF_ENU (..., 3, 3)`` for origins ``llh0 (..., 3)`` (h0 unused): columns E, N, U.

    ``v_ECEF = R_ECEF_ENU @ v_ENU``; the transpose maps ECEF vectors to ENU (the notes' §4
    matrix, whose rows are E, N, U). The rotation depends only on the geodetic latitude and
    longitude, not on the ellipsoid: ``ellipsoid`` is accepted (and type-checked) so that
    every local-frame function takes the same keywords.
    """
    if degrees is not True and degrees is not False:
        degrees = flag(degrees, "degrees")
    _check_ellipsoid(ellipsoid)
    g = as_array(llh0, (3,), "llh0")
    if g.shape == (3,):  # one origin: math module, ~20x faster (refusals and NaN: below)
        phi, lam = float(g[0]), float(g[1])
        if math.isfinite(phi + lam) and abs(phi) <= (90.0 if degrees else 0.5 * math.pi):
            sp, cp = _sincos_one(phi, degrees)
            sl, cl = _sincos_one(lam, degrees)
            return np.array(_enu9(sp, cp, sl, cl)).reshape(3, 3)
    lat = to_poles(g[..., 0], degrees)  # the point conversions' refusal, poles and slack
    sphi, cphi = _sincos(lat, degrees)
    slam, clam = _sincos(g[..., 1], degrees)
    zero = np.zeros_like(sphi)
    cols = [-slam, clam, zero, -sphi * clam, -sphi * slam, cphi, cphi * clam, cphi * slam, sphi]
    R = np.stack(cols, -1).reshape(g.shape[:-1] + (3, 3)).swapaxes(-1, -2).copy()
    R[_unknown(g)] = np.nan  # a NaN or inf latitude or longitude: the whole rotation NaN
    return R


def _unknown(g: np.ndarray) -> np.ndarray:
    """``(...)`` bool: origins ``g (..., 3)`` whose latitude or longitude is NaN or inf (their
    frame is unknown: every entry NaN, as conventions.md promises for a NaN rotation)."""
    with np.errstate(invalid="ignore"):
        return ~np.isfinite(g[..., 0] + g[..., 1])


def _enu9(sp: float, cp: float, sl: float, cl: float) -> tuple[float, ...]:
    """``R_ECEF_ENU`` row-major in Python floats (columns E, N, U) from sin/cos of φ and λ."""
    return (-sl, -sp * cl, cp * cl, cl, -sp * sl, cp * sl, 0.0, cp, sp)


def rotation_ecef_ned(
    llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """``R_ECEF_NED (..., 3, 3)`` for origins ``llh0 (..., 3)``: columns N, E, D (D = -U).

    Depends only on the geodetic latitude and longitude; ``ellipsoid`` as in
    :func:`rotation_ecef_enu`.
    """
    return rotation_ecef_enu(llh0, ellipsoid=ellipsoid, degrees=degrees) @ _NED_FROM_ENU


def enu_frame(llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False) -> SE3:
    """``X_ECEF_ENU``: the ENU frame at geodetic ``llh0 (..., 3)``, labelled ("ECEF", "ENU")."""
    R_ECEF_ENU = rotation_ecef_enu(llh0, degrees=degrees)
    p_ECEF_ENU = ecef_from_geodetic(llh0, ellipsoid=ellipsoid, degrees=degrees)
    return _frame(R_ECEF_ENU, p_ECEF_ENU, llh0, "ENU")


def ned_frame(llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False) -> SE3:
    """``X_ECEF_NED``: the NED frame at geodetic ``llh0 (..., 3)``, labelled ("ECEF", "NED")."""
    R_ECEF_NED = rotation_ecef_ned(llh0, degrees=degrees)
    p_ECEF_NED = ecef_from_geodetic(llh0, ellipsoid=ellipsoid, degrees=degrees)
    return _frame(R_ECEF_NED, p_ECEF_NED, llh0, "NED")


def _frame(R: np.ndarray, p: np.ndarray, llh0: object, name: str) -> SE3:
    """``X_ECEF_<name>`` from its rotation and origin; a whole NaN element where the origin's
    latitude or longitude is NaN or inf (the origin's Z alone would stay finite)."""
    X = se3.from_rt(R, p)
    unknown = _unknown(np.asarray(llh0, dtype=np.float64))
    if unknown.any():
        X[unknown] = np.nan
    return SE3._unchecked(X, ("ECEF", name))


def _minus(p: np.ndarray, p0: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``p − p0`` (into ``out``, else a new array) for points ``p (..., 3)`` and origins ``p0``.
    One origin ``(3,)`` goes column by column in three long loops: numpy's broadcast runs one
    3-element loop per row, 2.5-5x slower from 10³ rows."""
    if p0.shape != (3,) or p.ndim < 2:
        return np.subtract(p, p0, out=out)
    d = np.empty(p.shape) if out is None else out
    np.subtract(p.reshape(-1, 3).T, p0[:, None], out=d.reshape(-1, 3).T, order="C")
    return d


def _rotate_t(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``Rᵀ v`` for ``R (..., 3, 3)``, ``v (..., 3)`` (:func:`posekit.ops.so3.apply`: compiled
    with ``posekit[fast]``; on numpy, one origin's product by BLAS in blocks, as
    :func:`posekit.ops.so3.rotate_rows`: one product over 10⁷ rows spins OpenBLAS threads)."""
    return so3.apply(np.swapaxes(R, -1, -2), v)


def _broadcast(p: np.ndarray, g: np.ndarray, name: str) -> None:
    try:
        np.broadcast_shapes(p.shape, g.shape)
    except ValueError:
        raise InputError(
            f"{name} of shape {p.shape} and origins llh0 of shape {g.shape} do not broadcast"
        ) from None


def _one_origin(
    g0: list[float], ned: bool, ell: Ellipsoid, degrees: bool
) -> tuple[tuple[float, ...], tuple[float, float, float]] | None:
    """``R_ECEF_L`` (nine floats, row-major; ENU, or NED) and ``p0`` of one origin in Python
    floats, the entries the batch path has (:func:`rotation_ecef_enu`, its NED columns N, E,
    −U); None where the array path is needed (an origin not finite or not a latitude)."""
    lat, lon, h = g0
    if not (math.isfinite(lat + lon + h) and abs(lat) <= (90.0 if degrees else 0.5 * math.pi)):
        return None
    sp, cp = _sincos_one(lat, degrees)
    sl, cl = _sincos_one(lon, degrees)
    R = _enu9(sp, cp, sl, cl)
    if ned:  # columns N, E, −U
        R = tuple(v for r in range(0, 9, 3) for v in (R[r + 1], R[r], -R[r + 2]))
    return R, ecef_of_sincos(sp, cp, sl, cl, h, ell)


def _one_local(p: list[float], origin: tuple[tuple[float, ...], tuple[float, ...]]) -> np.ndarray:
    """``R_ECEF_Lᵀ (p − p0)`` of one point, the sums in the compiled loop's order."""
    R, (x0, y0, z0) = origin
    dx, dy, dz = p[0] - x0, p[1] - y0, p[2] - z0
    return np.array([R[k] * dx + R[3 + k] * dy + R[6 + k] * dz for k in range(3)])


def _one_ecef(p: list[float], origin: tuple[tuple[float, ...], tuple[float, ...]]) -> np.ndarray:
    """``R_ECEF_L p + p0`` of one point, the sums in the compiled loop's order."""
    R, p0 = origin
    x, y, z = p
    return np.array(
        [(R[3 * k] * x + R[3 * k + 1] * y + R[3 * k + 2] * z) + p0[k] for k in range(3)]
    )


def _origins(
    g: np.ndarray, rot: Callable[..., np.ndarray], ellipsoid: Ellipsoid, degrees: bool
) -> tuple[np.ndarray, np.ndarray]:
    """``R_ECEF_L`` and ``p0`` of the origins ``g (..., 3)``; a refused latitude is named as
    the origins' (llh0), not as the points' that the same message would otherwise suggest."""
    try:
        p0 = ecef_from_geodetic(g, ellipsoid=ellipsoid, degrees=degrees)
        return rot(g, degrees=degrees), p0
    except LatitudeError as exc:
        raise of_origins(exc) from None


def _local_from_ecef(
    p: object,
    llh0: object,
    rot: Callable[..., np.ndarray],
    ellipsoid: Ellipsoid,
    degrees: bool,
    name: str = "ECEF points",
) -> np.ndarray:
    """``R_ECEF_Lᵀ (p − p0)``; ``name``: what the caller passed as ``p``, for the messages."""
    if degrees is not True and degrees is not False:
        degrees = flag(degrees, "degrees")
    p_ECEF = as_array(p, (3,), name)
    g = as_array(llh0, (3,), "llh0")
    if p_ECEF.shape == (3,) == g.shape:  # one point, one origin: Python floats, ~5x faster
        ell = _check_ellipsoid(ellipsoid)
        origin = _one_origin(g.tolist(), rot is rotation_ecef_ned, ell, degrees)
        if origin is not None:
            return _one_local(p_ECEF.tolist(), origin)
    if g.shape != (3,):  # one origin broadcasts with any points
        _broadcast(p_ECEF, g, name)
    R, p0 = _origins(g, rot, ellipsoid, degrees)
    if g.shape == (3,) and p_ECEF.ndim >= 2:
        fast = kernel("rotate_offset", p_ECEF.size)
        if fast is not None:  # Rᵀ (p − p0) in one compiled loop
            return fast(R.T, p0, p_ECEF)
    return _rotate_t(R, _minus(p_ECEF, p0))


def _local_from_geodetic(
    llh: object, llh0: object, rot: Callable[..., np.ndarray], ellipsoid: Ellipsoid, degrees: bool
) -> np.ndarray:
    """``R_ECEF_Lᵀ (ecef_from_geodetic(llh) − p0)``, fused block by block for one origin."""
    if degrees is not True and degrees is not False:
        degrees = flag(degrees, "degrees")
    g, g0 = as_array(llh, (3,), "llh"), as_array(llh0, (3,), "llh0")
    if g0.shape != (3,) or g.ndim < 2:
        p_ECEF = ecef_from_geodetic(g, ellipsoid=ellipsoid, degrees=degrees)
        return _local_from_ecef(p_ECEF, g0, rot, ellipsoid, degrees, "llh")
    ell = _check_ellipsoid(ellipsoid)
    R, p0 = _origins(g0, rot, ell, degrees)

    def fused(block: np.ndarray, out: np.ndarray) -> None:
        # the forward by block: p − p0 and R stay in cache
        p_ECEF = ecef_from_geodetic(block, ellipsoid=ell, degrees=degrees)
        _minus(p_ECEF, p0, out=p_ECEF)
        np.matmul(p_ECEF, R, out=out)  # (p − p0)ᵀ R = (Rᵀ (p − p0))ᵀ

    try:
        fast = kernel("local_from_geodetic", g.size)
        if fast is None:
            return blocked(fused, g, 1, (3,), _BLOCK)
        out, left = fast(g, ell.a, ell.e2, ell.e2m, degrees, np.ascontiguousarray(R.T), p0)
        if left is not None:  # huge or non-finite angles, refused latitudes: the numpy path
            out[left] = blocked(fused, g[left], 1, (3,), _BLOCK)
    except LatitudeError:  # a block (or the left-out points) named its own index, not g's
        raise latitude_error(g[..., 0], degrees) from None
    return out


def _ecef_from_local(
    p: object,
    llh0: object,
    rot: Callable[..., np.ndarray],
    ellipsoid: Ellipsoid,
    degrees: bool,
    name: str,
) -> np.ndarray:
    """``R_ECEF_L p + p0``; ``name``: what the caller passed (the local points, or ``aer``)."""
    if degrees is not True and degrees is not False:
        degrees = flag(degrees, "degrees")
    p_L = as_array(p, (3,), name)
    g = as_array(llh0, (3,), "llh0")
    if p_L.shape == (3,) == g.shape:  # one point, one origin: Python floats
        ell = _check_ellipsoid(ellipsoid)
        origin = _one_origin(g.tolist(), rot is rotation_ecef_ned, ell, degrees)
        if origin is not None:
            return _one_ecef(p_L.tolist(), origin)
    if g.shape != (3,):
        _broadcast(p_L, g, name)
    R, p0 = _origins(g, rot, ellipsoid, degrees)
    if g.shape != (3,) or p_L.ndim == 1:  # a point, or an origin per point: no broadcast
        return so3.apply(R, p_L) + p0
    return se3.apply(se3.from_rt(R, p0), p_L)  # R p + p0 in one pass, as SE3.apply


def enu_from_ecef(
    p_ECEF: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """ENU ``(..., 3)`` of ECEF points: ``enu_frame(llh0).inv().apply(p_ECEF)`` (fused)."""
    return _local_from_ecef(p_ECEF, llh0, rotation_ecef_enu, ellipsoid, degrees)


def ecef_from_enu(
    p_ENU: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """ECEF ``(..., 3)`` of ENU points: ``enu_frame(llh0).apply(p_ENU)`` (fused)."""
    return _ecef_from_local(p_ENU, llh0, rotation_ecef_enu, ellipsoid, degrees, "ENU points")


def ned_from_ecef(
    p_ECEF: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """NED ``(..., 3)`` of ECEF points: ``ned_frame(llh0).inv().apply(p_ECEF)`` (fused)."""
    return _local_from_ecef(p_ECEF, llh0, rotation_ecef_ned, ellipsoid, degrees)


def ecef_from_ned(
    p_NED: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """ECEF ``(..., 3)`` of NED points: ``ned_frame(llh0).apply(p_NED)`` (fused)."""
    return _ecef_from_local(p_NED, llh0, rotation_ecef_ned, ellipsoid, degrees, "NED points")


def enu_from_geodetic(
    llh: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """ENU ``(..., 3)`` of geodetic points ``llh`` seen from the origin ``llh0``.

    Reads as ``enu_from_ecef(ecef_from_geodetic(llh), llh0)``; fused in blocks for one origin.
    """
    return _local_from_geodetic(llh, llh0, rotation_ecef_enu, ellipsoid, degrees)


def geodetic_from_enu(
    p_ENU: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """Geodetic ``(..., 3)`` of ENU points around the origin ``llh0``."""
    p_ECEF = ecef_from_enu(p_ENU, llh0, ellipsoid=ellipsoid, degrees=degrees)
    return geodetic_from_ecef(p_ECEF, ellipsoid=ellipsoid, degrees=degrees)


def ned_from_geodetic(
    llh: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """NED ``(..., 3)`` of geodetic points ``llh`` seen from the origin ``llh0``.

    Reads as ``ned_from_ecef(ecef_from_geodetic(llh), llh0)``; fused in blocks for one origin.
    """
    return _local_from_geodetic(llh, llh0, rotation_ecef_ned, ellipsoid, degrees)


def geodetic_from_ned(
    p_NED: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """Geodetic ``(..., 3)`` of NED points around the origin ``llh0``."""
    p_ECEF = ecef_from_ned(p_NED, llh0, ellipsoid=ellipsoid, degrees=degrees)
    return geodetic_from_ecef(p_ECEF, ellipsoid=ellipsoid, degrees=degrees)


def _vectors(v: object, R: np.ndarray) -> np.ndarray:
    """Free vectors ``(..., 3)`` as float64, their batch checked against the origins' (``R``)."""
    a = as_array(v, (3,), "vectors")
    if R.ndim > 2:
        _broadcast(a, R[..., 0], "vectors")  # R[..., 0]: the origins' batch shape + (3,)
    return a


def enu_from_ecef_vector(
    v_ECEF: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """Rotate free vectors ``(..., 3)`` from ECEF to ENU (no translation): ``R_ECEF_ENUᵀ v``.

    Rotation only, so the result depends on the geodetic latitude and longitude of ``llh0``
    alone; ``ellipsoid`` is accepted for the same keywords as the point conversions.
    """
    R = rotation_ecef_enu(llh0, ellipsoid=ellipsoid, degrees=degrees)
    return _rotate_t(R, _vectors(v_ECEF, R))


def ecef_from_enu_vector(
    v_ENU: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """Rotate free vectors ``(..., 3)`` from ENU to ECEF: ``R_ECEF_ENU v`` (``ellipsoid``:
    see :func:`enu_from_ecef_vector`)."""
    R = rotation_ecef_enu(llh0, ellipsoid=ellipsoid, degrees=degrees)
    return so3.apply(R, _vectors(v_ENU, R))


def ned_from_ecef_vector(
    v_ECEF: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """Rotate free vectors ``(..., 3)`` from ECEF to NED: ``R_ECEF_NEDᵀ v`` (``ellipsoid``:
    see :func:`enu_from_ecef_vector`)."""
    R = rotation_ecef_ned(llh0, ellipsoid=ellipsoid, degrees=degrees)
    return _rotate_t(R, _vectors(v_ECEF, R))


def ecef_from_ned_vector(
    v_NED: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """Rotate free vectors ``(..., 3)`` from NED to ECEF: ``R_ECEF_NED v`` (``ellipsoid``:
    see :func:`enu_from_ecef_vector`)."""
    R = rotation_ecef_ned(llh0, ellipsoid=ellipsoid, degrees=degrees)
    return so3.apply(R, _vectors(v_NED, R))


def aer_from_geodetic(
    llh: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """AER ``(..., 3)`` of geodetic targets ``llh`` seen from the observer ``llh0``."""
    p_ENU = enu_from_geodetic(llh, llh0, ellipsoid=ellipsoid, degrees=degrees)
    return aer_from_enu(p_ENU, degrees=degrees)


def aer_from_ecef(
    p_ECEF: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """AER ``(..., 3)`` of ECEF targets seen from the observer ``llh0``."""
    p_ENU = enu_from_ecef(p_ECEF, llh0, ellipsoid=ellipsoid, degrees=degrees)
    return aer_from_enu(p_ENU, degrees=degrees)


def ecef_from_aer(
    aer: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """ECEF ``(..., 3)`` of the targets at ``aer`` from the observer ``llh0``:
    ``enu_frame(llh0).apply(enu_from_aer(aer))``."""
    p_ENU = enu_from_aer(aer, degrees=degrees)  # the messages name aer, not these points
    return _ecef_from_local(p_ENU, llh0, rotation_ecef_enu, ellipsoid, degrees, "aer")


def geodetic_from_aer(
    aer: object, llh0: object, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False
) -> np.ndarray:
    """Geodetic ``(..., 3)`` of the targets at ``aer`` from the observer ``llh0``."""
    p_ECEF = ecef_from_aer(aer, llh0, ellipsoid=ellipsoid, degrees=degrees)
    return geodetic_from_ecef(p_ECEF, ellipsoid=ellipsoid, degrees=degrees)
