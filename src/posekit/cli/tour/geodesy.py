"""Chapters 14-15: WGS84, ECEF, ENU/NED frames and a GPS fix from simulated satellites."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import posekit as pk
from posekit.cli.tour._show import DEG, SITE, check, close, section, show, table


@section("Geodesy: WGS84, a GPS point in ECEF and in local ENU / NED frames")
def _geodesy() -> None:
    from posekit import geodesy

    ell = pk.WGS84
    show("WGS84: a [m], 1/f, b [m], e²", f"{ell.a:.1f}, {1 / ell.f:.9f}, {ell.b:.4f}, {ell.e2:.9e}")
    llh = SITE
    p = geodesy.ecef_from_geodetic(llh, degrees=True)
    show("ECEF of (φ, λ, h) = (48.137°, 11.575°, 519 m) [m]", p)
    phi, lam, h = llh[0] * DEG, llh[1] * DEG, llh[2]
    N = ell.a / np.sqrt(1 - ell.e2 * np.sin(phi) ** 2)
    formula = [
        (N + h) * np.cos(phi) * np.cos(lam),
        (N + h) * np.cos(phi) * np.sin(lam),
        ((1 - ell.e2) * N + h) * np.sin(phi),
    ]
    claim = "  = ((N+h) cos φ cos λ, (N+h) cos φ sin λ, ((1−e²)N+h) sin φ), N = a/√(1−e² sin²φ)"
    close(claim, p, formula, 1e-8)
    back = geodesy.geodetic_from_ecef(p, degrees=True)
    show("  back to (φ, λ, h)", back)
    close("  round trip", back, llh, 1e-9)
    X_ECEF_ENU = geodesy.enu_frame(llh, degrees=True)
    show("the ENU frame at that site is an SE3", X_ECEF_ENU.frames)
    up = X_ECEF_ENU.rotation.as_matrix()[:, 2]
    close(
        "  its z axis (Up) is the ellipsoid normal (cos φ cos λ, cos φ sin λ, sin φ)",
        up,
        [np.cos(phi) * np.cos(lam), np.cos(phi) * np.sin(lam), np.sin(phi)],
    )
    tower = geodesy.ecef_from_geodetic([48.1386, 11.5736, 610.0], degrees=True)
    enu = X_ECEF_ENU.inv().apply(tower)
    show("a second point (48.1386°, 11.5736°, 610 m) in ENU [m] = X_ECEF_ENU.inv().apply(p)", enu)
    close(
        "  = enu_from_ecef(p, origin)", enu, geodesy.enu_from_ecef(tower, SITE, degrees=True), 1e-9
    )
    ned = geodesy.ned_from_ecef(tower, llh, degrees=True)
    show("  in NED [m]", ned)
    close("  NED = (north, east, −up)", ned, [enu[1], enu[0], -enu[2]], 1e-9)
    show("  azimuth, elevation [deg], slant range [m]", geodesy.aer_from_enu(enu, degrees=True))


@section("GPS: a receiver's fix from simulated satellites (ECEF, pseudoranges, clock bias)")
def _gps() -> None:
    from posekit import geodesy

    p = geodesy.ecef_from_geodetic(SITE, degrees=True)
    X_ECEF_ENU = geodesy.enu_frame(SITE, degrees=True)
    m = 8
    az, el = np.random.default_rng(1).uniform([0, 15 * DEG], [2 * np.pi, 85 * DEG], (m, 2)).T
    sats = X_ECEF_ENU.apply(geodesy.enu_from_aer(np.stack([az, el, np.full(m, 2.2e7)], -1)))
    show(f"{m} satellites 22,000 km away, elevations [deg]", np.round(np.rad2deg(el), 1))
    bias = 1.5e-4 * 299_792_458.0
    rho = np.linalg.norm(sats - p, axis=-1) + bias
    fix = pk.gnss.solve_position(sats, rho)
    e = float(np.linalg.norm(fix.position - p))
    check(
        "fix from the pseudoranges ρ_i = ‖s_i − x‖ + b",
        bool(fix.success) and e < 1e-6,
        f"position error {e:.1e} m",
    )
    four = pk.gnss.solve_position(sats[:4], rho[:4])
    e4 = float(np.linalg.norm(four.position - p))
    try:
        pk.gnss.solve_position(sats[:3], rho[:3])
        three_refused = False
    except pk.InputError:
        three_refused = True
    check(
        "  4 satellites are the minimum (4 unknowns x, y, z, b): 4 give the fix, 3 are refused",
        bool(four.success) and e4 < 1e-6 and three_refused,
        f"error with 4: {e4:.1e} m",
    )
    show("  clock bias b [m]: solved, true (1.5e-4 s × c)", f"{fix.clock_bias:.3f}, {bias:.3f}")
    dop = np.array([getattr(fix.dop, k) for k in ("gdop", "pdop", "hdop", "vdop", "tdop")])
    show("  DOP (G, P, H, V, T)", dop)
    show("  the fix as (φ, λ, h)", geodesy.geodetic_from_ecef(fix.position, degrees=True))
    _real_station()


def station_files() -> tuple[Path, Path] | None:
    """The 0759 RINEX files of a source checkout (tests/data/gnss), or None when installed."""
    for folder in Path(__file__).resolve().parents:
        data = folder / "tests" / "data" / "gnss"
        if (data / "07590920.05o").is_file() and (data / "07590920.05n").is_file():
            return data / "07590920.05o", data / "07590920.05n"
    return None


def _real_station() -> None:
    """The chapter's end: a real receiver (GEONET 0759, RINEX 2.10), as RTKLIB measures it."""
    from posekit import gnss

    files = station_files()
    if files is None:
        show("a real station (GEONET 0759)", "its RINEX files come with a source checkout")
        return
    obs, nav = gnss.read_obs(files[0]), gnss.read_nav(files[1])
    show(
        "a real receiver: GEONET 0759, RINEX observations + broadcast ephemerides",
        f"{len(obs)} epochs, {len(obs.satellites)} GPS satellites, {len(nav)} ephemerides",
    )
    ref = obs.header.approx_position
    rows = []
    for label, kw in (("everything", {}), ("without Earth rotation", {"sagnac": False}),
                      ("without ionosphere", {"iono": None}), ("without troposphere", {"tropo": None}),
                      ("L1/L2 iono-free", {"iono": "iono-free"})):  # fmt: skip
        s = gnss.error_summary(gnss.spp(obs, nav, **kw), ref)
        rows.append((label, f"{s.median_3d:.2f}", f"{s.p95_3d:.2f}", f"{s.max_3d:.2f}"))
    table(["spp (mask 10°), 3D error [m]", "median", "95 %", "worst"], rows)
    s = gnss.error_summary(gnss.spp(obs, nav), ref)
    gap = np.abs(np.array([s.median_3d, s.p95_3d, s.max_3d]) - [0.70, 2.72, 3.22])
    check(
        "RTKLIB's rnx2rtkp on the same files: 0.70 / 2.72 / 3.22 m, equal to its printed cm",
        np.all(gap <= 0.005),
        f"largest gap {gap.max() * 1e3:.1f} mm",
    )
