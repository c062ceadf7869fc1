"""Review 11 (plot): ``draw_graph`` of a graph with stamped edges.

``graph.get`` refuses a dynamic edge without a time and says "give at=time", but
``draw_graph`` had no ``at``: the advice could not be followed and such a graph could not be
drawn at all. ``draw_graph(graph, at=t)`` now draws it at one time ``t``.
"""

import numpy as np
import pytest

pytest.importorskip("matplotlib")

import posekit as pk
from plot_helpers import lines_by_gid, triad
from posekit import plot


def _graph():
    g = pk.FrameGraph()
    odom = pk.SE3.from_translation([[0.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0]], frames=("odom", "base"))
    g.add(odom, stamps=[0.0, 1.0, 2.0])
    g.add(pk.SE3(pk.SO3.rz(0.5), [0.0, 0.0, 1.0], frames=("base", "camera")))
    return g


def test_a_graph_with_stamped_edges_is_drawn_at_a_time():
    g = _graph()
    with pytest.raises(pk.FrameError, match="give at=time"):
        plot.draw_graph(g)
    ax = plot.draw_graph(g, at=1.25, length=0.3)
    for name in g.frames:
        origin, axes = triad(ax, name)
        X = g.get("odom", name, at=1.25)
        np.testing.assert_allclose(origin, X.translation, atol=1e-12)
        np.testing.assert_allclose(axes, 0.3 * X.rotation.as_matrix(), atol=1e-12)
    (seg,) = lines_by_gid(ax, "edge:odom:base")
    np.testing.assert_allclose(seg, [[0.0, 0, 0], [1.25, 0, 0]], atol=1e-12)


def test_draw_graph_at_many_times_is_refused_as_a_batch():
    with pytest.raises(pk.InputError, match="one pose per frame"):
        plot.draw_graph(_graph(), at=[0.5, 1.5])


@pytest.mark.parametrize(
    ("X", "got"),
    [
        (pk.SE3.from_translation(np.zeros((0, 3))), r"an SE3 of shape \(0,\)"),
        (pk.SE3.from_translation(np.zeros((2, 2, 3))), r"an SE3 of shape \(2, 2\)"),
        (np.zeros((3, 4, 4)), "ndarray"),
    ],
)
def test_a_bad_cartesian_path_is_named_with_what_came(X, got):
    """The refusal said only "expected the path as an SE3 of shape (T,)"; an empty path,
    shape (0,), seemed to match it."""
    from posekit.plot.trajectory import animate_ik_path, plot_cartesian_path

    with pytest.raises(pk.InputError, match=r"shape \(T,\) with T >= 1, got " + got):
        plot_cartesian_path(X)
    with pytest.raises(pk.InputError, match=r"shape \(T,\) with T >= 1, got " + got):
        animate_ik_path(pk.puma560(), X, "never.gif")
