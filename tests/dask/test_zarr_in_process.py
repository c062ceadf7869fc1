"""Zarr without ``--dask``: the in-process batch job reads and writes Zarr arrays as it does
.npy files (the same rows bit for bit, a store that appears whole or not at all), and refuses
what is not an (n, k) numeric Zarr array with a message saying what came."""

import sys

import numpy as np
import pytest
import zarr

import posekit as pk
import posekit._files
from cli_helpers import run
from posekit.cli import zarr_files

ROT = ("rot", "quat", "--to", "matrix")


@pytest.fixture
def quats(tmp_path):
    q = pk.SO3.random(3_000, rng=21).as_quat()
    q[7] = -q[7]  # q and -q: the same rotation
    np.save(tmp_path / "q.npy", q)
    z = zarr.create_array(store=str(tmp_path / "q.zarr"), shape=q.shape, chunks=(700, 4),
                          dtype="f8")  # fmt: skip
    z[:] = q
    return q


def test_zarr_to_zarr_equals_npy_to_npy(capsys, tmp_path, quats, monkeypatch):
    from posekit.cli import batch

    monkeypatch.setattr(batch, "CHUNK_ROWS", 1_000)  # several blocks, the last one short
    assert run(capsys, *ROT, "--input", tmp_path / "q.npy", "--output", tmp_path / "m.npy")[0] == 0
    rc, _, err = run(capsys, *ROT, "--input", tmp_path / "q.zarr", "--output", tmp_path / "m.zarr")
    assert rc == 0, err
    assert "3000 rows -> " in err
    got = zarr.open_array(str(tmp_path / "m.zarr"), mode="r")
    assert got.shape == (3_000, 9) and got.dtype == np.float64
    assert got[:].tobytes() == np.load(tmp_path / "m.npy").tobytes()
    want = pk.SO3.from_quat(quats).as_matrix().reshape(-1, 9)
    np.testing.assert_allclose(got[:], want, rtol=0, atol=4e-16)


def test_csv_to_zarr_and_zarr_to_csv(capsys, tmp_path, quats):
    text = "w,x,y,z\n# a comment\n" + "\n".join(
        ",".join(repr(float(v)) for v in r) for r in quats[:50]
    )
    (tmp_path / "q.csv").write_text(text + "\n")
    assert run(capsys, *ROT, "--input", tmp_path / "q.csv", "--output", tmp_path / "c.zarr")[0] == 0
    assert run(capsys, *ROT, "--input", tmp_path / "q.csv", "--output", tmp_path / "c.npy")[0] == 0
    got = zarr.open_array(str(tmp_path / "c.zarr"), mode="r")[:]
    assert got.tobytes() == np.load(tmp_path / "c.npy").tobytes()
    zarr.create_array(store=str(tmp_path / "q50.zarr"), shape=(50, 4), dtype="f8")[:] = quats[:50]
    rc, from_zarr, _ = run(capsys, *ROT, "--input", tmp_path / "q50.zarr")
    assert rc == 0 and len(from_zarr.splitlines()) == 51  # a header and 50 rows
    assert from_zarr == run(capsys, *ROT, "--input", tmp_path / "q.csv")[1]  # the same text


def test_negative_zero_and_nan_survive_the_store(tmp_path):
    """Every chunk is written, also one equal to the fill value: -0.0 stays -0.0."""
    with zarr_files.zarr_output(tmp_path / "z.zarr", 0, 2, 2) as (_, array):
        writer = zarr_files.ZarrWriter(array)
        writer.write(np.array([[-0.0, -0.0], [-0.0, -0.0]]))
        writer.write(np.array([[np.nan, 1.0]]))
    got = zarr.open_array(str(tmp_path / "z.zarr"), mode="r")[:]
    assert got.shape == (3, 2)
    assert np.signbit(got[:2]).all() and (got[:2] == 0).all()
    assert np.isnan(got[2, 0]) and got[2, 1] == 1.0


def test_an_array_inside_a_group_is_read_by_its_path(capsys, tmp_path, quats):
    group = zarr.open_group(str(tmp_path / "log.zarr"), mode="w")
    group.create_array("attitude", shape=quats.shape, dtype="f8")[:] = quats
    rc, _, err = run(capsys, *ROT, "--input", tmp_path / "log.zarr" / "attitude",
                     "--output", tmp_path / "m.npy")  # fmt: skip
    assert rc == 0, err
    want = pk.SO3.from_quat(quats).as_matrix().reshape(-1, 9)
    np.testing.assert_allclose(np.load(tmp_path / "m.npy"), want, rtol=0, atol=4e-16)


