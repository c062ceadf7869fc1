"""``--dask`` on the command line against the shared LocalCluster (and one ``local:2``):
the output file is byte for byte the in-process job's (same blocks, same kernel), bad rows are
named as in one process, nothing partial is left, an unreachable scheduler fails in seconds."""

import time

import numpy as np
import pytest

import posekit as pk
from cli_helpers import run
from posekit.cli import dask_batch, dask_option

ENU = ("geo", "ecef", "--to", "enu", "--origin", "48", "11", "500")


@pytest.fixture(autouse=True)
def small_tasks(monkeypatch):
    """One 65536-row block per task (default 16), so test-sized files make several tasks."""
    monkeypatch.setattr(dask_batch, "TASK_CHUNKS", 1)


@pytest.fixture(scope="module")
def points(tmp_path_factory):
    rng = np.random.default_rng(1414)
    path = tmp_path_factory.mktemp("dask") / "ecef.npy"
    np.save(path, rng.normal(size=(250_000, 3)) * 6.4e6)  # 4 tasks, the last one short
    return path


def test_geo_on_the_cluster_writes_the_in_process_bytes(capsys, client, points, tmp_path):
    alone, spread = tmp_path / "alone.npy", tmp_path / "spread.npy"
    assert run(capsys, *ENU, "--input", points, "--output", alone)[0] == 0
    rc, out, err = run(capsys, *ENU, "--input", points, "--output", spread,
                       "--dask", client.scheduler.address)  # fmt: skip
    assert rc == 0, err
    assert out == "" and "250000 rows -> " in err
    assert spread.read_bytes() == alone.read_bytes()
    got = np.load(spread)
    want = pk.geodesy.enu_from_ecef(np.load(points), [48, 11, 500], degrees=True)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-15 * 2e7)


def test_ik_on_a_local_cluster_of_two(capsys, tmp_path):
    r = pk.puma560()
    rng = np.random.default_rng(6)
    q = rng.uniform(r.qlim[0], r.qlim[1], size=(9_000, 6))
    X = pk.SE3.from_matrix(r.fk_matrix(q))
    poses = tmp_path / "poses.npy"
    np.save(poses, np.column_stack([X.translation, X.rotation.as_quat()]))
    alone, spread = tmp_path / "alone.npy", tmp_path / "spread.npy"
    ik = ("ik", "puma560", "--input", poses, "--radians")
    assert run(capsys, *ik, "--output", alone)[0] == 0
    rc, _, err = run(capsys, *ik, "--output", spread, "--dask", "local:2")
    assert rc == 0, err
    assert spread.read_bytes() == alone.read_bytes()  # 9000 rows: 3 tasks of 4096
    sol = np.load(spread)
    assert sol.shape == (9_000, 7) and (sol[:, 6] == 1).all()
    np.testing.assert_allclose(r.fk_matrix(sol[:, :6]), X.as_matrix(), rtol=0, atol=1e-12)


def test_a_bad_row_fails_the_job_as_in_one_process(capsys, client, tmp_path):
    q = pk.SO3.random(200_000, rng=8).as_quat()
    q[150_001] = 0.0  # in the third task
    q[190_000] = 0.0  # a later one: the first in the file is named
    path, out = tmp_path / "q.npy", tmp_path / "m.npy"
    np.save(path, q)
    out.write_bytes(b"keep me")
    cmd = ("rot", "quat", "--to", "matrix", "--input", path, "--output", out)
    rc, _, alone = run(capsys, *cmd)
    assert rc == 1 and "row 150001" in alone
    rc, _, spread = run(capsys, *cmd, "--dask", client.scheduler.address)
    assert rc == 1
    assert spread == alone  # the same message, the same row
    assert out.read_bytes() == b"keep me"  # untouched, and no temporary file left beside it
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.npy", "q.npy"]


def test_a_non_finite_value_is_named(capsys, client, points, tmp_path):
    p = np.load(points)
    p[70_000, 2] = np.inf
    bad = tmp_path / "bad.npy"
    np.save(bad, p)
    rc, _, err = run(capsys, *ENU, "--input", bad, "--output", tmp_path / "o.npy",
                     "--dask", client.scheduler.address)  # fmt: skip
    assert rc == 1
    assert "row 70000, column 3 (z): expected a finite number, found inf" in err
    assert not (tmp_path / "o.npy").exists()


def test_an_unreachable_scheduler_fails_within_seconds(capsys, points, tmp_path):
    start = time.monotonic()
    rc, _, err = run(capsys, *ENU, "--input", points, "--output", tmp_path / "o.npy",
                     "--dask", "tcp://127.0.0.1:9")  # fmt: skip
    assert time.monotonic() - start < 30  # CONNECT_TIMEOUT_S is 3 s; imports on a loaded box
    assert rc == 1
    assert "cannot reach the Dask scheduler at 'tcp://127.0.0.1:9'" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (("--input", "rows.csv", "--output", "o.npy"), "convert it to .npy first"),
        (("--input", "-", "--output", "o.npy"), "not CSV on stdin: convert it to .npy first"),
        (("--input", "in.npy"), "give --output FILE.npy"),
        (("--input", "in.npy", "--output", "o.csv"), "give --output FILE.npy"),
        (("--input", "in.npy", "--output", "o.h5"), "expected a .npy file or a .zarr store"),
        (("--input", "in.h5", "--output", "o.zarr"), "got '.h5'"),
        ((), "--dask needs --input"),
    ],
)
def test_what_dask_refuses_is_a_usage_error(capsys, extra, message):
    with pytest.raises(SystemExit) as info:
        run(capsys, *ENU, *extra, "--dask", "local")
    assert info.value.code == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("value", ["local:0", "local:x", "local:-1", "local:", ""])
def test_a_bad_dask_value_is_refused(capsys, value):
    with pytest.raises(SystemExit) as info:
        run(capsys, *ENU, "--input", "in.npy", "--output", "o.npy", "--dask", value)
    assert info.value.code == 2
    assert "expected local, local:N" in capsys.readouterr().err


def test_a_host_named_local_something_is_an_address():
    assert dask_option.dask_address("localhost:8786") == "localhost:8786"
    assert dask_option.dask_address("local:3") == "local:3"


def test_progress_is_fed_by_completed_tasks(capsys, client, points, tmp_path, monkeypatch):
    fed = []
    real = dask_batch._progress_bar

    def recording(enabled, total, unit):  # the real tqdm bar, its updates recorded
        bar = real(enabled, total, unit)
        update = bar.update
        bar.update = lambda n: (fed.append(n), update(n))
        return bar

    monkeypatch.setattr(dask_batch, "_progress_bar", recording)
    n = dask_batch.convert(
        client.scheduler.address, points, tmp_path / "o.npy", lambda a: a * 2.0,
        ["x", "y", "z"], ["x", "y", "z"], chunk_rows=65_536, progress=True,
    )  # fmt: skip
    assert n == 250_000
    np.testing.assert_array_equal(np.load(tmp_path / "o.npy"), np.load(points) * 2.0)
    assert sorted(fed) == [250_000 - 3 * 65_536, 65_536, 65_536, 65_536]  # one per task
    assert "/250k" in capsys.readouterr().err  # tqdm drew on stderr
