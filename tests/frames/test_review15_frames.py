"""Review 15 (named frames, the frame graph and timestamps): defects found and fixed.

- Far extrapolation (``extrapolate=`` large or ``math.inf``): one time crashed with a bare
  ``ValueError: math domain error`` where ``|u φ| > 1e154`` while the batch answered; an
  infinite time raised numpy's RuntimeWarning in a batch and was half NaN as one time; a NaN
  static edge at one time had the last row ``0 0 0 1`` (NaN whole everywhere else).
- Stamps whose interval overflows ([-1e308, 1e308]) were accepted (a warning, a held pose).
- Names that print alike (NFC / NFD 'café') or differ in case only: baffling or no hints.
- ``copy.copy(graph)`` shared every table with the original.
- numpy ``datetime64`` / ``timedelta64`` stamps, times and margins were refused.
- Refusal wording: samples for a static edge, time travel whose times do not broadcast.
- A dynamic edge claimed fresh samples in the drift bookkeeping, whatever they carried.
- The newest stamp again (tf2's repeated data) rebuilt the whole edge (10 ms at 5000 stamps);
  samples older than a full buffer rebuilt every cache and changed nothing.
- Checked and right: lookups against scipy's Slerp, spatialmath and posekit.trajectory.
"""

from __future__ import annotations

import itertools
import math
import pickle
import warnings

import numpy as np
import pytest

from posekit import SE3, SO3, FrameError, FrameGraph, InputError, Points, Vectors
from posekit.errors import ExtrapolationError


def _rotating(stamps=(0.0, 1.0, 2.0)):
    g = FrameGraph()
    X = SE3(
        SO3.from_rotvec([[0.0, 0.0, 0.0], [0.3, 0.0, 0.5], [0.3, 0.2, 1.0]]),
        [[0.0, 0.0, 0.0], [1.0, 0.5, 0.0], [2.0, 1.5, -1.0]],
        frames=("odom", "base"),
    )
    g.add(X, stamps=list(stamps))
    g.add(SE3.from_translation([0.0, 0.0, 1.0], frames=("base", "camera")))
    return g, X


def _orthonormal_error(M):
    R = M[..., :3, :3]
    return np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max()


@pytest.mark.parametrize("t", [1e200, 1e300, -1e300])
@pytest.mark.parametrize("pair", [("odom", "base"), ("base", "odom"), ("odom", "camera")])
def test_far_extrapolation_by_slerp_answers_as_one_time_and_in_a_batch(t, pair):
    g, X = _rotating()
    one = g.get(*pair, t, extrapolate=math.inf).as_matrix()
    batch = g.get(*pair, [t, 0.5], extrapolate=math.inf).as_matrix()[0]
    assert np.isfinite(one).all() and np.isfinite(batch).all()
    # the rotation is some rotation (its angle, ~1e300 rad, has no digits left)
    assert _orthonormal_error(one) < 1e-12 and _orthonormal_error(batch) < 1e-12
    if pair == ("odom", "base"):  # the translation continues the end interval linearly
        p = X.translation
        k, h = (1, 1.0) if t > 0 else (0, 1.0)
        u = (t - (1.0 if t > 0 else 0.0)) / h
        want = p[k] + u * (p[k + 1] - p[k])
        np.testing.assert_allclose(one[:3, 3], want, rtol=1e-15)
        np.testing.assert_allclose(batch[:3, 3], want, rtol=1e-15)


