"""The tour's figures: the lecture's scenes drawn with :mod:`posekit.plot`, written to a folder.

``posekit tour --out DIR`` calls :func:`write_tour_figures`. Everything runs headless (Agg,
no pyplot) at 100 dpi and takes a few seconds.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

import posekit as pk
from posekit.cli.tour._show import SITE, robot_scene

__all__ = ["write_tour_figures"]

DPI = 100.0


def robot_scene_graph() -> pk.FrameGraph:
    """The tour's robot scene (world, base, gripper, camera) as a FrameGraph."""
    g = pk.FrameGraph()
    for X in robot_scene():
        g.add(X)
    return g


#: the Euler figure's viewpoint: from mplot3d's default (elev 30°, azim -60°) the rotated y'
#: axis of R(z, 30°) lies exactly behind z; from here every axis of every panel shows
EULER_VIEW = {"elev": 22.0, "azim": -38.0}
#: the ENU figure's viewpoint: from the default, the ECEF y axis ended on Munich on screen;
#: from here the ENU frame stands clear of every ECEF axis
ENU_VIEW = {"elev": 18.0, "azim": -20.0}


def frames_figure() -> Any:
    from posekit import plot

    ax = plot.draw_graph(robot_scene_graph(), "world", length=0.3)
    ax.set_title("FrameGraph: every frame expressed in world", fontsize=9)
    plot.color_key(ax)
    return ax.get_figure()


def puma_figure() -> Any:
    from posekit import plot

    robot = pk.puma560()
    ax = plot.draw_robot(robot, robot.qd, frames=True, length=0.08, alpha=0.5)
    angles = ", ".join(f"{d:g}°" if d else "0" for d in np.round(np.rad2deg(robot.qd), 6))
    ax.set_title(f"Puma 560 at the drawn pose θ = ({angles})\n"
                 f"with its DH frames S0..S{robot.n}", fontsize=9)  # fmt: skip
    plot.color_key(ax)
    return ax.get_figure()


def puma_ik_figure() -> Any:
    from posekit import plot

    robot = pk.puma560()
    target = robot.fk(np.deg2rad([20.0, -40.0, 60.0, 10.0, 30.0, 45.0]))  # the tour's target
    return plot.plot_ik_branches(robot, target, figsize=(12.0, 7.0))


def euler_figure() -> Any:
    from posekit import plot

    psi, theta, phi = 30.0, 20.0, 10.0  # the tour's yaw, pitch, roll
    steps = [
        pk.SE3.rz(psi, degrees=True, frames=("A", "A'")),
        pk.SE3.ry(theta, degrees=True, frames=("A'", "A''")),
        pk.SE3.rx(phi, degrees=True, frames=("A''", "B")),
    ]
    fig = plot.new_figure((9.0, 3.6))
    names = ["A", "A'", "A''", "B"]
    titles = ["start: A", f"R(z, ψ={psi:g}°)", f"R(y', θ={theta:g}°)", f"R(x'', φ={phi:g}°)"]
    X = pk.SE3.identity(frames=("A", "A"))
    for i, title in enumerate(titles):
        ax = fig.add_subplot(1, 4, i + 1, projection="3d")
        if i:  # the frame before this step, faded, then the step applied about its axis
            plot.draw_frame(X, ax, length=1.0, alpha=0.25, label="", fit=False)
            X = X @ steps[i - 1]
        plot.draw_frame(X, ax, label=names[i], length=1.0, fit=False)
        plot.equal_aspect(ax, [[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]])
        ax.view_init(**EULER_VIEW)
        ax.set(xlabel="", ylabel="", zlabel="")
        ax.tick_params(labelsize=7)
        ax.set_title(title, fontsize=9)
    fig.suptitle("yaw-pitch-roll zy'x'': rotations about the rotated axes "
                 "(faded: the frame before the step)", fontsize=10)  # fmt: skip
    plot.color_key(fig)
    return fig


