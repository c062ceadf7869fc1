"""Review 14 (plot): refusals before anything is drawn, non-finite input refused instead of an
empty picture, ``save`` checking what it is given before it touches the disk."""

import numpy as np
import pytest

pytest.importorskip("matplotlib")  # figures outside pyplot: no window, no backend state

import posekit as pk
from plot_helpers import lines_by_gid
from posekit import plot
from posekit.plot.trajectory import plot_cartesian_path


def _path(frames=("world", "tool")):
    p = np.c_[np.linspace(0.0, 1.0, 6), np.zeros(6), np.linspace(0.0, 0.5, 6)]
    return pk.SE3.from_translation(p, frames=frames)


@pytest.mark.parametrize("triads", [0, 3])
def test_a_cartesian_path_in_another_frame_is_refused_before_it_is_drawn(triads):
    """The path line was drawn first and the frames checked only by the triads after it: a
    refused path left its line on the caller's axes, and with ``frames=0`` a path in 'world'
    was drawn on axes showing 'A' without a word."""
    ax = plot.draw_frame(pk.SE3.identity(frames=("A", "A")))
    before = len(ax.lines)
    with pytest.raises(pk.FrameError, match="these axes show coordinates in 'A'"):
        plot_cartesian_path(_path(), ax, frames=triads)
    assert len(ax.lines) == before
    assert lines_by_gid(ax, "path") == []


def test_a_labelled_cartesian_path_names_its_frame_on_the_axes_without_triads():
    ax = plot_cartesian_path(_path(), frames=0)
    assert ax.get_xlabel() == "x [m] in world"
    (line,) = lines_by_gid(ax, "path")
    np.testing.assert_array_equal(line, _path().translation)
    plot_cartesian_path(_path(), ax, frames=2)  # the same frame: accepted on the same axes
    assert len(lines_by_gid(ax, "path")) == 2


@pytest.mark.parametrize("length", [0.0, -1.0, np.nan])
def test_a_bad_triad_length_leaves_the_axes_untouched(length):
    ax = plot.new_axes()
    with pytest.raises(pk.InputError, match="finite triad length > 0"):
        plot_cartesian_path(_path(), ax, length=length)
    assert len(ax.lines) == 0


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_draw_robot_refuses_a_non_finite_configuration(bad):
    """``draw_robot(puma, [nan] * 6)`` drew the base point alone and returned: an empty
    picture of a robot, no error (``animate_trajectory`` refused the same row)."""
    robot = pk.puma560()
    q = np.array(robot.qd)
    q[3] = bad
    ax = plot.new_axes()
    with pytest.raises(pk.InputError, match=r"finite joint values q, got .* for joint 4"):
        plot.draw_robot(robot, q, ax)
    assert len(ax.lines) == 0
    assert np.isfinite(q[[0, 1, 2, 4, 5]]).all() and not np.isfinite(q[3])  # q untouched


def test_plot_ik_branches_refuses_a_non_finite_target():
    """A NaN target drew eight panels of "no solution" titled "invalid" (as for a pose out of
    reach) around an invisible target: the picture claimed an unreachable pose."""
    robot = pk.puma560()
    M = robot.fk(robot.qd).as_matrix()
    M[0, 3] = np.nan
    with pytest.raises(pk.InputError, match="finite target pose"):
        plot.plot_ik_branches(robot, M)
    far = plot.plot_ik_branches(robot, pk.SE3.from_translation([2.0, 0.0, 0.0]))
    assert "0 valid" in far.get_suptitle()  # out of reach is still drawn, as "no solution"


def _saved(tmp_path):
    return sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*"))


def test_save_takes_the_axes_the_drawing_functions_return(tmp_path):
    """``plot.save(plot.draw_frame(X), "x.png")`` was an AttributeError ('Axes3D' object has
    no attribute 'savefig'): every draw_* function returns an axes, not a figure."""
    ax = plot.draw_frame(pk.SE3.identity(frames=("A", "B")))
    out = plot.save(ax, tmp_path / "frame.png")
    assert out.read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(TypeError, match=r"expected a matplotlib Figure .* got str"):
        plot.save("frame", tmp_path / "other.png")
    assert _saved(tmp_path) == ["frame.png"]


