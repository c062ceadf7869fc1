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
