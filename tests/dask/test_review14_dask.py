"""Session 14's defect hunt in posekit.dask: graph structure, chunkings, empty inputs, dtypes."""

import numpy as np
import pytest

da = pytest.importorskip("dask.array", reason="posekit[dask] is a test requirement")

import posekit as pk  # noqa: E402

ORIGIN = [48.0, 11.0, 500.0]


def _layers_and_tasks(y):
    graph = y.__dask_graph__()
    return len(graph.layers), len(dict(graph))


def test_the_graph_has_a_constant_number_of_layers_whatever_the_blocks():
    """A layer per block (from_delayed + concatenate) made every compute cull each layer
    against all keys: quadratic in the blocks (8,000 blocks took 21 s of overhead, 4,000 5 s)."""
    few = pk.dask.enu_from_ecef(da.ones((20, 3), chunks=(2, 3)), ORIGIN, degrees=True)
    many = pk.dask.enu_from_ecef(da.ones((2000, 3), chunks=(2, 3)), ORIGIN, degrees=True)
    layers_few, tasks_few = _layers_and_tasks(few)
    layers_many, tasks_many = _layers_and_tasks(many)
    assert layers_many == layers_few <= 6
    assert tasks_many <= 100 * tasks_few  # linear: 100x the blocks, at most 100x the tasks
    want = pk.geodesy.enu_from_ecef(np.ones((2000, 3)), ORIGIN, degrees=True)
    np.testing.assert_allclose(many.compute(scheduler="sync"), want, rtol=0, atol=1e-9)


def test_a_dict_result_keeps_a_constant_number_of_layers():
    r = pk.puma560()
    X = np.broadcast_to(r.fk_matrix(np.full(6, 0.3)), (40, 4, 4))
    few = pk.dask.ik(r, X, chunk_rows=20)
    many = pk.dask.ik(r, X, chunk_rows=1)
    assert len(few["q"].__dask_graph__().layers) == len(many["q"].__dask_graph__().layers)
    sol = r.ik(X)
    np.testing.assert_array_equal(many["valid"].compute(scheduler="sync"), sol.valid)
    np.testing.assert_allclose(many["q"].compute(scheduler="sync"), sol.q, rtol=0, atol=1e-12)


def test_empty_ik_gives_text_as_object_as_every_other_length():
    r = pk.puma560()
    empty = pk.dask.ik(r, da.zeros((0, 4, 4), chunks=(5, 4, 4)))
    some = pk.dask.ik(r, np.broadcast_to(np.eye(4), (3, 4, 4)))
    assert empty["reason"].dtype == some["reason"].dtype == np.dtype(object)
    assert empty["reason"].compute().dtype == np.dtype(object)


def _boom(block):
    raise RuntimeError("the input was computed")


def test_building_a_job_computes_nothing_of_its_input():
    """Shape and dtype came from func on the first row, computed at once: one block of the
    input's graph ran at construction (a chain of k wrappers ran k - 1 upstream blocks, each
    again at compute), and a bad row 0 failed before any compute."""
    never = da.zeros((100, 3), chunks=(10, 3)).map_blocks(_boom, dtype=float)
    llh = pk.dask.geodetic_from_ecef(never)
    enu = pk.dask.enu_from_ecef(pk.dask.ecef_from_geodetic(llh), ORIGIN, degrees=True)
    assert enu.shape == (100, 3) and enu.dtype == np.float64
    r = pk.puma560()
    sol = pk.dask.ik(
        r, pk.dask.fk(r, da.zeros((20, 6), chunks=(5, 6)).map_blocks(_boom, dtype=float))
    )
    assert sol["q"].shape == (20, 8, 6) and sol["reason"].dtype == object
    numeric = pk.dask.ik(
        r, da.zeros((20, 4, 4), chunks=(5, 4, 4)).map_blocks(_boom, dtype=float), numeric=True
    )
    assert numeric["q"].shape == (20, 6) and numeric["iterations"].dtype.kind == "i"
    with pytest.raises(RuntimeError, match="input was computed"):
        enu.compute(scheduler="sync")