@pytest.mark.parametrize("dpi", [0, -10.0, np.nan, np.inf, True, "high"])
def test_save_refuses_a_bad_dpi_before_it_creates_anything(tmp_path, dpi):
    """dpi=nan was matplotlib's "cannot convert float NaN to integer" from inside the
    renderer, after the folders were made."""
    with pytest.raises(pk.InputError, match="dpi as a finite number > 0"):
        plot.save(plot.new_figure(), tmp_path / "new" / "x.png", dpi=dpi)
    assert _saved(tmp_path) == []


@pytest.mark.parametrize("name", ["x.txt", "x.tar.gz", "x.png.bak"])
def test_save_refuses_an_unknown_format_before_it_creates_the_folders(tmp_path, name):
    """The folders were created, then matplotlib refused the format: a failed save left
    empty folders behind, and its ValueError was not posekit's InputError."""
    with pytest.raises(pk.InputError, match=r"matplotlib writes no '\w+' files \(its formats: "):
        plot.save(plot.new_figure(), tmp_path / "a" / "b" / name)
    assert _saved(tmp_path) == []


@pytest.mark.parametrize(("name", "magic"), [("x.PNG", b"\x89PNG"), ("x.Pdf", b"%PDF"),
                                             ("x.svg", b"<?xml"), ("x", b"\x89PNG")])  # fmt: skip
def test_save_writes_each_format_by_its_suffix_in_any_case(tmp_path, name, magic):
    out = plot.save(plot.draw_frame(pk.SE3.identity()).get_figure(), tmp_path / "d" / name)
    assert out == tmp_path / "d" / name and out.read_bytes()[: len(magic)] == magic
    assert _saved(tmp_path) == ["d", f"d/{name}"]


def test_save_onto_a_folder_names_the_folder(tmp_path):
    """Saving to an existing folder rendered the figure, then failed renaming a temporary
    file: "Is a directory: '/tmp/.x.k3f8' -> '/tmp/x'", a name the caller never gave."""
    (tmp_path / "pics").mkdir()
    with pytest.raises(IsADirectoryError, match="got a folder") as err:
        plot.save(plot.new_figure(), tmp_path / "pics")
    assert err.value.filename == str(tmp_path / "pics")
    assert _saved(tmp_path) == ["pics"]


def test_animations_refuse_a_bad_dpi_before_they_start(tmp_path):
    robot = pk.puma560()
    with pytest.raises(pk.InputError, match="dpi as a finite number > 0"):
        plot.animate_trajectory(robot, [robot.qz, robot.qd], tmp_path / "a.gif", dpi=np.nan)
    assert _saved(tmp_path) == []


def test_plot_interpolation_takes_4x4_matrices_as_its_docstring_says():
    """ "X0, X1: single SE3 (or 4×4 arrays)", but an array was a TypeError ("expected X0 as an
    SE3 or SO3, got ndarray"); an np.int64 number of steps was refused as not an int."""
    from posekit.plot.interpolation import plot_interpolation

    X1 = pk.SE3(pk.SO3.rz(90, degrees=True), [1.0, 1.0, 0.5])
    fig = plot_interpolation(np.eye(4), X1.as_matrix(), steps=np.int64(5))
    ref = plot_interpolation(pk.SE3.identity(), X1, steps=5)
    for panel, want in zip(fig.axes, ref.axes, strict=True):
        got = [np.column_stack(ln.get_data_3d()) for ln in panel.lines]
        exp = [np.column_stack(ln.get_data_3d()) for ln in want.lines]
        assert len(got) == len(exp) >= 3 * 5  # five triads and the paths
        for a, b in zip(got, exp, strict=True):
            np.testing.assert_array_equal(a, b)
    with pytest.raises(pk.InputError):
        plot_interpolation(np.eye(3), X1)  # not a pose
    with pytest.raises(pk.InputError, match="steps as an int >= 2"):
        plot_interpolation(X1, X1, steps=True)


def test_plot_interpolation_labels_both_panels_with_the_reference_frame():
    from posekit.plot.interpolation import plot_interpolation

    X0 = pk.SE3.identity(frames=("A", "B"))
    X1 = pk.SE3.from_translation([1.0, 0.0, 0.0], frames=("A", "B"))
    fig = plot_interpolation(X0, X1)
    assert [ax.get_xlabel() for ax in fig.axes] == ["x [m] in A"] * 2


