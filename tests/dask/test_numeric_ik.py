"""posekit.dask.ik with numeric IK on a real LocalCluster: each block is called with its global
start row as ``first_index``, so the blocks draw the restarts of one ``ik_numeric`` call over
all rows and the result equals that call bit for bit (restarts, iterations, q, errors), on the
numpy path and on the compiled one (numba on or off in the workers and here alike: a fresh
process runs batches under 128 targets on numpy until numba is loaded, and the two paths agree
to round-off, not bit for bit: tests/kinematics/test_numeric_restarts.py)."""

import contextlib

import dask.array as da
import numpy as np
import pytest

import posekit as pk
import posekit.dask as pkd
from posekit import _fast

WAIT_S = 120  # seconds: a bound on every wait for the cluster
FIELDS = ("q", "success", "iterations", "restarts", "pos_error", "rot_error", "reason")
KW = {"tol": 1e-10, "max_iter": 8, "restarts": 20, "rng": 11}  # few steps: restarts are common


def _hard(robot, n, seed):
    """Targets of configurations near the joint limits (q0 = 0 then often fails)."""
    rng = np.random.default_rng(seed)
    lo, width = robot._sample_box()
    u = rng.choice([0.03, 0.97], (n, robot.n)) + rng.uniform(-0.02, 0.02, (n, robot.n))
    return robot.fk_matrix(lo + width * u)


@contextlib.contextmanager
def _path(client, path):
    """The numpy or the compiled path in this process and in every worker."""
    switch = _fast.disable if path == "numpy" else _fast.enable
    if path == "compiled":
        assert _fast.load() and all(client.run(lambda: bool(_fast.load())).values())
    switch()
    client.run(switch)
    try:
        yield
    finally:
        _fast.enable()
        client.run(_fast.enable)


def _same(got, one):
    for f in FIELDS:
        a, b = np.asarray(got[f]), np.asarray(getattr(one, f))
        if f == "reason":  # object arrays of str from the blocks (their widths differ)
            a = a.astype(b.dtype)
        assert a.shape == b.shape and a.dtype == b.dtype, f
        assert a.tobytes() == b.tobytes(), f  # bit for bit


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_numeric_ik_on_the_cluster_equals_one_call(client, path):
    robot = pk.robots.panda()  # no closed form: pkd.ik takes the numeric one by itself
    X = _hard(robot, 300, 7)
    X[150, 1, 3] = np.inf  # refused in place ("not_finite"): the rows do not shift
    with _path(client, path):
        one = robot.ik_numeric(X, **KW)
        assert (one.restarts > 0).sum() >= 40 and (one.restarts > 3).sum() >= 10
        assert one.reason[150] == "not_finite" and one.success.sum() >= 100
        lazy = [
            pkd.ik(robot, da.from_array(X, chunks=(70, 4, 4)), **KW),  # 70, 70, 70, 70, 20
            pkd.ik(robot, X, chunk_rows=64, **KW),  # numpy input, cut by posekit.dask
        ]
        assert set(lazy[0]) == set(FIELDS) and lazy[0]["q"].shape == (300, 7)
        for got in client.compute(lazy):
            _same(got.result(timeout=WAIT_S), one)


def test_numeric_ik_of_a_closed_form_robot_on_request(client):
    """The Puma has ``ik`` (closed form): ``numeric=True`` asks for ``Puma560.ik_numeric``
    (its reasons refined by the closed form), with ``q0`` and ``q_ref`` constants."""
    robot = pk.puma560()
    X = _hard(robot, 120, 8)
    kw = {**KW, "q0": np.full(6, 0.1), "q_ref": np.zeros(6)}
    with _path(client, "compiled"):  # blocks of 25 rows: numba loaded first, as for one call
        one = robot.ik_numeric(X, **kw)
        assert (one.restarts > 0).sum() >= 10
        got = pkd.ik(robot, da.from_array(X, chunks=(25, 4, 4)), numeric=True, **kw)
        _same(client.compute(got).result(timeout=WAIT_S), one)
    closed = pkd.ik(robot, da.from_array(X, chunks=(25, 4, 4)))  # the default: closed form
    assert closed["q"].shape == (120, 8, 6)
