"""Numeric IK's ``first_index`` as an index per target (an integer array of the batch shape):
a target draws the restarts of its own index, wherever it stands in the batch, so the same
target with the same index gives the same answer in any batch, any order, any chunking (the
CLI keys each row's restarts by a hash of its pose: ``tests/cli/test_review17_cli.py``).

Before, the only form was one int (target ``t`` draws index ``first_index + t``), so a batch
whose rows were reordered or cut otherwise than one call drew other restarts for the moved
targets: the hard ones (needing restarts) came out with other joint angles, or failed.
"""

from __future__ import annotations

import numpy as np
import pytest

import posekit as pk
from fast_helpers import compiled_solver
from posekit import _cores
from posekit._fast import _shared

from .test_numeric_restarts import _hard, numpy_path

FIELDS = ("q", "success", "iterations", "restarts", "pos_error", "rot_error", "reason")
KW = dict(tol=1e-10, max_iter=15, restarts=20, rng=11)

compiled = compiled_solver("chain_solve")  # every batch size uses the compiled solver


def _run(path, fn):
    return numpy_path(fn) if path == "numpy" else fn()


def _rows(sol, rows):
    return {f: np.asarray(getattr(sol, f))[rows] for f in FIELDS}


def _same(a, b):
    for f in FIELDS:
        x, y = np.asarray(a[f]), np.asarray(b[f])
        assert x.dtype == y.dtype and x.shape == y.shape, f
        assert x.tobytes() == y.tobytes(), f  # bit for bit (NaN included)


@pytest.fixture(scope="module")
def panda_hard():
    robot = pk.robots.panda()
    X, q0 = _hard(robot, 60, 4)
    index = np.random.default_rng(5).integers(0, 2**62, 60)
    return robot, X, q0, index


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_an_index_per_target_gives_its_answer_in_any_order_and_chunk(panda_hard, path):
    robot, X, q0, index = panda_hard
    one = _run(path, lambda: robot.ik_numeric(X, q0=q0, first_index=index, **KW))
    assert (one.restarts > 0).sum() >= 10 and (one.restarts > 1).sum() >= 4  # restarts ran
    perm = np.random.default_rng(2).permutation(len(X))
    moved = _run(
        path, lambda: robot.ik_numeric(X[perm], q0=q0[perm], first_index=index[perm], **KW)
    )
    _same(_rows(moved, np.argsort(perm)), _rows(one, slice(None)))
    for a, b in ((0, 2), (2, 33), (33, 60)):  # chunks of two or more (one target: to rounding)
        part = _run(path, lambda a=a, b=b: robot.ik_numeric(
            X[a:b], q0=q0[a:b], first_index=index[a:b], **KW))  # fmt: skip
        _same(_rows(part, slice(None)), _rows(one, slice(a, b)))
    # the same target twice in one batch, with one index: the same answer twice
    twice = _run(path, lambda: robot.ik_numeric(
        X[[5, 9, 5]], q0=q0[[5, 9, 5]], first_index=index[[5, 9, 5]], **KW))  # fmt: skip
    _same(_rows(twice, [0]), _rows(twice, [2]))
    _same(_rows(twice, [0, 1]), _rows(one, [5, 9]))


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_the_indices_first_plus_t_equal_the_int_form(panda_hard, path):
    robot, X, q0, _ = panda_hard
    as_int = _run(path, lambda: robot.ik_numeric(X, q0=q0, first_index=1000, **KW))
    as_array = _run(path, lambda: robot.ik_numeric(
        X, q0=q0, first_index=1000 + np.arange(len(X)), **KW))  # fmt: skip
    _same(_rows(as_array, slice(None)), _rows(as_int, slice(None)))
    k = int(np.flatnonzero(as_int.restarts > 0)[0])  # one target: an array of one or of ()
    single = _run(path, lambda: robot.ik_numeric(X[k], q0=q0[k], first_index=1000 + k, **KW))
    for idx in (np.array(1000 + k), np.array(1000 + k, dtype=np.uint64)):
        got = _run(path, lambda idx=idx: robot.ik_numeric(X[k], q0=q0[k], first_index=idx, **KW))
        _same(_rows(got, ()), _rows(single, ()))
    with pytest.raises(pk.InputError, match=r"first_index of shape \(1,\) .* batch shape \(\)"):
        robot.ik_numeric(X[k], first_index=[1000 + k])  # it does not make a batch of one


def test_a_grid_takes_an_index_array_of_its_shape_or_broadcast(panda_hard):
    robot, X, q0, index = panda_hard
    grid = robot.ik_numeric(
        X[:12].reshape(3, 4, 4, 4), q0=q0[:12].reshape(3, 4, -1),
        first_index=index[:12].reshape(3, 4), **KW,
    )  # fmt: skip
    flat = robot.ik_numeric(X[:12], q0=q0[:12], first_index=index[:12], **KW)
    _same({f: np.reshape(v, np.shape(getattr(flat, f))) for f, v in _rows(grid, ...).items()},
          _rows(flat, slice(None)))  # fmt: skip
    rows = np.repeat(index[:3], 4).reshape(3, 4)  # one index per row of the grid, broadcast
    col = robot.ik_numeric(
        X[:12].reshape(3, 4, 4, 4), q0=q0[:12].reshape(3, 4, -1),
        first_index=index[:3].reshape(3, 1), **KW,
    )  # fmt: skip
    full = robot.ik_numeric(
        X[:12].reshape(3, 4, 4, 4), q0=q0[:12].reshape(3, 4, -1), first_index=rows, **KW
    )
    _same(_rows(col, ...), _rows(full, ...))


def test_index_arrays_in_threads_equal_the_serial_bits(panda_hard, monkeypatch):
    """The compiled batch in parts on two (forced idle) cores: each target's restarts come
    from its own index, not from the part it falls in."""
    monkeypatch.setattr(_cores, "_IDLE", {"at": float("inf"), "cores": 2.0})
    monkeypatch.setitem(_shared.THREADS, "on", True)
    monkeypatch.setitem(_shared.THREADS, "force", True)
    robot, X, q0, index = panda_hard
    X, q0, index = np.tile(X, (3, 1, 1)), np.tile(q0, (3, 1)), np.tile(index, 3)  # 180 rows
    parts = robot.ik_numeric(X, q0=q0, first_index=index, **KW)
    monkeypatch.setitem(_shared.THREADS, "on", False)
    serial = robot.ik_numeric(X, q0=q0, first_index=index, **KW)
    _same(_rows(parts, slice(None)), _rows(serial, slice(None)))
    _same(_rows(parts, slice(0, 60)), _rows(parts, slice(120, 180)))  # same targets, same bits


@pytest.mark.parametrize(
    "bad",
    [
        [-1, 0],
        [0.0, 1.0],
        [True, False],
        [2**62, 0],
        ["1", "2"],
        [[1], [2, 3]],
        np.zeros((3,), int),
    ],
)
def test_bad_index_arrays_are_refused_by_name(bad):
    robot = pk.robots.panda()
    with pytest.raises(pk.InputError, match="first_index"):
        robot.ik_numeric(robot.fk_matrix(np.zeros((2, 7))), first_index=bad)
