"""Review 18 (numeric IK, numpy path: the memory of a large batch reachable only beyond the
joint limits).

Before, ``_numeric_restarts._solve_batch`` kept every random restart that converged beyond a
limit, of every target, until the whole batch ended (then its box pass used them): targets x
restarts x (n floats + two int64), ~0.4 GB for 1e5 Panda targets reachable only beyond the
limits, while the compiled loop keeps one target's. Now q0 and the last resort go 8,192 targets
at a time and at most ``flight_size(restarts)`` targets are in their restart rounds (8,192, or
2**18 / restarts, at least 128; one leaving makes room for the next); the store goes to the
box pass when it passes ``2 flight_size restarts`` or the rounds end, those of targets still
in their rounds kept. The key is drawn from ``rng`` once and each target keeps its global
index, so every target's ``q``, steps and starts are those of the unchunked solver, bit for
bit (``_reference`` below: the old code, verbatim), on typical, beyond-limit, unreachable and
mixed batches, and both paths still agree.
"""

from __future__ import annotations

import tracemalloc
from typing import Any

import numpy as np
import pytest

import posekit as pk
from fast_helpers import on_path
from posekit.kinematics import DHRobot
from posekit.kinematics import _numeric_restarts as rs
from posekit.kinematics._numeric_lm import (
    _PATIENT_NEAR,
    _attempt,
    _patient,
    patient_budget,
)  # fmt: skip
from posekit.kinematics._numeric_residual import mask_weights, solver_weights
from posekit.kinematics._numeric_seeds import restart_key, restart_q

#: The box pass as the module has it (unchanged by the chunks), bound here so that the tests'
#: spies on ``rs._box_pass`` count the new solver's calls only.
_BOX_PASS = rs._box_pass

FIELDS = ("q", "success", "iterations", "restarts", "pos_error", "rot_error", "reason")


