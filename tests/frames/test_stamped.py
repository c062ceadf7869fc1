"""Stamped (dynamic) edges: interpolated lookups, time travel, extrapolation, buffer, printing."""

import itertools

import numpy as np
import pytest
from pytransform3d.transform_manager import NumpyTimeseriesTransform, TemporalTransformManager

from posekit.errors import ExtrapolationError, FrameError, InputError
from posekit.frames import FrameGraph
from posekit.groups import SE3, SO3
from posekit.ops import se3, se3_lie, so3


def samples(rng, K, step=0.3):
    rv = np.cumsum(rng.normal(0.0, step, (K, 3)), axis=0)
    p = np.cumsum(rng.normal(0.0, step, (K, 3)), axis=0)
    return SE3(SO3.from_rotvec(rv), p)


def by_hand(t, stamps, X, method):
    """The interpolation written out: X_k exp(u ξ) (screw) or (R_k exp(u φ), lerp p)."""
    k = np.searchsorted(stamps, t, side="right") - 1
    k = min(k, len(stamps) - 2)
    u = (t - stamps[k]) / (stamps[k + 1] - stamps[k])
    A, B = X[k], X[k + 1]
    if method == "screw":
        return A @ se3_lie.exp(u * se3_lie.log(np.linalg.inv(A) @ B))
    out = np.eye(4)
    out[:3, :3] = A[:3, :3] @ so3.exp(u * so3.log(A[:3, :3].T @ B[:3, :3]))
    out[:3, 3] = (1 - u) * A[:3, 3] + u * B[:3, 3]
    return out


@pytest.fixture
def scene(rng):
    """world -> base (static), base -> arm (dynamic), arm -> cam (dynamic), world -> odom (dyn)."""
    g = FrameGraph()
    g.add(SE3.from_translation([1.0, 2.0, 0.0], frames=("world", "base")))
    t_arm, t_cam = np.linspace(0.0, 10.0, 21), np.linspace(-1.0, 12.0, 40)
    arm, cam = samples(rng, 21), samples(rng, 40)
    g.add(arm, "base", "arm", stamps=t_arm)
    g.add(cam, "arm", "cam", stamps=t_cam)
    return g, (t_arm, arm.as_matrix()), (t_cam, cam.as_matrix())


@pytest.mark.parametrize("method", ["slerp", "screw"])
def test_lookup_is_the_interpolated_composition(scene, rng, method):
    g, (ta, Xa), (tc, Xc) = scene
    X_wb = g.get("world", "base").as_matrix()
    for t in rng.uniform(0.0, 10.0, 20):
        want = X_wb @ by_hand(t, ta, Xa, method) @ by_hand(t, tc, Xc, method)
        got = g.get("world", "cam", at=t, method=method)
        assert got.frames == ("world", "cam")
        np.testing.assert_allclose(got.as_matrix(), want, rtol=0, atol=1e-12)
        back = g.get("cam", "world", at=t, method=method).as_matrix()
        np.testing.assert_allclose(back, np.linalg.inv(want), rtol=0, atol=1e-12)
    ts = rng.uniform(0.0, 10.0, (4, 5))
    batch = g.get("world", "cam", at=ts, method=method).as_matrix()
    assert batch.shape == (4, 5, 4, 4)
    for idx in np.ndindex(4, 5):
        one = g.get("world", "cam", at=ts[idx], method=method).as_matrix()
        np.testing.assert_allclose(batch[idx], one, rtol=0, atol=1e-13)


def test_exact_stamps_return_the_stored_pose_exactly(scene):
    g, (ta, Xa), _ = scene
    for k in (0, 7, 20):
        np.testing.assert_array_equal(g.get("base", "arm", at=ta[k]).as_matrix(), Xa[k])
    np.testing.assert_array_equal(g.get("base", "arm", at=ta).as_matrix(), Xa)
    np.testing.assert_array_equal(g.get("base", "arm", at=ta, method="screw").as_matrix(), Xa)


