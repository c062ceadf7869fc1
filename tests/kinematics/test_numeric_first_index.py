"""Numeric IK's ``first_index``: a batch cut into chunks, each called with the global index of
its first target, returns what one call over all targets returns, bit for bit, restarts
included, on the numpy path and on the compiled one (restart ``r`` of target ``t`` is drawn
from ``(first_index + t, r)``: ``kinematics/_numeric_seeds.py``, ``_fast/_chain.py``).

Chunks of at least 2 targets: one target runs the one-target loop, which equals the batch rows
only to round-off (``test_numeric_restarts.test_one_target_equals_its_batch_row``).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import posekit as pk
from fast_helpers import compiled_solver
from posekit.kinematics._numeric_seeds import restart_key, restart_q

from .test_numeric_restarts import _hard, numpy_path

FIELDS = ("q", "success", "iterations", "restarts", "pos_error", "rot_error", "reason")
KW = dict(tol=1e-10, max_iter=15, restarts=20, rng=11)


compiled = compiled_solver("chain_solve")  # every batch size uses the compiled solver


def _chunked(robot, X, q0, cuts, with_index=True, **kw):
    """``ik_numeric`` over the pieces of ``X`` between ``cuts``, concatenated field by field."""
    edges = [0, *cuts, len(X)]
    parts = [
        robot.ik_numeric(X[a:b], q0=q0[a:b], first_index=a if with_index else 0, **kw)
        for a, b in itertools.pairwise(edges)
    ]
    return {f: np.concatenate([np.asarray(getattr(p, f)) for p in parts]) for f in FIELDS}


def _same(got, ref):
    for f in FIELDS:
        a, b = np.asarray(got[f] if isinstance(got, dict) else getattr(got, f)), getattr(ref, f)
        assert a.dtype == b.dtype and a.shape == b.shape, f
        assert a.tobytes() == b.tobytes(), f  # bit for bit (NaN included)


# steps per attempt that make restarts common (as in test_numeric_restarts)
ROBOTS = {"panda": (pk.robots.panda, 15), "ur5": (pk.robots.ur5, 6), "puma560": (pk.puma560, 15)}


@pytest.mark.parametrize("path", ["numpy", "compiled"])
@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_chunks_with_first_index_equal_one_call(name, path):
    make, max_iter = ROBOTS[name]
    robot, kw = make(), {**KW, "max_iter": max_iter}
    X, q0 = _hard(robot, 90, 4)
    X[7, 0, 3] = np.nan  # a refused target keeps its place: the indices do not shift
    run = numpy_path if path == "numpy" else (lambda fn: fn())
    one = run(lambda: robot.ik_numeric(X, q0=q0, **kw))
    assert (one.restarts > 0).sum() >= 15 and (one.restarts > 1).sum() >= 5  # restarts ran
    assert one.reason[7] == "not_finite" and one.success.sum() >= 30
    for cuts in ([2, 45, 88], [30, 60], list(range(9, 90, 9))):
        _same(run(lambda cuts=cuts: _chunked(robot, X, q0, cuts, **kw)), one)


def test_without_first_index_chunks_draw_other_restarts():
    """The test above is sensitive: chunks that all start at index 0 differ from one call."""
    robot = pk.robots.panda()
    X, q0 = _hard(robot, 90, 4)
    one = robot.ik_numeric(X, q0=q0, **KW)
    other = _chunked(robot, X, q0, [30, 60], with_index=False, **KW)
    restarted = np.flatnonzero(one.restarts > 0)
    assert restarted.min() < 30  # the first chunk is the one call's start: equal there
    tail = restarted[restarted >= 30]
    differ = (other["restarts"][tail] != one.restarts[tail]) | (
        np.abs(other["q"][tail] - one.q[tail]).max(-1) > 1e-6
    )
    assert differ.sum() >= 5, differ.sum()
    head = np.arange(30)
    assert np.array_equal(other["restarts"][head], one.restarts[head])


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_one_target_with_first_index_is_that_row_of_the_batch(path):
    """Batch shape () with ``first_index=k`` draws row ``k``'s restarts: the same restarts
    and success (the one-target loop equals the batch rows to round-off, 1e-6 on the Panda's
    self-motion: test_numeric_restarts)."""
    robot = pk.robots.panda()
    X, q0 = _hard(robot, 40, 5)
    run = numpy_path if path == "numpy" else (lambda fn: fn())
    batch = run(lambda: robot.ik_numeric(X, q0=q0, **KW))
    seen = 0
    for k in np.flatnonzero(batch.restarts > 0)[:8]:
        one = run(lambda k=k: robot.ik_numeric(X[k], q0=q0[k], first_index=int(k), **KW))
        assert one.restarts == batch.restarts[k] and one.success == batch.success[k]
        if one.success:
            assert np.abs(one.q - batch.q[k]).max() <= 1e-6
        seen += 1
    assert seen >= 5


def test_first_index_of_a_multi_dimensional_batch_counts_the_flattened_targets():
    robot = pk.robots.ur5()
    X, q0 = _hard(robot, 24, 6)
    flat = robot.ik_numeric(X, q0=q0, first_index=100, **KW)
    grid = robot.ik_numeric(X.reshape(4, 6, 4, 4), q0=q0.reshape(4, 6, -1), first_index=100, **KW)
    _same({f: np.reshape(getattr(grid, f), np.shape(getattr(flat, f))) for f in FIELDS}, flat)
    second = robot.ik_numeric(X[12:], q0=q0[12:], first_index=112, **KW)
    _same({f: np.asarray(getattr(flat, f))[12:] for f in FIELDS}, second)


def test_compiled_kernel_draws_restarts_at_the_global_index():
    from posekit._fast import _chain  # loaded by the fixture (numba)

    key = restart_key(3)
    robot = pk.robots.panda()
    box = robot._sample_box()
    for first, t, r in ((0, 5, 17), (1000, 0, 1), (2**40, 7, 3), (123_456, 2**20, 49)):
        got = _chain._restart(box, np.array([key, first], dtype=np.uint64), t, r, np.empty(7))
        want = restart_q(robot, key, np.array([first + t]), np.array([r]))[0]
        assert np.array_equal(got, want)


@pytest.mark.parametrize("bad", [-1, 1.5, True, "3", None, 2**62])
def test_bad_first_index_is_refused(bad):
    robot = pk.robots.panda()
    with pytest.raises(pk.InputError, match="first_index"):
        robot.ik_numeric(np.eye(4), first_index=bad)