def test_a_function_that_cannot_take_no_rows_is_sampled_on_the_first_row():
    p = np.arange(12.0).reshape(4, 3)
    centred = pk.dask.map(lambda a: a - a.mean(axis=0), p, chunk_rows=4)  # warns on no rows
    np.testing.assert_array_equal(centred.compute(scheduler="sync"), p - p.mean(axis=0))
    reshaped = pk.dask.map(lambda a: a.reshape(len(a), -1), p, chunk_rows=3)  # fails on none
    np.testing.assert_array_equal(reshaped.compute(scheduler="sync"), p)


def test_a_block_of_other_rows_than_it_was_given_is_refused_not_mislabelled():
    """The lazy result declared (n, ...) but computed whatever the blocks returned: a
    function keeping one row of each block gave a (3, 3) array where (10, 3) was declared."""
    x = da.from_array(np.arange(30.0).reshape(10, 3), chunks=4)
    lazy = pk.dask.map(lambda p: p[:1], x)
    assert lazy.shape == (10, 3)
    with pytest.raises(
        pk.InputError, match=r"keep the leading axis.*rows \d+ to \d+ gave \(1, 3\)"
    ):
        lazy.compute(scheduler="sync")
    wrong_dtype = pk.dask.map(lambda p: p if len(p) == 0 else p.astype(np.float32), x)
    with pytest.raises(pk.InputError, match=r"float64 it gave before: rows .* float32"):
        wrong_dtype.compute(scheduler="sync")


def test_a_dask_array_constant_is_computed_once_not_in_every_block(client):
    """A dask array among the constants was handed to every block unevaluated: each block
    computed it again (5 blocks, 5 computes; on a cluster, a compute from inside a task)."""
    computed = []

    def counted(b):
        computed.append(1)
        return b

    origin = da.from_array(np.array(ORIGIN)).map_blocks(counted, dtype=float)
    rng = np.random.default_rng(3)
    llh = np.column_stack(
        [rng.uniform(47, 49, 50), rng.uniform(10, 12, 50), rng.uniform(0, 900, 50)]
    )
    ecef = pk.geodesy.ecef_from_geodetic(llh, degrees=True)
    lazy = pk.dask.map(
        lambda p, llh0: pk.geodesy.enu_from_ecef(p, np.asarray(llh0), degrees=True),
        da.from_array(ecef, chunks=10),
        llh0=origin,
    )
    before = len(computed)
    got = lazy.compute(scheduler="sync")
    assert len(computed) - before == 1
    want = pk.geodesy.enu_from_ecef(ecef, ORIGIN, degrees=True)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-8)
    on_cluster = client.compute(lazy).result(timeout=120)
    np.testing.assert_allclose(on_cluster, want, rtol=0, atol=1e-8)


@pytest.mark.parametrize("rows", [1, 7, 97, 500])
def test_any_chunking_threaded_equals_the_per_block_numpy_call(rows):
    """Chunks of 1 row, primes, the whole array, chunks that cut the 3 x 3 core axes: the
    threaded scheduler's blocks equal the numpy call of the same blocks, bit for bit."""
    R = pk.SO3.random(500, rng=rows).as_matrix()
    R[13] = np.nan
    lazy = pk.dask.euler_from_matrix(
        da.from_array(R, chunks=(rows, 2, 1)), "zyx", convention="intrinsic"
    )
    assert lazy.chunks[0] == da.from_array(R, chunks=(rows, 3, 3)).chunks[0]
    got = lazy.compute(scheduler="threads", num_workers=4)
    want = np.concatenate(
        [pk.SO3.from_matrix(R[i : i + rows]).as_euler("zyx", convention="intrinsic")
         for i in range(0, 500, rows)]
    )  # fmt: skip
    np.testing.assert_array_equal(got, want)
    assert np.isnan(got[13]).all()


