"""Batch files: ``posekit.cli.batch.convert`` (streamed in chunks, atomic) against the obvious
load-everything approach (``np.loadtxt`` the whole file, one kernel call, ``np.savetxt`` with
``%.17g``; pandas ``read_csv``/``to_csv`` when installed), on the same geodetic -> ECEF job.

N = 200,000 rows (200 with ``--smoke``). Both write numbers that read back exactly; posekit's
shortest round-trip form is also shorter. The load-everything approach holds the whole file in
memory; ``convert`` holds one chunk (10 million rows convert in ~70 MB, docs/cli.md).
"""

from __future__ import annotations

import atexit
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.harness import Row, optional
from posekit.cli.batch import convert
from posekit.geodesy import ecef_from_geodetic

IN, OUT = ("lat", "lon", "h"), ("x", "y", "z")


def _kernel(rows: np.ndarray) -> np.ndarray:
    return ecef_from_geodetic(rows, degrees=True)


def rows(smoke: bool) -> list[Row]:
    n = 200 if smoke else 200_000
    work = Path(tempfile.mkdtemp(prefix="posekit-bench-"))
    atexit.register(shutil.rmtree, work, ignore_errors=True)
    rng = np.random.default_rng(0)
    llh = np.stack(
        [rng.uniform(-90, 90, n), rng.uniform(-180, 180, n), rng.uniform(-1e3, 1e4, n)], -1
    )
    src_csv, src_npy = work / "in.csv", work / "in.npy"
    np.savetxt(src_csv, llh, delimiter=",", header=",".join(IN), comments="", fmt="%.17g")
    np.save(src_npy, llh)

    def load_all_numpy() -> None:
        data = np.loadtxt(src_csv, delimiter=",", skiprows=1, ndmin=2)
        np.savetxt(work / "np.csv", _kernel(data), delimiter=",", fmt="%.17g", header="x,y,z")

    peers_csv: dict[str, Any] = {"loadtxt+savetxt": load_all_numpy}
    pd = optional("pandas")
    if pd is not None:

        def load_all_pandas() -> None:
            frame = pd.read_csv(src_csv)
            out = pd.DataFrame(_kernel(frame.to_numpy()), columns=list(OUT))
            out.to_csv(work / "pd.csv", index=False, float_format="%.17g")

        peers_csv["pandas"] = load_all_pandas

    def load_all_npy() -> None:
        np.save(work / "np.npy", _kernel(np.load(src_npy)))

    npy_peer = {"np.load+np.save": load_all_npy}
    g = f"batch files, geodetic -> ECEF, N = {n:,} rows"
    return [
        Row(g, "CSV -> CSV", lambda: _convert(src_csv, work / "o.csv"), peers_csv, unit="ms"),
        Row(g, "CSV -> .npy", lambda: _convert(src_csv, work / "o.npy"), {}, unit="ms"),
        Row(g, ".npy -> .npy", lambda: _convert(src_npy, work / "o2.npy"), npy_peer, unit="ms"),
    ]


def _convert(src: Path, dest: Path) -> int:
    return convert(src, dest, _kernel, IN, OUT, progress=False)
