"""Session 8's ops/dask/plot review: animation titles name the robot's own branches, fps checked."""

import numpy as np
import pytest

pytest.importorskip("matplotlib")
pytest.importorskip("PIL.Image")

from mpl_toolkits.mplot3d import Axes3D

import posekit as pk
from posekit import plot
from posekit.errors import InputError
from posekit.kinematics import robots
from posekit.kinematics.results import BRANCHES, UR_BRANCHES
from posekit.plot.trajectory import animate_ik_path


def _titles(monkeypatch, robot, tmp_path):
    seen: list[str] = []
    old = Axes3D.set_title

    def record(self, label, *args, **kwargs):
        seen.append(label)
        return old(self, label, *args, **kwargs)

    monkeypatch.setattr(Axes3D, "set_title", record)
    q = np.full(robot.n, 0.3)
    X = pk.SE3.from_matrix(robot.fk_matrix(np.linspace(q, q + 0.05, 3)))
    animate_ik_path(robot, X, tmp_path / "a.gif", q_start=q, dpi=20, figsize=(1.0, 1.0))
    return seen


def test_numeric_ik_samples_that_succeed_are_not_titled_no_solution(monkeypatch, tmp_path):
    seen = _titles(monkeypatch, robots.panda(), tmp_path)
    assert len(seen) == 3
    assert not any("no solution" in s for s in seen), seen


def test_ur_samples_are_titled_with_the_ur_branch_names(monkeypatch, tmp_path):
    seen = _titles(monkeypatch, robots.ur5(), tmp_path)
    assert all(s.split(": ", 1)[1] in UR_BRANCHES for s in seen), seen
    seen = _titles(monkeypatch, pk.puma560(), tmp_path)
    assert all(s.split(": ", 1)[1] in BRANCHES for s in seen), seen


@pytest.mark.parametrize("fps", [0, -1, float("nan"), "5"])
def test_animate_ik_path_checks_fps(tmp_path, fps):
    r = pk.puma560()
    X = pk.SE3.from_matrix(r.fk_matrix(np.linspace(r.qz, r.qz + 0.1, 2)))
    with pytest.raises(InputError, match="expected fps > 0"):
        animate_ik_path(r, X, tmp_path / "b.gif", fps=fps)
    assert list(tmp_path.iterdir()) == []


def test_numpy_integer_fps_is_accepted(tmp_path):
    r = pk.puma560()
    out = plot.animate_trajectory(r, np.zeros((2, 6)), tmp_path / "c.gif", fps=np.int64(5), dpi=20)
    assert out.stat().st_size > 0


def test_animate_trajectory_in_degrees_leaves_prismatic_joints_in_metres(monkeypatch, tmp_path):
    from posekit.kinematics import DHLink, DHRobot
    from posekit.plot import animate
    from posekit.plot.robot import chain_points

    robot = DHRobot(
        [DHLink(0, 0, 0.0), DHLink(-np.pi / 2, 0, 0.2, joint="prismatic"), DHLink(0, 0.3, 0)]
    )
    q = np.array([[30.0, 0.5, 45.0], [40.0, 0.6, 50.0]])  # degrees, metres, degrees
    drawn = []
    real = animate.chain_points
    monkeypatch.setattr(animate, "chain_points", lambda r, t: drawn.append(t) or real(r, t))
    plot.animate_trajectory(robot, q, tmp_path / "p.gif", degrees=True, dpi=20)
    want = np.array([np.radians(q[:, 0]), q[:, 1], np.radians(q[:, 2])]).T
    np.testing.assert_allclose(drawn[0], want, rtol=1e-15)
    np.testing.assert_allclose(
        real(robot, drawn[0]), chain_points(robot, q, degrees=True), rtol=0, atol=1e-15
    )


BAD_LENGTHS = [-0.1, 0.0, float("nan"), float("inf"), "0.1", True]


@pytest.mark.parametrize("length", BAD_LENGTHS)
def test_a_triad_length_must_be_a_positive_number(tmp_path, length):
    # a negative length drew every axis reversed (a silently wrong picture), NaN drew nothing
    X = pk.SE3.from_matrix(np.eye(4))
    kind = TypeError if isinstance(length, str | bool) else InputError
    ax = plot.new_axes()
    with pytest.raises(kind, match="triad length"):
        plot.draw_frame(X, ax, length=length)
    with pytest.raises(kind, match="triad length"):
        plot.draw_frames([X, X], ax, length=length)
    with pytest.raises(kind, match="triad length"):
        plot.draw_chain([X, X], ax, length=length)
    g = pk.FrameGraph()
    g.add(X, "world", "a")
    with pytest.raises(kind, match="triad length"):
        plot.draw_graph(g, ax=ax, length=length)
    assert not ax.lines  # refused before anything was drawn
    with pytest.raises(kind, match="triad length"):
        plot.draw_robot(pk.puma560(), np.zeros(6), length=length)
    with pytest.raises(kind, match="triad length"):
        plot.animate_trajectory(pk.puma560(), np.zeros((2, 6)), tmp_path / "t.gif", length=length)
    assert list(tmp_path.iterdir()) == []


def test_plot_interpolation_checks_its_triad_length():
    from posekit.plot.interpolation import plot_interpolation

    X0, X1 = pk.SE3.from_matrix(np.eye(4)), pk.SE3.from_matrix(np.eye(4))
    with pytest.raises(InputError, match="triad length"):
        plot_interpolation(X0, X1, length=-1.0)
    assert plot_interpolation(X0, X1, length=np.float32(0.5)) is not None


@pytest.mark.parametrize(("kw", "want"), [
    ({"vmax": [1.0, 2.0]}, r"vmax of shape \(\) or \(3,\), got \(2,\)"),
    ({"amax": np.ones((2, 3))}, r"amax of shape \(\) or \(3,\), got \(2, 3\)"),
    ({"vmax": "fast"}, r"vmax as numbers"),
    ({"qlim": "wide"}, r"qlim as numbers"),
])  # fmt: skip
def test_plot_joint_trajectory_names_a_bad_limit(kw, want):
    from posekit.plot.trajectory import plot_joint_trajectory
    from posekit.trajectory import jtraj

    with pytest.raises(InputError, match=want):
        plot_joint_trajectory(jtraj(np.zeros(3), np.ones(3), 5), **kw)


@pytest.mark.parametrize("frames", [2.5, "8", True])
def test_plot_cartesian_path_wants_an_integer_count_of_frames(frames):
    from posekit.plot.trajectory import plot_cartesian_path

    X = pk.SE3.from_matrix(np.tile(np.eye(4), (5, 1, 1)))
    with pytest.raises(InputError, match=r"expected frames as an integer ≥ 0"):
        plot_cartesian_path(X, frames=frames)
    assert plot_cartesian_path(X, frames=np.int64(3)) is not None