def _reference(robot, T, q0, live, tol, max_iter, restarts, rng, ref, W, offset):
    """The solver before the chunks (session 17's ``_solve_batch``, verbatim; its box pass is
    ``_box_pass``, which the change left as it was): one set of rounds over the whole batch,
    every restart converged beyond a limit kept to the end."""
    N = q0.shape[0]
    q_out, best = q0.copy(), np.full(N, np.inf)
    steps, starts = np.zeros(N, dtype=np.int64), np.zeros(N, dtype=np.int64)
    solved = ~live
    tid, q = np.flatnonzero(live), q0[live]
    rix = np.zeros(tid.size, dtype=np.int64)
    key = None
    box_t, box_r, box_q = [], [], []
    while tid.size:
        q, ok, err, n, out = _attempt(robot, T, q, tid, rix, tol, max_iter, ref, W)
        win = np.full(N, np.iinfo(np.int64).max)
        np.minimum.at(win, tid[ok], rix[ok])
        run = np.flatnonzero(rix <= win[tid])
        np.add.at(steps, tid[run], n[run])
        keep = run[out[run] & (rix[run] > 0)]
        box_t.append(tid[keep])
        box_r.append(rix[keep])
        box_q.append(q[keep])
        err = np.where(ok, -1.0, err)
        order = run[np.lexsort((rix[run], err[run], tid[run]))]
        t_first, i_first = np.unique(tid[order], return_index=True)
        pick = order[i_first]
        better = err[pick] < best[t_first]
        q_out[t_first[better]], best[t_first[better]] = q[pick[better]], err[pick[better]]
        won = ok[pick]
        solved[t_first[won]], starts[t_first[won]] = True, rix[pick[won]]
        left = t_first[~solved[t_first] & (starts[t_first] < restarts)]
        k = np.clip(2048 // max(left.size, 1), 1, 16)
        k = np.minimum(k, restarts - starts[left])
        tid = np.repeat(left, k)
        first = np.repeat(np.cumsum(k) - k, k)
        rix = starts[tid] + 1 + np.arange(tid.size) - first
        starts[left] += k
        if tid.size:
            key = restart_key(rng) if key is None else key
            index = offset + tid if isinstance(offset, int) else offset[tid]
            q = restart_q(robot, key, index, rix)
    if box_t and restarts:
        cand = (np.concatenate(box_t), np.concatenate(box_r), np.concatenate(box_q))
        _BOX_PASS(robot, T, cand, ref, W, tol, max_iter, restarts, solved, steps, best, q_out)
    rest = np.flatnonzero(live & ~solved & (best <= _PATIENT_NEAR))
    if rest.size:
        r = None if ref is None else ref[rest]
        budget = patient_budget(max_iter, restarts, steps[rest])
        c, ok, err, n = _patient(robot, T[rest], q_out[rest], r, W, tol, max_iter, budget)
        take = ok | (err < best[rest])
        q_out[rest[take]], steps[rest] = c[take], steps[rest] + n
    return q_out, steps, starts


def _narrow() -> DHRobot:
    """The Puma's table with every joint limited to +-40 deg: a target past a limit has no
    other branch inside the box, so its restarts converge beyond the limits and are stored."""
    rows = [(-90, 0, 0), (0, 0.43, 0.15), (90, 0, 0), (-90, 0, 0.43), (90, 0, 0), (0, 0, 0.06)]
    return DHRobot.from_table([(*r, (-40, 40)) for r in rows], degrees=True)


def _past_limits(robot, n, seed, lo_past=0.05, hi_past=0.3):
    """FK of in-limit configurations with one joint pushed past a limit (as review 17)."""
    rng = np.random.default_rng(seed)
    q = robot.random_q(rng, n)
    lo, hi = robot.qlim
    j = rng.integers(0, robot.n, n)
    past = rng.uniform(lo_past, hi_past, n)
    q[np.arange(n), j] = np.where(rng.random(n) < 0.5, hi[j] + past, lo[j] - past)
    return robot.fk_matrix(q)


def _unreachable(robot, n, seed):
    """Poses inside the reach bound, most of them outside the workspace (random position in
    the outer tenth of the ball, random orientation)."""
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(n, 3))
    v *= (robot.reach() * rng.uniform(0.9, 0.99, n) / np.linalg.norm(v, axis=-1))[:, None]
    X = np.tile(np.eye(4), (n, 1, 1))
    X[:, :3, :3] = pk.ops.so3.matrix_from_rotvec(rng.normal(size=(n, 3)))
    X[:, :3, 3] = v
    if robot.base is not None:
        X = robot.base @ X
    return X


def _solve(robot, X, how: str, monkeypatch, **kw: Any):
    """``ik_numeric`` on the numpy path: ``"reference"`` (the unchunked solver), ``"default"``,
    or ``"outer=m"`` (q0 and the last resort ``m`` targets at a time) and / or ``"flight=m"``
    (``m`` targets in their restart rounds at once, the store passed to the box pass at
    ``2 m restarts``), comma-separated."""
    with monkeypatch.context() as m:
        if how == "reference":
            m.setattr(rs, "_solve_batch", _reference)
        for part in how.split(","):
            if part.startswith("outer="):
                m.setattr(rs, "_CHUNK", int(part[6:]))
            elif part.startswith("flight="):
                m.setattr(rs, "flight_size", lambda restarts, m=int(part[7:]): m)
        return on_path("numpy", lambda: robot.ik_numeric(X, **kw))


def _same_bits(a, b):
    for f in FIELDS:
        x, y = np.asarray(getattr(a, f)), np.asarray(getattr(b, f))
        assert x.dtype == y.dtype and x.shape == y.shape, f
        assert x.tobytes() == y.tobytes(), f  # bit for bit (NaN included)


