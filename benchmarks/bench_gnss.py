"""GNSS: RINEX reading, satellites, single point positioning (issue 15).

Rows: reading the 0759 files (georinex, if installed, as the peer: it loads the same RINEX 2.10
files into xarray); satellites from ephemerides for 10⁵ (epoch, satellite) pairs; ``spp`` on the
0759 files (120 epochs) and on 10⁴ synthetic epochs × 10 satellites (target ≤ 0.25 s, files
already read, batched), on the compiled path (posekit[fast]) beside the numpy path in the
same process. ``extra`` times the whole ``posekit gnss`` command in a fresh process (import,
read, fix, print; target ≤ 1 s wall; RTKLIB's ``rnx2rtkp``: 31 ms on this machine; it stays on
numpy, numba is not loaded), and in fresh processes the 10⁴-epoch row's first call (numba's
cache load included) and its second, with ``np.eye(4)`` timed beside them for the machine's
speed mode (docs/performance.md).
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

from benchmarks.harness import Row, numpy_path, optional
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
            {"numpy path": numpy_path(lambda: spp(synth, nav))},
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
        f"(median of 5) -> {med / RNX2RTKP_S:.1f}x RTKLIB rnx2rtkp's 31 ms   [{verdict} <=1000ms]",
        *_fresh_spp(env),
    ]


_FRESH = """
import time, numpy as np
from benchmarks.bench_gnss import NAV, _synthetic
from posekit.gnss import read_nav, spp
nav = read_nav(NAV); synth = _synthetic(nav, 10_000)
def eye():
    best = 1e9
    for _ in range(2000):
        t = time.perf_counter(); np.eye(4); best = min(best, time.perf_counter() - t)
    return best
e = eye()
t = time.perf_counter(); spp(synth, nav); first = time.perf_counter() - t
runs = []
for _ in range(7):
    t = time.perf_counter(); spp(synth, nav); runs.append(time.perf_counter() - t)
print(e, first, min(runs), float(np.median(runs)))
"""


def _fresh_spp(env: dict[str, str]) -> list[str]:
    """spp over 10⁴ x 10 in 5 fresh processes: first call (numba's cache load), then min and
    median of 7 calls, np.eye(4) beside them."""
    root = Path(__file__).resolve().parents[1]
    lines = []
    for _ in range(5):
        out = subprocess.run([sys.executable, "-c", _FRESH], check=True, capture_output=True,
                             text=True, env=env, cwd=root).stdout.split()  # fmt: skip
        e, first, best, med = map(float, out)
        verdict = "ok" if med <= 0.25 else "MISS"
        lines.append(
            f"spp 10,000 x 10, fresh process: first call {first * 1e3:.0f} ms (numba cache load "
            f"included), then min {best * 1e3:.0f} / median {med * 1e3:.0f} ms; np.eye(4) "
            f"{e * 1e6:.2f} us   [{verdict} <=250ms]"
        )
    return lines
