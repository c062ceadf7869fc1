"""Pictures of frames, transform chains and the Puma 560 (matplotlib, headless).

Every function builds on :class:`matplotlib.figure.Figure` (no pyplot state, no window), so
it runs on the Agg backend anywhere. Functions that draw into a 3D axes take ``ax=None``
(a new figure with one 3D axes is made) and return the axes; functions that make a whole
figure return the ``Figure``. Save with :func:`save` (or ``fig.savefig``). Triads follow the
usual colours: x red, y green, z blue. Nothing drawn modifies the caller's arrays.

Needs matplotlib: ``pip install posekit[plot]``. ``import posekit`` never loads it.
"""

from __future__ import annotations

try:
    import matplotlib  # noqa: F401  (checked here so the message names the extra)
except ImportError as exc:  # pragma: no cover - exercised in a subprocess test
    raise ImportError(
        "posekit.plot needs matplotlib, which is not installed: pip install posekit[plot]"
    ) from exc

from posekit.plot.animate import animate_trajectory
from posekit.plot.axes import color_key, equal_aspect, new_axes, new_figure, save
from posekit.plot.frames import draw_chain, draw_frame, draw_frames, draw_graph
from posekit.plot.robot import draw_robot, plot_ik_branches

__all__ = [
    "animate_trajectory",
    "color_key",
    "draw_chain",
    "draw_frame",
    "draw_frames",
    "draw_graph",
    "draw_robot",
    "equal_aspect",
    "new_axes",
    "new_figure",
    "plot_ik_branches",
    "save",
]
