"""posekit.dask on a real LocalCluster: results equal numpy's, errors name the global row.

Equality is bit for bit against the numpy call on the same row blocks (each task runs exactly
that call); against one numpy call on the whole array it is to round-off only, because a BLAS
matrix product (``v @ R`` in the local frames) may round a row differently depending on where it
sits in the block it is handed.
"""

import itertools

import dask
import dask.array as da
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import posekit as pk
import posekit.dask as pkd
from posekit import geodesy
from posekit.errors import InputError, LatitudeError, NotARotationError

WAIT_S = 120  # seconds: a bound on every wait for the cluster
ORIGIN = np.array([48.137, 11.575, 519.0])


def per_block(func, x, chunks, **kw):
    """The numpy reference: ``func`` on each row block of ``x``, concatenated."""
    edges = np.cumsum([0, *chunks])
    return np.concatenate([func(x[a:b], **kw) for a, b in itertools.pairwise(edges)])


@pytest.fixture(scope="module")
def ecef():
    rng = np.random.default_rng(14)
    llh = np.column_stack(
        [
            rng.uniform(-90, 90, 21_000),
            rng.uniform(-180, 180, 21_000),
            rng.uniform(-1e3, 1e5, 21_000),
        ]
    )
    return geodesy.ecef_from_geodetic(llh, degrees=True)


def test_enu_from_ecef_on_the_cluster_equals_numpy(client, ecef):
    x = da.from_array(ecef, chunks=(3_000, 3))  # 7 partitions
    lazy = pkd.enu_from_ecef(x, ORIGIN, degrees=True)
    assert lazy.shape == ecef.shape and lazy.dtype == np.float64
    assert lazy.numblocks[0] == 7
    got = client.compute(lazy).result(timeout=WAIT_S)
    want = per_block(geodesy.enu_from_ecef, ecef, x.chunks[0], llh0=ORIGIN, degrees=True)
    np.testing.assert_array_equal(got, want)
    whole = geodesy.enu_from_ecef(ecef, ORIGIN, degrees=True)
    np.testing.assert_allclose(got, whole, rtol=0, atol=1e-15 * 4e7)  # |p| < 4e7 m
    # reference: R_ENU_ECEF (p - p0) with the textbook rotation (Hofmann-Wellenhof, GNSS 2008)
    lat, lon = np.radians(ORIGIN[:2])
    R = np.array(
        [
            [-np.sin(lon), np.cos(lon), 0.0],
            [-np.sin(lat) * np.cos(lon), -np.sin(lat) * np.sin(lon), np.cos(lat)],
            [np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)],
        ]
    )
    p0 = geodesy.ecef_from_geodetic(ORIGIN, degrees=True)
    np.testing.assert_allclose(got, (ecef - p0) @ R.T, rtol=0, atol=1e-7)


def test_geodetic_round_trip_and_numpy_inputs(client, ecef):
    llh = client.compute(pkd.geodetic_from_ecef(ecef, degrees=True, chunk_rows=4_000))
    llh = llh.result(timeout=WAIT_S)
    np.testing.assert_array_equal(
        llh, per_block(geodesy.geodetic_from_ecef, ecef, [4_000] * 5 + [1_000], degrees=True)
    )
    back = pkd.ecef_from_geodetic(da.from_array(llh, chunks=(12_000, 3)), degrees=True)
    np.testing.assert_allclose(back.compute(), ecef, rtol=0, atol=1e-8)


def test_rotation_conversions_equal_the_object_layer(client):
    R = pk.SO3.random(20_000, rng=3).as_matrix()
    x = da.from_array(R, chunks=(6_000, 3, 3))
    q, eul, rv = dask.compute(
        pkd.quat_from_matrix(x),
        pkd.euler_from_matrix(x, "zy'x''", degrees=True),
        pkd.rotvec_from_matrix(x),
    )
    chunks = x.chunks[0]
    np.testing.assert_array_equal(
        q, per_block(lambda m: pk.SO3.from_matrix(m).as_quat(), R, chunks)
    )
    np.testing.assert_array_equal(
        eul, per_block(lambda m: pk.SO3.from_matrix(m).as_euler("zy'x''", degrees=True), R, chunks)
    )
    back = pkd.matrix_from_quat(da.from_array(q, chunks=(5_000, 4))).compute()
    np.testing.assert_allclose(back, R, rtol=0, atol=1e-15 * 8)
    again = pkd.matrix_from_euler(da.from_array(eul, chunks=(5_000, 3)), "zy'x''", degrees=True)
    np.testing.assert_allclose(again.compute(), R, rtol=0, atol=1e-13)
    np.testing.assert_allclose(pkd.matrix_from_rotvec(rv).compute(), R, rtol=0, atol=1e-14)


