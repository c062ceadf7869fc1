"""Geodesy: ellipsoids, geodetic <-> ECEF, local ENU/NED/AER frames, GNSS positioning."""

from posekit.geodesy.ecef import ecef_from_geodetic, geodetic_from_ecef
from posekit.geodesy.ellipsoid import ELLIPSOIDS, GRS80, MARS, MOON, SPHERE, WGS72, WGS84, Ellipsoid

__all__ = [
    "ELLIPSOIDS",
    "GRS80",
    "MARS",
    "MOON",
    "SPHERE",
    "WGS72",
    "WGS84",
    "Ellipsoid",
    "ecef_from_geodetic",
    "geodetic_from_ecef",
]