@pytest.mark.parametrize("method", ["slerp", "screw"])
@pytest.mark.parametrize("pair", [("odom", "base"), ("base", "odom"), ("odom", "camera")])
@pytest.mark.parametrize("t", [math.inf, -math.inf])
def test_an_infinite_time_with_an_infinite_margin_is_a_nan_pose_whole(method, pair, t):
    g, _ = _rotating()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's RuntimeWarning was raised in the batch
        one = g.get(*pair, t, extrapolate=math.inf, method=method).as_matrix()
        batch = g.get(*pair, [t, 0.5], extrapolate=math.inf, method=method).as_matrix()
    assert np.isnan(one).all() and np.isnan(batch[0]).all()
    assert np.isfinite(batch[1]).all()  # the other time is untouched
    # a finite time far out with a finite margin still answers finitely (1e6 s at 1 s steps)
    assert np.isfinite(g.get(*pair, 1e6, extrapolate=1e7, method=method).as_matrix()).all()


@pytest.mark.parametrize("t", [1e20, 1e200, 1e300, -1e300])
def test_far_extrapolation_by_screw_is_the_same_pose_or_nan_whole_on_both_paths(t):
    g, _ = _rotating()
    one = g.get("odom", "camera", t, extrapolate=math.inf, method="screw").as_matrix()
    batch = g.get("odom", "camera", [t], extrapolate=math.inf, method="screw").as_matrix()[0]
    for M in (one, batch):
        assert np.isfinite(M).all() or np.isnan(M).all()
    assert np.isfinite(one).all() == np.isfinite(batch).all()


def test_one_sample_is_held_at_any_time_within_the_margin():
    g = FrameGraph()
    X = SE3(SO3.rz(0.4), [1.0, 2.0, 3.0], frames=("a", "b"))
    g.add(X, stamps=5.0)
    for t in (5.0, -1e300, 1e300):
        assert np.array_equal(g.get("a", "b", t, extrapolate=math.inf).as_matrix(), X.as_matrix())
        batch = g.get("a", "b", [t], extrapolate=math.inf).as_matrix()[0]
        assert np.array_equal(batch, X.as_matrix())


@pytest.mark.parametrize("at", [None, 0.0, 0, np.float64(0.0), np.array(0.0), [0.0]])
def test_a_nan_static_edge_is_a_nan_pose_whole_as_one_time_and_in_a_batch(at):
    # groups' NaN pose is NaN in all 16 entries; the one-time path gave a last row 0 0 0 1
    g = FrameGraph()
    g.add(SE3(SO3.rz(math.nan), [0.0, 0.0, 0.0]), "a", "b")
    g.add(SE3.from_translation([1.0, 0.0, 0.0]), "b", "c")
    for pair in (("a", "c"), ("c", "a"), ("a", "b")):
        M = g.get(*pair, at).as_matrix()
        assert M.shape == ((1, 4, 4) if isinstance(at, list) else (4, 4))
        assert np.isnan(M).all()


def _named(*names):
    g = FrameGraph()
    for name in names:
        g.add(SE3.from_translation([1.0, 0.0, 0.0], frames=("world", name)))
    return g


@pytest.mark.parametrize(
    ("stored", "asked", "why"),
    [
        ("caf\u00e9", "cafe\u0301", r"Unicode normalisation \('cafe\\u0301' and 'caf\\xe9'\)"),
        ("x", "X", "letter case"),
        ("base_link", "BASE_LINK", "letter case"),
        ("base", " base", "spaces around"),
        ("\u00c5ngstr\u00f6m", "a\u030angstro\u0308m", "letter case, Unicode normalisation"),
    ],
)
def test_an_unknown_frame_that_differs_only_in_case_spaces_or_unicode_form_says_so(
    stored, asked, why
):
    # 'café' (NFC) asked as 'café' (NFD: e + combining accent) was "unknown frame 'café'; did
    # you mean 'café'?", two names that print the same; 'X' for 'x' had no hint at all
    g = _named(stored, "camera")
    for call in (lambda: g.get("world", asked), lambda: g.path(asked, "camera")):
        with pytest.raises(FrameError, match=f"did you mean {stored!r}.*{why}") as err:
            call()
        assert str(err.value).startswith(f"unknown frame {asked!r}")


