"""plot/trajectory.py: what is drawn is the data (read back by gid), and it renders."""

import numpy as np
import pytest

from plot_helpers import lines_by_gid, non_white_fraction, triad
from posekit.errors import InputError
from posekit.groups import SE3, SO3
from posekit.plot.trajectory import plot_cartesian_path, plot_joint_trajectory
from posekit.trajectory import ctraj, trapezoidal


def test_joint_trajectory_curves_and_limits():
    tr = trapezoidal([0.0, 0.0], [2.0, -1.0], 101, vmax=[1.0, 0.8], amax=[2.0, 2.0])
    qlim = np.array([[-1.0, -2.0], [2.5, 1.0]])
    fig = plot_joint_trajectory(tr, qlim=qlim, vmax=[1.0, 0.8], amax=2.0, degrees=True)
    top, mid, bottom = fig.axes
    line = next(ln for ln in top.lines if ln.get_gid() == "joint:q:1")
    np.testing.assert_array_equal(line.get_xdata(), tr.t)
    np.testing.assert_allclose(line.get_ydata(), np.degrees(tr.q[:, 1]))
    hi = next(ln for ln in mid.lines if ln.get_gid() == "limit:qd:1:hi")
    np.testing.assert_allclose(hi.get_ydata(), np.degrees(0.8))
    assert {ln.get_gid() for ln in bottom.lines} >= {"joint:qdd:0", "limit:qdd:0:lo"}
    frac, _ = non_white_fraction(fig)
    assert frac > 0.02
    with pytest.raises(InputError, match=r"qlim of shape \(2, 2\)"):
        plot_joint_trajectory(tr, qlim=[1.0, 2.0])
    with pytest.raises(TypeError):
        plot_joint_trajectory(tr.q)


def test_cartesian_path_line_and_frames():
    X0 = SE3.from_translation([0.0, 0.0, 0.0], frames=("world", "tool"))
    X1 = SE3(SO3.rz(90, degrees=True), [1.0, 1.0, 0.5], frames=("world", "tool"))
    X = ctraj(X0, X1, 50)
    ax = plot_cartesian_path(X, frames=5, length=0.2)
    (path,) = lines_by_gid(ax, "path")
    np.testing.assert_allclose(path, X.as_matrix()[:, :3, 3])
    origin, axes = triad(ax, "tool[49]")
    np.testing.assert_allclose(origin, [1.0, 1.0, 0.5])
    np.testing.assert_allclose(axes, 0.2 * X1.as_matrix()[:3, :3], atol=1e-12)
    frac, _ = non_white_fraction(ax.figure)
    assert frac > 0.01
    with pytest.raises(InputError, match=r"shape \(T,\)"):
        plot_cartesian_path(X0)


def test_animate_ik_path_writes_a_gif(tmp_path):
    from PIL import Image

    from posekit.kinematics import puma560
    from posekit.plot.trajectory import animate_ik_path

    r = puma560()
    qa, qb = np.radians([[0, -40, 60, 10, 30, 45], [20, -60, 100, -30, 60, -45]])
    X = ctraj(r.fk(qa), r.fk(qb), 6, method="decoupled")
    out = animate_ik_path(r, X, tmp_path / "a" / "puma.gif", q_start=qa, fps=5)
    with Image.open(out) as img:
        assert img.n_frames >= 2
    with pytest.raises(InputError, match=r"\.gif or \.mp4"):
        animate_ik_path(r, X, tmp_path / "puma.txt")


def _rpr_robot():
    from posekit.kinematics import DHLink, DHRobot

    links = [
        DHLink(0, 0, 0.0, qlim=(-2.0, 2.0)),
        DHLink(-np.pi / 2, 0, 0.2, joint="prismatic", qlim=(0.0, 0.5)),
        DHLink(0, 0.3, 0),  # no limits: no dashed line
    ]
    return DHRobot(links, name="rpr")


def test_joint_trajectory_keeps_a_robots_prismatic_joint_in_metres():
    robot = _rpr_robot()
    tr = trapezoidal([0.0, 0.1, 0.0], [1.0, 0.4, -1.0], 51, vmax=1.0, amax=2.0)
    fig = plot_joint_trajectory(tr, degrees=True, robot=robot, vmax=1.0)
    top, mid, _ = fig.axes
    ys = {ln.get_gid(): ln.get_ydata() for ln in top.lines}
    np.testing.assert_allclose(ys["joint:q:0"], np.degrees(tr.q[:, 0]))
    np.testing.assert_array_equal(ys["joint:q:1"], tr.q[:, 1])  # metres, not "degrees"
    np.testing.assert_allclose(ys["joint:q:2"], np.degrees(tr.q[:, 2]))
    # the robot's limits are the default qlim, in each joint's unit; the unlimited joint has none
    np.testing.assert_allclose(ys["limit:q:0:hi"], np.degrees(2.0))
    np.testing.assert_array_equal(ys["limit:q:1:hi"], 0.5)
    assert not any(g.startswith("limit:q:2") for g in ys)
    vel = {ln.get_gid(): ln.get_ydata() for ln in mid.lines}
    np.testing.assert_array_equal(vel["limit:qd:1:hi"], 1.0)  # m/s
    np.testing.assert_allclose(vel["limit:qd:0:hi"], np.degrees(1.0))
    assert top.get_ylabel() == "position [deg or m]"
    assert mid.get_ylabel() == "velocity [deg or m/s]"
    legend = [t.get_text() for t in top.get_legend().get_texts()]
    assert legend == [
        f"{robot.joint_names[0]}",
        f"{robot.joint_names[1]} [m]",
        robot.joint_names[2],
    ]


def test_joint_trajectory_units_without_degrees_and_all_prismatic():
    from posekit.kinematics import Joint, Robot

    robot = Robot([Joint("prismatic", (1.0, 0.0, 0.0)), Joint("prismatic", (0.0, 1.0, 0.0))])
    tr = trapezoidal([0.0, 0.0], [0.3, 0.2], 21, vmax=1.0, amax=2.0)
    fig = plot_joint_trajectory(tr, degrees=True, robot=robot)
    assert fig.axes[0].get_ylabel() == "position [m]"
    line = next(ln for ln in fig.axes[0].lines if ln.get_gid() == "joint:q:0")
    np.testing.assert_array_equal(line.get_ydata(), tr.q[:, 0])
    fig = plot_joint_trajectory(trapezoidal([0.0], [1.0], 5, vmax=1.0, amax=1.0))
    assert fig.axes[0].get_ylabel() == "position [rad]"


def test_joint_trajectory_refuses_a_robot_of_other_joints():
    tr = trapezoidal([0.0, 0.0], [1.0, 1.0], 5, vmax=1.0, amax=1.0)
    with pytest.raises(InputError, match=r"robot of 2 joints .* got 3"):
        plot_joint_trajectory(tr, robot=_rpr_robot())
    with pytest.raises(TypeError, match="posekit Robot"):
        plot_joint_trajectory(tr, robot="puma")
