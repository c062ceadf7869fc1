"""Review 12 (revdask): many blocks, one answer."""

import dask
import dask.array as da
import numpy as np
import pytest

import posekit as pk
import posekit.dask as pkd


def _unknown_rows(a, chunk):
    """``a`` as a dask array whose number of rows dask does not know (boolean indexing)."""
    d = da.from_array(a, chunks=(chunk, *a.shape[1:]))
    return d[da.from_array(np.ones(len(a), bool), chunks=chunk)]


def test_numeric_ik_of_unknown_row_count_is_refused_by_name():
    """pkd.ik took numeric IK's row numbers from da.arange(nan): a bare ValueError ("cannot
    convert float NaN to integer") where fk and every other wrapper say what to do."""
    robot = pk.robots.panda()
    X = _unknown_rows(robot.fk_matrix(np.zeros((5, 7))), 2)
    assert np.isnan(X.shape[0])
    with pytest.raises(pk.InputError, match=r"unknown number of rows.*compute_chunk_sizes"):
        pkd.ik(robot, X)
    with pytest.raises(pk.InputError, match=r"unknown number of rows.*compute_chunk_sizes"):
        pkd.ik(pk.puma560(), X, numeric=True)


def test_numeric_ik_after_compute_chunk_sizes_equals_one_call():
    """The advice works: the same rows as one ik_numeric call over all rows."""
    robot = pk.robots.panda()
    X_np = robot.fk_matrix(np.random.default_rng(4).uniform(-1, 1, (6, 7)))
    X = _unknown_rows(X_np, 3).compute_chunk_sizes()
    one = robot.ik_numeric(X_np, rng=5)
    with dask.config.set(scheduler="synchronous"):
        got = dask.compute(pkd.ik(robot, X, rng=5))[0]
    np.testing.assert_array_equal(got["success"], one.success)
    np.testing.assert_array_equal(got["restarts"], one.restarts)
    np.testing.assert_allclose(got["q"], one.q, atol=1e-8)


@pytest.fixture(params=["numpy", "compiled"])
def path(request):
    """The numpy or the compiled path of ik_numeric (here, as in the synchronous blocks)."""
    from posekit import _fast

    if request.param == "compiled" and not _fast.load():
        pytest.skip("numba is not installed")  # pragma: no cover - make test installs it
    (_fast.disable if request.param == "numpy" else _fast.enable)()
    yield request.param
    _fast.enable()


FIELDS = ("q", "success", "iterations", "restarts", "pos_error", "rot_error", "reason")
KW = {"tol": 1e-10, "max_iter": 8, "restarts": 20, "rng": 11}  # few steps: restarts are common


def _targets(robot, n, seed):
    """Targets near the joint limits (q0 = 0 often fails: restarts drawn)."""
    rng = np.random.default_rng(seed)
    lo, width = robot._sample_box()
    u = rng.choice([0.03, 0.97], (n, robot.n)) + rng.uniform(-0.02, 0.02, (n, robot.n))
    return robot.fk_matrix(lo + width * u)


def _same(got, one):
    for f in FIELDS:
        a, b = np.asarray(got[f]), np.asarray(getattr(one, f))
        if f == "reason":  # object arrays of str from the blocks
            a = a.astype(b.dtype)
        assert a.shape == b.shape, f
        assert a.tobytes() == b.tobytes(), f  # bit for bit


def test_numeric_ik_of_rows_of_several_targets_draws_one_calls_restarts(path):
    """X (n, 3, 4, 4): a block starting at row r was called with first_index=r, but target
    (r, 0) is flat index 3r of one call: its restarts were other draws (other q, iterations,
    restarts than the one call the docs promise, bit for bit)."""
    robot = pk.robots.panda()
    X = _targets(robot, 24, 3).reshape(8, 3, 4, 4)
    one = robot.ik_numeric(X, **KW)
    assert (one.restarts > 0).sum() >= 6
    with dask.config.set(scheduler="synchronous"):
        for chunks in [(3, 3, 4, 4), (2, 1, 4, 4), (8, 3, 4, 4)]:
            _same(dask.compute(pkd.ik(robot, da.from_array(X, chunks=chunks), **KW))[0], one)
        _same(dask.compute(pkd.ik(robot, X, chunk_rows=5, **KW))[0], one)