def test_an_unknown_frame_still_gets_close_matches_and_the_known_frames():
    g = _named("gripper", "camera")
    with pytest.raises(FrameError, match=r"unknown frame 'griper'; did you mean 'gripper'\?"):
        g.get("world", "griper")
    with pytest.raises(
        FrameError, match=r"unknown frame 'tool' \(frames: camera, gripper, world\)"
    ):
        g.get("world", "tool")


_NFC, _NFD = "caf\u00e9", "cafe\u0301"  # print the same, compare different


@pytest.mark.parametrize(
    "call",
    [
        lambda: (
            SE3.from_translation([1.0, 0, 0], frames=("w", _NFC))
            @ SE3.from_translation([1.0, 0, 0], frames=(_NFD, "x"))
        ),
        lambda: SE3.from_translation([1.0, 0, 0], frames=("w", _NFC)).apply(
            Points([0.0, 0, 0], frame=_NFD)
        ),
        lambda: Points([0.0, 0, 0], frame=_NFC) - Points([0.0, 0, 0], frame=_NFD),
        lambda: Vectors([0.0, 0, 0], frame=_NFC) + Vectors([0.0, 0, 0], frame=_NFD),
        lambda: SE3.from_translation([1.0, 0, 0], frames=(_NFC, "a")).interpolate(
            SE3.from_translation([1.0, 0, 0], frames=(_NFD, "a")), 0.5
        ),
    ],
)
def test_frames_that_print_alike_are_told_apart_in_every_operator(call):
    # "the inner frames 'café' and 'café' must be the same": the message now shows both
    with pytest.raises(
        FrameError, match=r"('cafe\\u0301' and 'caf\\xe9'|'caf\\xe9' and 'cafe\\u0301') print alike"
    ):
        call()


@pytest.mark.parametrize("stamps", [[-1e308, 1e308], [0.0, 1.7e308], [-9e307, 9e307]])
def test_stamps_from_2_to_the_1023_on_are_refused_so_every_interval_is_finite(stamps):
    # the interval length was inf: the batch raised numpy's overflow RuntimeWarning and one time
    # held the first pose everywhere (u = (t - t0)/inf = 0)
    g = FrameGraph()
    X = SE3.from_translation([[0.0, 0, 0], [1.0, 0, 0]], frames=("a", "b"))
    with pytest.raises(InputError, match=r"finite stamps.*2\*\*1023"):
        g.add(X, stamps=stamps)
    assert "a" not in g


def test_stamps_just_inside_the_range_interpolate():
    g = FrameGraph()
    t = np.nextafter(2.0**1023, 0.0)
    g.add(SE3.from_translation([[0.0, 0, 0], [2.0, 0, 0]], frames=("a", "b")), stamps=[-t, t])
    assert g.get("a", "b", 0.0).translation.tolist() == [1.0, 0.0, 0.0]
    assert g.get("a", "b", [0.0]).translation.tolist() == [[1.0, 0.0, 0.0]]


@pytest.mark.parametrize("how", ["copy", "deepcopy", "pickle"])
def test_a_copied_graph_is_independent_of_the_original(how):
    # copy.copy shared every table: an edge added to the copy appeared in the original
    import copy
    import pickle

    g, X = _rotating()
    before = {p: g.get(*p, 0.5).as_matrix() for p in (("odom", "base"), ("odom", "camera"))}
    h = {
        "copy": copy.copy,
        "deepcopy": copy.deepcopy,
        "pickle": lambda g: pickle.loads(pickle.dumps(g)),
    }[how](g)
    h.add(SE3.from_translation([0.0, 1.0, 0.0], frames=("camera", "lens")))
    h.add(X[2], stamps=3.0)  # one more sample, streamed
    h.add(X[0], stamps=0.25)  # one more sample, merged
    h.replace(SE3.from_translation([5.0, 0.0, 0.0], frames=("base", "camera")))
    assert g.frames == ["odom", "base", "camera"] and h.frames[-1] == "lens"
    assert g.stamps("odom", "base").tolist() == [0.0, 1.0, 2.0]
    assert h.stamps("odom", "base").tolist() == [0.0, 0.25, 1.0, 2.0, 3.0]
    for p, M in before.items():
        assert np.array_equal(g.get(*p, 0.5).as_matrix(), M)
    g.remove("base", "camera")  # and the other way round
    assert h.path("odom", "lens") == ["odom", "base", "camera", "lens"]
    assert np.allclose(h.get("base", "camera").translation, [5.0, 0.0, 0.0])