def _listing(folder):
    return sorted(p.name for p in folder.iterdir())


def test_a_failed_job_leaves_no_half_written_zarr(tmp_path):
    """``result.to_zarr(path)`` (dask's) creates the store first: a RowError in block 7 left a
    (100, 3, 3) store whose unwritten blocks read back as zeros that look like data."""
    zarr = pytest.importorskip("zarr")
    q = np.tile([1.0, 0.0, 0.0, 0.0], (100, 1))
    q[77] = 0.0
    lazy = pk.dask.matrix_from_quat(da.from_array(q, chunks=10))
    dest = tmp_path / "R.zarr"
    with pytest.raises(pk.dask.RowError, match=r"^row 77: "):
        pk.dask.to_zarr(lazy, dest)
    assert _listing(tmp_path) == []  # neither the store nor its temporary folder
    q[77] = [0.0, 0.0, 0.0, 1.0]
    good = pk.dask.matrix_from_quat(da.from_array(q, chunks=10))
    assert pk.dask.to_zarr(good, dest) == dest
    np.testing.assert_array_equal(
        zarr.open_array(str(dest), mode="r")[:], pk.SO3.from_quat(q).as_matrix()
    )
    with pytest.raises(FileExistsError, match="overwrite=True"):
        pk.dask.to_zarr(good, dest)
    q[3] = 0.0  # a failed overwrite keeps the old store as it was
    with pytest.raises(pk.dask.RowError, match=r"^row 3: "):
        pk.dask.to_zarr(pk.dask.matrix_from_quat(da.from_array(q, chunks=10)), dest, overwrite=True)
    assert _listing(tmp_path) == ["R.zarr"]
    np.testing.assert_array_equal(zarr.open_array(str(dest), mode="r")[:], good.compute())
    pk.dask.to_zarr(2.0 * good, dest, overwrite=True)
    np.testing.assert_array_equal(zarr.open_array(str(dest), mode="r")[:], 2.0 * good.compute())
    assert _listing(tmp_path) == ["R.zarr"]


def test_an_ik_result_is_stored_as_a_group_text_included(tmp_path):
    zarr = pytest.importorskip("zarr")
    r = pk.puma560()
    X = r.fk_matrix(np.random.default_rng(2).uniform(-1, 1, (30, 6)))
    X[4] = np.nan
    sol = pk.dask.ik(r, da.from_array(X, chunks=(7, 4, 4)))
    pk.dask.to_zarr(sol, tmp_path / "ik.zarr")
    group = zarr.open_group(str(tmp_path / "ik.zarr"), mode="r")
    want = r.ik(X)
    np.testing.assert_array_equal(group["valid"][:], want.valid)
    np.testing.assert_array_equal(group["q"][:], sol["q"].compute())
    assert list(group["reason"][:]) == list(want.reason) and want.reason[4] == "not_finite"


def test_to_zarr_refuses_what_it_cannot_replace_whole(tmp_path):
    lazy = pk.dask.matrix_from_quat(np.tile([1.0, 0.0, 0.0, 0.0], (4, 1)))
    folder = tmp_path / "photos"
    folder.mkdir()
    (folder / "a.jpg").write_bytes(b"x")
    with pytest.raises(pk.InputError, match="not a Zarr store"):
        pk.dask.to_zarr(lazy, folder, overwrite=True)
    assert _listing(folder) == ["a.jpg"]
    with pytest.raises(pk.InputError, match="object storage"):
        pk.dask.to_zarr(lazy, "s3://bucket/out.zarr")
    with pytest.raises(pk.InputError, match="existing folder"):
        pk.dask.to_zarr(lazy, tmp_path / "no" / "out.zarr")
    with pytest.raises(pk.InputError, match="expected a dask array"):
        pk.dask.to_zarr(np.zeros((4, 3)), tmp_path / "x.zarr")


