"""Review 12 (frames): defects found by the adversarial review of session 12, one test each.

(1) A NaN time on a path without dynamic edges gave two answers: one time (``at=nan``) a NaN
pose (the single-time path's rule, "NaN time: a NaN pose", and what a dynamic path gives in
both forms), a batch (``at=[nan]``) the static pose, and a frame to itself the identity in
both forms. A NaN time is now a NaN pose on every path, one time or a batch.
(2) One pose given with several stamps (``add(X, stamps=[1, 2])``, ``X`` of batch shape ``()``)
was refused as "got poses (1,) and stamps (2,)": a shape the caller never gave. The message
names the pose's own batch shape ``()``.
(3) Frame names that are ``str`` subclasses — ``np.str_`` (names read with numpy) or a
``class Frame(str, Enum)`` member — compare as their strings but were stored as given, so
messages and printed graphs named another thing than the frame: ``X_F.WORLD_F.BASE``,
``<F.BASE: 'base'>``, ``np.str_('base')``, and a printed tree with ``world`` as the root but
``F.BASE`` below it. Labels (and Points', Twists' frames, and ``get``'s names) are now the
plain strings.
(4) A frame name that is no string and not hashable (a list, an array) was Python's bare
"unhashable type: 'list'" from ``get`` (one time), ``path``, ``stamps`` and ``remove``;
``get`` with a hashable non-string already said "expected a frame name (str), got 1". Every
lookup by name now says that.
(5) A bool where times are expected — ``add(X, stamps=True)``, ``get(..., at=True)``, a mask
``at=np.array([True, False])`` passed for the times — was taken as 1 s and 0 s: a finite pose
at a time nobody asked for (session 8 refused ``extrapolate=True`` for the same reason). It
is a TypeError naming the argument now.
"""

from __future__ import annotations

from enum import Enum

import numpy as np
import pytest

from posekit import SE3, FrameGraph, Points, Twist
from posekit.errors import FrameError, InputError


def _graph() -> FrameGraph:
    g = FrameGraph()
    g.add(SE3.from_translation([1.0, 2.0, 3.0], frames=("base", "cam")))
    g.add(SE3.from_translation([[0.0, 0, 0], [1.0, 0, 0]], frames=("odom", "base")), stamps=[0, 1])
    g.add(SE3.from_translation([[0.0, 0, 1], [0.0, 0, 2]], frames=("base", "arm")))  # a batch
    return g


@pytest.mark.parametrize(
    ("a", "c"),
    [("base", "cam"), ("cam", "base"), ("arm", "cam"), ("cam", "cam"), ("odom", "cam")],
    ids=["static", "static-inverse", "static-batch", "identity", "dynamic"],
)
def test_a_nan_time_is_a_nan_pose_on_every_path_one_time_or_a_batch(a, c):
    g = _graph()
    fine = g.get(a, c, at=0.5).as_matrix()
    for at in (np.nan, np.float64(np.nan), np.array(np.nan)):
        one = g.get(a, c, at=at)
        assert one.frames == (a, c)
        assert one.shape == fine.shape[:-2] and np.isnan(one.as_matrix()).all()
    batch = g.get(a, c, at=np.array([[0.5], [np.nan], [0.5]])).as_matrix()  # (3, 1) times
    assert batch.shape == (3,) + np.broadcast_shapes((1,), fine.shape[:-2]) + (4, 4)
    for k in (0, 2):
        assert np.array_equal(batch[k], np.broadcast_to(fine, batch[k].shape))
    assert np.isnan(batch[1]).all()


@pytest.mark.parametrize(
    ("shape", "stamps", "said"),
    [((), [1.0, 2.0], r"poses \(\) and stamps \(2,\)"),
     ((3,), [1.0, 2.0], r"poses \(3,\) and stamps \(2,\)"),
     ((2,), 1.0, r"poses \(2,\) and stamps \(\)")],
)  # fmt: skip
def test_a_pose_stamp_count_mismatch_names_the_shapes_given(shape, stamps, said):
    X = SE3.identity(shape, frames=("odom", "base"))
    for g in (FrameGraph(), _graph()):  # a new dynamic edge, and samples for one
        with pytest.raises(InputError, match=said):
            g.add(X, stamps=stamps)


class _F(str, Enum):
    WORLD = "world"
    BASE = "base"


@pytest.mark.parametrize(
    ("world", "base"),
    [(_F.WORLD, _F.BASE), (np.str_("world"), np.str_("base"))],
    ids=["enum", "np"],
)
def test_frame_names_of_str_subclasses_are_stored_and_named_as_plain_strings(world, base):
    X = SE3.from_translation([1.0, 0.0, 0.0], frames=(world, base))
    assert X.frames == ("world", "base") and all(type(f) is str for f in X.frames)
    assert repr(X).startswith("SE3[world←base]")
    assert type(X.with_frames(world, base).frames[0]) is str
    for located in (Points([1.0, 0, 0], base), Twist(np.zeros(6), base)):
        assert type(located.frame) is str and located.frame == "base"
    with pytest.raises(FrameError) as err:
        X @ SE3(frames=("cam", "x"))
    assert "X_world_base @ X_cam_x" in str(err.value) and "'base'" in str(err.value)
    g = FrameGraph()
    g.add(X)
    g.add(SE3(frames=(base, "cam")))
    assert str(g).splitlines()[:2] == ["world", "└── base"]
    assert all(type(f) is str for f in g.frames)
    for Y in (g.get(world, "cam"), g.get(world, "cam", at=1.0), g[base, world]):
        assert all(type(f) is str for f in Y.frames)
    assert g.get(world, "cam").frames == ("world", "cam")


@pytest.mark.parametrize("bad", [["world"], np.array(["world"]), 1, None])
@pytest.mark.parametrize(
    "call",
    [
        lambda g, n: g.get(n, "cam"),
        lambda g, n: g.get("cam", n, at=0.5),
        lambda g, n: g.get("cam", n, at=[0.5]),
        lambda g, n: g.path(n, "cam"),
        lambda g, n: g.stamps(n, "base"),
        lambda g, n: g.remove("base", n),
    ],
    ids=["get", "get-one-time", "get-batch", "path", "stamps", "remove"],
)
def test_a_frame_name_that_is_no_string_is_named_by_every_lookup(call, bad):
    g = _graph()
    with pytest.raises(TypeError, match=r"expected a frame name \(str\), got "):
        call(g, bad)


@pytest.mark.parametrize(
    "call",
    [
        lambda g: g.get("odom", "cam", at=True),
        lambda g: g.get("odom", "cam", at=np.True_),
        lambda g: g.get("odom", "cam", at=np.array([True, False])),
        lambda g: g.get("odom", "cam", at=[True, False]),
        lambda g: g.get("base", "cam", at=True),  # a static path: still no time
        lambda g: g.get("cam", "cam", at=0.5, source_at=True, fixed="odom"),
        lambda g: g.add(SE3(frames=("odom", "base")), stamps=True),
        lambda g: g.add(SE3.identity(2, frames=("odom", "base")), stamps=np.array([1, 0], bool)),
    ],
)
def test_a_bool_where_times_are_expected_is_refused(call):
    g = _graph()
    with pytest.raises(TypeError, match=r"as seconds \(numbers\), got (the bool|booleans)"):
        call(g)
    assert np.array_equal(g.stamps("odom", "base"), [0.0, 1.0])  # nothing was added
    assert g.get("odom", "cam", at=1).translation.tolist() == [2.0, 2.0, 3.0]  # ints are times
    assert g.get("odom", "cam", at=np.array([0, 1])).shape == (2,)