def _epoch_graph():
    g = FrameGraph()
    X = SE3(SO3.rz([0.0, 0.4]), [[0.0, 0, 0], [2.0, 0, 0]], frames=("odom", "base"))
    stamps = np.array(["2026-12-18T12:00:00.000", "2026-12-18T12:00:00.100"], dtype="M8[ns]")
    g.add(X, stamps=stamps)
    return g, X, stamps


def test_numpy_datetime64_stamps_and_times_are_seconds_since_the_unix_epoch():
    # a pandas/numpy user's datetime64 stamps were refused ("expected stamps as real numbers")
    g, X, stamps = _epoch_graph()
    t0 = (stamps[0] - np.datetime64("1970-01-01T00:00:00")) / np.timedelta64(1, "s")
    assert g.stamps("odom", "base").tolist() == [t0, t0 + 0.1]
    assert t0 == 1797595200.0
    for at in (stamps[1], stamps[1].astype("M8[ms]"), np.datetime64("2026-12-18T12:00:00.1")):
        assert np.array_equal(g.get("odom", "base", at).as_matrix(), X.as_matrix()[1])
    mid = g.get("odom", "base", np.datetime64("2026-12-18T12:00:00.050", "ns"))
    np.testing.assert_allclose(mid.translation, [1.0, 0.0, 0.0], atol=1e-6)  # t at 2.4e-7 s
    np.testing.assert_allclose(mid.rotation.as_matrix(), SO3.rz(0.2).as_matrix(), atol=1e-6)
    batch = g.get("odom", "base", stamps)  # an array of them, and float seconds the same
    assert np.array_equal(batch.as_matrix(), X.as_matrix())
    assert np.array_equal(g.get("odom", "base", [t0, t0 + 0.1]).as_matrix(), X.as_matrix())
    nat = g.get("odom", "base", np.array(["NaT", stamps[0]], dtype="M8[ns]")).as_matrix()
    assert np.isnan(nat[0]).all() and np.array_equal(nat[1], X.as_matrix()[0])
    with pytest.raises(ExtrapolationError):
        g.get("odom", "base", np.datetime64("2026-12-18T12:00:01"))


def test_timedelta64_stamps_are_seconds_and_months_are_refused():
    g = FrameGraph()
    X = SE3.from_translation([[0.0, 0, 0], [1.0, 0, 0]], frames=("a", "b"))
    g.add(X, stamps=np.array([0, 500], dtype="m8[ms]"))
    assert g.stamps("a", "b").tolist() == [0.0, 0.5]
    assert g.get("a", "b", np.timedelta64(250, "ms")).translation.tolist() == [0.5, 0.0, 0.0]
    with pytest.raises(InputError, match="no fixed length in seconds"):
        g.get("a", "b", np.timedelta64(1, "M"))
    with pytest.raises(TypeError, match="booleans"):  # the bool refusal stays
        g.get("a", "b", np.array([True]))


# --- checked and found right: lookups against scipy's Slerp, spatialmath and posekit's own
# trajectory Slerp, on seeded random trees (every direction, static and dynamic edges, epoch
# times), one time and batched