def test_to_zarr_on_the_cluster_and_of_irregular_blocks(client, tmp_path):
    zarr = pytest.importorskip("zarr")
    q = pk.SO3.random(200, rng=4).as_quat()
    lazy = pk.dask.matrix_from_quat(da.from_array(q, chunks=((0, 13, 50, 0, 7, 130), (4,))))
    with dask_config_set(client):
        pk.dask.to_zarr({"R": lazy, "twice": 2.0 * lazy}, tmp_path / "g.zarr")
        bad = q.copy()
        bad[150] = 0.0
        with pytest.raises(pk.dask.RowError, match=r"^row 150: "):
            pk.dask.to_zarr(
                pk.dask.matrix_from_quat(da.from_array(bad, chunks=20)), tmp_path / "b.zarr"
            )
    group = zarr.open_group(str(tmp_path / "g.zarr"), mode="r")
    np.testing.assert_array_equal(group["R"][:], pk.SO3.from_quat(q).as_matrix())
    np.testing.assert_array_equal(group["twice"][:], 2.0 * group["R"][:])
    assert _listing(tmp_path) == ["g.zarr"]


def dask_config_set(client):
    import dask

    return dask.config.set(scheduler=client)


def test_dict_outputs_are_taken_by_key_not_by_position():
    """A block's dict was read by position: a function building its dict in another order for
    some blocks had its outputs swapped there, silently."""

    def parts(p):
        x, y = p[:, 0], p[:, 1] * 10
        return {"x": x, "y": y} if len(p) and p[0, 0] < 5 else {"y": y, "x": x}

    p = np.arange(20.0).reshape(10, 2)
    got = pk.dask.map(parts, da.from_array(p, chunks=2))
    np.testing.assert_array_equal(got["x"].compute(scheduler="sync"), p[:, 0])
    np.testing.assert_array_equal(got["y"].compute(scheduler="sync"), p[:, 1] * 10)
    missing = pk.dask.map(lambda a: {"x": a} if len(a) == 0 else {"z": a}, p, chunk_rows=5)
    with pytest.raises(pk.InputError, match=r"rows \d+ to \d+ gave no output 'x'"):
        missing["x"].compute(scheduler="sync")


def test_zero_length_blocks_and_non_float64_inputs_equal_the_numpy_call():
    q = pk.SO3.random(50, rng=8).as_quat()
    want = pk.SO3.from_quat(q).as_matrix()
    lazy = pk.dask.matrix_from_quat(da.from_array(q, chunks=((0, 10, 0, 40, 0), (4,))))
    assert lazy.shape == (50, 3, 3) and lazy.dtype == np.float64
    np.testing.assert_array_equal(lazy.compute(scheduler="threads"), want)
    small = q.astype(np.float32)
    got = pk.dask.matrix_from_quat(da.from_array(small, chunks=7))
    assert got.dtype == np.float64
    np.testing.assert_array_equal(got.compute(), pk.SO3.from_quat(small).as_matrix())
    llh = np.array([[48, 11, 500], [0, 0, 0]], dtype=np.int32)
    ecef = pk.dask.ecef_from_geodetic(llh, degrees=True, chunk_rows=1)
    assert ecef.dtype == np.float64
    np.testing.assert_array_equal(ecef.compute(), pk.geodesy.ecef_from_geodetic(llh, degrees=True))


@pytest.mark.skipif(not hasattr(BaseException, "add_note"), reason="notes need Python 3.11")
def test_a_failure_other_than_a_refusal_names_the_rows_of_its_block():
    def picky(p):
        if len(p) and (p[:, 0] == 42.0).any():
            raise ZeroDivisionError("no 42 here")
        return p

    p = np.zeros((100, 3))
    p[57, 0] = 42.0
    with pytest.raises(ZeroDivisionError) as info:
        pk.dask.map(picky, da.from_array(p, chunks=20)).compute(scheduler="sync")
    assert "posekit.dask: in the block of rows 40 to 59" in info.value.__notes__


