"""A dynamic edge fed one sample at a time (tf's use: a sensor at a rate, lookups between).

Every ``add`` used to merge by a full sort and drop the interval tables, so the next lookup
took the logarithm of all K intervals again: a stream of K adds with lookups cost O(K²) (4.4
ms a step at K = 4000, 17.7 s in all). Newer samples in order are now appended and the tables
extended by the new intervals only. These tests hold the streamed edge equal to the same
samples added at once, count the intervals whose logarithm is taken (O(K), not a timing), and
keep the merge path's rules (out of order, a repeated stamp: newest wins; ``buffer``).
"""

from __future__ import annotations

import numpy as np
import pytest

import posekit._stamped as stamped
from posekit import SE3, FrameGraph
from posekit.errors import ExtrapolationError

K = 120


@pytest.fixture(scope="module")
def samples():
    rng = np.random.default_rng(11)
    X = SE3.exp(rng.normal(size=(K, 6)) * 0.3).as_matrix()
    t = np.cumsum(rng.uniform(0.1, 1.0, K))
    return X, t


def _streamed(X, t, buffer=None, method="slerp", every=5):
    g = FrameGraph(buffer=buffer)
    g.add(SE3.from_matrix(X[0]), "w", "r", stamps=t[0])
    for k in range(1, len(t)):
        g.add(SE3.from_matrix(X[k]), "w", "r", stamps=t[k])
        if k % every == 0:  # a lookup between adds: the caches are extended, not rebuilt
            g.get("w", "r", at=t[k] - 0.05, method=method)
            g.get("w", "r", at=np.array([t[k] - 0.05]), method=method)
    return g


def _lookups(g, times, method):
    one = np.array([g.get("w", "r", at=float(s), method=method).as_matrix() for s in times])
    return one, g.get("w", "r", at=times, method=method).as_matrix()


@pytest.mark.parametrize("method", ["slerp", "screw"])
@pytest.mark.parametrize("buffer", [None, 40])
def test_a_streamed_edge_equals_the_same_samples_added_at_once(samples, method, buffer):
    X, t = samples
    batch = FrameGraph(buffer=buffer)
    batch.add(SE3.from_matrix(X), "w", "r", stamps=t)
    stream = _streamed(X, t, buffer, method)
    np.testing.assert_array_equal(stream.stamps("w", "r"), batch.stamps("w", "r"))
    first = 0 if buffer is None else K - buffer
    times = np.random.default_rng(3).uniform(t[first], t[-1], 64)
    times[:3] = t[first], t[-1], t[K - 7]  # exact stamps: the stored poses
    for got, ref in zip(
        _lookups(stream, times, method), _lookups(batch, times, method), strict=True
    ):
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(
        stream.get("w", "r", at=float(t[-1])).as_matrix(), X[-1]
    )  # an exact stamp returns the stored pose exactly


def test_the_buffer_keeps_the_newest_stamps_while_streaming(samples):
    X, t = samples
    g = _streamed(X, t, buffer=10)
    np.testing.assert_array_equal(g.stamps("w", "r"), t[-10:])
    with pytest.raises(ExtrapolationError):
        g.get("w", "r", at=float(t[-11]))
    np.testing.assert_array_equal(g.get("w", "r", at=float(t[-10])).as_matrix(), X[-10])


def test_older_or_repeated_stamps_after_a_stream_take_the_merge_path(samples):
    X, t = samples
    g = _streamed(X[:60], t[:60])
    g.get("w", "r", at=t[30] + 0.01)  # caches built
    moved = SE3.exp(np.array([0.1, 0, 0, 0, 0, 0.2])).as_matrix() @ X[30]
    g.add(SE3.from_matrix(moved), "w", "r", stamps=t[30])  # a repeated stamp: newest wins
    g.add(SE3.from_matrix(X[60:]), "w", "r", stamps=t[60:])
    ref = FrameGraph()
    X_ref = X.copy()
    X_ref[30] = moved
    ref.add(SE3.from_matrix(X_ref), "w", "r", stamps=t)
    np.testing.assert_array_equal(g.stamps("w", "r"), t)
    times = np.linspace(t[0], t[-1], 50)
    for got, want in zip(_lookups(g, times, "slerp"), _lookups(ref, times, "slerp"), strict=True):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(g.get("w", "r", at=float(t[30])).as_matrix(), moved)


def test_a_batch_of_newer_samples_in_order_is_appended_and_one_out_of_order_merged(samples):
    X, t = samples
    g = FrameGraph()
    g.add(SE3.from_matrix(X[:50]), "w", "r", stamps=t[:50])
    g.add(SE3.from_matrix(X[[70, 60]]), "w", "r", stamps=t[[70, 60]])  # newer, not in order
    g.add(SE3.from_matrix(X[50:60]), "w", "r", stamps=t[50:60])  # older than the last: merged
    g.add(SE3.from_matrix(X[61:70]), "w", "r", stamps=t[61:70])
    g.add(SE3.from_matrix(X[71:]), "w", "r", stamps=t[71:])  # newer, in order: appended
    np.testing.assert_array_equal(g.stamps("w", "r"), t)
    for k in (0, 49, 50, 60, 70, 71, K - 1):
        np.testing.assert_array_equal(g.get("w", "r", at=float(t[k])).as_matrix(), X[k])


def test_a_stream_takes_each_intervals_logarithm_once(samples, monkeypatch):
    """The evidence for O(K) without a timing: the rows passed to the logarithm."""
    X, t = samples
    rows = []
    for name in ("so3", "se3_lie"):
        module = getattr(stamped, name)
        real = module.log

        def counted(R, real=real):
            rows.append(len(R))
            return real(R)

        monkeypatch.setattr(module, "log", counted)
    _streamed(X, t, every=1)
    assert sum(rows) == K - 1  # every interval once; the old code: ~K²/2 = 7140 rows