def _reference_edge(ts, R, p, t):
    from scipy.spatial.transform import Slerp

    M = np.eye(4)
    if len(ts) == 1:
        M[:3, :3], M[:3, 3] = R[0].as_matrix(), p[0]
    else:
        M[:3, :3] = Slerp(ts, R)(t).as_matrix()
        M[:3, 3] = [np.interp(t, ts, p[:, j]) for j in range(3)]
    return M


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("t0", [0.0, 1.7e9])
def test_lookups_on_random_trees_equal_scipy_slerp_and_linear_translation(seed, t0):
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(seed)
    g, edges = FrameGraph(), {}
    for k in range(1, 7):
        a, b = f"f{int(rng.integers(0, k))}", f"f{k}"
        if rng.random() < 0.5:
            a, b = b, a
        K = int(rng.integers(1, 5)) if rng.random() < 0.6 else 0
        ts = t0 + np.sort(rng.choice(np.arange(0.0, 4.0, 0.25), max(K, 1), replace=False))
        R = Rotation.random(max(K, 1), random_state=int(rng.integers(2**31)))
        p = rng.normal(size=(max(K, 1), 3))
        X = SE3(SO3.from_matrix(R.as_matrix()), p, frames=(a, b))
        g.add(X, stamps=ts) if K else g.add(X[0])
        edges[frozenset((a, b))] = (a, ts if K else ts[:1], R, p)
    for a, c in [("f0", "f6"), ("f6", "f0"), ("f3", "f5"), ("f1", "f1"), ("f2", "f4")]:
        path = g.path(a, c)
        steps = [edges[frozenset(uv)] for uv in itertools.pairwise(path)]
        lo = max((s[1][0] for s in steps), default=t0)
        hi = min((s[1][-1] for s in steps), default=t0)
        if lo > hi:
            continue
        times = np.linspace(lo, hi, 4)
        got = g.get(a, c, times).as_matrix()
        assert np.array_equal(g.get(a, c, times, extrapolate=4.0).as_matrix(), got)
        for j, t in enumerate(times):
            want = np.eye(4)
            for (u, _), (ref, ts, R, p) in zip(itertools.pairwise(path), steps, strict=True):
                M = _reference_edge(ts, R, p, t)
                want = want @ (M if ref == u else np.linalg.inv(M))
            np.testing.assert_allclose(got[j], want, atol=1e-12)
            np.testing.assert_allclose(
                g.get(a, c, float(t), extrapolate=4.0).as_matrix(), want, atol=1e-12
            )


def test_an_edge_equals_spatialmath_interp_and_the_trajectory_slerp():
    sm = pytest.importorskip("spatialmath")
    from posekit.trajectory import Slerp

    X = SE3.random(6, rng=3).with_frames("w", "b")
    ts = np.cumsum(np.random.default_rng(4).uniform(0.1, 1.0, 6))
    g = FrameGraph()
    g.add(X, stamps=ts)
    tq = np.linspace(ts[0], ts[-1], 41)
    got = g.get("w", "b", tq)
    np.testing.assert_allclose(
        got.rotation.as_matrix(), Slerp(ts, X.rotation)(tq).as_matrix(), atol=1e-14
    )
    k = np.clip(np.searchsorted(ts, tq, side="right") - 1, 0, len(ts) - 2)
    for j, t in enumerate(tq):
        s = (t - ts[k[j]]) / (ts[k[j] + 1] - ts[k[j]])
        A, B = (sm.SE3(X.as_matrix()[i], check=False) for i in (k[j], k[j] + 1))
        np.testing.assert_allclose(got.as_matrix()[j], A.interp(B, s).A, atol=1e-14)


def test_adding_samples_to_a_static_edge_says_how_to_make_it_dynamic():
    # "X_base_camera is in the graph already: use replace() to move it", also where the caller
    # gave stamps (samples for a static edge) or gave none for a dynamic one (a static pose)
    g, X = _rotating()
    cam = SE3.from_translation([[0.0, 0, 1.0], [0.0, 0, 2.0]], frames=("base", "camera"))
    with pytest.raises(
        FrameError, match=r"X_base_camera is in the graph already, static: replace\(X, stamps=t\)"
    ):
        g.add(cam, stamps=[0.0, 1.0])
    with pytest.raises(
        FrameError, match=r"X_odom_base is in the graph already, dynamic: add\(X, stamps=t\)"
    ):
        g.add(X[0])
    with pytest.raises(FrameError, match=r"X_base_camera is in the graph already: use replace\(\)"):
        g.add(cam[0])


