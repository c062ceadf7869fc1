"""Any serial chain (:class:`Robot`: DH tables, URDFs, the Puma 560) at a configuration, and
the eight IK branches of a closed form.

Links are thick lines through the link frame origins (``S0, S1, ..., Sn`` for DH; the URDF's
link names) from :meth:`Robot.fk_all` and, with a tool, on to the tool point (:meth:`Robot.fk`);
the line's ``gid`` is ``"links"``, so its last vertex is the drawn end-effector.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.errors import InputError
from posekit.groups import SE3
from posekit.kinematics import Robot
from posekit.plot.axes import (
    Axes3D,
    color_key,
    equal_aspect,
    express_in,
    new_axes,
    new_figure,
)
from posekit.plot.frames import check_length, draw_frame, draw_frames

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["chain_points", "draw_robot", "plot_ik_branches"]


def check_robot(robot: Any) -> Robot:
    if not isinstance(robot, Robot):
        raise TypeError(
            f"expected a Robot or DHRobot (e.g. posekit.puma560()), got {type(robot).__name__}"
        )
    return robot


def _configuration(robot: Robot, q: Any, degrees: bool) -> np.ndarray:
    """One finite configuration ``(n,)`` in radians (revolute joints), a new array (NaN would
    draw the base point alone: an empty picture instead of a refusal)."""
    arr = np.array(q, dtype=np.float64)  # a copy: the caller's array is never touched
    if arr.shape != (robot.n,):
        raise InputError(f"expected one configuration q of shape ({robot.n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise InputError(f"expected finite joint values q, got {arr[bad]} for joint {bad + 1}")
    return robot.joint_array(arr, degrees)


def chain_points(robot: Robot, q: Any, *, degrees: bool = False) -> np.ndarray:
    """The drawn link vertices ``(..., n + 1 [+ 1], 3)``: base origin, ``S1 .. Sn``, tool point.

    ``q (..., n)`` batches; the tool point is added only when the robot has a tool.
    """
    frames = robot.fk_all(q, degrees=degrees)
    p = [X.translation for X in frames]
    base = np.zeros(3) if robot.base is None else robot.base[:3, 3]
    pts = [np.broadcast_to(base, p[0].shape), *p]
    if robot.tool is not None:
        pts.append(robot.fk(q, degrees=degrees).translation)
    return np.stack(pts, axis=-2)


def _base_frame(robot: Robot) -> SE3:
    M = np.eye(4) if robot.base is None else robot.base
    return SE3.from_matrix(M, frames=(robot.frames[0], robot.root))


def draw_robot(
    robot: Robot,
    q: Any,
    ax: Any = None,
    *,
    degrees: bool = False,
    frames: bool = False,
    frame_labels: bool = True,
    length: float | None = None,
    color: str = "0.3",
    linewidth: float = 5.0,
    linestyle: str = "-",
    alpha: float = 1.0,
    fit: bool = True,
) -> Axes3D:
    """Draw ``robot`` at one configuration ``q (n,)`` (radians, or ``degrees=True``; NaN or
    inf is refused with ``InputError``).

    The links are one thick line (``gid`` ``"links"``) through the base origin, the DH frame
    origins ``S1 .. Sn`` and, with a tool, the tool point. ``frames=True`` also draws
    ``S0 .. Sn`` as triads (``length`` default 0.1 m; ``gid`` ``"frame:Si:x"`` ...), named
    unless ``frame_labels=False``.
    Returns the axes.
    """
    robot = check_robot(robot)
    q = _configuration(robot, q, degrees)
    check_length(length)
    ax = new_axes(ax)
    express_in(ax, (robot.fk(q).frames or (None,))[0])
    pts = chain_points(robot, q)
    ax.plot(*pts.T, color=color, lw=linewidth, ls=linestyle, alpha=alpha, solid_capstyle="round",
            marker="o", ms=linewidth, gid="links")  # fmt: skip
    if frames:
        size = 0.1 if length is None else length
        poses = [_base_frame(robot), *robot.fk_all(q)]  # one call: coinciding origins share a label
        names = None if frame_labels else [""] * len(poses)
        draw_frames(poses, ax, labels=names, length=size, fit=False)
    return equal_aspect(ax) if fit else ax


def _branch_title(result: Any, b: int) -> str:
    valid, within = bool(result.valid[b]), bool(result.within_limits[b])
    status = (
        "invalid" if not valid else "valid, within limits" if within else "valid, outside limits"
    )
    flags = [name for name, on in (
        ("shoulder", result.singular_shoulder), ("elbow", result.singular_elbow),
        ("wrist", result.singular_wrist[b]),
    ) if valid and bool(on)]  # fmt: skip
    sing = f"\nsingular: {', '.join(flags)}" if flags else ""
    return f"{b}: {result.branches[b]}\n{status}{sing}"


def _small_axes(ax: Axes3D) -> None:
    """A panel's axis names (``x [m]``...) and three readable ticks per axis (7 pt)."""
    from matplotlib.ticker import MaxNLocator

    for axis, name in ((ax.xaxis, "x"), (ax.yaxis, "y"), (ax.zaxis, "z")):
        axis.set_major_locator(MaxNLocator(3))
        axis.set_label_text(f"{name} [m]", fontsize=7)
        axis.labelpad = -4
    ax.tick_params(labelsize=7, pad=-1)