def _case(name):
    """(robot, targets, keywords) of each class; restarts and steps cut where the targets
    run every restart (the beyond-limit and unreachable ones), to keep the test short."""
    if name in ("puma", "panda", "ur5"):
        robot = {"puma": pk.puma560, "panda": pk.robots.panda, "ur5": pk.robots.ur5}[name]()
        return robot, robot.fk_matrix(robot.random_q(np.random.default_rng(3), 300)), {"rng": 4}
    if name == "narrow_beyond":
        robot = _narrow()
        return robot, _past_limits(robot, 150, 5), {"rng": 6, "restarts": 20, "max_iter": 10}
    if name == "panda_beyond":
        robot = pk.robots.panda()
        return robot, _past_limits(robot, 150, 6), {"rng": 1, "restarts": 10}
    if name == "unreachable":
        robot = pk.puma560()
        return robot, _unreachable(robot, 150, 7), {"rng": 8, "restarts": 10, "max_iter": 15}
    assert name == "mix"  # all of them shuffled, q0 and an index per target
    robot = _narrow()
    rng = np.random.default_rng(9)
    X = np.concatenate([robot.fk_matrix(robot.random_q(rng, 120)), _past_limits(robot, 60, 10),
                        _unreachable(robot, 60, 11)])  # fmt: skip
    X = X[rng.permutation(len(X))]
    q0 = robot.random_q(rng, len(X))
    index = rng.integers(0, 2**62, len(X))
    return robot, X, {"rng": 12, "restarts": 15, "max_iter": 12, "q0": q0, "first_index": index}


CASES = ("puma", "panda", "ur5", "narrow_beyond", "panda_beyond", "unreachable", "mix")


@pytest.fixture(scope="module", params=CASES)
def case(request):
    robot, X, kw = _case(request.param)
    mp = pytest.MonkeyPatch()
    try:
        ref = _solve(robot, X, "reference", mp, **kw)
    finally:
        mp.undo()
    return request.param, robot, X, kw, ref


def test_the_classes_do_what_they_are_named_for(case):
    """Typical targets solved, the beyond-limit ones run their restarts (the box pass's
    store is non-empty), unreachable ones fail: the tests below exercise the chunks."""
    name, _, _, kw, ref = case
    restarts = kw.get("restarts", 50)
    if name in ("puma", "panda", "ur5"):
        assert ref.success.mean() >= 0.99 and (ref.restarts > 0).sum() >= 20
    elif name == "narrow_beyond":
        assert ref.success.mean() < 0.1 and (ref.restarts == restarts).mean() > 0.9
    elif name == "panda_beyond":
        assert (ref.restarts == restarts).sum() >= 5 and ref.success.mean() > 0.5
    elif name == "unreachable":
        assert (~ref.success).sum() >= 100
    else:
        assert 0.3 < ref.success.mean() < 0.8


@pytest.mark.parametrize("how", ["default", "outer=7", "flight=5", "outer=100,flight=13"])
def test_chunked_restart_rounds_give_the_unchunked_bits(case, how, monkeypatch):
    """q, success, steps, starts and the errors, bit for bit, whatever the chunk size."""
    _, robot, X, kw, ref = case
    _same_bits(_solve(robot, X, how, monkeypatch, **kw), ref)


def test_a_batch_within_one_flight_takes_one_box_pass(case, monkeypatch):
    """Up to ``flight_size`` targets the store goes to the box pass once, at the end, as
    before (one call per chunk ran each chunk's box-pass rounds: 78 calls of the projected
    LM instead of 30 on 20,000 Panda targets, ~20 % more CPU)."""
    _, robot, X, kw, ref = case
    calls = []
    box = rs._box_pass
    monkeypatch.setattr(rs, "_box_pass", lambda *a: calls.append(1) or box(*a))
    _same_bits(on_path("numpy", lambda: robot.ik_numeric(X, **kw)), ref)
    assert len(calls) == int((ref.restarts > 0).any())


def test_the_compiled_path_still_agrees(case):
    """The compiled loop (one target at a time) and the chunked numpy rounds: the same
    successes, steps and starts of the successes (as tests/kinematics/test_numeric_compiled.py)."""
    name, robot, X, kw, _ = case
    if name in ("puma", "panda", "ur5"):
        X, kw = X[:150], {**kw, "max_iter": 15}  # restarts common: both paths run them
    n = on_path("numpy", lambda: robot.ik_numeric(X, **kw))
    c = on_path("compiled", lambda: robot.ik_numeric(X, **kw))
    assert np.array_equal(c.success, n.success)
    s = c.success
    assert np.array_equal(c.iterations[s], n.iterations[s])
    assert np.array_equal(c.restarts[s], n.restarts[s])
    assert np.allclose(c.q[s], n.q[s], rtol=0, atol=1e-6)


