"""GNSS: RINEX reading, satellites, single point positioning (issue 15).

Rows: reading the 0759 files (georinex, if installed, as the peer: it loads the same RINEX 2.10
files into xarray); satellites from ephemerides for 10⁵ (epoch, satellite) pairs; ``spp`` on the
0759 files (120 epochs) and on 10⁴ synthetic epochs × 10 satellites (target ≤ 0.25 s, files
already read, batched). ``extra`` times the whole ``posekit gnss`` command in a fresh process
(import, read, fix, print; target ≤ 1 s wall; RTKLIB's ``rnx2rtkp``: 31 ms on this machine).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from benchmarks.harness import Row, optional
from posekit.gnss import read_nav, read_obs, satellite_state, select, spp
from posekit.gnss.simulate import simulate

DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "gnss"
OBS, NAV = DATA / "07590920.05o", DATA / "07590920.05n"
REFERENCE = np.array([-3976219.5082, 3382372.5671, 3652512.9849])
RNX2RTKP_S = 0.031  # RTKLIB 2.4.2 rnx2rtkp on the same job, measured on this machine (issue 15)


def _synthetic(nav, epochs: int, sats: int = 10):
    """``epochs`` × ``sats`` observations at 0759: the ``sats`` satellites seen longest."""
    tow = 518400.0 + np.arange(epochs) * (3600.0 / epochs)
    obs = simulate(nav, REFERENCE, 1316, tow, clock_bias=np.linspace(0, 3e4, epochs))
    keep = np.argsort(-np.isfinite(obs.data["C1"]).sum(0), kind="stable")[:sats]
    return replace(
        obs,
        satellites=tuple(obs.satellites[k] for k in keep),
        prn=obs.prn[keep],
        data={k: v[:, keep] for k, v in obs.data.items()},
    )


def rows(smoke: bool) -> list[Row]:
    nav, obs = read_nav(NAV), read_obs(OBS)
    georinex = optional("georinex")
    peers = {} if georinex is None else {"georinex": lambda: georinex.load(str(OBS))}
    n = 100 if smoke else 10_000
    synth = _synthetic(nav, n)
    idx = select(nav, synth.prn, synth.week, synth.tow)
    W, T = synth.week[:, None], synth.tow[:, None] - 0.07
    return [
        Row(
            "gnss, the 0759 files", "read_obs (120 epochs)", lambda: read_obs(OBS), peers, unit="ms"
        ),
        Row("gnss, the 0759 files", "read_nav (162 records)", lambda: read_nav(NAV), unit="ms"),
        Row(
            "gnss, the 0759 files",
            "spp, Klobuchar + Saastamoinen",
            lambda: spp(obs, nav),
            unit="ms",
        ),
        Row(
            "gnss, synthetic",
            f"satellite_state, {n:,} epochs x 10",
            lambda: satellite_state(nav, idx, W, T),
            unit="ms",
        ),
        Row(
            "gnss, synthetic",
            f"spp, {n:,} epochs x 10 satellites",
            lambda: spp(synth, nav),
            abs_target_s=None if smoke else 0.25,
            unit="ms",
        ),
    ]


def extra(smoke: bool) -> list[str]:
    """The whole ``posekit gnss OBS NAV --reference-from-header`` in a fresh process, wall."""
    cmd = [
        sys.executable,
        "-m",
        "posekit.cli.main",
        "gnss",
        str(OBS),
        str(NAV),
        "--reference-from-header",
    ]
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    times = []
    for _ in range(1 if smoke else 5):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, env=env)
        times.append(time.perf_counter() - t0)
    if smoke:
        return ["fresh-process job: ran"]
    med = statistics.median(times)
    verdict = "ok" if med <= 1.0 else "MISS"
    return [
        f"posekit gnss on 0759 (fresh process, 120 fixes printed): {med * 1e3:.0f} ms wall "
        f"(median of 5) -> {med / RNX2RTKP_S:.1f}x RTKLIB rnx2rtkp's 31 ms   [{verdict} <=1000ms]"
    ]