def test_matches_pytransform3d_temporal_transform_manager(rng):
    tm, g = TemporalTransformManager(), FrameGraph()
    stamps = np.linspace(0.0, 5.0, 51)
    names = ["a", "b", "c", "d"]
    for u, v in itertools.pairwise(names):
        X = samples(rng, 51)
        g.add(X, u, v, stamps=stamps)
        m = X.as_matrix()
        pqs = np.hstack([m[:, :3, 3], SO3.from_matrix(m[:, :3, :3]).as_quat()])
        tm.add_transform(v, u, NumpyTimeseriesTransform(stamps, pqs))  # p_u = A2B p_v
    for t in rng.uniform(0.0, 5.0, 25):
        want = tm.get_transform_at_time("d", "a", t)
        got = g.get("a", "d", at=t, method="screw").as_matrix()
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def test_pieces_out_of_order_equal_one_batch(rng):
    stamps = np.linspace(0.0, 3.0, 31)
    X = samples(rng, 31)
    whole, pieces = FrameGraph(), FrameGraph()
    whole.add(X.with_frames("odom", "robot"), stamps=stamps)
    order = rng.permutation(31)
    for part in np.array_split(order, 5):
        pieces.add(X[part].with_frames("odom", "robot"), stamps=stamps[part])
    np.testing.assert_array_equal(pieces.stamps("odom", "robot"), stamps)
    tq = rng.uniform(0.0, 3.0, 50)
    np.testing.assert_array_equal(
        pieces.get("odom", "robot", at=tq).as_matrix(),
        whole.get("odom", "robot", at=tq).as_matrix(),
    )
    # the opposite direction appends inverted samples; a repeated stamp takes the new pose
    pieces.add(SE3.identity(frames=("robot", "odom")), stamps=1.5)
    np.testing.assert_array_equal(pieces.get("odom", "robot", at=1.5).as_matrix(), np.eye(4))
    assert len(pieces.stamps("odom", "robot")) == 31


def test_time_travel_through_a_fixed_frame(scene, rng):
    g, _, _ = scene
    g.add(samples(rng, 11).with_frames("world", "odom"), stamps=np.linspace(0.0, 10.0, 11))
    t, s = 7.25, 2.5
    got = g.get("cam", "cam", at=t, source_at=s, fixed="world")
    want = g.get("cam", "world", at=t) @ g.get("world", "cam", at=s)
    np.testing.assert_allclose(got.as_matrix(), want.as_matrix(), rtol=0, atol=1e-15)
    assert got.frames == ("cam", "cam")
    # a point seen by the camera at s, expressed in the camera at t, via the static world
    p_s = np.array([0.1, 0.2, 3.0])
    p_world = g.get("world", "cam", at=s).apply(p_s)
    np.testing.assert_allclose(got.apply(p_s), g.get("cam", "world", at=t).apply(p_world))
    with pytest.raises(InputError, match="together"):
        g.get("cam", "arm", at=1.0, fixed="world")


def test_extrapolation_is_an_error_naming_edge_and_range(scene):
    g, _, _ = scene
    with pytest.raises(ExtrapolationError) as err:
        g.get("world", "cam", at=10.5)
    e = err.value
    assert isinstance(e, FrameError)
    assert (e.edge, e.first, e.last, e.count, e.time) == (("base", "arm"), 0.0, 10.0, 21, 10.5)
    assert "X_base_arm has 21 stamps in [0, 10]" in str(e) and "after" in str(e)
    with pytest.raises(ExtrapolationError, match="before"):
        g.get("world", "cam", at=np.array([1.0, -0.5]))
    # with a margin: the last interval continued (the same screw/geodesic), refused beyond it
    near = g.get("base", "arm", at=10.2, extrapolate=0.5, method="screw").as_matrix()
    ta = g.stamps("base", "arm")
    X9, X10 = (
        g.get("base", "arm", at=ta[-2]).as_matrix(),
        g.get("base", "arm", at=ta[-1]).as_matrix(),
    )
    xi = se3_lie.log(se3.inverse(X9) @ X10)
    np.testing.assert_allclose(near, X9 @ se3_lie.exp(1.4 * xi), atol=1e-12)
    with pytest.raises(ExtrapolationError, match=r"extrapolate=0.1 s"):
        g.get("base", "arm", at=10.2, extrapolate=0.1)


