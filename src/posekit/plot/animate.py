"""An animation of a joint trajectory, written frame by frame to a GIF (Pillow) or an MP4.

The figure is built once; each trajectory sample only moves the link line (and the triads),
so the cost is one render per sample. Frames = samples: bounded by the trajectory.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from posekit._files import replaced_atomically
from posekit.errors import InputError
from posekit.kinematics import Robot
from posekit.plot.axes import check_dpi, equal_aspect, express_in, new_axes
from posekit.plot.frames import AXIS_COLORS, check_length
from posekit.plot.robot import chain_points, check_robot

__all__ = ["animate_trajectory"]


def _writer(path: Path, fps: int) -> Any:
    """The matplotlib writer for ``path``'s suffix (``.gif`` Pillow, ``.mp4`` ffmpeg)."""
    from matplotlib import animation

    suffix = path.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise RuntimeError(
                f"cannot write {path}: MP4 needs ffmpeg, and matplotlib finds no ffmpeg writer "
                "(install ffmpeg, or save as .gif, which needs only Pillow)"
            )
        return animation.FFMpegWriter(fps=fps)
    raise InputError(f"expected an animation path ending in .gif or .mp4, got {path.name!r}")


def check_fps(fps: Any) -> None:
    """Refuse anything but a finite number of frames per second > 0 (numpy numbers included)."""
    number = isinstance(fps, int | float | np.integer | np.floating) and not isinstance(fps, bool)
    if not (number and fps > 0 and np.isfinite(fps)):
        raise InputError(f"expected fps > 0 (frames per second), got {fps!r}")


def _trajectory(robot: Robot, q: Any, degrees: bool) -> np.ndarray:
    traj = np.array(q, dtype=np.float64)  # a copy: the caller's array is never touched
    if traj.ndim != 2 or traj.shape[1] != robot.n or traj.shape[0] < 1:
        raise InputError(
            f"expected a joint trajectory of shape (N, {robot.n}) with N >= 1, got {traj.shape}"
        )
    if not np.all(np.isfinite(traj)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(traj), axis=1))[0])
        raise InputError(f"expected finite joint angles, got NaN or inf in row {bad}")
    return robot.joint_array(traj, degrees)  # degrees: revolute joints only (prismatic in m)


def animate_trajectory(
    robot: Robot,
    q: Any,
    path: Any,
    *,
    degrees: bool = False,
    fps: int = 10,
    dpi: float = 80.0,
    frames: bool = True,
    length: float = 0.1,
    figsize: tuple[float, float] = (4.0, 4.0),
) -> Path:
    """Animate ``robot`` (any :class:`~posekit.kinematics.Robot`: a DH table or a URDF chain)
    along ``q (N, n)`` and write it to ``path`` (one frame per row).

    ``.gif`` is written with Pillow (``matplotlib.animation.PillowWriter``); ``.mp4`` needs an
    ffmpeg writer (``RuntimeError`` naming the fix when there is none); another suffix raises
    ``ValueError``. The axes cover the whole trajectory (fixed limits, equal aspect).
    ``degrees=True``: revolute joints in degrees (prismatic ones stay in metres).
    ``frames=True`` draws the tool frame as a triad. Parent folders are created. Note that
    Pillow merges identical consecutive frames of a GIF. Returns the path.
    """
    robot = check_robot(robot)  # any serial chain: DH tables and URDF chains alike
    check_fps(fps)
    check_dpi(dpi)
    check_length(length)
    traj = _trajectory(robot, q, degrees)
    out = Path(path)
    writer = _writer(out, fps)
    pts = chain_points(robot, traj)  # (N, k, 3)
    tools = robot.fk_matrix(traj)  # (N, 4, 4)
    ax = new_axes(figsize=figsize)
    fig = ax.get_figure()
    (links,) = ax.plot(*pts[0].T, color="0.3", lw=4, marker="o", ms=4, gid="links")
    triad = [ax.plot([], [], [], color=c, lw=2)[0] for c in AXIS_COLORS] if frames else []
    tips = tools[:, None, :3, 3] + length * np.moveaxis(tools[:, :3, :3], -1, -2)  # (N, 3, 3)
    equal_aspect(ax, np.concatenate([pts.reshape(-1, 3), tips.reshape(-1, 3)]))
    express_in(ax, (robot.fk(traj[0]).frames or (None,))[0])
    out.parent.mkdir(parents=True, exist_ok=True)
    # a failed job leaves no half file (the writer picks its format from the suffix)
    with replaced_atomically(out, suffix=out.suffix) as tmp, writer.saving(fig, str(tmp), dpi):
        for i in range(len(traj)):
            links.set_data_3d(*pts[i].T)
            for j, line in enumerate(triad):
                line.set_data_3d(*np.stack([tools[i, :3, 3], tips[i, j]], axis=1))
            ax.set_title(f"{robot.name or 'robot'}: sample {i + 1}/{len(traj)}", fontsize=8)
            writer.grab_frame()
    return out
