"""GNSS test helpers: the real data of tests/data/gnss (GEONET 0759) and RINEX 3 writers."""

from __future__ import annotations

import datetime as dt
from dataclasses import replace
from pathlib import Path

import numpy as np

from posekit.gnss import spp
from posekit.gnss.simulate import simulate

DATA = Path(__file__).resolve().parent / "data" / "gnss"
OBS = DATA / "07590920.05o"
NAV = DATA / "07590920.05n"
REFERENCE = np.array([-3976219.5082, 3382372.5671, 3652512.9849])  # the header's station position


def _d19(x: float) -> str:
    """A number as RINEX writes it in navigation files: D19.12."""
    return f"{x:19.12E}".replace("E", "D")


def rinex3_obs(obs, epochs: int, extra_glonass: bool = True) -> str:
    """A RINEX 3.04 observation file of the first ``epochs`` epochs of ``obs`` (codes renamed
    C1->C1C, L1->L1C, P2->C2W, L2->L2W), with a GLONASS satellite added to be skipped."""
    names = {"C1": "C1C", "L1": "L1C", "P2": "C2W", "L2": "L2W"}
    codes = obs.header.obs_types["G"]
    x, y, z = obs.header.approx_position
    head = [
        f"{'3.04':>9}{'':11}{'OBSERVATION DATA':20}{'M':20}RINEX VERSION / TYPE",
        f"{'0759':60}MARKER NAME",
        f"{x:14.4f}{y:14.4f}{z:14.4f}{'':18}APPROX POSITION XYZ",
        f"{0.0:14.4f}{0.0:14.4f}{0.0:14.4f}{'':18}ANTENNA: DELTA H/E/N",
        f"G{len(codes):5d} "
        + "".join(f"{names[c]:>4}" for c in codes).ljust(53)
        + "SYS / # / OBS TYPES",
        f"R{2:5d} " + " C1C L1C".ljust(53) + "SYS / # / OBS TYPES",
        f"{30.0:10.3f}{'':50}INTERVAL",
        f"{'':60}END OF HEADER",
    ]
    lines = head
    for t in range(epochs):
        sats = [j for j in range(len(obs.satellites)) if np.isfinite(obs.data["C1"][t, j])]
        tow = obs.tow[t] - 518400.0
        hh, mm, ss = int(tow // 3600), int(tow % 3600 // 60), tow % 60
        n = len(sats) + (1 if extra_glonass else 0)
        lines.append(f"> 2005 04 02 {hh:02d} {mm:02d}{ss:11.7f}  0{n:3d}")
        for j in sats:
            vals = "".join(
                f"{obs.data[c][t, j]:14.3f}  " if np.isfinite(obs.data[c][t, j]) else " " * 16
                for c in codes
            )
            lines.append(obs.satellites[j] + vals.rstrip())
        if extra_glonass:
            lines.append(f"R05{21000000.123:14.3f}  {110000000.456:14.3f}")
    return "\n".join(lines) + "\n"


def rinex3_nav(nav, records: int) -> str:
    """A RINEX 3.04 navigation file of the first ``records`` GPS records, plus a GLONASS and a
    Galileo record to be skipped."""
    from posekit.gnss.rinex_nav import ORBIT_FIELDS

    a, b = nav.ion[:4], nav.ion[4:]
    lines = [
        f"{'3.04':>9}{'':11}{'N: GNSS NAV DATA':20}{'M':20}RINEX VERSION / TYPE",
        "GPSA " + "".join(f"{v:12.4E}".replace("E", "D") for v in a).ljust(55) + "IONOSPHERIC CORR",
        "GPSB " + "".join(f"{v:12.4E}".replace("E", "D") for v in b).ljust(55) + "IONOSPHERIC CORR",
        f"{13:6d}{'':54}LEAP SECONDS",
        f"{'':60}END OF HEADER",
    ]
    lines += ["R05 2005 04 02 00 15 00" + _d19(1e-5) + _d19(0.0) + _d19(0.0)]
    lines += ["    " + _d19(1.0) * 4] * 3
    lines += ["E11 2005 04 02 00 10 00" + _d19(1e-5) + _d19(0.0) + _d19(0.0)]
    lines += ["    " + _d19(1.0) * 4] * 7
    for k in range(records):
        t = dt.datetime(1980, 1, 6) + dt.timedelta(
            weeks=int(nav.toc_week[k]), seconds=float(nav.toc[k])
        )
        head = f"G{nav.prn[k]:02d} {t:%Y %m %d %H %M %S}"
        lines.append(head + "".join(_d19(nav[f][k]) for f in ("af0", "af1", "af2")))
        for row in range(7):
            fields = ORBIT_FIELDS[4 * row : 4 * row + 4]
            vals = [nav[f][k] for f in fields]
            lines.append("    " + "".join(_d19(v) if np.isfinite(v) else " " * 19 for v in vals))
    return "\n".join(lines) + "\n"


# the spp configurations of tests/gnss/test_spp_regression.py (and test_fast.py)
CASES = (
    "l1",
    "iono_free",
    "no_iono",
    "no_tropo",
    "no_sagnac",
    "blunder",
    "raim_blunder",
    "synth",
    "noisy",
)


def _blunder(obs):
    c1 = obs.data["C1"].copy()
    c1[10, np.flatnonzero(np.isfinite(c1[10]))[2]] += 150.0
    return replace(obs, data={**obs.data, "C1": c1})


def _synthetic(nav, epochs: int, noise: float):
    """``epochs`` × 10 satellites at 0759 (as benchmarks/bench_gnss.py), with noise: blunders
    of 60-200 m in every 25th epoch for RAIM."""
    tow = 518400.0 + np.arange(epochs) * (3600.0 / epochs)
    obs = simulate(
        nav, REFERENCE, 1316, tow, clock_bias=np.linspace(0, 3e4, epochs), noise=noise, seed=3
    )
    keep = np.argsort(-np.isfinite(obs.data["C1"]).sum(0), kind="stable")[:10]
    data = {k: v[:, keep] for k, v in obs.data.items()}
    if noise:
        rows = np.arange(0, epochs, 25)
        data["C1"][rows, rows % 10] += np.linspace(60.0, 200.0, rows.size)
    prns = obs.prn[keep]
    return replace(obs, satellites=tuple(f"G{p:02d}" for p in prns), prn=prns, data=data)


def _run(case: str, obs, nav):
    if case == "synth":
        return spp(_synthetic(nav, 300, 0.0), nav)
    if case == "noisy":
        return spp(_synthetic(nav, 300, 1.0), nav, raim=True)
    kw = {
        "l1": {},
        "iono_free": {"iono": "iono-free"},
        "no_iono": {"iono": None},
        "no_tropo": {"tropo": None},
        "no_sagnac": {"sagnac": False},
        "blunder": {},
        "raim_blunder": {"raim": True},
    }[case]
    return spp(_blunder(obs) if "blunder" in case else obs, nav, **kw)
