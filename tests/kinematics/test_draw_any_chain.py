"""plot.draw_robot draws any chain: a URDF arm through its link origins, to the tool point."""

from __future__ import annotations

import numpy as np

from posekit.kinematics import Robot, robots

from ..plot_helpers import lines_by_gid
from .peers import URDF


def test_draw_robot_panda_urdf_and_named():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from posekit.plot import draw_robot

    for robot in (Robot.from_urdf(URDF["panda"], tip="panda_hand_tcp"), robots.panda()):
        q = robot.qr if hasattr(robot, "qr") else np.array([0, -0.3, 0, -2.2, 0, 2, 0.8])
        ax = draw_robot(robot, q, frames=True)
        (pts,) = lines_by_gid(ax, "links")
        links = [X.translation for X in robot.fk_all(q)]
        np.testing.assert_allclose(pts[1 : 1 + robot.n], links, atol=1e-12)
        np.testing.assert_allclose(pts[-1], robot.fk(q).translation, atol=1e-12)  # the tool
        plt.close(ax.figure)
