"""Zarr in and out of ``--dask`` batch jobs on the shared LocalCluster (2 worker processes):
the rows are the in-process job's bit for bit, the output store is chunked by the job's blocks
(``da.from_zarr`` partitions it so), a bad row is named by its row in the whole array, and a
failed job leaves no store (an existing one untouched)."""

import dask.array as da
import numpy as np
import pytest
import zarr

import posekit as pk
from cli_helpers import run
from posekit.cli import dask_batch

ENU = ("geo", "ecef", "--to", "enu", "--origin", "48", "11", "500")
N = 250_000  # 4 tasks of 65536 rows (TASK_CHUNKS = 1 here), the last one short
BLOCKS = ((65_536, 65_536, 65_536, N - 3 * 65_536), (3,))


@pytest.fixture(autouse=True)
def small_tasks(monkeypatch):
    monkeypatch.setattr(dask_batch, "TASK_CHUNKS", 1)


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """The same ECEF points as .npy and as a Zarr store whose chunks (100000 rows) do not
    line up with the tasks; and the in-process job's .npy output for them."""
    work = tmp_path_factory.mktemp("zarr")
    points = np.random.default_rng(1415).normal(size=(N, 3)) * 6.4e6
    np.save(work / "ecef.npy", points)
    store = zarr.create_array(
        store=str(work / "ecef.zarr"), shape=points.shape, chunks=(100_000, 3), dtype="f8"
    )
    store[:] = points
    return work


@pytest.fixture(scope="module")
def alone(inputs):
    """The in-process job on the .npy input (run once; capsys is per test)."""
    from posekit.cli.main import main

    out = inputs / "alone.npy"
    assert main([*ENU, "--input", str(inputs / "ecef.npy"), "--output", str(out)]) == 0
    return np.load(out)


def _zarr_rows(path):
    got = da.from_zarr(str(path))
    assert got.chunks == BLOCKS  # the job's blocks: one chunk each, aligned with the tasks
    return got.compute()


@pytest.mark.parametrize(("src", "dst"), [("npy", "zarr"), ("zarr", "zarr"), ("zarr", "npy")])
def test_zarr_in_or_out_gives_the_in_process_rows(capsys, client, inputs, alone, tmp_path, src, dst):  # fmt: skip
    out = tmp_path / f"enu.{dst}"
    rc, _, err = run(capsys, *ENU, "--input", inputs / f"ecef.{src}", "--output", out,
                     "--dask", client.scheduler.address)  # fmt: skip
    assert rc == 0, err
    assert f"{N} rows -> " in err
    got = _zarr_rows(out) if dst == "zarr" else np.load(out)
    assert got.dtype == np.float64 and got.tobytes() == alone.tobytes()  # bit for bit
    want = pk.geodesy.enu_from_ecef(np.load(inputs / "ecef.npy"), [48, 11, 500], degrees=True)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-15 * 2e7)  # and numpy's answer
    assert sorted(p.name for p in tmp_path.iterdir()) == [out.name]  # no temporary left


def test_the_in_process_zarr_output_is_the_same_store(capsys, client, inputs, tmp_path):
    here, there = tmp_path / "here.zarr", tmp_path / "there.zarr"
    argv = (*ENU, "--input", inputs / "ecef.zarr", "--output")
    assert run(capsys, *argv, here)[0] == 0
    assert run(capsys, *argv, there, "--dask", client.scheduler.address)[0] == 0
    a, b = zarr.open_array(str(here), mode="r"), zarr.open_array(str(there), mode="r")
    assert a.shape == b.shape == (N, 3) and a.chunks == b.chunks == (65_536, 3)
    assert a[:].tobytes() == b[:].tobytes()


def _quats(tmp_path, bad_rows, chunks):
    q = pk.SO3.random(200_000, rng=8).as_quat()
    q[list(bad_rows)] = 0.0
    path = tmp_path / "q.zarr"
    z = zarr.create_array(store=str(path), shape=q.shape, chunks=(chunks, 4), dtype="f8")
    z[:] = q
    return path


def test_a_bad_row_in_a_zarr_block_is_named_by_its_global_row(capsys, client, tmp_path):
    src = _quats(tmp_path, [150_001, 190_000], chunks=50_000)  # 4th chunk, 3rd task
    out = tmp_path / "m.zarr"
    cmd = ("rot", "quat", "--to", "matrix", "--input", src, "--output", out)
    rc, _, alone = run(capsys, *cmd)
    assert rc == 1 and f"{src}, row 150001" in alone
    rc, _, spread = run(capsys, *cmd, "--dask", client.scheduler.address)
    assert rc == 1
    assert spread == alone  # the same message, the first bad row of the whole array
    assert sorted(p.name for p in tmp_path.iterdir()) == ["q.zarr"]  # no output, no temporary


def test_a_failed_job_leaves_an_existing_store_untouched(capsys, client, inputs, tmp_path):
    out = tmp_path / "enu.zarr"
    old = zarr.create_array(store=str(out), shape=(5, 3), chunks=(2, 3), dtype="f8")
    old[:] = np.arange(15.0).reshape(5, 3)
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    bad = np.load(inputs / "ecef.npy")
    bad[200_000, 1] = np.nan
    np.save(tmp_path / "bad.npy", bad)
    rc, _, err = run(capsys, *ENU, "--input", tmp_path / "bad.npy", "--output", out,
                     "--dask", client.scheduler.address)  # fmt: skip
    assert rc == 1
    assert "row 200000, column 2 (y): expected a finite number, found nan" in err
    after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.npy", "enu.zarr"]


def test_a_successful_job_replaces_an_existing_store(capsys, client, inputs, alone, tmp_path):
    out = tmp_path / "enu.zarr"
    zarr.create_array(store=str(out), shape=(5, 3), chunks=(2, 3), dtype="f8")[:] = 1.0
    rc, _, err = run(capsys, *ENU, "--input", inputs / "ecef.npy", "--output", out,
                     "--dask", client.scheduler.address)  # fmt: skip
    assert rc == 0, err
    assert _zarr_rows(out).tobytes() == alone.tobytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["enu.zarr"]


def test_a_folder_that_is_not_a_store_is_never_replaced(capsys, inputs, tmp_path):
    out = tmp_path / "photos.zarr"
    out.mkdir()
    (out / "holiday.jpg").write_bytes(b"precious")
    rc, _, err = run(
        capsys, *ENU, "--input", inputs / "ecef.npy", "--output", out, "--dask", "tcp://127.0.0.1:9"
    )  # refused before any scheduler is asked
    assert rc == 1
    assert "is a folder that is not a Zarr store" in err
    assert (out / "holiday.jpg").read_bytes() == b"precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["photos.zarr"]


def test_a_zarr_group_is_refused_with_its_arrays_named(capsys, tmp_path):
    group = zarr.open_group(str(tmp_path / "survey.zarr"), mode="w")
    group.create_array("points", shape=(4, 3), dtype="f8")
    rc, _, err = run(capsys, *ENU, "--input", tmp_path / "survey.zarr", "--output",
                     tmp_path / "o.npy", "--dask", "local:1")  # fmt: skip
    assert rc == 1
    assert "a Zarr group, expected an array" in err and "points" in err
