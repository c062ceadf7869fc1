"""One time through a stamped chain (the Python-float path over a cached plan): equal to the
batched numpy path, exact at stamps, and the cached plan follows every change of the graph."""

import itertools

import numpy as np
import pytest

from posekit.errors import ExtrapolationError
from posekit.frames import FrameGraph
from posekit.groups import SE3, SO3


def samples(rng, K, step=0.3):
    rv = np.cumsum(rng.normal(0.0, step, (K, 3)), axis=0)
    p = np.cumsum(rng.normal(0.0, step, (K, 3)), axis=0)
    return SE3(SO3.from_rotvec(rv), p)


@pytest.fixture
def chain(rng):
    """F0 .. F6: dynamic edges, one stored backwards (F3 -> F2), one static (F4 -> F5)."""
    g, names = FrameGraph(), [f"F{i}" for i in range(7)]
    stamps = np.sort(rng.uniform(0.0, 10.0, 40))
    stamps[[0, -1]] = 0.0, 10.0
    for k, (a, b) in enumerate(itertools.pairwise(names)):
        if k == 2:
            g.add(samples(rng, 40).with_frames(b, a), stamps=stamps)
        elif k == 4:
            g.add(SE3.random(rng=rng, frames=(a, b)))
        else:
            g.add(samples(rng, 40).with_frames(a, b), stamps=stamps)
    return g, stamps


@pytest.mark.parametrize("method", ["slerp", "screw"])
def test_one_time_equals_the_batched_lookup(chain, rng, method):
    g, stamps = chain
    ts = np.concatenate([rng.uniform(0.0, 10.0, 200), stamps[::5]])
    batch = g.get("F0", "F6", at=ts, method=method).as_matrix()
    back = g.get("F6", "F0", at=ts, method=method).as_matrix()
    for k, t in enumerate(ts.tolist()):
        one = g.get("F0", "F6", at=t, method=method)
        assert one.frames == ("F0", "F6") and one.shape == ()
        # two formulas for exp (Rodrigues in floats, the quaternion kernel in numpy) and two
        # product orders: equal to a few ulp of the chain's magnitude
        np.testing.assert_allclose(one.as_matrix(), batch[k], rtol=0, atol=2e-14)
        np.testing.assert_allclose(g.get("F6", "F0", at=t, method=method).as_matrix(), back[k],
                                   rtol=0, atol=2e-14)  # fmt: skip


def test_every_scalar_time_type_gives_the_same_answer(chain):
    g, _ = chain
    want = g.get("F0", "F6", at=3.0).as_matrix()
    for t in (3, np.float64(3.0), np.float32(3.0), np.array(3.0), np.int64(3)):
        np.testing.assert_array_equal(g.get("F0", "F6", at=t).as_matrix(), want)
    assert np.isnan(g.get("F0", "F6", at=float("nan")).as_matrix()).all()
    assert np.isnan(g.get("F0", "F6", at=np.float64("nan")).as_matrix()).all()
    with pytest.raises(ExtrapolationError, match="after"):
        g.get("F0", "F6", at=10.5)
    with pytest.raises(ExtrapolationError, match="after"):
        g.get("F0", "F6", at=float("inf"))
    assert np.isfinite(g.get("F0", "F6", at=10.5, extrapolate=1.0).as_matrix()).all()


def test_exact_stamps_are_the_stored_poses_bit_for_bit(rng):
    g = FrameGraph()
    X = samples(rng, 30).with_frames("a", "b")
    stamps = np.cumsum(rng.uniform(0.01, 1.0, 30))
    g.add(X, stamps=stamps)
    for method in ("slerp", "screw"):
        for k, t in enumerate(stamps.tolist()):
            np.testing.assert_array_equal(
                g.get("a", "b", at=t, method=method).as_matrix(), X.as_matrix()[k]
            )


def test_the_cached_plan_follows_changes_of_the_graph(chain, rng):
    g, stamps = chain
    t = 4.321
    before = g.get("F0", "F6", at=t).as_matrix()
    # new samples of a dynamic edge (one inside the interval around t)
    X01 = g.get("F0", "F1", at=stamps)
    g.add(SE3.random(rng=rng, frames=("F0", "F1")), stamps=t)
    changed = g.get("F0", "F6", at=t).as_matrix()
    assert not np.allclose(changed, before)
    want = g.get("F0", "F1", at=t).as_matrix() @ g.get("F1", "F6", at=t).as_matrix()
    np.testing.assert_allclose(changed, want, rtol=0, atol=1e-13)
    # a static edge replaced, then made dynamic, then static again
    for new in (SE3.random(rng=rng), None, SE3.random(rng=rng)):
        if new is None:
            g.replace(samples(rng, 3).with_frames("F4", "F5"), stamps=[0.0, 5.0, 10.0])
        else:
            g.replace(new.with_frames("F4", "F5"))
        want = (g.get("F0", "F4", at=t).as_matrix() @ g.get("F4", "F5", at=t).as_matrix()
                @ g.get("F5", "F6", at=t).as_matrix())  # fmt: skip
        np.testing.assert_allclose(g.get("F0", "F6", at=t).as_matrix(), want, rtol=0, atol=1e-13)
    # a dynamic edge replaced by other samples
    g.replace(X01.with_frames("F0", "F1"), stamps=stamps + 0.5)
    with pytest.raises(ExtrapolationError, match="X_F0_F1"):
        g.get("F0", "F6", at=0.25)
    # removed and re-added elsewhere: the path changes
    g.remove("F5", "F6")
    g.add(SE3.from_translation([0.0, 0.0, 1.0], frames=("F0", "F6")))
    np.testing.assert_array_equal(g.get("F0", "F6", at=t).as_matrix()[:3, 3], [0.0, 0.0, 1.0])


def test_a_static_batch_edge_takes_the_numpy_path(chain, rng):
    g, _ = chain
    g.replace(SE3.random(4, rng=rng).with_frames("F4", "F5"))
    one = g.get("F0", "F6", at=2.0)
    assert one.shape == (4,)
    want = (
        g.get("F0", "F4", at=2.0).as_matrix()
        @ g["F4", "F5"].as_matrix()
        @ g.get("F5", "F6", at=2.0).as_matrix()
    )
    np.testing.assert_allclose(one.as_matrix(), want, rtol=0, atol=1e-13)