def test_nan_times_give_nan_and_bad_calls_are_refused(scene):
    g, _, _ = scene
    out = g.get("world", "cam", at=np.array([1.0, np.nan])).as_matrix()
    assert np.isfinite(out[0]).all() and np.isnan(out[1]).all()
    assert np.isnan(g.get("world", "cam", at=np.nan).as_matrix()).all()
    with pytest.raises(FrameError, match=r"dynamic .* give at="):
        g.get("world", "cam")
    np.testing.assert_array_equal(
        g.get("world", "base", at=3.0).as_matrix(), g["world", "base"].as_matrix()
    )
    assert g.get("world", "base", at=np.zeros(3)).shape == (3,)
    with pytest.raises(InputError, match="method="):
        g.get("world", "cam", at=1.0, method="linear")
    with pytest.raises(InputError, match="one stamp per pose"):
        g.add(samples(np.random.default_rng(1), 3).with_frames("arm", "cam"), stamps=[1.0, 2.0])
    with pytest.raises(InputError, match="finite stamps"):
        g.add(SE3.identity(frames=("arm", "cam")), stamps=np.nan)
    with pytest.raises(FrameError, match="static, not dynamic"):
        g.stamps("world", "base")
    with pytest.raises(InputError, match="buffer"):
        FrameGraph(buffer=0)


def test_buffer_keeps_the_newest_stamps(rng):
    g = FrameGraph(buffer=10)
    X = samples(rng, 25).with_frames("map", "robot")
    for start in range(0, 25, 5):
        g.add(X[start : start + 5], stamps=np.arange(start, start + 5) * 0.1)
    np.testing.assert_allclose(g.stamps("map", "robot"), np.arange(15, 25) * 0.1)
    np.testing.assert_array_equal(g.get("map", "robot", at=24 * 0.1).as_matrix(), X.as_matrix()[24])
    with pytest.raises(ExtrapolationError):
        g.get("map", "robot", at=0.5)


def test_print_shows_static_and_dynamic_edges(scene):
    g, _, _ = scene
    text = str(g)
    assert "base  [static]" in text
    assert "arm  [dynamic: 21 stamps, 0 .. 10]" in text
    assert "cam  [dynamic: 40 stamps, -1 .. 12]" in text
    assert g.dynamic_edges == [("base", "arm"), ("arm", "cam")]


def test_replace_and_remove_switch_between_static_and_dynamic(scene, rng):
    g, _, _ = scene
    g.replace(SE3.identity(frames=("base", "arm")))
    assert g.dynamic_edges == [("arm", "cam")]
    np.testing.assert_array_equal(g.get("base", "arm").as_matrix(), np.eye(4))
    g.replace(samples(rng, 3).with_frames("world", "base"), stamps=[0.0, 1.0, 2.0])
    assert ("world", "base") in g.dynamic_edges
    g.remove("arm", "cam")
    assert "cam" not in g and g.dynamic_edges == [("world", "base")]
    with pytest.raises(FrameError, match="already"):
        g.add(SE3.identity(frames=("world", "base")))


def test_extrapolation_error_pickles_with_its_fields(scene):
    import pickle

    g, _, _ = scene
    with pytest.raises(ExtrapolationError) as err:
        g.get("base", "arm", at=-3.0)
    back = pickle.loads(pickle.dumps(err.value))
    assert str(back) == str(err.value) and back.edge == ("base", "arm") and back.time == -3.0
