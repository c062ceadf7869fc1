"""How a ``--dask`` job reaches the cluster: all its tasks in one graph (one ``update_graph`` on
the scheduler, the job pickled once), and ``--dask local``'s workers without Dask's 10 ms
statistical profiler (its CPU is the workers' own, docs/scale.md)."""

import numpy as np
from dask.distributed import SchedulerPlugin

from cli_helpers import run
from posekit.cli import dask_batch

ENU = ("geo", "ecef", "--to", "enu", "--origin", "48", "11", "500")


class _Graphs(SchedulerPlugin):
    """Counts the graphs the scheduler is sent with posekit's row tasks, and their tasks."""

    name = "posekit-test-graphs"

    def __init__(self):
        self.graphs = []

    def update_graph(self, scheduler, *, keys, **kwargs):
        rows = [k for k in keys if str(k).startswith("posekit-rows-")]
        if rows:
            self.graphs.append(len(rows))


def test_a_job_is_one_graph_of_all_its_tasks(capsys, client, tmp_path, monkeypatch):
    monkeypatch.setattr(dask_batch, "TASK_CHUNKS", 1)  # 65,536 rows a task
    points = tmp_path / "ecef.npy"
    np.save(points, np.random.default_rng(3).normal(size=(200_000, 3)) * 6.4e6)
    client.register_plugin(_Graphs())
    try:
        rc, _, err = run(capsys, *ENU, "--input", points, "--output", tmp_path / "enu.npy",
                         "--dask", client.scheduler.address)  # fmt: skip
        graphs = client.run_on_scheduler(
            lambda dask_scheduler: list(dask_scheduler.plugins[_Graphs.name].graphs)
        )
    finally:
        client.unregister_scheduler_plugin(_Graphs.name)
    assert rc == 0, err
    assert graphs == [4]  # 200,000 rows: 3 full tasks and a short one, sent together
    alone = tmp_path / "alone.npy"
    assert run(capsys, *ENU, "--input", points, "--output", alone)[0] == 0
    assert (tmp_path / "enu.npy").read_bytes() == alone.read_bytes()


def _profiling(dask_worker=None):
    return "profile" in dask_worker.periodic_callbacks


def test_local_workers_run_without_the_statistical_profiler():
    with dask_batch.client_for("local:1") as client:
        assert list(client.run(_profiling).values()) == [False]
        assert client.submit(sum, [1, 2], pure=False).result(timeout=60) == 3


def test_the_shared_cluster_profiles_as_dask_does_by_default(client):
    """The control: a cluster started with Dask's defaults has the profiler on."""
    assert set(client.run(_profiling).values()) == {True}


def test_an_empty_input_writes_an_empty_output(capsys, client, tmp_path):
    np.save(tmp_path / "none.npy", np.empty((0, 3)))
    out, alone = tmp_path / "enu.npy", tmp_path / "alone.npy"
    rc, _, err = run(capsys, *ENU, "--input", tmp_path / "none.npy", "--output", out,
                     "--dask", client.scheduler.address)  # fmt: skip
    assert rc == 0, err
    assert run(capsys, *ENU, "--input", tmp_path / "none.npy", "--output", alone)[0] == 0
    assert out.read_bytes() == alone.read_bytes()
    assert np.load(out).shape == (0, 3)
