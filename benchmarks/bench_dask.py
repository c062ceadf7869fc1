"""``--dask``: batch jobs (.npy -> .npy) on a LocalCluster of 1 and 2 worker processes against
the in-process streaming CLI, in one run (issue #14's speed rows).

Rows (full run): ECEF -> ENU on 10^8 points (2 workers vs 1: throughput ratio, target >= 1.6;
one worker's peak memory at 10^7 and 10^8 points: bounded by the chunk, not the data) and on
10^7 points (1 worker vs the in-process CLI: target <= 1.3); the same for the Puma's batch IK
on 10^7 poses (10^6 for the memory row's small size). Each job runs once (they take seconds to
minutes); clusters are started before the clock runs (as a running scheduler is used), and the
cost of ``--dask local`` starting one is shown apart. ``--smoke``: 2e4 points / 2e3 poses, one
worker, nothing checked. Peak memory: VmHWM of the worker processes (Linux; fresh workers per row).

Environment: ``POSEKIT_BENCH_DIR`` the folder for the data files (default: the system's temporary
folder; ``/dev/shm`` takes the disk out of the measurement: 10^8 points are 2.4 GB in and 2.4 GB
out), ``POSEKIT_BENCH_DASK`` ``enu`` or ``ik`` for one job only, ``POSEKIT_BENCH_IK_POSES`` the
IK job's size (default 10^7; its overhead row runs a tenth of it), ``POSEKIT_BENCH_REPEATS`` runs of
the 1- and 2-worker rows, interleaved, the fastest of each kept (default 1; on a shared machine
the neighbours' load changes from one minute to the next).
"""

from __future__ import annotations

import contextlib
import importlib
import io
import os
import resource
import shutil
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

import posekit as pk
from benchmarks.harness import Row
from posekit.cli.main import main

ORIGIN = ["--origin", "48", "11", "500"]


def rows(smoke: bool) -> list[Row]:
    return []  # each job runs once: printed by extra()


def _peak_mb() -> float:
    """This process's peak resident memory since it started (VmHWM; ``ru_maxrss`` would
    carry over the benchmark process's own peak into the workers it spawns)."""
    with open("/proc/self/status") as f:
        line = next(x for x in f if x.startswith("VmHWM:"))
    return int(line.split()[1]) / 1024.0  # kB


@contextlib.contextmanager
def _cluster(workers: int) -> Iterator[Any]:
    """A running cluster of ``workers`` processes, as ``--dask local:N`` starts it."""
    from posekit.cli.dask_batch import local_cluster

    with local_cluster(workers) as client:
        yield client


def _job(argv: list[str]) -> float:
    """Seconds of one ``posekit`` command run in this process (stderr silenced)."""
    start = time.perf_counter()
    with contextlib.redirect_stderr(io.StringIO()):
        status = main(argv)
    if status != 0:
        raise RuntimeError(f"posekit {' '.join(argv)} failed with status {status}")
    return time.perf_counter() - start


def _usage() -> tuple[float, float, int, float]:
    """This process's user and system CPU seconds (all threads), minor page faults, and the
    seconds its threads were ready to run but waited for a core (Linux ``schedstat``: time
    the machine's other processes took; 0 elsewhere)."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime, usage.ru_stime, usage.ru_minflt, _run_queue_s()


def _run_queue_s() -> float:
    waited = 0
    for stat in Path("/proc/self/task").glob("*/schedstat"):
        with contextlib.suppress(OSError, ValueError, IndexError):
            waited += int(stat.read_text().split()[1])  # ns on the run queue
    return waited / 1e9


def _work(client: Any) -> np.ndarray:
    """The workers' ``_usage`` summed: ``[user s, system s, page faults, run-queue s]``."""
    return np.sum([np.array(u, dtype=float) for u in client.run(_usage).values()], axis=0)


def _warm(argv: list[str]) -> None:
    """Run the command in this process (a worker, or the benchmark's) on a small input, so
    imports and compiled kernels are loaded before the clock runs, as on a running cluster."""
    argv = list(argv)
    out = Path(argv[argv.index("--output") + 1])
    mine = out.with_name(f"warm_{os.getpid()}_{out.name}")
    argv[argv.index("--output") + 1] = str(mine)
    _job(argv)
    mine.unlink()


def _import_tasks() -> None:
    """Import the module of the CLI's Dask tasks (a running cluster has run one before)."""
    importlib.import_module("posekit.cli.dask_batch")


