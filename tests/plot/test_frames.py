"""Triads, frame sets, FrameGraph and chains: the drawn segments are the poses."""

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from hypothesis import given, settings
from hypothesis import strategies as st

import posekit as pk
from plot_helpers import lines_by_gid, non_white_fraction, triad
from posekit import plot
from strategies import unit_quat, vec3


@settings(max_examples=20)
@given(q=unit_quat, t=vec3, length=st.floats(0.01, 10.0))
def test_triad_starts_at_the_origin_and_points_along_the_rotation_columns(q, t, length):
    X = pk.SE3(pk.SO3.from_quat(q), t, frames=("A", "B"))
    before = X.as_matrix()
    ax = plot.draw_frame(X, length=length)
    origin, axes = triad(ax, "B")
    np.testing.assert_allclose(origin, t, rtol=0, atol=1e-12 * (1 + np.abs(t).max()))
    np.testing.assert_allclose(
        axes, length * X.rotation.as_matrix(), atol=1e-9 * (1 + np.abs(t).max())
    )
    np.testing.assert_array_equal(X.as_matrix(), before)  # the caller's pose is untouched


def test_triad_colours_label_and_axis_names():
    ax = plot.draw_frame(pk.SE3.from_translation([1.0, 2.0, 3.0], frames=("world", "tool")))
    colours = [lines_by_gid(ax, f"frame:tool:{a}") and a for a in "xyz"]
    assert colours == ["x", "y", "z"]
    by_gid = {line.get_gid(): line.get_color() for line in ax.lines}
    assert (
        by_gid["frame:tool:x"],
        by_gid["frame:tool:y"],
        by_gid["frame:tool:z"],
    ) == plot.frames.AXIS_COLORS
    (text,) = ax.texts
    assert text.get_text().strip() == "tool"
    np.testing.assert_array_equal(text.get_position_3d(), [1.0, 2.0, 3.0])
    assert "world" in ax.get_xlabel()


def test_so3_is_drawn_at_the_origin_and_unlabelled_frames_carry_no_text():
    R = pk.SO3.from_ypr(30, 20, 10, degrees=True)
    ax = plot.draw_frame(R, length=2.0)
    origin, axes = triad(ax, "")
    np.testing.assert_array_equal(origin, np.zeros(3))
    np.testing.assert_allclose(axes, 2.0 * R.as_matrix(), atol=1e-15)
    assert len(ax.texts) == 0


def test_equal_aspect_makes_a_cube_around_everything_drawn():
    ax = plot.draw_frames(
        [pk.SE3.from_translation([0.0, 0.0, 0.0]), pk.SE3.from_translation([4.0, 1.0, 0.5])],
        length=1.0,
    )
    spans = [np.ptp(lim) for lim in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())]
    np.testing.assert_allclose(spans, spans[0])
    assert spans[0] >= 5.0  # x from 0 to 5 (origin 4 plus the x axis of length 1)
    assert ax.get_xlim()[0] <= 0.0 and ax.get_xlim()[1] >= 5.0
    np.testing.assert_allclose(ax.get_box_aspect() / ax.get_box_aspect()[0], 1.0)


def test_a_batch_draws_one_named_triad_per_element():
    X = pk.SE3.random(4, rng=3, frames=("W", "C"))
    ax = plot.draw_frames(X, length=0.5)
    for i in range(4):
        origin, axes = triad(ax, f"C[{i}]")
        np.testing.assert_allclose(origin, X[i].translation, atol=1e-15)
        np.testing.assert_allclose(axes, 0.5 * X[i].rotation.as_matrix(), atol=1e-15)
    ax = plot.draw_frames(X, labels=["a", "b", "c", "d"])
    assert sorted(t.get_text().strip() for t in ax.texts) == ["a", "b", "c", "d"]
    with pytest.raises(ValueError, match="expected 4 labels"):
        plot.draw_frames(X, labels=["a"])