@pytest.mark.parametrize("points", [[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]], np.zeros((2, 6)), 5.0])
def test_equal_aspect_refuses_points_that_are_not_xyz(points):
    """``equal_aspect(ax, [[0, 0], [1, 1], [2, 2]])`` reshaped the six numbers to two points
    (0, 0, 1), (1, 2, 2) and set limits around those: silently wrong."""
    ax = plot.new_axes()
    limits = ax.get_xlim(), ax.get_ylim(), ax.get_zlim()
    with pytest.raises(pk.InputError, match=r"points of shape \(k, 3\)"):
        plot.equal_aspect(ax, points)
    assert (ax.get_xlim(), ax.get_ylim(), ax.get_zlim()) == limits


def test_equal_aspect_takes_one_point_a_batch_or_nothing():
    ax = plot.equal_aspect(plot.new_axes(), [[0.0, 0.0, 0.0], [2.0, 1.0, 0.0]])
    np.testing.assert_allclose(ax.get_xlim(), [1.0 - 1.16, 1.0 + 1.16])
    np.testing.assert_allclose(ax.get_ylim(), [0.5 - 1.16, 0.5 + 1.16])
    plot.equal_aspect(ax, np.zeros((2, 2, 3)) + [5.0, 0.0, 0.0])  # one place: a unit cube there
    np.testing.assert_allclose(ax.get_xlim(), [4.0, 6.0])
    plot.equal_aspect(ax, [])  # nothing: [-1, 1]^3
    np.testing.assert_allclose(ax.get_zlim(), [-1.0, 1.0])


@pytest.fixture(scope="module")
def station_fixes():
    from gnss_helpers import NAV, OBS

    return pk.gnss.spp(OBS, NAV)


@pytest.mark.parametrize("bad", [[np.nan, 0.0, 0.0], [[np.inf, 0.0, 0.0]]])
def test_enu_error_plot_refuses_a_reference_that_is_nowhere(station_fixes, bad):
    """A NaN reference drew a figure of NaN lines titled "median nan m ... (120/120 epochs)":
    every fix counted as good, none drawn."""
    from posekit.plot.gnss import enu_error_plot

    with pytest.raises(pk.InputError, match="finite reference position"):
        enu_error_plot(station_fixes, bad)


def test_enu_error_plot_draws_the_epochs_a_per_epoch_reference_has(station_fixes):
    from gnss_helpers import REFERENCE
    from posekit.plot.gnss import enu_error_plot

    ref = np.tile(REFERENCE, (len(station_fixes), 1))
    ref[:10] = np.nan  # a truth with a gap: those epochs are NaN, the others drawn
    (line,) = [ln for ln in enu_error_plot(station_fixes, ref).axes[1].lines
               if ln.get_gid() == "err:3d"]  # fmt: skip
    d = np.asarray(line.get_ydata())
    assert np.isnan(d[:10]).all() and np.isfinite(d[10:]).all()
    want = np.linalg.norm(station_fixes.enu(REFERENCE)[10:], axis=-1)
    np.testing.assert_allclose(d[10:], want, atol=1e-8)  # ECEF round-off (1e-9 m at 6e6 m)


def test_the_elements_of_a_2d_batch_are_labelled_by_the_index_that_picks_them():
    """A labelled (2, 3) batch was labelled B[0] .. B[5], flat positions; ``X[5]`` is an
    IndexError there and ``X[1]`` a row. Now B[0, 0] .. B[1, 2], the triads where X[i, j] is."""
    from plot_helpers import triad

    X = pk.SE3.random((2, 3), rng=1, frames=("W", "B"))
    ax = plot.draw_frames(X, length=0.5)
    assert [t.get_text() for t in ax.texts] == [f" B[{i}, {j}]" for i in range(2) for j in range(3)]
    origin, axes = triad(ax, "B[1, 2]")
    np.testing.assert_array_equal(origin, X[1, 2].translation)
    np.testing.assert_allclose(axes, 0.5 * X[1, 2].rotation.as_matrix(), atol=1e-15)
    one_d = plot.draw_frames(X[0], length=0.5)  # (3,): B[0] .. B[2], as before
    assert [t.get_text() for t in one_d.texts] == [" B[0]", " B[1]", " B[2]"]


def test_animate_ik_path_labels_its_axes_with_the_paths_frame(tmp_path, monkeypatch):
    """animate_trajectory's axes said "x [m] in S0"; animate_ik_path's, of the same robot,
    had no axis labels at all."""
    from posekit.plot import trajectory

    made = []

    def keep(*args, **kw):
        made.append(plot.new_axes(*args, **kw))
        return made[-1]

    monkeypatch.setattr(trajectory, "new_axes", keep)
    robot = pk.puma560()
    X = robot.fk(np.linspace(robot.qz, robot.qd, 3))
    trajectory.animate_ik_path(robot, X, tmp_path / "ik.gif", dpi=20)
    assert [ax.get_xlabel() for ax in made] == ["x [m] in S0"]