def test_a_generator_rng_is_drawn_once_across_the_chunks(monkeypatch):
    """A Generator gives one key for the whole call (not one per chunk): the same answer and
    the Generator in the same state as the unchunked solver."""
    robot = _narrow()
    X = np.concatenate([_past_limits(robot, 30, 13), robot.fk_matrix(robot.random_q(14, 30))])
    got = {}
    for how in ("reference", "outer=8,flight=3"):
        g = np.random.default_rng(15)
        got[how] = _solve(robot, X, how, monkeypatch, rng=g, restarts=8, max_iter=10)
        got[how + " next"] = g.integers(0, 2**62)
    _same_bits(got["outer=8,flight=3"], got["reference"])
    assert got["outer=8,flight=3 next"] == got["reference next"]


def test_flight_size_bounds_the_store():
    """At most 8,192 targets in their restart rounds, 2**18 / restarts where smaller, 128 at
    least (a round's 2,048 candidates stay full): the store passed to the box pass at
    ``2 flight_size restarts`` <= max(2**19, 256 restarts) entries."""
    assert rs.flight_size(0) == rs.flight_size(32) == 8192
    assert rs.flight_size(50) == 5242 and rs.flight_size(10**6) == 128
    for r in (0, 1, 31, 32, 33, 50, 1000, 2048, 2049, 10**6):
        c = rs.flight_size(r)
        assert 128 <= c <= 8192 and 2 * c * r <= max(2**19, 256 * r)


def _peak(fn):
    tracemalloc.start()
    try:
        out = fn()
        return out, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_memory_of_a_batch_reachable_only_beyond_the_limits(monkeypatch):
    """4,000 targets whose restarts converge beyond a limit: the unchunked solver's
    tracemalloc peak grows with the batch (its store: ~24 restarts x 64 bytes per target;
    measured 25.4 MB), 256 targets at a time it stays near a round's arrays (7.1 MB); the
    same bits."""
    robot = _narrow()
    X = _past_limits(robot, 4000, 16)
    N, W = len(X), solver_weights(robot, mask_weights(None))
    args = (robot, X, np.zeros((N, robot.n)), np.ones(N, bool), 1e-8, 8, 30, 17, None, W, 0)
    monkeypatch.setattr(rs, "_CHUNK", 256, raising=False)  # (none before)
    stored, kept = [], []
    box, due = rs._box_pass, getattr(rs, "_box_due", None)  # (none before)
    monkeypatch.setattr(rs, "_box_pass", lambda *a: stored.append(len(a[2][0])) or box(*a))

    def spy(*a):
        store, n = due(*a)
        kept.append(n)  # the store of the targets still in their rounds
        return store, n

    if due is not None:
        monkeypatch.setattr(rs, "_box_due", spy)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # as ik_numeric
        old, old_peak = _peak(lambda: _reference(*args))
        new, new_peak = _peak(lambda: rs._solve_batch(*args))
    for a, b in zip(old, new, strict=True):
        assert a.tobytes() == b.tobytes()
    assert (old[2] == 30).mean() > 0.95  # the targets ran all their restarts
    print(f"tracemalloc peak: unchunked {old_peak / 1e6:.1f} MB, 256 at a time "
          f"{new_peak / 1e6:.1f} MB")  # fmt: skip
    assert old_peak > 20 * N * 64  # the store of the old solver
    assert new_peak < old_peak / 3
    assert sum(stored) > 20 * N and max(stored) <= 2 * 256 * 30 + 2048  # bounded
    assert len(stored) > 4 and max(kept) > 0  # passed on mid-rounds, those in flight kept