def _drifted(n, frames, seed):
    """Samples that are products of 15 poses: a drift bound of 176 EPS (groups' bookkeeping)."""
    Y = SE3.random(n, rng=seed)
    for k in range(14):
        Y = Y @ SE3.random(n, rng=seed + k + 1)
    return Y.with_frames(*frames)


@pytest.mark.parametrize("at", [0.0, 0.5, [0.0, 0.5]])
def test_a_dynamic_edge_carries_its_samples_drift_bound(at):
    # a lookup through a dynamic edge claimed a fresh sample (8 EPS) plus one interpolation,
    # whatever its samples carried: three edges of 176-EPS samples claimed 44 < DRIFT_LIMIT and
    # were never re-orthonormalised, so the documented |RᵀR − I| bound was not an upper one
    from posekit.groups._base import DRIFT_LIMIT, FRESH_DRIFT, PRODUCT_DRIFT

    g = FrameGraph()
    for i, frames in enumerate([("a", "b"), ("c", "b"), ("c", "d")]):
        X = _drifted(2, frames, 10 * i)
        assert X._drift == 176
        g.add(X, stamps=[0.0, 1.0])
    one = g.get("a", "b", at)
    assert one._drift == 176 + PRODUCT_DRIFT  # the sample's, plus one interpolation
    assert g.get("b", "c", at)._drift == 176 + PRODUCT_DRIFT  # inverse: the same bound
    assert 3 * (176 + PRODUCT_DRIFT) > DRIFT_LIMIT
    Y = g.get("a", "d", at)  # past the limit: re-orthonormalised, a fresh bound
    assert Y._drift == FRESH_DRIFT and _orthonormal_error(Y.as_matrix()) < 1e-14
    g.add(_drifted(1, ("a", "b"), 50)[0].with_frames("a", "b"), stamps=2.0)  # kept: the largest
    assert g.get("a", "b", 2.0)._drift == 176 + PRODUCT_DRIFT
    g.replace(SE3.random(2, rng=1).with_frames("a", "b"), stamps=[0.0, 1.0])  # fresh samples
    assert g.get("a", "b", 0.5)._drift == FRESH_DRIFT + PRODUCT_DRIFT


def test_time_travel_with_times_that_do_not_broadcast_names_at_and_source_at():
    # "cannot compose: batch shapes (3,) and (2,) do not broadcast": no word of the times
    g, _ = _rotating()
    with pytest.raises(InputError, match=r"at= \(3,\).*source_at= \(2,\)"):
        g.get("camera", "camera", [0.5, 1.0, 1.5], source_at=[0.5, 1.0], fixed="odom")
    ok = g.get("camera", "camera", [[0.5], [1.0]], source_at=[0.5, 1.0, 1.5], fixed="odom")
    assert ok.shape == (2, 3)


def test_extrapolate_takes_a_timedelta64_as_the_times_take_datetime64():
    g, _, stamps = _epoch_graph()
    late = stamps[1] + np.timedelta64(50, "ms")
    with pytest.raises(ExtrapolationError):
        g.get("odom", "base", late)
    near = g.get("odom", "base", late, extrapolate=np.timedelta64(60, "ms"))
    same = g.get("odom", "base", late, extrapolate=0.06)
    assert np.array_equal(near.as_matrix(), same.as_matrix())
    with pytest.raises(InputError, match="extrapolate"):
        g.get("odom", "base", late, extrapolate=np.timedelta64("NaT"))


