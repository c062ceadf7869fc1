"""Screw vs decoupled interpolation of the same two poses, side by side (docs/lie.md).

``method="screw"`` follows the one-parameter subgroup ``X0 exp(t log(X0⁻¹ X1))``: one constant
twist, the origin on a helix about the screw axis. ``method="decoupled"`` slerps the rotation
and moves the origin on the straight chord. Both have the same rotations at every ``t``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.errors import InputError
from posekit.groups import SE3
from posekit.plot.axes import equal_aspect, express_in, new_figure
from posekit.plot.frames import _triad, as_pose, auto_length, check_length

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_interpolation"]

#: The two methods drawn, with their panel titles.
_METHODS = (("screw", "screw (ScLERP): X0 exp(t log(X0⁻¹X1))"),
            ("decoupled", "decoupled: slerp + straight line"))  # fmt: skip


def _path(X0: SE3, X1: SE3, method: str, n: int) -> np.ndarray:
    """``(n, 4, 4)`` poses along ``method`` (read only by the drawing)."""
    return X0.interpolate(X1, np.linspace(0.0, 1.0, n), method=method).as_matrix()


def _screw_axis(X0: SE3, X1: SE3, origins: np.ndarray) -> np.ndarray | None:
    """Two points ``(2, 3)`` of the screw axis spanning the drawn ``origins (k, 3)``, in the
    reference frame; None for a pure translation (no axis). The axis of ``log(X0⁻¹ X1) = (ω,
    v)`` passes through ``ω × v / |ω|²`` along ω (Modern Robotics §3.3.2), in X0's frame."""
    xi = (X0.inv() @ X1).log()
    w, v = xi[:3], xi[3:]
    s = float(w @ w)
    if s < 1e-12:
        return None
    u, q = w / np.sqrt(s), np.cross(w, v) / s
    along = (X0.inv().apply(origins) - q) @ u
    ends = q + np.outer([along.min() - 0.2, along.max() + 0.2], u)
    return np.asarray(X0.apply(ends))


def _pose(X: Any, name: str) -> SE3:
    """An SE3 / SO3 as :func:`as_pose` takes it, or a ``(4, 4)`` matrix (checked by
    ``SE3.from_matrix``)."""
    if isinstance(X, np.ndarray | list | tuple):
        return SE3.from_matrix(X)
    return as_pose(X, name)


def plot_interpolation(
    X0: Any,
    X1: Any,
    *,
    steps: int = 9,
    length: float | None = None,
    figsize: tuple[float, float] = (10.0, 5.0),
) -> Figure:
    """A figure of two 3D panels: the same ``X0 → X1`` by ``method="screw"`` and
    ``"decoupled"`` (``steps`` frames each, the origins' paths drawn, and in the screw panel
    the screw axis dashed). ``X0``, ``X1``: single SE3 (or 4×4 arrays) in one reference frame,
    which labels the axes. ``steps``: an integer >= 2. Returns the ``Figure``."""
    X0, X1 = _pose(X0, "X0"), _pose(X1, "X1")
    if X0.shape != () or X1.shape != ():
        raise InputError(f"expected two single poses, got batch shapes {X0.shape} and {X1.shape}")
    if isinstance(steps, bool) or not (isinstance(steps, int | np.integer) and steps >= 2):
        raise InputError(f"expected steps as an int >= 2, got {steps!r}")
    check_length(length)
    fig = new_figure(figsize)
    paths = [_path(X0, X1, m, steps) for m, _ in _METHODS]
    fine = [_path(X0, X1, m, 80)[:, :3, 3] for m, _ in _METHODS]
    size = auto_length(np.concatenate([p[:, :3, 3] for p in paths])) if length is None else length
    for k, ((method, title), M, line) in enumerate(zip(_METHODS, paths, fine, strict=True)):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        express_in(ax, X0.frames[0] if X0.frames else None)  # "x [m] in A"
        for i, m in enumerate(M):
            end = i in (0, len(M) - 1)
            text = ("X0" if i == 0 else "X1") if end else ""
            _triad(ax, m, f"{method}[{i}]", size, 2.0 if end else 1.0, 1.0 if end else 0.7, text)
        ax.plot(*line.T, color="0.3", lw=1.0, gid=f"path:{method}")
        if method == "screw":
            axis = _screw_axis(X0, X1, line)
            if axis is not None:
                ax.plot(*axis.T, color="purple", ls="--", lw=1.0, gid="screw-axis")
        ax.set_title(title, fontsize=9)
        equal_aspect(ax)
    return fig