def test_one_row_stored_as_k_is_one_row(capsys, tmp_path):
    zarr.create_array(store=str(tmp_path / "one.zarr"), shape=(4,), dtype="f8")[:] = [1, 0, 0, 0]
    rc, out, _ = run(capsys, *ROT, "--input", tmp_path / "one.zarr")
    assert rc == 0
    assert out.splitlines()[1] == "1.0,0.0,0.0,0.0,1.0,0.0,0.0,0.0,1.0"


@pytest.mark.parametrize(
    ("shape", "dtype", "message"),
    [
        ((10, 3), "f8", "expected a Zarr array of shape (n, 4) with columns w,x,y,z"),
        ((2, 5, 4), "f8", "got shape (2, 5, 4)"),
        ((10, 4), "bool", "expected a numeric Zarr array, got dtype bool"),
    ],
)
def test_what_is_not_n_by_k_numbers_is_refused(capsys, tmp_path, shape, dtype, message):
    zarr.create_array(store=str(tmp_path / "bad.zarr"), shape=shape, dtype=dtype)
    rc, _, err = run(capsys, *ROT, "--input", tmp_path / "bad.zarr", "--output", tmp_path / "o.npy")
    assert rc == 1
    assert message in err
    assert not (tmp_path / "o.npy").exists()


def test_a_missing_or_non_store_input_is_named(capsys, tmp_path):
    rc, _, err = run(capsys, *ROT, "--input", tmp_path / "none.zarr")
    assert rc == 1 and "cannot read input Zarr store" in err and "no such store" in err
    (tmp_path / "empty.zarr").mkdir()
    rc, _, err = run(capsys, *ROT, "--input", tmp_path / "empty.zarr")
    assert rc == 1 and "not a Zarr store (no zarr.json or .zarray" in err


def test_a_failed_in_process_job_leaves_the_old_store(capsys, tmp_path, quats):
    out = tmp_path / "m.zarr"
    zarr.create_array(store=str(out), shape=(2, 9), dtype="f8")[:] = 5.0
    bad = quats.copy()
    bad[2_500] = 0.0
    np.save(tmp_path / "bad.npy", bad)
    rc, _, err = run(capsys, *ROT, "--input", tmp_path / "bad.npy", "--output", out)
    assert rc == 1 and "row 2500" in err
    assert (zarr.open_array(str(out), mode="r")[:] == 5.0).all()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.npy", "m.zarr", "q.npy", "q.zarr"]


@pytest.mark.parametrize("exchange", [True, False])
def test_an_existing_store_or_file_is_replaced(capsys, tmp_path, quats, monkeypatch, exchange):
    if not exchange:  # the two-rename fallback (no renameat2)
        monkeypatch.setattr(posekit._files, "_exchange", lambda a, b: False)
    out = tmp_path / "m.zarr"
    zarr.create_array(store=str(out), shape=(2, 9), dtype="f8")[:] = 5.0
    file_out = tmp_path / "f.zarr"
    file_out.write_bytes(b"a file of that name")
    for dest in (out, file_out):
        assert run(capsys, *ROT, "--input", tmp_path / "q.npy", "--output", dest)[0] == 0
        got = zarr.open_array(str(dest), mode="r")[:]
        np.testing.assert_allclose(
            got, pk.SO3.from_quat(quats).as_matrix().reshape(-1, 9), rtol=0, atol=4e-16
        )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.zarr", "m.zarr", "q.npy", "q.zarr"]


def test_precision_is_refused_for_zarr_output(capsys, tmp_path, quats):
    with pytest.raises(SystemExit) as info:
        run(capsys, *ROT, "--input", tmp_path / "q.npy", "--output", tmp_path / "m.zarr",
            "--precision", "3")  # fmt: skip
    assert info.value.code == 2
    assert "Zarr hold every float64 digit" in capsys.readouterr().err


def test_without_zarr_installed_the_advice_is_how_to_get_it(capsys, tmp_path, quats, monkeypatch):
    monkeypatch.setitem(sys.modules, "zarr", None)  # import zarr raises ImportError
    with pytest.raises(SystemExit) as info:
        run(capsys, *ROT, "--input", tmp_path / "q.zarr", "--output", tmp_path / "m.npy")
    assert info.value.code == 2
    assert "pip install 'posekit[dask]'" in capsys.readouterr().err
    assert not (tmp_path / "m.npy").exists()