@pytest.mark.parametrize("buffer", [None, 4])
def test_the_newest_stamp_again_is_replaced_in_place_and_lookups_follow(buffer, monkeypatch):
    # a repeated newest stamp (tf2's TF_REPEATED_DATA, a driver republishing its last pose)
    # went through the full merge: every interval's logarithm again, 11 ms a sample at 5000
    # stamps (0.07 ms for a new stamp); now O(1), with the same answers as a fresh edge
    from posekit._stamped import StampedEdge

    rng = np.random.default_rng(8)
    g = FrameGraph(buffer=buffer)
    poses = {}
    for k in range(12):
        for again in range(2 if k % 3 else 1):
            X = SE3(SO3.from_rotvec(rng.normal(size=3)), rng.normal(size=3), frames=("a", "b"))
            if k and again:  # the same stamp once more, in either direction
                monkeypatch.setattr(StampedEdge, "_merge", None)  # (it must not be needed)
                g.add(X.inv() if k % 2 else X, stamps=float(k))
                monkeypatch.undo()
            else:
                g.add(X, stamps=float(k))
            poses[float(k)] = X
            ts = sorted(poses)[-buffer:] if buffer else sorted(poses)
            fresh = FrameGraph()
            fresh.add(SE3.stack([poses[t] for t in ts]), stamps=ts)
            q = np.array(ts + [t + 0.5 for t in ts[:-1]])
            for method in ("slerp", "screw"):
                want = fresh.get("a", "b", q, method=method).as_matrix()
                np.testing.assert_allclose(
                    g.get("a", "b", q, method=method).as_matrix(), want, atol=1e-14
                )
                for j in (-1, len(ts) - 2, len(q) - 1):
                    one = g.get("a", "b", float(q[j]), method=method).as_matrix()
                    np.testing.assert_allclose(one, want[j], atol=1e-14)


def test_samples_older_than_a_full_buffer_change_nothing_and_rebuild_nothing():
    # they were merged, dropped again by the buffer, and every cached table rebuilt
    g = FrameGraph(buffer=3)
    X = SE3(SO3.rz([0.0, 0.2, 0.4, 0.6]), np.zeros((4, 3)), frames=("a", "b"))
    g.add(X, stamps=[1.0, 2.0, 3.0, 4.0])
    before = g.get("a", "b", [2.5, 3.5]).as_matrix()
    g.get("a", "b", 2.5)
    edge = g._dynamic[frozenset(("a", "b"))]
    cached = (edge._base, dict(edge._tab), dict(edge._one))
    g.add(X[:2], stamps=[0.0, 1.5])
    g.add(X[0], stamps=1.0)  # the stamp dropped before, older than the buffer too
    assert edge._base == cached[0]  # no fresh ids: nothing merged
    assert all(edge._tab[m] is cached[1][m] for m in cached[1])  # the tables kept
    assert all(edge._one[m] is cached[2][m] for m in cached[2])  # the lists kept
    assert g.stamps("a", "b").tolist() == [2.0, 3.0, 4.0]
    assert np.array_equal(g.get("a", "b", [2.5, 3.5]).as_matrix(), before)
    g.add(X[0], stamps=2.5)  # within the buffer's range: merged (the oldest, 2.0, leaves)
    assert g.stamps("a", "b").tolist() == [2.5, 3.0, 4.0]


def test_an_edge_of_one_stamp_says_so_when_a_lookup_leaves_it():
    """ExtrapolationError said "X_wr has 1 stamps in [2, 2]; ... 1 s after them"."""
    g = FrameGraph()
    g.add(SE3.rz(0.1, frames=("w", "r")), stamps=2.0)
    with pytest.raises(ExtrapolationError) as err:
        g.get("w", "r", at=3.0)
    text = str(err.value)
    assert "X_wr has one stamp at 2; t = 3 is 1 s after it" in text, text
    assert pickle.loads(pickle.dumps(err.value)).args == err.value.args