def test_fk_and_ik_of_the_puma(client):
    r = pk.puma560()
    rng = np.random.default_rng(560)
    q = rng.uniform(r.qlim[0], r.qlim[1], size=(6_000, 6))
    X = pkd.fk(r, da.from_array(q, chunks=(1_500, 6)))
    assert X.shape == (6_000, 4, 4)
    sol = pkd.ik(r, X, q_ref=np.zeros(6))
    assert sol["q"].shape == (6_000, 8, 6) and sol["reason"].shape == (6_000,)
    got_X, got = (f.result(timeout=WAIT_S) for f in client.compute([X, sol]))
    np.testing.assert_array_equal(got_X, per_block(r.fk_matrix, q, [1_500] * 4))
    want = per_block(lambda m: r.ik(m, q_ref=np.zeros(6)).q, got_X, [1_500] * 4)
    np.testing.assert_array_equal(got["q"], want)
    assert got["reachable"].all() and (got["reason"] == "").all()
    # the answer, not only the same answer: one branch reproduces the pose
    err = np.abs(r.fk_matrix(got["q"]) - got_X[:, None]).max(axis=(-1, -2)).min(axis=-1)
    assert err.max() < 1e-12


def test_a_bad_row_is_named_by_its_global_index(client):
    R = pk.SO3.random(30_000, rng=5).as_matrix()
    R[23_456] *= 2.0  # no rotation; in the fourth block of 7000 rows
    lazy = pkd.quat_from_matrix(da.from_array(R, chunks=(7_000, 3, 3)))
    with pytest.raises(pkd.RowError) as info:
        client.compute(lazy).result(timeout=WAIT_S)
    assert info.value.row == 23_456
    assert isinstance(info.value.cause, NotARotationError) and info.value.cause.index is None
    assert str(info.value).startswith("row 23456: expected a rotation matrix")
    assert isinstance(info.value, InputError)  # callers catching posekit's refusals still do


def test_a_latitude_beyond_90_is_named_and_nan_propagates():
    llh = np.tile([10.0, 20.0, 30.0], (10_000, 1))
    llh[1_234] = np.nan  # NaN in, NaN out: no error
    ok = pkd.ecef_from_geodetic(llh, degrees=True, chunk_rows=1_000).compute(scheduler="sync")
    assert np.isnan(ok[1_234]).all() and np.isfinite(np.delete(ok, 1_234, axis=0)).all()
    llh[8_765, 0] = 95.0
    with pytest.raises(pkd.RowError, match=r"^row 8765: expected latitudes") as info:
        pkd.ecef_from_geodetic(llh, degrees=True, chunk_rows=1_000).compute(scheduler="sync")
    assert isinstance(info.value.cause, LatitudeError)


def test_a_bad_first_row_fails_when_computed():  # session 14: building computes nothing
    q = np.tile([1.0, 0.0, 0.0, 0.0], (100, 1))
    q[0] = 0.0
    lazy = pkd.matrix_from_quat(da.from_array(q, chunks=(10, 4)))
    with pytest.raises(pkd.RowError, match=r"^row 0: "):
        lazy.compute(scheduler="sync")