def tour_graph():
    g = pk.FrameGraph()
    g.add(pk.SE3(pk.SO3.rz(0.4), [1.0, 0.0, 0.0], frames=("world", "base")))
    g.add(pk.SE3(pk.SO3.rx(-0.7), [0.0, 0.2, 0.5], frames=("base", "gripper")))
    g.add(
        pk.SE3.from_translation([0.0, 2.0, 1.0], frames=("world", "camera")).inv()
    )  # stored camera -> world
    return g


@pytest.mark.parametrize("root", ["world", "camera", "gripper"])
def test_graph_frames_lie_where_the_graph_says(root):
    g = tour_graph()
    ax = plot.draw_graph(g, root, length=0.3)
    for name in g.frames:
        origin, axes = triad(ax, name)
        X = g.get(root, name)
        np.testing.assert_allclose(origin, X.translation, atol=1e-12)
        np.testing.assert_allclose(axes, 0.3 * X.rotation.as_matrix(), atol=1e-12)
    for A, B in g.edges:  # the thin parent -> child lines join the two origins
        (seg,) = lines_by_gid(ax, f"edge:{A}:{B}")
        np.testing.assert_allclose(
            seg, [g.get(root, A).translation, g.get(root, B).translation], atol=1e-12
        )
    assert root in ax.get_xlabel()


def test_graph_root_defaults_to_a_frame_that_is_nobodys_body_and_bad_roots_are_named():
    g = pk.FrameGraph()
    g.add(pk.SE3.from_translation([1.0, 0.0, 0.0], frames=("world", "base")))
    g.add(pk.SE3.from_translation([0.0, 0.0, 0.5], frames=("base", "gripper")))
    ax = plot.draw_graph(g)
    assert "world" in ax.get_xlabel()
    with pytest.raises(pk.FrameError, match="unknown frame 'wrold'"):
        plot.draw_graph(g, "wrold")
    with pytest.raises(ValueError, match="empty"):
        plot.draw_graph(pk.FrameGraph())
    g.replace(pk.SE3.from_translation(np.zeros((3, 3)), frames=("base", "gripper")))
    with pytest.raises(ValueError, match=r"one pose per frame.*gripper"):
        plot.draw_graph(g)


def test_chain_draws_every_partial_product_and_joins_the_origins():
    steps = [
        pk.SE3(pk.SO3.rz(0.5), [1.0, 0.0, 0.0], frames=("0", "1")),
        pk.SE3(pk.SO3.ry(-0.3), [0.0, 1.0, 0.2], frames=("1", "2")),
        pk.SE3(pk.SO3.rx(1.1), [0.3, 0.0, 0.7], frames=("2", "3")),
    ]
    ax = plot.draw_chain(steps, length=0.2)
    M = np.eye(4)
    expected = [M]
    for X in steps:  # the reference: plain matrix products, left to right
        M = M @ X.as_matrix()
        expected.append(M)
    (line,) = lines_by_gid(ax, "chain")
    np.testing.assert_allclose(line, [m[:3, 3] for m in expected], atol=1e-12)
    for name, m in zip("0123", expected, strict=True):
        origin, axes = triad(ax, name)
        np.testing.assert_allclose(origin, m[:3, 3], atol=1e-12)
        np.testing.assert_allclose(axes, 0.2 * m[:3, :3], atol=1e-12)


def test_chain_checks_the_labels_and_names_its_frames():
    X_01 = pk.SE3.from_translation([1.0, 0.0, 0.0], frames=("0", "1"))
    with pytest.raises(pk.FrameError, match="at step 1"):
        plot.draw_chain([X_01, X_01])
    ax = plot.draw_chain([pk.SO3.rz(0.3), pk.SE3.from_translation([1.0, 0.0, 0.0])])
    # frame 1 is 0 turned in place: one shared label at the common origin
    assert sorted(t.get_text().strip() for t in ax.texts) == ["0, 1", "2"]
    with pytest.raises(ValueError, match="at least one"):
        plot.draw_chain([])
    with pytest.raises(TypeError, match="sequence"):
        plot.draw_chain(X_01)