def test_numeric_ik_of_one_row_blocks_equals_one_call(path):
    """A block of one row (a ragged last chunk, chunk_rows=1) ran ik_numeric's one-target
    path, which rounds otherwise than the batch of one call over all rows: on the numpy path
    every such row differed (q by ~1e-10, within tol, not the bits the docs promise)."""
    robot = pk.robots.panda()
    X = _targets(robot, 9, 5)
    one = robot.ik_numeric(X, **KW)
    with dask.config.set(scheduler="synchronous"):
        for chunks in [(1, 4, 4), (4, 4, 4)]:  # 4, 4, 1: a ragged last row
            _same(dask.compute(pkd.ik(robot, da.from_array(X, chunks=chunks), **KW))[0], one)
        _same(dask.compute(pkd.ik(robot, X, chunk_rows=2, **KW))[0], one)
        # one row in all: one call of one target, as the blocks' single task
        single = robot.ik_numeric(X[:1], **KW)
        _same(dask.compute(pkd.ik(robot, X[:1], **KW))[0], single)


def _store_with_points(tmp_path):
    """A Zarr group ``s.zarr`` holding the arrays ``points`` (5, 3) and ``other``."""
    zarr = pytest.importorskip("zarr")
    group = zarr.open_group(str(tmp_path / "s.zarr"), mode="w")
    group.create_array("points", shape=(5, 3), dtype="f8")[:] = np.full((5, 3), 7e6)
    group.create_array("other", shape=(2,), dtype="f8")[:] = 1.0
    return tmp_path / "s.zarr"


ENU = ("geo", "ecef", "--to", "enu", "--origin", "48", "11", "500")


def test_dask_output_store_around_the_input_is_refused(capsys, tmp_path):
    """--input s.zarr/points --output s.zarr --dask ran, then swapped the output array in
    place of the store: the input and the store's other arrays were deleted."""
    from cli_helpers import run

    store = _store_with_points(tmp_path)
    with pytest.raises(SystemExit) as info:  # a usage error: before any cluster starts
        run(capsys, *ENU, "--input", store / "points", "--output", store, "--dask", "local:1")
    err = capsys.readouterr().err
    assert info.value.code == 2 and "holds the input" in err and "would delete the input" in err
    assert sorted(p.name for p in store.iterdir()) == ["other", "points", "zarr.json"]
    np.testing.assert_array_equal(np.load(_npy_of(store / "points", tmp_path)), 7e6)


def _npy_of(array_path, tmp_path):
    """The Zarr array at ``array_path`` saved as .npy (reads it back)."""
    import zarr

    out = tmp_path / "read.npy"
    np.save(out, zarr.open_array(str(array_path), mode="r")[:])
    return out


def test_in_process_output_store_around_the_input_is_refused(capsys, tmp_path):
    """The same without --dask: the in-process job deletes the input store's arrays too."""
    from cli_helpers import run

    store = _store_with_points(tmp_path)
    with pytest.raises(SystemExit) as info:
        run(capsys, *ENU, "--input", store / "points", "--output", store)
    assert sorted(p.name for p in store.iterdir()) == ["other", "points", "zarr.json"]
    assert info.value.code == 2 and "holds the input" in capsys.readouterr().err


def test_a_joint_row_per_target_is_refused_by_name():
    """q_ref (or q0) of one row per target is documented as one row for all: it was refused
    as "func must keep the leading axis" (closed form) or with a block's shape, (1, 4, 4), as
    if the targets were wrong (numeric), naming neither the argument nor the caller's shape."""
    puma, panda = pk.puma560(), pk.robots.panda()
    X6, X7 = puma.fk_matrix(np.zeros((6, 6))), panda.fk_matrix(np.zeros((6, 7)))
    with pytest.raises(
        pk.InputError, match=r"one q_ref of shape \(6,\) for all rows, got \(6, 6\)"
    ):
        pkd.ik(puma, X6, q_ref=np.zeros((6, 6)), chunk_rows=2)
    with pytest.raises(pk.InputError, match=r"one q0 of shape \(7,\) for all rows, got \(6, 7\)"):
        pkd.ik(panda, X7, q0=np.zeros((6, 7)), chunk_rows=2)
    with pytest.raises(
        pk.InputError, match=r"one q_ref of shape \(7,\) for all rows, got \(6, 7\)"
    ):
        pkd.ik(panda, X7, q_ref=np.zeros((6, 7)), chunk_rows=2)
    # one row for all, as (dof,) or (1, dof): as one call
    with dask.config.set(scheduler="synchronous"):
        for ref in (np.full(6, 0.1), np.full((1, 6), 0.1)):
            got = pkd.ik(puma, X6, q_ref=ref, chunk_rows=4)["q"].compute()
            np.testing.assert_allclose(got, puma.ik(X6, q_ref=ref).q, rtol=0, atol=1e-12)


def test_first_index_of_the_caller_is_refused_by_name():
    """first_index=3 was Python's TypeError "got multiple values for keyword argument"
    from inside a block (the blocks set it themselves)."""
    panda = pk.robots.panda()
    with pytest.raises(pk.InputError, match=r"expected no first_index.*got first_index=3"):
        pkd.ik(panda, panda.fk_matrix(np.zeros((4, 7))), first_index=3)