def test_shape_and_dtype_come_from_the_first_row_only():
    def boom(block):
        raise RuntimeError("the whole input was computed")

    first = da.from_array(np.tile([0.0, 0.0, 7e6], (10, 1)), chunks=(10, 3))
    rest = da.from_array(np.zeros((90, 3)), chunks=(30, 3)).map_blocks(boom, dtype=float)
    lazy = pkd.geodetic_from_ecef(da.concatenate([first, rest]))  # builds: row 0 only
    assert lazy.shape == (100, 3) and lazy.dtype == np.float64
    with pytest.raises(RuntimeError, match="whole input"):
        lazy.compute(scheduler="sync")


def test_map_any_function_tuple_and_dict_results():
    p = np.arange(3_000.0).reshape(1_000, 3)
    s = pkd.map(lambda a, b: (a + b, a.sum(axis=1)), p, 2 * p, chunk_rows=300)
    got = dask.compute(*s, scheduler="sync")
    np.testing.assert_array_equal(got[0], 3 * p)
    np.testing.assert_array_equal(got[1], p.sum(axis=1))
    d = pkd.map(lambda a: {"x": a[:, 0], "n": np.char.mod("%d", a[:, 1])}, p, chunk_rows=256)
    got = dask.compute(d, scheduler="sync")[0]
    assert got["n"][999] == "2998" and got["x"].dtype == np.float64  # text: wider later
    assert d["n"].dtype == object


def test_bad_calls_are_refused_clearly():
    p = np.zeros((10, 3))
    with pytest.raises(InputError, match="same number of rows"):
        pkd.map(np.add, p, np.zeros((9, 3)))
    with pytest.raises(InputError, match="leading"):
        pkd.map(np.negative, np.float64(1.0))
    with pytest.raises(InputError, match="keep the leading axis"):
        pkd.map(lambda a: a.sum(axis=0), p)
    with pytest.raises(InputError, match="at least one array"):
        pkd.map(np.negative)
    with pytest.raises(InputError, match="chunk_rows"):
        pkd.map(np.negative, p, chunk_rows=0)
    with pytest.raises(InputError, match=r"shape \(n, \.\.\., 3\), got \(10, 2\)"):
        pkd.enu_from_ecef(np.zeros((10, 2)), ORIGIN)


def test_inputs_are_not_modified_and_empty_inputs_work():
    p = np.tile([6.4e6, 0.0, 0.0], (50, 1))
    before = p.copy()
    pkd.geodetic_from_ecef(p, chunk_rows=7).compute(scheduler="sync")
    np.testing.assert_array_equal(p, before)
    empty = pkd.enu_from_ecef(np.zeros((0, 3)), ORIGIN, degrees=True)
    assert empty.shape == (0, 3) and empty.compute().shape == (0, 3)


@settings(max_examples=25)
@given(st.lists(st.integers(1, 400), min_size=1, max_size=8))
def test_any_partition_gives_the_per_block_numpy_result(chunks):
    rng = np.random.default_rng(len(chunks))
    x = rng.normal(size=(sum(chunks), 3)) * 6.4e6
    lazy = pkd.geodetic_from_ecef(da.from_array(x, chunks=(tuple(chunks), 3)))
    got = lazy.compute(scheduler="sync")
    np.testing.assert_array_equal(got, per_block(geodesy.geodetic_from_ecef, x, chunks))


def test_local_frame_wrappers_invert_each_other(ecef):
    x = da.from_array(ecef[:5_000], chunks=(2_000, 3))
    ned = pkd.ned_from_ecef(x, ORIGIN, degrees=True)
    enu = pkd.enu_from_ecef(x, ORIGIN, degrees=True)
    got_ned, got_enu = dask.compute(ned, enu, scheduler="sync")
    ned_of_enu = got_enu[:, [1, 0, 2]] * [1, 1, -1]  # NED = (n, e, -u)
    np.testing.assert_allclose(got_ned, ned_of_enu, rtol=0, atol=1e-15 * 8e7)
    back = dask.compute(
        pkd.ecef_from_ned(got_ned, ORIGIN, degrees=True, chunk_rows=1_500),
        pkd.ecef_from_enu(got_enu, ORIGIN, degrees=True, chunk_rows=1_500),
        scheduler="sync",
    )
    for b in back:
        np.testing.assert_allclose(b, ecef[:5_000], rtol=0, atol=1e-15 * 8e7)