def plot_ik_branches(
    robot: Any,
    X: Any,
    *,
    q_ref: Any = None,
    frames: bool = True,
    figsize: tuple[float, float] = (12.0, 6.5),
) -> Figure:
    """All eight closed-form IK branches of ``robot.ik(X)`` for one target pose, side by side.

    A 2 x 4 figure of 3D axes in branch order (``PumaIKResult.branches``), each titled with
    its branch, validity (``valid``, ``within_limits``) and singular flags; the target frame
    is drawn in every panel, and with ``frames=True`` (default) every DH frame (the wrist
    flip shows only in them). Valid branches outside the limits are drawn dashed in orange,
    invalid ones (unreachable pose) show only the target and the text "no solution" (a target
    with NaN or inf is refused: ``InputError``). All
    panels share one cube of limits. Needs a robot whose ``ik`` returns all branches
    (:class:`posekit.Puma560`). Returns the figure.
    """
    robot = check_robot(robot)
    if not hasattr(robot, "ik"):
        raise TypeError(
            f"expected a robot with closed-form ik() (posekit.puma560()), got {robot!r}"
        )
    result = robot.ik(X, q_ref=q_ref)
    if result.q.shape != (8, 6):
        raise InputError(f"expected one target pose, got a batch of shape {result.q.shape[:-2]}")
    T = X if isinstance(X, SE3) else SE3.from_matrix(X)
    if not np.all(np.isfinite(T.as_matrix())):  # not "no solution": there is no target
        raise InputError("expected a finite target pose, got NaN or inf: nothing to draw")
    base = np.zeros(3) if robot.base is None else robot.base[:3, 3]  # not the world origin
    pts = [T.translation[None], base[None]]
    pts += [chain_points(robot, q) for q, ok in zip(result.q, result.valid, strict=True) if ok]
    box = np.concatenate(pts)
    fig = new_figure(figsize)
    for b in range(8):
        ax = fig.add_subplot(2, 4, b + 1, projection="3d")
        if result.valid[b]:
            within = bool(result.within_limits[b])
            draw_robot(robot, result.q[b], ax, frames=frames, frame_labels=False, fit=False, linewidth=4.0,
                       color="0.3" if within else "tab:orange", linestyle="-" if within else "--")  # fmt: skip
        else:
            ax.text2D(0.5, 0.5, "no solution", transform=ax.transAxes, ha="center", color="tab:red")
        draw_frame(T, ax, label="target", length=0.12, linewidth=1.2, fit=False)
        ax.set_title(_branch_title(result, b), fontsize=8)
        _small_axes(ax)
        equal_aspect(ax, box)
    color_key(fig)
    n_valid, n_within = int(np.sum(result.valid)), int(np.sum(result.within_limits))
    fig.suptitle(f"{robot.name or 'robot'}: the eight IK branches of one target "
                 f"({n_valid} valid, {n_within} within limits)", fontsize=10)  # fmt: skip
    return fig
