"""The named conversions on row-partitioned arrays: geodetic <-> ECEF, the local frames ENU
and NED at an origin, rotation matrices <-> quaternions, rotation vectors, Euler angles. Each is
:func:`~posekit.dask._partition.map` over the kernel of ``posekit.geodesy`` or the checked
:class:`~posekit.groups.SO3` constructors. Public through :mod:`posekit.dask`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit._array import as_array
from posekit._options import flag
from posekit.dask._partition import map
from posekit.dask._refusals import rows_of
from posekit.errors import InputError
from posekit.geodesy import WGS84, Ellipsoid
from posekit.geodesy import ecef as _ecef
from posekit.geodesy import local as _local
from posekit.groups import SO3
from posekit.ops import so3 as _so3

__all__ = [
    "ecef_from_enu",
    "ecef_from_geodetic",
    "ecef_from_ned",
    "enu_from_ecef",
    "euler_from_matrix",
    "geodetic_from_ecef",
    "matrix_from_euler",
    "matrix_from_quat",
    "matrix_from_rotvec",
    "ned_from_ecef",
    "quat_from_matrix",
    "rotvec_from_matrix",
]


def ecef_from_geodetic(
    llh: Any, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False, **opts: Any
) -> Any:
    """ECEF ``(n, 3)`` of geodetic rows ``(n, 3)``: ``posekit.geodesy.ecef_from_geodetic``."""
    return map(
        _ecef.ecef_from_geodetic,
        rows_of(llh, (3,), "geodetic rows (lat, lon, h)"),
        ellipsoid=ellipsoid,
        degrees=flag(degrees, "degrees"),
        **opts,
    )


def geodetic_from_ecef(
    xyz: Any, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False, **opts: Any
) -> Any:
    """Geodetic ``(n, 3)`` of ECEF rows ``(n, 3)``: ``posekit.geodesy.geodetic_from_ecef``."""
    return map(
        _ecef.geodetic_from_ecef,
        rows_of(xyz, (3,), "ECEF rows"),
        ellipsoid=ellipsoid,
        degrees=flag(degrees, "degrees"),
        **opts,
    )


def _at_origin(kernel: Any, doc: str) -> Any:
    """A wrapper of a local-frame conversion ``kernel(points, llh0, *, ellipsoid, degrees)``:
    the origin travels to every block as a small array, the points are partitioned."""

    def wrapper(
        points: Any, llh0: Any, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False, **opts: Any
    ) -> Any:
        origin = as_array(llh0, (3,), "llh0")
        if origin.shape not in ((3,), (1, 3)):  # rows against all the origins: not row-wise
            raise InputError(
                f"expected one origin llh0 of shape (3,) for all rows, got {origin.shape}; "
                f"for an origin per row, partition both: posekit.dask.map("
                f"posekit.geodesy.{kernel.__name__}, points, origins)"
            )
        return map(
            kernel,
            rows_of(points, (3,), "points"),
            llh0=origin,
            ellipsoid=ellipsoid,
            degrees=flag(degrees, "degrees"),
            **opts,
        )

    wrapper.__name__ = wrapper.__qualname__ = kernel.__name__
    wrapper.__doc__ = f"{doc}: ``posekit.geodesy.{kernel.__name__}``."
    return wrapper


enu_from_ecef = _at_origin(_local.enu_from_ecef, "ENU ``(n, 3)`` at origin ``llh0`` of ECEF rows")
ecef_from_enu = _at_origin(_local.ecef_from_enu, "ECEF ``(n, 3)`` of ENU rows at origin ``llh0``")
ned_from_ecef = _at_origin(_local.ned_from_ecef, "NED ``(n, 3)`` at origin ``llh0`` of ECEF rows")
ecef_from_ned = _at_origin(_local.ecef_from_ned, "ECEF ``(n, 3)`` of NED rows at origin ``llh0``")


def _quat_from_matrix(R: np.ndarray, atol: float) -> np.ndarray:
    return SO3.from_matrix(R, atol=atol).as_quat()


def _matrix_from_quat(q: np.ndarray) -> np.ndarray:
    return SO3.from_quat(q).as_matrix()


def _rotvec_from_matrix(R: np.ndarray, atol: float, degrees: bool) -> np.ndarray:
    return SO3.from_matrix(R, atol=atol).as_rotvec(degrees=degrees)


def _matrix_from_rotvec(v: np.ndarray, degrees: bool) -> np.ndarray:
    return SO3.from_rotvec(v, degrees=degrees).as_matrix()


def _euler_from_matrix(R: np.ndarray, seq: str, **kw: Any) -> np.ndarray:
    atol = kw.pop("atol")
    return SO3.from_matrix(R, atol=atol).as_euler(seq, **kw)


def _matrix_from_euler(angles: np.ndarray, seq: str, **kw: Any) -> np.ndarray:
    return SO3.from_euler(angles, seq, **kw).as_matrix()


def quat_from_matrix(R: Any, *, atol: float = _so3.DEFAULT_ATOL, **opts: Any) -> Any:
    """Quaternions ``(n, 4)`` wxyz of rotation matrices ``(n, 3, 3)``, checked (SO3.from_matrix)."""
    return map(_quat_from_matrix, rows_of(R, (3, 3), "rotation matrices"), atol=atol, **opts)


def matrix_from_quat(q: Any, **opts: Any) -> Any:
    """Rotation matrices ``(n, 3, 3)`` of quaternions ``(n, 4)`` wxyz (SO3.from_quat)."""
    return map(_matrix_from_quat, rows_of(q, (4,), "quaternions (w, x, y, z)"), **opts)


def rotvec_from_matrix(
    R: Any, *, atol: float = _so3.DEFAULT_ATOL, degrees: bool = False, **opts: Any
) -> Any:
    """Rotation vectors ``(n, 3)`` of rotation matrices ``(n, 3, 3)`` (SO3.as_rotvec)."""
    return map(
        _rotvec_from_matrix,
        rows_of(R, (3, 3), "rotation matrices"),
        atol=atol,
        degrees=flag(degrees, "degrees"),
        **opts,
    )


def matrix_from_rotvec(v: Any, *, degrees: bool = False, **opts: Any) -> Any:
    """Rotation matrices ``(n, 3, 3)`` of rotation vectors ``(n, 3)`` (SO3.from_rotvec)."""
    v, degrees = rows_of(v, (3,), "rotation vectors"), flag(degrees, "degrees")
    return map(_matrix_from_rotvec, v, degrees=degrees, **opts)


def euler_from_matrix(
    R: Any,
    seq: str,
    *,
    convention: str | None = None,
    degrees: bool = False,
    atol: float = _so3.DEFAULT_ATOL,
    **opts: Any,
) -> Any:
    """Euler angles ``(n, 3)`` of rotation matrices ``(n, 3, 3)`` (SO3.as_euler)."""
    kw: dict[str, Any] = {
        "seq": seq,
        "convention": convention,
        "degrees": flag(degrees, "degrees"),
        "atol": atol,
    }
    return map(_euler_from_matrix, rows_of(R, (3, 3), "rotation matrices"), **kw, **opts)


def matrix_from_euler(
    angles: Any, seq: str, *, convention: str | None = None, degrees: bool = False, **opts: Any
) -> Any:
    """Rotation matrices ``(n, 3, 3)`` of Euler angles ``(n, 3)`` (SO3.from_euler)."""
    kw: dict[str, Any] = {"seq": seq, "convention": convention, "degrees": flag(degrees, "degrees")}
    letters = sum(ch in "xyz" for ch in seq) if isinstance(seq, str) else 3
    trailing = (letters,) if letters in (2, 3) else ()  # "z": one angle per row
    return map(_matrix_from_euler, rows_of(angles, trailing, "Euler angles"), **kw, **opts)
