"""Pictures of motion: a joint trajectory against time with its limits, a Cartesian path
with frames along it.

Lines carry ``gid`` names for tests and callers: ``"joint:<q|qd|qdd>:<j>"`` for the curves,
``"limit:<q|qd|qdd>:<j>:<lo|hi>"`` for the dashed limits, ``"path"`` for the Cartesian
polyline, and the triads the ``"frame:..."`` gids of :func:`posekit.plot.draw_frames`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from posekit._files import replaced_atomically
from posekit._options import flag
from posekit.errors import InputError
from posekit.groups import SE3
from posekit.kinematics import Robot
from posekit.plot.axes import Axes3D, check_dpi, equal_aspect, express_in, new_axes, new_figure
from posekit.plot.frames import auto_length, check_length, draw_frames
from posekit.trajectory import JointTrajectory

__all__ = ["animate_ik_path", "plot_cartesian_path", "plot_joint_trajectory"]

_ROWS = (("q", "position", ""), ("qd", "velocity", "/s"), ("qdd", "acceleration", "/s²"))


def _limit_rows(qlim: Any, vmax: Any, amax: Any, n: int) -> dict[str, np.ndarray | None]:
    out: dict[str, np.ndarray | None] = {"q": None, "qd": None, "qdd": None}
    if qlim is not None:
        lim = _numbers(qlim, "qlim")
        if lim.shape != (2, n):
            raise InputError(f"expected qlim of shape (2, {n}), got {lim.shape}")
        out["q"] = lim
    for key, name, v in (("qd", "vmax", vmax), ("qdd", "amax", amax)):
        if v is not None:
            m = _numbers(v, name)
            if m.shape not in ((), (n,)):
                raise InputError(f"expected {name} of shape () or ({n},), got {m.shape}")
            m = np.broadcast_to(m, (n,))
            out[key] = np.stack([-m, m])
    return out


def _numbers(x: Any, name: str) -> np.ndarray:
    try:
        return np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected {name} as numbers, got {x!r}") from None


def plot_joint_trajectory(
    traj: JointTrajectory, *, qlim: Any = None, vmax: Any = None, amax: Any = None,
    degrees: bool = False, names: Sequence[str] | None = None, robot: Robot | None = None,
) -> Any:  # fmt: skip
    """``q``, ``q̇``, ``q̈`` against time (three rows), one colour per joint, the limits
    (``qlim (2, n)``, ``vmax``, ``amax``, radians and metres) dashed in the joint's colour.
    ``degrees=True`` shows degrees. ``robot`` (the :class:`~posekit.kinematics.Robot` the
    trajectory moves) gives each joint its unit: its prismatic joints stay in metres with
    ``degrees=True`` and are labelled "[m]"; its joint names and finite limits are the
    defaults of ``names`` and ``qlim``. Without ``robot`` every joint is taken as revolute.
    Returns the Figure."""
    if not isinstance(traj, JointTrajectory):
        raise TypeError(f"expected a JointTrajectory, got {type(traj).__name__}")
    n, degrees = traj.n, flag(degrees, "degrees")
    revolute = _revolute_joints(robot, n)
    if names is None and robot is not None:
        names = robot.joint_names
    if isinstance(names, str):  # "q1" would be two joints named "q" and "1"
        raise TypeError(
            f"expected names as a sequence of {n} joint names, got the string {names!r}"
        )
    labels = list(names) if names is not None else [f"q{j + 1}" for j in range(n)]
    if len(labels) != n:
        raise InputError(f"expected {n} joint names, got {len(labels)}")
    if not revolute.all():  # a unit per joint: the legend says which are in metres
        labels = [f"{s} [m]" if not r else s for s, r in zip(labels, revolute, strict=True)]
    if qlim is None and robot is not None:
        qlim = robot.qlim
    limits = _limit_rows(qlim, vmax, amax, n)
    scale = np.where(revolute, 180.0 / np.pi if degrees else 1.0, 1.0)
    angle = "deg" if degrees else "rad"
    unit = angle if revolute.all() else "m" if not revolute.any() else f"{angle} or m"
    fig = new_figure(figsize=(7.0, 7.0))
    fig.set_layout_engine("constrained")
    axes = fig.subplots(3, 1, sharex=True)
    colors = [f"C{j % 10}" for j in range(n)]
    for ax, (key, title, per) in zip(axes, _ROWS, strict=True):
        data = getattr(traj, key) * scale
        for j in range(n):
            ax.plot(traj.t, data[:, j], color=colors[j], label=labels[j], gid=f"joint:{key}:{j}")
            lim = limits[key]
            if lim is not None:
                for side, val in zip(("lo", "hi"), lim[:, j] * scale[j], strict=True):
                    if np.isfinite(val):  # an unlimited joint has no line to draw
                        ax.axhline(val, color=colors[j], linestyle="--", linewidth=0.8,
                                   gid=f"limit:{key}:{j}:{side}")  # fmt: skip
        ax.set_ylabel(f"{title} [{unit}{per}]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize="small", ncol=min(n, 6))
    axes[-1].set_xlabel("t [s]")
    return fig


def _revolute_joints(robot: Robot | None, n: int) -> np.ndarray:
    """``(n,)`` bool: which joints are revolute (all, without a robot)."""
    if robot is None:
        return np.ones(n, dtype=bool)
    if not isinstance(robot, Robot):
        raise TypeError(f"expected robot as a posekit Robot, got {type(robot).__name__}")
    if robot.n != n:
        raise InputError(f"expected a robot of {n} joints (the trajectory's), got {robot.n}")
    return np.asarray(robot.revolute, dtype=bool)


def plot_cartesian_path(
    X: Any, ax: Any = None, *, frames: int = 8, length: float | None = None,
    color: str = "k", fit: bool = True,
) -> Axes3D:  # fmt: skip
    """The origin's path of poses ``X (T,)`` as a line and ``frames`` triads along it
    (evenly spaced, both ends included, the ends labelled). A labelled path claims the axes
    for its reference frame (axis labels ``x [m] in world``; axes showing another frame refuse
    it with ``FrameError`` before anything is drawn, ``frames=0`` too). ``fit``: rescale the
    axes to everything drawn (:func:`~posekit.plot.equal_aspect`), as every ``draw_*``
    function does. Returns the 3D axes."""
    _check_path(X)
    if isinstance(frames, bool) or not isinstance(frames, int | np.integer) or frames < 0:
        raise InputError(f"expected frames as an integer ≥ 0 (triads drawn), got {frames!r}")
    check_length(length)
    ax = new_axes(ax)
    express_in(ax, X.frames[0] if X.frames else None)  # before the line: a refusal draws nothing
    p = X.as_matrix()[:, :3, 3]
    ax.plot(p[:, 0], p[:, 1], p[:, 2], color=color, linewidth=2.0, gid="path")
    if frames:
        k = np.unique(np.linspace(0, len(X) - 1, min(frames, len(X))).round().astype(int))
        L = auto_length(p) * 0.5 if length is None else length
        body = X.frames[1] if X.frames else "X"
        labels = [f"{body}[{i}]" if i in (k[0], k[-1]) else "" for i in k]  # ends only
        draw_frames(X[k], ax, labels=labels, length=L, fit=False)
    return equal_aspect(ax) if fit else ax


def animate_ik_path(
    robot: Any, X: Any, path: Any, *, q_start: Any = None, fps: int = 10, dpi: float = 80.0,
    figsize: tuple[float, float] = (4.0, 4.0),
) -> Path:  # fmt: skip
    """Animate ``robot`` following the Cartesian path ``X (T,)`` (IK along it,
    :func:`posekit.kinematics.path.ik_path`) to ``path`` (.gif or .mp4): the tool's path
    drawn whole, the arm per sample, the title naming the IK branch (the robot's own names:
    ``BRANCHES`` for the Puma 560, ``UR_BRANCHES`` for a UR; "solved (numeric IK)" for a robot
    without a closed form) and marking samples without a solution. ``fps`` > 0. Returns the
    path."""
    from posekit.kinematics.path import ik_path
    from posekit.plot.animate import _writer, check_fps
    from posekit.plot.robot import chain_points

    check_fps(fps)
    check_dpi(dpi)
    _check_path(X)
    res = ik_path(robot, X, q_start)
    labels = _branch_labels(robot, X)
    out = Path(path)
    writer = _writer(out, fps)
    good = res.success
    q = np.where(good[:, None], res.q, np.nan)
    q_ok = np.where(good[:, None], q, q[np.argmax(good)] if good.any() else 0.0)
    pts = chain_points(robot, q_ok)  # (T, k, 3)
    ax = new_axes(figsize=figsize)
    express_in(ax, X.frames[0] if X.frames else None)  # "x [m] in S0", as animate_trajectory
    fig = ax.get_figure()
    p = X.as_matrix()[:, :3, 3]
    ax.plot(p[:, 0], p[:, 1], p[:, 2], color="tab:orange", lw=1.5, gid="path")
    (links,) = ax.plot(*pts[0].T, color="0.3", lw=4, marker="o", ms=4, gid="links")
    equal_aspect(ax, np.concatenate([pts.reshape(-1, 3), p]))
    out.parent.mkdir(parents=True, exist_ok=True)
    with replaced_atomically(out, suffix=out.suffix) as tmp, writer.saving(fig, str(tmp), dpi):
        for i in range(len(q)):
            links.set_data_3d(*pts[i].T)
            b = int(res.branch[i])
            if not good[i]:
                what = f"no solution ({res.reason[i]})"
            else:  # numeric IK has no branches (-1)
                what = labels[b] if 0 <= b < len(labels) else "solved (numeric IK)"
            ax.set_title(f"sample {i + 1}/{len(q)}: {what}", fontsize=8)
            writer.grab_frame()
    return out


def _check_path(X: Any) -> None:
    """Refuse anything but an SE3 of shape ``(T,)``, ``T >= 1``, saying what came."""
    if not isinstance(X, SE3) or len(X.shape) != 1 or len(X) < 1:
        got = f"an SE3 of shape {X.shape}" if isinstance(X, SE3) else type(X).__name__
        raise InputError(f"expected the path as an SE3 of shape (T,) with T >= 1, got {got}")


def _branch_labels(robot: Any, X: SE3) -> tuple[str, ...]:
    """The names of ``robot``'s closed-form branch slots (Puma 560 and UR name them apart),
    from the result type of its ``ik`` (none for numeric IK)."""
    if not callable(getattr(robot, "ik", None)):
        return ()
    return tuple(getattr(robot.ik(X[0].as_matrix()), "branches", ()))
