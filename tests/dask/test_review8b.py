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
        pkd.euler_from_matrix(R, "xyz", convention="extrinsic", chunk_rows=7)


@pytest.mark.parametrize("rows", [2.5, "7", True])
def test_chunk_rows_must_be_an_integer(rows):
    with pytest.raises(InputError, match="expected chunk_rows as an integer >= 1"):
        pkd.matrix_from_rotvec(np.zeros((5, 3)), chunk_rows=rows)


def test_chunk_rows_numpy_integer_is_accepted():
    got = pkd.matrix_from_rotvec(np.zeros((5, 3)), chunk_rows=np.int64(2)).compute()
    np.testing.assert_array_equal(got, np.broadcast_to(np.eye(3), (5, 3, 3)))
