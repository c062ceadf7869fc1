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