def test_joint_names_as_one_string_are_refused():
    """``names="q1q2"`` for a 4-joint trajectory labelled the joints "q", "1", "q", "2"."""
    from posekit.plot.trajectory import plot_joint_trajectory
    from posekit.trajectory import trapezoidal

    tr = trapezoidal([0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0], 11, vmax=1.0, amax=2.0)
    with pytest.raises(TypeError, match="sequence of 4 joint names, got the string 'q1q2'"):
        plot_joint_trajectory(tr, names="q1q2")
    fig = plot_joint_trajectory(tr, names=("a", "b", "c", "d"))
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == ["a", "b", "c", "d"]


def test_plot_ik_branches_frames_a_robot_on_a_moved_base():
    """The panels' cube always held the world origin: a Puma on a base at (5, 5, 0) got a
    6.9 m cube for its 1.1 m of arm, drawn six times smaller than the same arm at the origin."""
    base = pk.SE3.from_translation([5.0, 5.0, 0.0]).as_matrix()
    moved, home = pk.Puma560(base=base), pk.puma560()
    a = plot.plot_ik_branches(moved, moved.fk(moved.qd)).axes[0]
    b = plot.plot_ik_branches(home, home.fk(home.qd)).axes[0]
    for get in ("get_xlim", "get_ylim", "get_zlim"):
        np.testing.assert_allclose(np.diff(getattr(a, get)()), np.diff(getattr(b, get)()))
    np.testing.assert_allclose(np.subtract(a.get_xlim(), b.get_xlim()), [5.0, 5.0], atol=1e-9)


@pytest.mark.parametrize("figsize", [(0.0, 5.0), (np.nan, 5.0), (5.0,), "big", (-4.0, 3.0)])
def test_a_bad_figure_size_is_refused_where_the_figure_is_made(tmp_path, figsize):
    """figsize=(0, 5) made a figure matplotlib could not draw (it failed at save time);
    (nan, 5) was matplotlib's own ValueError, not posekit's InputError."""
    from posekit.plot.interpolation import plot_interpolation

    robot = pk.puma560()
    calls = [
        lambda: plot.new_figure(figsize),
        lambda: plot.new_axes(figsize=figsize),
        lambda: plot.plot_ik_branches(robot, robot.fk(robot.qd), figsize=figsize),
        lambda: plot_interpolation(pk.SE3.identity(), pk.SE3.identity(), figsize=figsize),
        lambda: plot.animate_trajectory(robot, [robot.qd], tmp_path / "a.gif", figsize=figsize),
    ]
    for call in calls:
        with pytest.raises(pk.InputError, match=r"figsize as \(width, height\) in inches"):
            call()
    assert _saved(tmp_path) == []


@pytest.mark.parametrize("dpi", [0.0, np.nan])
def test_a_bad_figure_dpi_is_refused_where_the_figure_is_made(dpi):
    with pytest.raises(pk.InputError, match="dpi as a finite number > 0"):
        plot.new_figure(dpi=dpi)


@pytest.mark.parametrize(
    "X",
    [pk.SE3.from_translation([np.nan, 1.0, 1.0], frames=("W", "B")),
     pk.SE3.from_translation([0.0, 0.0, np.inf])],
)  # fmt: skip
def test_draw_frame_refuses_a_non_finite_pose(X):
    """``draw_frame`` of a NaN pose returned axes with nothing drawn (an empty picture,
    and on shared axes nothing at all); a batch still draws its finite elements."""
    ax = plot.new_axes()
    with pytest.raises(pk.InputError, match="finite pose"):
        plot.draw_frame(X, ax)
    assert len(ax.lines) == 0 and len(ax.texts) == 0
    batch = pk.SE3.from_translation([[0.0, 0.0, 0.0], [np.nan, 1.0, 1.0], [1.0, 1.0, 1.0]])
    drawn = plot.draw_frames(batch, length=0.2)
    finite = [ln for ln in drawn.lines if np.isfinite(np.column_stack(ln.get_data_3d())).all()]
    assert len(finite) == 6  # two triads of three segments