def enu_figure() -> Any:
    from posekit import geodesy, plot

    a = pk.WGS84.a
    ax = plot.new_axes(figsize=(5.0, 5.0))
    t = np.linspace(0.0, 2.0 * np.pi, 73)
    for lat in np.radians([-60.0, -30.0, 0.0, 30.0, 60.0]):  # parallels
        ax.plot(a * np.cos(lat) * np.cos(t), a * np.cos(lat) * np.sin(t),
                np.full_like(t, a * np.sin(lat)), color="0.8", lw=0.6)  # fmt: skip
    for lon in np.radians(np.arange(0.0, 180.0, 30.0)):  # meridians
        ax.plot(a * np.cos(t) * np.cos(lon), a * np.cos(t) * np.sin(lon), a * np.sin(t),
                color="0.8", lw=0.6)  # fmt: skip
    plot.draw_frame(pk.SE3.identity(frames=("ECEF", "ECEF")), ax, length=1.3 * a, fit=False)
    X_ECEF_ENU = geodesy.enu_frame(SITE, degrees=True)
    plot.draw_frame(X_ECEF_ENU, ax, label="ENU (Munich)", length=0.5 * a, linewidth=2.5,
                    fit=False)  # fmt: skip
    plot.equal_aspect(ax, [[-1.3 * a] * 3, [1.3 * a] * 3])
    ax.view_init(**ENU_VIEW)
    from matplotlib.ticker import FuncFormatter

    megametres = FuncFormatter(lambda v, _: f"{v / 1e6:g}")  # no "1e6" offset over the labels
    for axis, name in ((ax.xaxis, "x"), (ax.yaxis, "y"), (ax.zaxis, "z")):
        axis.set_major_formatter(megametres)
        axis.set_label_text(f"{name} ECEF [1000 km]", fontsize=8)
    ax.tick_params(labelsize=7)
    lat, lon = SITE[0], SITE[1]
    where = f"{abs(lat):g}° {'N' if lat >= 0 else 'S'}, {abs(lon):g}° {'E' if lon >= 0 else 'W'}"
    ax.set_title(f"The ENU frame at {where} on WGS84 (X_ECEF_ENU)", fontsize=9)
    plot.color_key(ax)
    return ax.get_figure()


def _puma_gif(out: Path) -> Path:
    from posekit import plot

    robot = pk.puma560()
    q_end = np.deg2rad([60.0, -45.0, 150.0, 30.0, 45.0, 90.0])
    s = (1.0 - np.cos(np.linspace(0.0, np.pi, 20))) / 2.0  # smooth start and stop
    q = robot.qd + s[:, None] * (q_end - robot.qd)
    return plot.animate_trajectory(robot, q, out / "puma560.gif", fps=8, dpi=70.0)


def gnss_figures() -> dict[str, Any]:
    """The real station's pictures (GEONET 0759: sky plot, ENU error over the hour), or none
    when its RINEX files are absent (an installed package ships no test data)."""
    from posekit import gnss
    from posekit.cli.tour.geodesy import station_files
    from posekit.plot.gnss import enu_error_plot, sky_plot

    files = station_files()
    if files is None:
        return {}
    fixes = gnss.spp(*files)
    reference = gnss.read_obs(files[0]).header.approx_position
    return {
        "gnss_sky.png": sky_plot(fixes).figure,
        "gnss_enu.png": enu_error_plot(fixes, reference),
    }


def write_tour_figures(out: Path) -> list[Path]:
    """Write the tour's pictures into ``out`` (created, parents too); returns their paths.

    ``frames.png`` (world, base, gripper, camera as a FrameGraph), ``puma560.png`` (the drawn
    pose with DH frames), ``puma560_ik.png`` (the eight branches for the tour's target),
    ``euler.png`` (the intermediate frames of zy'x''), ``enu.png`` (an ENU frame on the
    Earth), ``puma560.gif`` (a 20-frame joint trajectory) and, in a source checkout, the real
    GPS station's ``gnss_sky.png`` and ``gnss_enu.png``. Needs matplotlib.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = [_save(make(), out / name) for name, make in FIGURES.items()]
    paths += [_save(fig, out / name) for name, fig in gnss_figures().items()]
    return [*paths, _puma_gif(out)]


def _save(fig: Any, path: Path) -> Path:
    """``fig`` written to ``path`` whole or not at all (:func:`posekit.plot.save`): a tour
    interrupted while it draws (Ctrl-C, SIGTERM, a full disk) leaves no half-written
    picture, and an existing one as it was."""
    from posekit import plot

    return plot.save(fig, path, dpi=DPI)


#: the tour's still figures by file name
FIGURES = {
    "frames.png": frames_figure,
    "puma560.png": puma_figure,
    "puma560_ik.png": puma_ik_figure,
    "euler.png": euler_figure,
    "enu.png": enu_figure,
}