def _warm_argv(argv: list[str]) -> list[str]:
    """``argv`` on the small warm-up input beside its input (``*_warm.npy``)."""
    i = argv.index("--input") + 1
    src = Path(argv[i])
    return [*argv[:i], str(src.with_name(src.name.split("_")[0] + "_warm.npy")), *argv[i + 1 :]]


def _on(workers: int, argv: list[str]) -> tuple[float, float, np.ndarray]:
    """Job seconds on a fresh cluster of ``workers`` (each warmed up), the workers' peak memory
    (MB) and their user and system CPU seconds, page faults and run-queue seconds for the job,
    summed (the work done, whatever the load), and this process's CPU seconds."""
    with _cluster(workers) as client:
        client.run(_warm, _warm_argv(argv))  # each worker: imports, compiled kernels, the task
        client.run(_import_tasks)
        _job([*_warm_argv(argv), "--dask", client.scheduler.address])  # the client's side
        before, mine = _work(client), np.array(_usage(), dtype=float)
        seconds = _job([*argv, "--dask", client.scheduler.address])
        work = _work(client) - before
        mine = np.array(_usage(), dtype=float) - mine  # the client, scheduler and nannies
        work = np.append(work, mine[0] + mine[1])
        peak = max(client.run(_peak_mb).values())
    return seconds, peak, work


def _enu_input(work: Path, n: int) -> Path:
    path = work / f"ecef_{n}.npy"
    out = np.lib.format.open_memmap(path, mode="w+", dtype=np.float64, shape=(n, 3))
    rng = np.random.default_rng(0)
    for lo in range(0, n, 1 << 22):  # written in pieces: 10^8 points are 2.4 GB
        hi = min(lo + (1 << 22), n)
        out[lo:hi] = rng.normal(size=(hi - lo, 3)) * 6.4e6
    out.flush()
    return path


def _ik_input(work: Path, n: int) -> Path:
    r = pk.puma560()
    path = work / f"poses_{n}.npy"
    out = np.lib.format.open_memmap(path, mode="w+", dtype=np.float64, shape=(n, 7))
    rng = np.random.default_rng(1)
    for lo in range(0, n, 1 << 18):
        hi = min(lo + (1 << 18), n)
        X = pk.SE3.from_matrix(r.fk_matrix(rng.uniform(r.qlim[0], r.qlim[1], (hi - lo, 6))))
        out[lo:hi] = np.column_stack([X.translation, X.rotation.as_quat()])
    out.flush()
    return path


def _load() -> str:
    return f"{os.getloadavg()[0]:.1f}"


def _compare(name: str, argv: list[str], big: int, small: int, work: Path) -> list[str]:
    """The rows of one job: scaling at ``big``, overhead and memory at ``small``."""
    repeats = int(os.environ.get("POSEKIT_BENCH_REPEATS", "1"))
    out = [f"\n### {name}  (seconds, throughput ratios; fastest of {repeats})"]
    src_big = argv[argv.index("--input") + 1]
    runs: dict[int, list[tuple[float, float, np.ndarray]]] = {1: [], 2: []}
    loads = [_load()]
    for _ in range(repeats):
        for workers in (1, 2):
            runs[workers].append(_on(workers, argv))
            loads.append(_load())
    (t1, m1, w1), (t2, m2, w2) = (min(runs[k], key=lambda r: r[0]) for k in (1, 2))
    c1, c2 = w1[0] + w1[1], w2[0] + w2[1]
    out.append(
        "runs (s): 1 worker " + ", ".join(f"{t:.1f}" for t, _, _ in runs[1]) + "; 2 workers "
        + ", ".join(f"{t:.1f}" for t, _, _ in runs[2]) + f"; load average {' '.join(loads)}"
    )  # fmt: skip
    out.append(
        f"worker CPU for the job: 1 worker {c1:.1f} s, 2 workers {c2:.1f} s together "
        f"({c2 / c1:.2f}x the work); 2 workers' CPU {c2 / t2:.2f} cores of the wall time, "
        f"1 worker's {c1 / t1:.2f}; user + system: 1 worker {w1[0]:.1f} + {w1[1]:.1f} s, "
        f"2 workers {w2[0]:.1f} + {w2[1]:.1f} s; page faults {w1[2]:.0f} and {w2[2]:.0f}"
    )
    out.append(
        f"the workers' threads waited for a core (run queue: others' load) {w1[3]:.1f} s "
        f"(1 worker) and {w2[3]:.1f} s (2 workers together); the client's process (client, "
        f"scheduler, nannies) used {w1[4]:.1f} s and {w2[4]:.1f} s of CPU"
    )
    speedup = t1 / t2
    verdict = "ok" if speedup >= 1.6 else "MISS"
    out.append(
        f"{big:.0e} rows ({Path(src_big).name}): 1 worker {t1:.1f} s, 2 workers {t2:.1f} s -> "
        f"{speedup:.2f}x throughput   [{verdict} >=1.6x]"
    )
    small_argv = [a.replace(f"_{big}.npy", f"_{small}.npy") for a in argv]
    _warm(_warm_argv(small_argv))
    u_in = np.array(_usage(), dtype=float)
    t_in = _job(small_argv)
    u_in = np.array(_usage(), dtype=float) - u_in
    t_d, m_small, w_d = _on(1, small_argv)
    t_local = _job([*small_argv, "--dask", "local:1"])
    loads.append(_load())
    ratio = t_d / t_in
    verdict = "ok" if ratio <= 1.3 else "MISS"
    out.append(
        f"{small:.0e} rows: in-process CLI {t_in:.1f} s, 1 worker {t_d:.1f} s -> {ratio:.2f}x "
        f"  [{verdict} <=1.3x]; --dask local:1 incl. starting it {t_local:.1f} s; "
        f"load average {loads[-1]}"
    )
    out.append(
        f"{small:.0e} rows, CPU user + system: in-process {u_in[0]:.2f} + {u_in[1]:.2f} s "
        f"(this process: the job and any BLAS threads), 1 worker {w_d[0]:.2f} + {w_d[1]:.2f} s "
        f"-> {(w_d[0] + w_d[1]) / (u_in[0] + u_in[1]):.2f}x the work"
    )
    out.append(
        f"peak memory per worker (VmHWM): {m_small:.0f} MB at {small:.0e} rows, "
        f"{m1:.0f} MB at {big:.0e} (1 worker), {m2:.0f} MB at {big:.0e} (2 workers)"
    )
    return out


