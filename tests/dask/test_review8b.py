"""Session 8's ops/dask/plot review: refusals of the call itself are not a row's, clear errors."""

import numpy as np
import pytest

import posekit as pk
import posekit.dask as pkd
from posekit.errors import EulerSequenceError, InputError


def test_a_bad_constant_is_not_blamed_on_row_0():
    R = pk.SO3.random(20, rng=1).as_matrix()
    with pytest.raises(EulerSequenceError, match="upper-case") as info:
        pkd.euler_from_matrix(R, "XYZ", chunk_rows=7)
    assert not isinstance(info.value, pkd.RowError)
    with pytest.raises(
        InputError, match=r"^expected llh0 of shape \(\.\.\., 3\), got \(2,\)"
    ) as e2:
        pkd.enu_from_ecef(np.zeros((5, 3)), [48.0, 11.0], chunk_rows=2)
    assert not isinstance(e2.value, pkd.RowError)


def test_a_bad_row_is_still_named_when_the_constants_are_fine():
    R = pk.SO3.random(20, rng=1).as_matrix()
    R[0] *= 2.0
    with pytest.raises(pkd.RowError, match=r"^row 0: expected a rotation matrix"):
        pkd.euler_from_matrix(R, "xyz", convention="extrinsic", chunk_rows=7).compute()


@pytest.mark.parametrize("rows", [2.5, "7", True])
def test_chunk_rows_must_be_an_integer(rows):
    with pytest.raises(InputError, match="expected chunk_rows as an integer >= 1"):
        pkd.matrix_from_rotvec(np.zeros((5, 3)), chunk_rows=rows)


def test_chunk_rows_numpy_integer_is_accepted():
    got = pkd.matrix_from_rotvec(np.zeros((5, 3)), chunk_rows=np.int64(2)).compute()
    np.testing.assert_array_equal(got, np.broadcast_to(np.eye(3), (5, 3, 3)))


def test_unknown_chunk_sizes_are_refused_clearly():
    da = pytest.importorskip("dask.array")
    x = da.from_array(np.random.default_rng(0).normal(size=(100, 3)), chunks=(30, 3))
    y = x[x[:, 0] > 0]  # boolean indexing: row counts unknown until computed
    with pytest.raises(InputError, match=r"unknown number of rows.*compute_chunk_sizes"):
        pkd.matrix_from_rotvec(y)
    got = pkd.matrix_from_rotvec(y.compute_chunk_sizes()).compute()
    np.testing.assert_array_equal(got, pk.SO3.from_rotvec(y.compute()).as_matrix())


@pytest.mark.parametrize(
    ("call", "shape", "want"),
    [
        (pkd.matrix_from_quat, (4,), r"\(n, \.\.\., 4\), got \(4,\)"),
        (pkd.quat_from_matrix, (3, 3), r"\(n, \.\.\., 3, 3\), got \(3, 3\)"),
        (pkd.matrix_from_rotvec, (5, 4), r"\(n, \.\.\., 3\), got \(5, 4\)"),
        (pkd.ecef_from_geodetic, (3,), r"\(n, \.\.\., 3\), got \(3,\)"),
    ],
)
def test_a_wrongly_shaped_input_is_named_with_the_callers_shape(call, shape, want):
    x = np.zeros(shape)
    with pytest.raises(InputError, match=want) as info:
        call(x)
    assert not isinstance(info.value, pkd.RowError)


def test_a_wrongly_shaped_input_of_the_local_frames_and_euler():
    with pytest.raises(InputError, match=r"\(n, \.\.\., 3\), got \(3,\)"):
        pkd.enu_from_ecef(np.zeros(3), [48.0, 11.0, 0.0])
    with pytest.raises(InputError, match=r"\(n, \.\.\., 3\), got \(2, 2\)"):
        pkd.matrix_from_euler(np.zeros((2, 2)), "xyz", convention="extrinsic")


def test_fk_and_ik_name_the_callers_shape():
    r = pk.puma560()
    with pytest.raises(InputError, match=r"joint rows q of shape \(n, \.\.\., 6\), got \(10, 5\)"):
        pkd.fk(r, np.zeros((10, 5)))
    with pytest.raises(
        InputError, match=r"target poses X of shape \(n, \.\.\., 4, 4\), got \(4, 4\)"
    ):
        pkd.ik(r, np.eye(4))
    with pytest.raises(InputError, match=r"got \(3, 3, 3\)"):
        pkd.ik(r, np.zeros((3, 3, 3)), numeric=True)