def test_to_zarr_of_unknown_block_sizes_says_what_to_do(tmp_path):
    x = da.from_array(pk.SO3.random(10, rng=1).as_quat(), chunks=3)
    lazy = pk.dask.map(lambda q: q * 2.0, x[x[:, 0] > 0].compute_chunk_sizes())
    pk.dask.to_zarr(lazy, tmp_path / "ok.zarr")
    with pytest.raises(pk.InputError, match="compute_chunk_sizes"):
        pk.dask.to_zarr(x[x[:, 0] > 0], tmp_path / "unknown.zarr")
    assert _listing(tmp_path) == ["ok.zarr"]


def test_numeric_ik_with_a_generator_is_repeatable_and_independent_of_the_blocks():
    """A Generator rng was state shared by the blocks: the restarts changed from one compute
    to the next (sync: the state ran on; threads: in the order the blocks ran)."""
    r = pk.puma560()
    X = r.fk_matrix(np.random.default_rng(1).uniform(-2, 2, (12, 6)))
    kw = {"numeric": True, "restarts": 3, "max_iter": 2, "q0": np.full(6, 2.5)}
    lazy = pk.dask.ik(r, da.from_array(X, chunks=3), rng=np.random.default_rng(7), **kw)
    first = lazy["q"].compute(scheduler="sync")
    assert (lazy["restarts"].compute(scheduler="sync") == 3).all()  # the draws matter here
    np.testing.assert_array_equal(lazy["q"].compute(scheduler="sync"), first)
    np.testing.assert_array_equal(lazy["q"].compute(scheduler="threads"), first)
    other = pk.dask.ik(r, da.from_array(X, chunks=5), rng=np.random.default_rng(7), **kw)
    np.testing.assert_array_equal(other["q"].compute(scheduler="threads"), first)
    seed = int(np.random.default_rng(7).integers(2**62))  # the seed drawn, documented
    one = r.ik_numeric(X, rng=seed, restarts=3, max_iter=2, q0=np.full(6, 2.5))
    np.testing.assert_allclose(first, one.q, rtol=0, atol=1e-12)


def test_a_row_by_row_function_takes_its_shape_from_the_first_row():
    """np.array([f(row) for row in block]) answers no rows with a (0,) float64 array, whatever
    its rows' shape: the first row decides (one block computes), and the job is right."""
    p = np.arange(12.0).reshape(4, 3)
    naive = pk.dask.map(lambda a: np.array([row[::-1] for row in a]), p, chunk_rows=2)
    assert naive.shape == (4, 3)
    np.testing.assert_array_equal(naive.compute(scheduler="sync"), p[:, ::-1])
    norms = pk.dask.map(lambda a: np.array([np.sqrt(row @ row) for row in a]), p, chunk_rows=2)
    assert norms.shape == (4,)
    np.testing.assert_allclose(norms.compute(scheduler="sync"), np.linalg.norm(p, axis=1))
    fixed = pk.dask.map(
        lambda a: np.array([row[::-1] for row in a]).reshape(len(a), 3), p, chunk_rows=2
    )
    np.testing.assert_array_equal(fixed.compute(scheduler="sync"), p[:, ::-1])
    # a function whose empty answer has the wrong trailing shape is still told at compute
    wrong = pk.dask.map(lambda a: a[:, :2] if len(a) == 0 else a, p, chunk_rows=2)
    with pytest.raises(pk.InputError, match="must return the right empty array"):
        wrong.compute(scheduler="sync")


def _epochs(n, m=6, seed=0):
    rng = np.random.default_rng(seed)
    llh = np.column_stack(
        [rng.uniform(-60, 60, n), rng.uniform(-180, 180, n), rng.uniform(0, 500, n)]
    )
    receiver = pk.geodesy.ecef_from_geodetic(llh, degrees=True)
    up = receiver / np.linalg.norm(receiver, axis=1, keepdims=True)
    d = rng.normal(size=(n, m, 3)) + 2.0 * up[:, None]
    d /= np.linalg.norm(d, axis=2, keepdims=True)
    sats = receiver[:, None] + 2.2e7 * d
    bias = rng.uniform(-1e3, 1e3, n)
    rho = np.linalg.norm(sats - receiver[:, None], axis=2) + bias[:, None]
    return sats, rho, receiver, bias