def test_bad_input_is_refused_with_a_message():
    from matplotlib.figure import Figure

    flat = Figure().add_subplot()
    with pytest.raises(TypeError, match="3D axes"):
        plot.draw_frame(pk.SE3.identity(), flat)
    with pytest.raises(ValueError, match="use draw_frames"):
        plot.draw_frame(pk.SE3.identity(3))
    with pytest.raises(TypeError, match="SE3 or SO3"):
        plot.draw_frame(np.eye(4))
    with pytest.raises(TypeError, match="SE3 or SO3"):
        plot.draw_frames([pk.SE3.identity(), "x"])


def test_drawing_into_one_axes_adds_up_and_renders(tmp_path):
    ax = plot.draw_frame(pk.SE3.identity(frames=("W", "W")))
    assert plot.draw_frame(pk.SE3.from_translation([2.0, 0.0, 0.0], frames=("W", "B")), ax) is ax
    assert {t.get_text().strip() for t in ax.texts} == {"W", "B"}
    assert ax.get_xlim()[1] >= 3.0  # refitted to both
    path = plot.save(ax.get_figure(), tmp_path / "sub" / "frames.png", dpi=40)
    assert path.exists() and path.stat().st_size > 1000
    fraction, shape = non_white_fraction(ax.get_figure())
    assert shape == (200, 200)  # 5 x 5 inches at 40 dpi
    assert 0.01 < fraction < 0.9


def test_frames_expressed_in_different_references_are_refused():
    # the plotting form of the index cancellation: one picture, one reference frame
    A_world = pk.SE3.from_translation([1.0, 0.0, 0.0], frames=("world", "a"))
    B_camera = pk.SE3.from_translation([0.0, 1.0, 0.0], frames=("camera", "b"))
    with pytest.raises(pk.FrameError, match=r"one reference frame, got \['camera', 'world'\]"):
        plot.draw_frames([A_world, B_camera])
    ax = plot.draw_frame(A_world)
    drawn = len(ax.lines)
    with pytest.raises(pk.FrameError, match=r"show coordinates in 'world'.*expressed in 'camera'"):
        plot.draw_frame(B_camera, ax)
    assert len(ax.lines) == drawn  # refused before anything was drawn
    plot.draw_frame(pk.SE3.from_translation([0.0, 0.0, 1.0]), ax)  # unlabelled: accepted
    X_camera_world = pk.SE3.from_translation([0.0, 0.0, 2.0], frames=("world", "camera"))
    plot.draw_frame(X_camera_world @ B_camera, ax)  # expressed in world first: fine
    assert ax.get_xlabel() == "x [m] in world"


def test_chain_names_come_from_each_steps_own_labels():
    X_AB = pk.SE3.from_translation([1.0, 0.0, 0.0], frames=("A", "B"))
    X_BC = pk.SE3.from_translation([0.0, 1.0, 0.0], frames=("B", "C"))
    free = pk.SE3.from_translation([0.0, 0.0, 1.0])
    ax = plot.draw_chain([free, X_BC])  # the product drops labels; the step still names C
    assert [t.get_text().strip() for t in ax.texts] == ["0", "1", "C"]
    ax = plot.draw_chain([X_AB, free])
    assert [t.get_text().strip() for t in ax.texts] == ["A", "B", "2"]


def test_frames_at_one_place_share_one_label_and_keep_their_own_triads():
    # regression: the Puma's S0/S1, S2/S3 and S4..S6 overprinted each other at the drawn pose
    robot = pk.puma560()
    ax = plot.draw_robot(robot, robot.qd, frames=True)
    texts = sorted(t.get_text().strip() for t in ax.texts)
    assert "S0, S1" in texts and not {"S0", "S1"} & set(texts)
    for i, X in enumerate(robot.fk_all(robot.qd), 1):  # every triad is still drawn and findable
        origin, _ = triad(ax, f"S{i}")
        np.testing.assert_allclose(origin, X.translation, atol=1e-12)
    from posekit.plot.frames import shared_labels

    assert shared_labels(np.zeros((2, 3)), ["a", None]) == ["a", None]
    assert shared_labels(np.zeros((2, 3)), ["", ""]) == ["", ""]
    unlabelled = plot.draw_robot(robot, robot.qd, frames=True, frame_labels=False)
    assert [t.get_text() for t in unlabelled.texts] == []
