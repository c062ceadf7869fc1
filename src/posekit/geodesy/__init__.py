"""Geodesy: ellipsoids, geodetic <-> ECEF, local ENU/NED/AER frames as SE3, GNSS positioning.

Conventions: ``llh`` = (lat, lon, h) on the last axis, radians unless ``degrees=True``, metres;
ECEF metres; ENU = (east, north, up), NED = (north, east, down); AER = (azimuth clockwise from
north in [0, 2π), elevation, slant range). ``enu_frame(llh0)`` is ``X_ECEF_ENU``.
"""

from posekit.geodesy.ecef import ecef_from_geodetic, geodetic_from_ecef
from posekit.geodesy.ellipsoid import ELLIPSOIDS, GRS80, MARS, MOON, SPHERE, WGS72, WGS84, Ellipsoid
from posekit.geodesy.gnss import DOP, PositionFix, solve_position
from posekit.geodesy.local import (
    aer_from_ecef,
    aer_from_enu,
    aer_from_geodetic,
    aer_from_ned,
    ecef_from_aer,
    ecef_from_enu,
    ecef_from_enu_vector,
    ecef_from_ned,
    ecef_from_ned_vector,
    enu_frame,
    enu_from_aer,
    enu_from_ecef,
    enu_from_ecef_vector,
    enu_from_geodetic,
    geodetic_from_aer,
    geodetic_from_enu,
    geodetic_from_ned,
    ned_frame,
    ned_from_aer,
    ned_from_ecef,
    ned_from_ecef_vector,
    ned_from_geodetic,
    rotation_ecef_enu,
    rotation_ecef_ned,
)

__all__ = [
    "DOP",
    "ELLIPSOIDS",
    "GRS80",
    "MARS",
    "MOON",
    "SPHERE",
    "WGS72",
    "WGS84",
    "Ellipsoid",
    "PositionFix",
    "aer_from_ecef",
    "aer_from_enu",
    "aer_from_geodetic",
    "aer_from_ned",
    "ecef_from_aer",
    "ecef_from_enu",
    "ecef_from_enu_vector",
    "ecef_from_geodetic",
    "ecef_from_ned",
    "ecef_from_ned_vector",
    "enu_frame",
    "enu_from_aer",
    "enu_from_ecef",
    "enu_from_ecef_vector",
    "enu_from_geodetic",
    "geodetic_from_aer",
    "geodetic_from_ecef",
    "geodetic_from_enu",
    "geodetic_from_ned",
    "ned_frame",
    "ned_from_aer",
    "ned_from_ecef",
    "ned_from_ecef_vector",
    "ned_from_geodetic",
    "rotation_ecef_enu",
    "rotation_ecef_ned",
    "solve_position",
]
