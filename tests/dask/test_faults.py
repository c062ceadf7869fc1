"""A worker process killed (SIGKILL) in the middle of a job: Dask reruns its tasks on the
other worker (and the nanny restarts it); the job completes with the same result."""

import os
import signal
import threading
import time

import dask.array as da
import numpy as np
import pytest

import posekit as pk
import posekit.dask as pkd
from cli_helpers import run
from posekit import geodesy
from posekit.cli import dask_batch

WAIT_S = 120

pytestmark = pytest.mark.skipif(os.name != "posix", reason="kills a worker with SIGKILL")


def _kill_one_worker_when_busy(client, done, min_finished=1):
    """SIGKILL a worker once ``min_finished`` tasks of the job are done and others still run;
    the pid killed (None if the job ended first)."""
    deadline = time.monotonic() + WAIT_S
    while time.monotonic() < deadline and not done():
        busy = {w: len(ts) for w, ts in client.processing().items() if ts}
        finished = sum(1 for s in client.run_on_scheduler(_states).values() if s == "memory")
        if busy and finished >= min_finished:
            pids = client.run(os.getpid)
            victim = max(busy, key=busy.get)
            os.kill(pids[victim], signal.SIGKILL)
            return pids[victim]
        time.sleep(0.05)
    return None


def _states(dask_scheduler=None):
    return {str(k): ts.state for k, ts in dask_scheduler.tasks.items()}


def test_library_job_survives_a_killed_worker(client):
    rng = np.random.default_rng(99)
    x = rng.normal(size=(8_000, 3)) * 6.4e6

    def slow(block):  # defined here: pickled by value to the workers
        time.sleep(0.15)
        return geodesy.geodetic_from_ecef(block)

    future = client.compute(pkd.map(slow, da.from_array(x, chunks=(500, 3))))  # 16 tasks
    victim = _kill_one_worker_when_busy(client, future.done, min_finished=2)
    assert victim is not None, "the job ended before a worker could be killed"
    got = future.result(timeout=WAIT_S)
    want = np.concatenate(
        [geodesy.geodetic_from_ecef(x[i : i + 500]) for i in range(0, 8_000, 500)]
    )
    # each block is the library call; a worker (or this process) that has loaded the compiled
    # kernels in an earlier test takes that path, which agrees with numpy's to a few ulp, not
    # to the last bit (docs/scale.md): seen 7e-9 m in heights of ~1e7 m, 1 ulp in the angles
    assert np.all(np.abs(got - want) <= [1e-14, 1e-14, 1e-7])  # rad, rad, m
    assert victim not in client.run(os.getpid).values()


def _run_killing_a_worker(capsys, client, argv):
    """Run the command ``argv`` on ``client``'s cluster, kill a worker mid-job; it succeeds."""
    status = {}
    spread = (*argv, "--dask", client.scheduler.address)
    job = threading.Thread(target=lambda: status.update(rc=run(capsys, *spread)[0]))
    job.start()
    victim = _kill_one_worker_when_busy(client, lambda: not job.is_alive(), min_finished=2)
    job.join(WAIT_S)
    assert not job.is_alive() and status["rc"] == 0
    assert victim is not None, "the job ended before a worker could be killed"


def test_cli_job_survives_a_killed_worker(capsys, client, tmp_path, monkeypatch):
    monkeypatch.setattr(dask_batch, "TASK_CHUNKS", 1)  # 4096 poses per task: 11 tasks
    r = pk.puma560()
    q = np.random.default_rng(7).uniform(r.qlim[0], r.qlim[1], size=(45_000, 6))
    X = pk.SE3.from_matrix(r.fk_matrix(q))
    poses = tmp_path / "poses.npy"
    np.save(poses, np.column_stack([X.translation, X.rotation.as_quat()]))
    cmd = ("ik", "puma560", "--input", poses, "--radians", "--output")
    assert run(capsys, *cmd, tmp_path / "alone.npy")[0] == 0
    _run_killing_a_worker(capsys, client, (*cmd, tmp_path / "spread.npy"))
    assert (tmp_path / "spread.npy").read_bytes() == (tmp_path / "alone.npy").read_bytes()


def test_zarr_job_survives_a_killed_worker(capsys, client, tmp_path, monkeypatch):
    """Zarr in and out: the rerun task rewrites its own whole chunks, the store is complete."""
    import zarr

    monkeypatch.setattr(dask_batch, "TASK_CHUNKS", 1)  # 4096 poses per task: 11 tasks
    r = pk.puma560()
    q = np.random.default_rng(8).uniform(r.qlim[0], r.qlim[1], size=(45_000, 6))
    X = pk.SE3.from_matrix(r.fk_matrix(q))
    poses = np.column_stack([X.translation, X.rotation.as_quat()])
    zarr.create_array(store=str(tmp_path / "poses.zarr"), shape=poses.shape, chunks=(10_000, 7),
                      dtype="f8")[:] = poses  # fmt: skip
    cmd = ("ik", "puma560", "--input", tmp_path / "poses.zarr", "--radians", "--output")
    assert run(capsys, *cmd, tmp_path / "alone.npy")[0] == 0
    _run_killing_a_worker(capsys, client, (*cmd, tmp_path / "q.zarr"))
    got = zarr.open_array(str(tmp_path / "q.zarr"), mode="r")
    assert got.chunks == (4_096, 7)
    assert got[:].tobytes() == np.load(tmp_path / "alone.npy").tobytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["alone.npy", "poses.zarr", "q.zarr"]


def test_a_task_that_keeps_killing_its_worker_fails_the_job_cleanly(capsys, tmp_path):
    """Past ``allowed-failures`` (0 here: the first death) the job ends with a data error naming
    the rows, and no output file; an existing one stays."""
    import logging

    import dask
    from dask.distributed import LocalCluster

    def deadly(a):  # kills the worker process that runs it
        os.kill(os.getpid(), signal.SIGKILL)
        return a

    src, out = tmp_path / "in.npy", tmp_path / "out.npy"
    np.save(src, np.ones((10, 3)))
    out.write_bytes(b"keep me")
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 0}),
        LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=":0",
                     silence_logs=logging.CRITICAL) as cluster,
        pytest.raises(dask_batch.DataError, match=r"died each time it ran rows 0-9"),
    ):  # fmt: skip
        dask_batch.convert(
            cluster.scheduler_address, src, out, deadly, ["x", "y", "z"], ["x", "y", "z"],
            chunk_rows=100,
        )  # fmt: skip
    assert out.read_bytes() == b"keep me"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.npy", "out.npy"]