def test_draw_graph_refuses_a_nan_time():
    """``draw_graph(g, at=nan)`` drew the stamped frames at NaN: their triads and labels
    vanished from the picture without a word, the static frames stayed."""
    g = pk.FrameGraph()
    g.add(pk.SE3.from_translation([1.0, 0.0, 0.0], frames=("w", "b")))
    g.add(pk.SE3.from_translation([[0.0, 0, 0], [1.0, 0, 0]], frames=("b", "c")), stamps=[0.0, 1.0])
    with pytest.raises(pk.InputError, match="one finite time at="):
        plot.draw_graph(g, at=np.nan)
    ax = plot.draw_graph(g, at=0.5, length=0.2)
    (seg,) = lines_by_gid(ax, "edge:b:c")
    np.testing.assert_allclose(seg, [[1.0, 0.0, 0.0], [1.5, 0.0, 0.0]], atol=1e-12)


def test_more_triads_than_poses_draws_each_pose_once():
    """``frames=10**12`` asked numpy for 10¹² sample positions (a MemoryError; 10⁹ was 8 GB)
    before unique() cut them back to the path's six poses."""
    ax = plot_cartesian_path(_path(), frames=10**12, length=0.1)
    segments = [ln for ln in ax.lines if ln.get_gid().startswith("frame:")]
    assert len(segments) == 6 * 3
    assert plot_cartesian_path(_path(), frames=6, length=0.1).texts[-1].get_text() == " tool[5]"


def test_plot_cartesian_path_keeps_the_limits_with_fit_false():
    """docs/plotting.md: every drawing function rescales its axes, "pass fit=False to keep the
    limits"; plot_cartesian_path had no fit (a TypeError) and always rescaled."""
    ax = plot.draw_frame(pk.SE3.identity(frames=("world", "world")), length=3.0)
    limits = ax.get_xlim(), ax.get_ylim(), ax.get_zlim()
    plot_cartesian_path(_path(), ax, fit=False)
    assert (ax.get_xlim(), ax.get_ylim(), ax.get_zlim()) == limits
    far = pk.SE3.from_translation([10.0, 0.0, 0.0], frames=("world", "world")) @ _path()
    plot_cartesian_path(far, ax)  # the default still fits everything drawn
    assert ax.get_xlim()[1] > 11.0 > limits[0][1]


def test_sky_plot_draws_the_mask_the_solution_used():
    """SppResult records the mask spp used; sky_plot draws it by default (it drew its own 10°
    for any solution), a number given still wins, and a mask below the horizon draws none."""
    from gnss_helpers import NAV, OBS
    from posekit.plot.gnss import sky_plot

    fixes = pk.gnss.spp(OBS, NAV, elevation_mask=20.0, degrees=True)
    assert fixes.elevation_mask == pytest.approx(np.deg2rad(20.0), rel=1e-15)
    (mask,) = lines_by_gid_2d(sky_plot(fixes), "sky:mask")
    np.testing.assert_allclose(mask, 90.0 - 20.0)  # zenith angle of the 20° mask
    (mask,) = lines_by_gid_2d(sky_plot(fixes, mask_deg=15.0), "sky:mask")
    np.testing.assert_allclose(mask, 90.0 - 15.0)
    low = pk.gnss.spp(OBS, NAV, elevation_mask=-5.0, degrees=True)
    assert lines_by_gid_2d(sky_plot(low), "sky:mask") == []
    with pytest.raises(pk.InputError, match="expected mask_deg as None or a number"):
        sky_plot(fixes, mask_deg="usd")


def lines_by_gid_2d(ax, gid):
    return [np.asarray(ln.get_ydata()) for ln in ax.lines if ln.get_gid() == gid]


def test_many_frames_at_one_place_share_a_short_label():
    """40 rotations drawn at the origin got one label of 269 characters, "B[0], B[1], ...,
    B[39]", running across the figure and beyond it; more than three at one place are now
    "B[0], B[1], …, B[39] (40 frames)". Two or three still list every name."""
    ax = plot.draw_frames(pk.SO3.random(40, rng=0, frames=("W", "B")))
    assert [t.get_text() for t in ax.texts] == [" B[0], B[1], …, B[39] (40 frames)"]
    three = plot.draw_frames(pk.SO3.random(3, rng=0, frames=("W", "B")))
    assert [t.get_text() for t in three.texts] == [" B[0], B[1], B[2]"]
    robot = pk.puma560()
    drawn = plot.draw_robot(robot, robot.qd, frames=True)
    assert [t.get_text() for t in drawn.texts] == [" S0, S1", " S2, S3", " S4, S5", " S6"]
