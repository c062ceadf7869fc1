"""Review 11 (frames): messages about stamps keep the digits that tell the times apart.

Stamps are often seconds since the Unix epoch (~1.7e9 s, ROS's ``header.stamp``); the
messages printed them in 9 significant digits, so ``[1.7e+09, 1.70000001e+09]; t =
1.70000001e+09 is after them`` named no usable time. A number is now written in at most 9
digits where those read back as the number, else in every digit.
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit import SE3, FrameGraph
from posekit.errors import ExtrapolationError, FrameError, InputError

T0 = 1_700_000_000.0
STAMPS = T0 + np.array([0.25, 1.5, 9.75])


def _graph() -> FrameGraph:
    g = FrameGraph()
    X = SE3.from_translation([[0.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0]], frames=("odom", "base"))
    g.add(X, stamps=STAMPS)
    return g


@pytest.mark.parametrize("at", [T0 + 10.0, np.array([T0 + 10.0])], ids=["one", "batch"])
def test_an_extrapolation_error_names_epoch_stamps_to_the_fraction(at):
    with pytest.raises(ExtrapolationError) as e:
        _graph().get("odom", "base", at=at)
    msg = str(e.value)
    assert "[1700000000.25, 1700000009.75]" in msg, msg
    assert "t = 1700000010 is 0.25 s after them" in msg, msg
    assert e.value.time == T0 + 10.0 and e.value.last == STAMPS[-1]


def test_small_stamps_keep_their_short_form():
    with pytest.raises(ExtrapolationError, match=r"stamps in \[0, 2\]; t = 2.5 is 0.5 s after"):
        g = FrameGraph()
        g.add(SE3.from_translation([[0.0, 0, 0], [1.0, 0, 0]], frames=("a", "b")), stamps=[0, 2])
        g.get("a", "b", at=2.5)
    with pytest.raises(ExtrapolationError, match=r"t = 2.0000000001 is 1e-10 s after"):
        g.get("a", "b", at=2.0000000001)


def test_a_dynamic_edge_without_a_time_names_its_stamps_to_the_fraction():
    with pytest.raises(FrameError, match=r"stamps 1700000000.25 .. 1700000009.75\): give at="):
        _graph().get("odom", "base")


def test_the_printed_tree_names_epoch_stamps_to_the_fraction():
    assert "[dynamic: 3 stamps, 1700000000.25 .. 1700000009.75]" in str(_graph())


def test_buffer_takes_numpy_integers_and_refuses_a_bool():
    """``FrameGraph(buffer=np.int64(3))`` (a count read from an array) was refused as if it
    were no number; ``buffer=True`` was taken silently as 1 stamp."""
    g = FrameGraph(buffer=np.int64(2))
    g.add(
        SE3.from_translation([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]], frames=("a", "b")),
        stamps=[0, 1, 2],
    )
    np.testing.assert_array_equal(g.stamps("a", "b"), [1.0, 2.0])
    for bad in (True, False, 0, 2.0, "3"):
        with pytest.raises(InputError, match="expected buffer as a number of stamps"):
            FrameGraph(buffer=bad)


def test_a_time_past_float_range_is_refused_not_an_overflow_error():
    with pytest.raises((InputError, TypeError), match="times at"):
        _graph().get("odom", "base", at=10**400)


def test_a_dynamic_edge_of_no_samples_is_refused_and_no_samples_more_change_nothing():
    """``add(X, stamps=[])`` with an empty batch made a dynamic edge without stamps (and
    ``replace`` too): printing the graph or any lookup then crashed with IndexError."""
    empty = SE3.from_translation(np.zeros((0, 3)), frames=("a", "b"))
    g = FrameGraph()
    with pytest.raises(InputError, match="at least one sample"):
        g.add(empty, stamps=[])
    assert "a" not in g and len(g) == 0
    g.add(SE3.from_translation([[1.0, 0, 0]], frames=("a", "b")), stamps=[1.0])
    g.add(empty, stamps=[])  # no samples more: the edge stays as it was
    np.testing.assert_array_equal(g.stamps("a", "b"), [1.0])
    with pytest.raises(InputError, match="at least one sample"):
        g.replace(empty, stamps=[])
    np.testing.assert_array_equal(g.get("a", "b", at=1.0).translation, [1.0, 0, 0])
    assert "[dynamic: 1 stamp, 1 .. 1]" in str(g)