def _ik_poses() -> int:
    """The IK job's size: 10^7 poses, or ``POSEKIT_BENCH_IK_POSES`` (an hour of one core at
    10^7 on a loaded machine)."""
    return int(float(os.environ.get("POSEKIT_BENCH_IK_POSES", "1e7")))


def extra(smoke: bool) -> list[str]:
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        return ["dask not installed: pip install 'posekit[dask]'"]
    work = Path(
        tempfile.mkdtemp(prefix="posekit-bench-dask-", dir=os.environ.get("POSEKIT_BENCH_DIR"))
    )
    jobs = os.environ.get("POSEKIT_BENCH_DASK", "enu,ik").split(",")
    try:
        n_enu, n_ik = (20_000, 2_000) if smoke else (10**8, _ik_poses())
        s_enu, s_ik = (10_000, 1_000) if smoke else (10**7, n_ik // 10)
        for n in (n_enu, s_enu) if "enu" in jobs or smoke else ():
            _enu_input(work, n)
        for n in (n_ik, s_ik) if "ik" in jobs or smoke else ():
            _ik_input(work, n)
        for name, n, rows in (("ecef", s_enu, 1 << 16), ("poses", s_ik, 1 << 12)):
            if (work / f"{name}_{n}.npy").exists():  # one block of the job: warm-up input
                np.save(work / f"{name}_warm.npy", np.load(work / f"{name}_{n}.npy")[:rows])
        enu = ["geo", "ecef", "--to", "enu", *ORIGIN, "--input", str(work / f"ecef_{n_enu}.npy"),
               "--output", str(work / "enu.npy")]  # fmt: skip
        ik = ["ik", "puma560", "--radians", "--input", str(work / f"poses_{n_ik}.npy"),
              "--output", str(work / "q.npy")]  # fmt: skip
        if smoke:
            with _cluster(1) as client:
                for argv in (enu, ik):
                    _job([*argv, "--dask", client.scheduler.address])
            return ["ecef -> enu and puma560 ik on a LocalCluster of 1: ran"]
        lines = [f"machine: {os.cpu_count()} cores, load average {_load()}; files in {work.parent}"]
        if "enu" in jobs:
            lines += _compare("ecef -> enu, .npy -> .npy", enu, n_enu, s_enu, work)
        if "ik" in jobs:
            lines += _compare("puma560 ik (nearest to 0), .npy -> .npy", ik, n_ik, s_ik, work)
        lines.append(f"load average after: {os.getloadavg()[0]:.1f}")
        return lines
    finally:
        shutil.rmtree(work, ignore_errors=True)