def test_gnss_fixes_of_partitioned_epochs_equal_one_call():
    """A PositionFix (a record) was no array, tuple or dict: map refused solve_position as
    'not keeping the leading axis' (an output of shape ()). Records now come as dicts."""
    sats, rho, receiver, bias = _epochs(60)
    rho[17] = np.nan  # NaN in, NaN out, reason not_finite
    want = pk.gnss.solve_position(sats, rho)
    for chunks in (1, 7, 60):
        fix = pk.dask.solve_position(da.from_array(sats, chunks=(chunks, 6, 3)), rho)
        assert fix["position"].shape == (60, 3) and fix["reason"].dtype == object
        got = dask_compute(fix)
        np.testing.assert_allclose(got["position"], want.position, rtol=0, atol=1e-6)
        np.testing.assert_array_equal(got["success"], want.success)
        assert list(got["reason"]) == list(want.reason) and got["reason"][17] == "not_finite"
        np.testing.assert_allclose(got["dop"]["gdop"], want.dop.gdop, rtol=1e-12)
    ok = np.delete(np.arange(60), 17)
    np.testing.assert_allclose(got["position"][ok], receiver[ok], rtol=0, atol=1e-4)
    np.testing.assert_allclose(got["clock_bias"][ok], bias[ok], rtol=0, atol=1e-4)
    generic = pk.dask.map(pk.gnss.solve_position, sats, rho, chunk_rows=13)
    np.testing.assert_array_equal(dask_compute(generic)["dop"]["pdop"], got["dop"]["pdop"])


def test_gnss_weights_and_start_are_partitioned_per_epoch(tmp_path):
    zarr = pytest.importorskip("zarr")
    sats, rho, receiver, _ = _epochs(20, seed=2)
    w = np.ones((20, 6))
    w[:, 5] = 0.0  # satellite 5 excluded
    rho[:, 5] += 5e3  # a blunder it would carry
    x0 = receiver + 100.0
    fix = pk.dask.solve_position(sats, rho, weights=w, x0=x0, chunk_rows=6)
    want = pk.gnss.solve_position(sats, rho, weights=w, x0=x0)
    np.testing.assert_allclose(fix["position"].compute(), want.position, rtol=0, atol=1e-6)
    np.testing.assert_allclose(fix["position"].compute(), receiver, rtol=0, atol=1e-4)
    pk.dask.to_zarr(fix, tmp_path / "fix.zarr")
    group = zarr.open_group(str(tmp_path / "fix.zarr"), mode="r")
    np.testing.assert_array_equal(group["dop/hdop"][:], want.dop.hdop)
    assert list(group["reason"][:]) == list(want.reason)
    with pytest.raises(
        pk.InputError, match=r"pseudoranges of shape \(n, \.\.\., 6\), got \(20, 5\)"
    ):
        pk.dask.solve_position(sats, rho[:, :5])


def dask_compute(x):
    import dask

    return dask.compute(x, scheduler="threads")[0]


def test_the_first_tasks_of_a_threaded_worker_all_find_glibc(monkeypatch):
    """_glibc set 'looked' before its answer: a second thread in that window got None and
    ran its task outside heap_kept (fresh pages for every temporary)."""
    import ctypes
    import threading
    import time

    from posekit.dask import _heap

    class FakeLibc:
        mallopt = malloc_trim = staticmethod(lambda *a: 1)

    def slow_cdll(name):
        time.sleep(0.2)
        return FakeLibc()

    monkeypatch.setattr(_heap._Heap, "looked", False)
    monkeypatch.setattr(_heap._Heap, "libc", None)
    monkeypatch.setattr(ctypes, "CDLL", slow_cdll)
    monkeypatch.setattr(_heap.sys, "platform", "linux")
    found = []
    threads = [threading.Thread(target=lambda: found.append(_heap._glibc())) for _ in range(4)]
    for t in threads:
        t.start()
        time.sleep(0.02)
    for t in threads:
        t.join()
    assert len(found) == 4 and all(isinstance(x, FakeLibc) for x in found)


