"""Geodesy: geodetic <-> ECEF and geodetic -> ENU against pyproj and pymap3d, same inputs.

Bulk rows use N = 1,000,000 points (1,000 with ``--smoke``), heights -10 km .. 40,000 km,
degrees in and out for everyone (pyproj EPSG:4978 <-> EPSG:4979 with ``always_xy=True``;
pymap3d's default ``deg=True``). posekit takes one ``(N, 3)`` array, the peers three arrays.
Targets (issue 5): ECEF->geodetic >= 2x pyproj's throughput and >= 4x pymap3d's;
geodetic->ECEF >= 1.3x pyproj's; geodetic->ENU at least as fast as both.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from benchmarks.harness import Row, optional
from posekit.geodesy import ecef_from_geodetic, enu_from_geodetic, geodetic_from_ecef
from posekit.gnss import solve_position


def _data(n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(0)
    lat = np.degrees(np.arcsin(rng.uniform(-1.0, 1.0, n)))
    llh = np.stack([lat, rng.uniform(-180.0, 180.0, n), rng.uniform(-1e4, 4e7, n)], -1)
    return llh, ecef_from_geodetic(llh, degrees=True)


def _columns(a: np.ndarray) -> list[np.ndarray]:
    return [np.ascontiguousarray(a[:, i]) for i in range(3)]


def _bulk(n: int, pyproj: Any, pm: Any) -> list[Row]:
    g = f"geodesy, N = {n:,} points"
    llh, xyz = _data(n)
    lat, lon, h = _columns(llh)
    x, y, z = _columns(xyz)
    origin = (48.0, 11.0, 500.0)
    inv: dict[str, Any] = {}
    fwd: dict[str, Any] = {}
    enu: dict[str, Any] = {}
    if pyproj is not None:
        to_geo = pyproj.Transformer.from_crs("EPSG:4978", "EPSG:4979", always_xy=True)
        to_ecef = pyproj.Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)
        topo = pyproj.Transformer.from_pipeline(
            "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad "
            "+step +proj=cart +ellps=WGS84 +step +proj=topocentric +ellps=WGS84 "
            f"+lat_0={origin[0]} +lon_0={origin[1]} +h_0={origin[2]}"
        )
        inv["pyproj"] = lambda: to_geo.transform(x, y, z)
        fwd["pyproj"] = lambda: to_ecef.transform(lon, lat, h)
        enu["pyproj"] = lambda: topo.transform(lon, lat, h)
    if pm is not None:
        inv["pymap3d"] = lambda: pm.ecef2geodetic(x, y, z)
        fwd["pymap3d"] = lambda: pm.geodetic2ecef(lat, lon, h)
        enu["pymap3d"] = lambda: pm.geodetic2enu(lat, lon, h, *origin)
    return [
        Row(
            g,
            "ECEF -> geodetic",
            lambda: geodetic_from_ecef(xyz, degrees=True),
            inv,
            {"pyproj": 0.5, "pymap3d": 0.25},
            unit="ms",
        ),
        Row(
            g,
            "geodetic -> ECEF",
            lambda: ecef_from_geodetic(llh, degrees=True),
            fwd,
            {"pyproj": 1 / 1.3, "pymap3d": 1.0},
            unit="ms",
        ),
        Row(
            g,
            "geodetic -> ENU",
            lambda: enu_from_geodetic(llh, origin, degrees=True),
            enu,
            {"pyproj": 1.0, "pymap3d": 1.0},
            unit="ms",
        ),
    ]


def _single(pyproj: Any, pm: Any) -> list[Row]:
    g = "geodesy, one point (Python floats in)"
    llh, xyz = [27.99, 86.93, 8820.0], [302271.43, 5635928.37, 2979666.13]
    inv: dict[str, Any] = {}
    fwd: dict[str, Any] = {}
    if pyproj is not None:
        to_geo = pyproj.Transformer.from_crs("EPSG:4978", "EPSG:4979", always_xy=True)
        to_ecef = pyproj.Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)
        inv["pyproj"] = lambda: to_geo.transform(*xyz)
        fwd["pyproj"] = lambda: to_ecef.transform(llh[1], llh[0], llh[2])
    if pm is not None:
        inv["pymap3d"] = lambda: pm.ecef2geodetic(*xyz)
        fwd["pymap3d"] = lambda: pm.geodetic2ecef(*llh)
    origin = [27.0, 86.0, 0.0]
    enu = {} if pm is None else {"pymap3d": lambda: pm.geodetic2enu(*llh, *origin)}
    return [
        Row(g, "ECEF -> geodetic", lambda: geodetic_from_ecef(xyz, degrees=True), inv),
        Row(g, "geodetic -> ECEF", lambda: ecef_from_geodetic(llh, degrees=True), fwd),
        Row(g, "geodetic -> ENU", lambda: enu_from_geodetic(llh, origin, degrees=True), enu),
    ]


def _gnss(n: int) -> list[Row]:
    rng = np.random.default_rng(1)
    sats = rng.normal(size=(n, 8, 3))
    sats *= 26_560e3 / np.linalg.norm(sats, axis=-1, keepdims=True)
    receiver = ecef_from_geodetic(np.array([0.8, 0.2, 100.0]))
    sats = np.where((sats @ receiver)[..., None] > 0, sats, -sats)  # roughly above the horizon
    rho = np.linalg.norm(sats - receiver, axis=-1) + 1e3
    return [
        Row(
            "GNSS",
            f"solve_position, {n:,} epochs x 8 satellites",
            lambda: solve_position(sats, rho),
            unit="ms",
        )
    ]


def rows(smoke: bool) -> list[Row]:
    pyproj, pm = optional("pyproj"), optional("pymap3d")
    n = 1000 if smoke else 1_000_000
    return _bulk(n, pyproj, pm) + _single(pyproj, pm) + _gnss(100 if smoke else 10_000)
