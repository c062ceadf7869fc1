"""Review 16 (the timestamped frame graph): out-of-order samples, and the monogram of names.

- A sample older than an edge's newest one was merged by a sort of the whole edge, and the
  interval tables and single-time lists were dropped: the next lookup took the logarithm of
  every interval again (~5-10 ms a sample at 5000 stamps, O(K²) for a stream a few samples
  late, tf's several publishers). Now such samples wait in arrival order and the next read
  merges them in one pass (a bisection each, the later samples moved up, the two intervals
  beside each new sample computed again). These tests hold the result equal, bit for bit, to
  an edge built fresh from the same samples (newest wins on a repeated stamp, ``buffer``
  keeps the newest) over seeded random insertion orders, with lookups between.
- Two frame names written as one were ambiguous: ``("base_link", "camera")`` and ``("base",
  "link_camera")`` both gave the monogram ``X_base_link_camera`` (composition errors,
  ExtrapolationError, the printed graph, the plot hint), so ``X_base_link_camera @
  X_base_link_camera`` was refused with both operands named alike; a repr's ``SE3[a←b←c]``
  was ``("a←b", "c")`` or ``("a", "b←c")``. A name holding the joining character, spaces or
  unprintable characters is now quoted: ``X['base_link', 'camera']``, ``SE3['a←b'←'c']``.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import posekit._stamped as stamped
from posekit import SE3, FrameGraph, _fast
from posekit.errors import ExtrapolationError, FrameError
from posekit.groups._labels import arrow, monogram

METHODS = ("slerp", "screw")


@pytest.fixture(params=["numpy", "compiled"])
def kernels(request):
    """Each test on one path throughout (the compiled kernels load on the first large batch:
    tables computed before and after would differ in the last bits, as before this review)."""
    was = _fast._STATE["enabled"]
    if request.param == "compiled":
        assert _fast.load(), "numba is part of the test environment (requirements/test.txt)"
        _fast.enable()
    else:
        _fast.disable()
    yield
    _fast.enable() if was else _fast.disable()


def _poses(rng, n):
    return SE3.exp(rng.normal(size=(n, 6)) * 0.4).as_matrix()


def _fresh(kept, buffer):
    """The reference: the samples as one sorted batch into a new edge (the old merge's
    result: every table computed from the sorted samples at once)."""
    ts = sorted(kept)[-buffer:] if buffer else sorted(kept)
    g = FrameGraph()
    g.add(SE3.from_matrix(np.array([kept[s] for s in ts])), "w", "r", stamps=ts)
    return g


def _same_lookups(g, ref, rng):
    ts = ref.stamps("w", "r")
    np.testing.assert_array_equal(g.stamps("w", "r"), ts)
    mid = (ts[:-1] + ts[1:]) / 2 if len(ts) > 1 else ts
    q = np.concatenate([ts, mid, rng.uniform(ts[0], ts[-1], 20)])
    for method in METHODS:
        want = ref.get("w", "r", q, method=method).as_matrix()
        np.testing.assert_array_equal(g.get("w", "r", q, method=method).as_matrix(), want)
        for j in rng.choice(len(q), 12):
            one = g.get("w", "r", float(q[j]), method=method).as_matrix()
            np.testing.assert_array_equal(
                one, ref.get("w", "r", float(q[j]), method=method).as_matrix()
            )
    edge, fresh = g._dynamic[frozenset("wr")], ref._dynamic[frozenset("wr")]
    for method in METHODS:  # the single-time lists and the tables: what a rebuild gives
        assert edge.lists(method) == fresh.lists(method)
        for key in ("h", "d"):
            np.testing.assert_array_equal(edge._tables(method)[key], fresh._tables(method)[key])


def _late(rng, n, share):
    """In order, ``share`` of the samples late by 1 to 5 places."""
    order = list(range(n))
    for k in rng.choice(np.arange(1, n), max(1, int(share * n)), replace=False):
        order.remove(k)
        order.insert(min(order.index(k - 1) + 1 + int(rng.integers(1, 6)), n - 1), k)
    return order


ORDERS = ("shuffled", "reversed", "late", "late_many", "batches", "sparse_reads")


@pytest.mark.usefixtures("kernels")
@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("buffer", [None, 7, 40])
@pytest.mark.parametrize("seed", [0, 1])
def test_any_insertion_order_equals_a_fresh_edge_bit_for_bit(order, buffer, seed):
    rng = np.random.default_rng([16, seed, ORDERS.index(order), buffer or 0])
    n = 90
    grid = np.round(np.cumsum(rng.uniform(0.05, 1.0, n)), 3)
    X = _poses(rng, 2 * n)
    idx = {
        "shuffled": list(rng.permutation(n)),
        "reversed": list(range(n))[::-1],
        "late": _late(rng, n, 0.05),
        "late_many": _late(rng, n, 0.3),
        "batches": list(rng.permutation(n)),
        "sparse_reads": list(rng.permutation(n)),  # many wait: the merge of more than 8
    }[order]
    idx += list(rng.choice(n, 15))  # repeated stamps, new poses: newest wins
    g, kept, k, step = FrameGraph(buffer=buffer), {}, 0, 0
    while k < len(idx):
        size = int(rng.integers(1, 5)) if order == "batches" else 1
        part = idx[k : k + size]
        if order == "batches" and rng.random() < 0.5:
            part = sorted(set(part))  # some batches in order
        stamps = grid[part]
        poses = X[step : step + len(part)]
        step = (step + len(part)) % n
        g.add(SE3.from_matrix(poses if len(part) > 1 else poses[0]), "w", "r",
              stamps=stamps if len(part) > 1 else float(stamps[0]))  # fmt: skip
        for s, P in zip(stamps.tolist(), poses, strict=True):
            kept[s] = P
        k += len(part)
        if rng.random() < (0.03 if order == "sparse_reads" else 0.3):  # lookups between:
            # the caches exist when samples are merged
            ts = g.stamps("w", "r")
            when = float(rng.uniform(ts[0], ts[-1]))
            g.get("w", "r", at=when, method=METHODS[int(rng.integers(2))])
            g.get("w", "r", at=np.array([when]), method=METHODS[int(rng.integers(2))])
        if rng.random() < 0.05:
            _same_lookups(g, _fresh(kept, buffer), rng)
    _same_lookups(g, _fresh(kept, buffer), rng)


@pytest.mark.usefixtures("kernels")
def test_a_late_sample_recomputes_only_the_two_intervals_beside_it(monkeypatch):
    """The evidence for O(1) tables per late sample without a timing: the rows passed to the
    logarithm (the old merge took every interval's again at the next lookup)."""
    rng = np.random.default_rng(5)
    n, order = 300, _late(rng, 300, 0.03)
    t, X = np.arange(n) * 0.1, _poses(rng, n)
    rows = []
    real = stamped.so3.log

    def counted(R):
        rows.append(len(R))
        return real(R)

    monkeypatch.setattr(stamped.so3, "log", counted)
    g = FrameGraph()
    for k in order:
        g.add(SE3.from_matrix(X[k]), "w", "r", stamps=float(t[k]))
        g.get("w", "r", at=float(t[k]))
    late = sum(1 for a, b in itertools.pairwise(order) if b < a)
    assert sum(rows) <= n - 1 + 2 * late, (sum(rows), late)  # old: ~n per late sample
    monkeypatch.undo()
    ref = FrameGraph()
    ref.add(SE3.from_matrix(X), "w", "r", stamps=t)
    _same_lookups(g, ref, rng)


@pytest.mark.usefixtures("kernels")
def test_waiting_samples_are_copies_and_bounded_without_reads():
    # a write-only edge keeps at most max(64, K) samples waiting (memory stays bounded by the
    # buffer), and a caller reusing its arrays after add() does not change stored samples
    g = FrameGraph(buffer=10)
    X = _poses(np.random.default_rng(2), 1)[0]
    g.add(SE3.from_matrix(X), "w", "r", stamps=1e6)
    edge = g._dynamic[frozenset("wr")]
    t, P = np.zeros(1), X.copy()
    for k in range(500):
        t[0] = 1e6 - 1 - k * 1e-3  # older each time
        edge.add(P[None], t)
        assert edge._waiting <= 64
    t[0], P[:3, 3] = 123.0, 99.0  # the caller's arrays, reused
    edge.add(P[None], np.array([1e6 - 0.5]))
    t[0], P[:3, 3] = -5.0, 98.0
    stamps = g.stamps("w", "r")
    assert stamps[-1] == 1e6 and stamps[-2] == 1e6 - 0.5 and stamps[0] == 1e6 - 1 - 7 * 1e-3
    assert len(stamps) == 10 and np.all(np.diff(stamps) > 0)
    assert np.sum(edge.X[:, :3, 3] == 99.0) == 3  # the one added with 99 only
    assert not np.any(edge.X[:, :3, 3] == 98.0)


@pytest.mark.usefixtures("kernels")
def test_a_batch_reaching_past_the_newest_stamp_merges_at_once_then_appends_follow():
    # a batch not in order whose newest stamp is past the last: waiting, a later in-order
    # sample could share a stamp with it and be taken as older; it is merged at once instead
    rng = np.random.default_rng(3)
    X = _poses(rng, 6)
    g = FrameGraph()
    g.add(SE3.from_matrix(X[:2]), "w", "r", stamps=[0.0, 1.0])
    g.add(SE3.from_matrix(X[[2, 3]]), "w", "r", stamps=[3.0, 2.0])  # past 1, not in order
    g.add(SE3.from_matrix(X[4]), "w", "r", stamps=3.5)  # appended
    g.add(SE3.from_matrix(X[5]), "w", "r", stamps=3.0)  # newest wins over X[2]
    kept = {0.0: X[0], 1.0: X[1], 2.0: X[3], 3.0: X[5], 3.5: X[4]}
    _same_lookups(g, _fresh(kept, None), rng)


def _names():
    """Every name of one to three characters over letters, ``_``, a space and ``←``."""
    alphabet = "ab_ ←"
    return ["".join(p) for k in (1, 2, 3) for p in itertools.product(alphabet, repeat=k)]


@pytest.mark.parametrize("write", [monogram, arrow])
def test_two_names_written_as_one_never_collide(write):
    names = _names()
    written = {write((a, b)) for a in names for b in names}
    assert len(written) == len(names) ** 2


def test_plain_names_keep_their_monograms_and_reprs():
    assert monogram(("A", "B")) == "X_AB" and monogram(("world", "base")) == "X_world_base"
    assert monogram(("base_link", "camera")) == "X['base_link', 'camera']"
    assert monogram(("odom", "base ")) == "X['odom', 'base ']"  # a trailing space shows
    assert arrow(("A", "B")) == "A←B" and arrow(("left arm", "base_link")) == "left arm←base_link"
    assert repr(SE3.identity(frames=("a←b", "c"))).startswith("SE3['a←b'←'c'](")
    assert repr(SE3.identity(frames=("a", "b←c"))).startswith("SE3['a'←'b←c'](")


def test_a_refused_composition_names_the_two_operands_apart():
    left = SE3.identity(frames=("base", "link_camera"))
    right = SE3.identity(frames=("base_link", "camera"))
    with pytest.raises(FrameError) as err:
        left @ right  # both were "X_base_link_camera"
    assert "cannot compose X['base', 'link_camera'] @ X['base_link', 'camera']" in str(err.value)


def test_the_stamped_graph_names_edges_with_underscores_unambiguously():
    g = FrameGraph()
    X = SE3.from_translation([[0.0, 0, 0], [1, 0, 0]])
    g.add(X, "odom", "base_link", stamps=[0.0, 1.0])
    g.add(SE3.identity(), "base_link", "laser")
    with pytest.raises(ExtrapolationError, match=r"X\['odom', 'base_link'\] has 2 stamps"):
        g.get("odom", "laser", at=2.0)
    with pytest.raises(FrameError, match=r"X\['base_link', 'laser'\] is in the graph already"):
        g.add(SE3.identity(), "base_link", "laser")
    h = FrameGraph()
    h.add(SE3.identity(), "world", "a_b")
    h.add(SE3.identity(), "c_d", "a_b")  # printed from world: the other way round
    assert "c_d  (stored as X['c_d', 'a_b'])" in str(h)


def test_the_plot_hint_writes_the_monogram():
    from types import SimpleNamespace

    from posekit.plot.axes import express_in

    ax = SimpleNamespace(_posekit_frame="base_link")
    with pytest.raises(FrameError, match=r"e\.g\. X\['base_link', 'camera'\] @ X"):
        express_in(ax, "camera")
    ax = SimpleNamespace(_posekit_frame="A")
    with pytest.raises(FrameError, match=r"e\.g\. X_AB @ X"):  # was X_A_B
        express_in(ax, "B")


@pytest.mark.parametrize(
    ("module", "allowed"),
    [("_labels_text", ()), ("_stamped_flat", ("posekit.ops",))],
)
def test_the_new_modules_keep_the_layering(module, allowed):
    # tests/test_architecture.py's LAYER does not list them: _labels_text serves errors
    # (layer 0) and imports nothing of posekit; _stamped_flat (frames' layer) only ops
    import ast
    from pathlib import Path

    import posekit

    path = Path(posekit.__file__).parent / f"{module}.py"
    found = [
        node.module
        for node in ast.walk(ast.parse(path.read_text()))
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("posekit")
    ]
    assert all(m.startswith(allowed) for m in found) if allowed else not found, found