def test_gnss_one_start_or_weighting_for_all_epochs():
    sats, rho, receiver, _ = _epochs(9, seed=5)
    w = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 0.0])
    x0 = receiver[0] + 10.0
    fix = pk.dask.solve_position(sats, rho, weights=w, x0=x0, chunk_rows=4)
    want = pk.gnss.solve_position(sats, rho, weights=w, x0=x0)
    np.testing.assert_allclose(fix["position"].compute(), want.position, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(fix["iterations"].compute(), want.iterations)


def test_a_function_of_lists_or_group_objects_is_sampled_on_the_first_row():
    """numpy turns a list (or an SO3) of no rows into an empty float64 array, which said
    nothing of the blocks' outputs: the job declared (n,) float64 and failed at compute."""
    q = np.tile([1.0, 0.0, 0.0, 0.0], (5, 1))
    objects = pk.dask.map(lambda a: pk.SO3.from_quat(a), q, chunk_rows=2)
    assert objects.dtype == object and len(objects.compute()) == 5
    rows = pk.dask.map(lambda a: [row[::-1] for row in a], q, chunk_rows=2)
    assert rows.shape == (5, 4)
    np.testing.assert_array_equal(rows.compute(), q[:, ::-1])


def test_ik_of_numpy_poses_is_cut_into_blocks_a_worker_can_hold():
    """The default 2**20 rows per block made IK tasks of ~0.8 GB (its temporaries are ~600 B
    a pose), past the worker memory docs/scale.md calls ample; IK now cuts 2**16 poses."""
    r = pk.puma560()
    X = np.broadcast_to(r.fk_matrix(np.full(6, 0.2)), (3 << 15, 4, 4))
    sol = pk.dask.ik(r, X)
    assert sol["q"].chunks[0] == (1 << 16, 1 << 15) == (pk.dask.IK_CHUNK_ROWS, 1 << 15)
    assert pk.dask.ik(r, X, chunk_rows=1 << 17)["q"].numblocks[0] == 1
    dask_X = da.from_array(X, chunks=(1 << 17, 4, 4))
    assert pk.dask.ik(r, dask_X)["q"].chunks[0] == dask_X.chunks[0]  # dask input keeps its own


def test_a_refusal_of_a_block_that_no_row_alone_meets_is_not_blamed_on_a_row():
    """Bisection took the block's refusal for one row's: a function refusing blocks of more
    than 3 rows gave 'row 3: ...', a row that is fine on its own."""

    def at_most_three(p):
        if len(p) > 3:
            raise pk.InputError(f"expected at most 3 rows, got {len(p)}")
        return p

    lazy = pk.dask.map(at_most_three, np.zeros((10, 3)), chunk_rows=5)
    with pytest.raises(pk.InputError, match="at most 3 rows") as info:
        lazy.compute(scheduler="sync")
    assert not isinstance(info.value, pk.dask.RowError)
    if hasattr(info.value, "__notes__"):
        assert info.value.__notes__[-1].startswith("posekit.dask: the block of rows ")


def test_a_ragged_list_is_refused_as_posekit_refuses_it():
    with pytest.raises(
        pk.InputError, match=r"expected points as an array of shape \(n, \.\.\., 3\)"
    ):
        pk.dask.enu_from_ecef([[1.0, 2.0, 3.0], [1.0, 2.0]], ORIGIN)
    with pytest.raises(pk.InputError, match="expected arrays of rows"):
        pk.dask.map(np.negative, [[1.0, 2.0], [3.0]])
