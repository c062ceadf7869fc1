"""Axes helpers: a headless 3D axes, equal aspect from the drawn data, saving a figure."""

from __future__ import annotations

import errno
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit._files import replaced_atomically
from posekit.errors import InputError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: A ``mpl_toolkits.mplot3d.axes3d.Axes3D`` (mplot3d ships no type information).
Axes3D = Any

__all__ = [
    "Axes3D",
    "check_dpi",
    "color_key",
    "equal_aspect",
    "express_in",
    "new_axes",
    "new_figure",
    "save",
    "screen_points",
]


def new_figure(figsize: tuple[float, float] = (5.0, 5.0), dpi: float = 100.0) -> Figure:
    """A :class:`~matplotlib.figure.Figure` outside pyplot (garbage-collected, no window).

    ``figsize``: (width, height) in inches, finite and > 0; ``dpi`` finite and > 0 (else
    ``InputError``: matplotlib took a zero size or dpi and failed only when drawing)."""
    from matplotlib.figure import Figure

    check_figsize(figsize)
    check_dpi(dpi)
    return Figure(figsize=figsize, dpi=dpi, layout="constrained")


def check_figsize(figsize: Any) -> None:
    """Refuse a figure size that is not two finite numbers of inches > 0."""
    try:
        size = np.asarray(figsize, dtype=float)
        ok = size.shape == (2,) and bool(np.all(np.isfinite(size)) and np.all(size > 0))
    except (TypeError, ValueError):
        ok = False
    if not ok or isinstance(figsize, str):
        raise InputError(f"expected figsize as (width, height) in inches, finite and > 0, "
                         f"got {figsize!r}")  # fmt: skip


def new_axes(ax: Any = None, *, figsize: tuple[float, float] = (5.0, 5.0)) -> Axes3D:
    """``ax`` itself when it is a 3D axes; ``None`` makes a new figure with one 3D axes.

    Anything else raises ``TypeError`` (a 2D axes cannot show a frame).
    """
    import mpl_toolkits.mplot3d  # type: ignore[import-untyped]  # noqa: F401  (the "3d" projection)

    if ax is None:
        return new_figure(figsize).add_subplot(projection="3d")
    if getattr(ax, "name", None) != "3d":
        raise TypeError(
            "expected a 3D axes (fig.add_subplot(projection='3d')) or None, "
            f"got {type(ax).__name__}"
        )
    return ax


def drawn_points(ax: Axes3D) -> np.ndarray:
    """Every vertex of the axes' lines and the anchor of its texts, ``(k, 3)`` (finite only)."""
    parts = [np.column_stack(line.get_data_3d()) for line in ax.lines]
    parts += [np.asarray(t.get_position_3d(), dtype=float)[None] for t in ax.texts]
    if not parts:
        return np.zeros((0, 3))
    pts = np.concatenate([np.asarray(p, dtype=float).reshape(-1, 3) for p in parts])
    return pts[np.all(np.isfinite(pts), axis=1)]


def equal_aspect(ax: Axes3D, points: Any = None, *, margin: float = 0.08) -> Axes3D:
    """One length unit looks the same along x, y and z, so frames look orthogonal.

    Sets a cube of limits around ``points (k, 3)`` (default: everything drawn so far,
    see :func:`drawn_points`) with ``margin`` of its side added, and a ``(1, 1, 1)`` box
    aspect. With nothing finite drawn the cube is ``[-1, 1]^3``. Returns ``ax``.
    """
    pts = drawn_points(ax) if points is None else _points3(points)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if len(pts) == 0:
        centre, half = np.zeros(3), 1.0
    else:
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        centre, half = (lo + hi) / 2.0, float(np.max(hi - lo)) / 2.0
        half = half * (1.0 + 2.0 * margin) if half > 0 else 1.0
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1.0, 1.0, 1.0), zoom=0.9)  # room for the z label inside the figure
    return ax


def _points3(points: Any) -> np.ndarray:
    """``(k, 3)`` floats from one point ``(3,)`` or any ``(..., 3)`` (nothing: ``(0, 3)``); other
    shapes are refused (``(3, 2)`` reshaped to ``(2, 3)`` would be two wrong points)."""
    try:
        arr = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected points as numbers of shape (k, 3), got {points!r}") from None
    if arr.size == 0:
        return np.zeros((0, 3))
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise InputError(f"expected points of shape (k, 3) (x, y, z), got shape {arr.shape}")
    return arr.reshape(-1, 3)


def express_in(ax: Axes3D, frame: str | None) -> None:
    """Claim ``ax`` for coordinates expressed in ``frame`` (labelling its axes the first time).

    The axes remember their frame: drawing something expressed in another named frame raises
    ``FrameError`` before anything is drawn, the plotting form of the index cancellation.
    ``None`` (an unlabelled pose) is accepted anywhere.
    """
    if frame is None:
        return
    shown = getattr(ax, "_posekit_frame", None)
    if shown is None:
        ax._posekit_frame = frame
        label_axes(ax, frame)
    elif shown != frame:
        from posekit.errors import FrameError
        from posekit.groups._labels import monogram

        raise FrameError(
            f"these axes show coordinates in {shown!r}, but this pose is expressed in "
            f"{frame!r}: express it in {shown!r} first (e.g. {monogram((shown, frame))} @ X), "
            "or draw it on new axes"
        )


def label_axes(ax: Axes3D, frame: str | None, unit: str = "m") -> None:
    """Axis labels ``x [m]`` ..., naming the frame the coordinates are expressed in."""
    where = f" in {frame}" if frame else ""
    for axis, name in zip((ax.set_xlabel, ax.set_ylabel, ax.set_zlabel), "xyz", strict=True):
        axis(f"{name} [{unit}]{where}", fontsize=8)
    ax.tick_params(labelsize=7)


def color_key(target: Any, *, fontsize: float = 7.0) -> Any:
    """A legend saying what the triads' colours mean: x red, y green, z blue.

    ``target``: a 3D axes (the key in its upper left corner) or a ``Figure`` with several
    panels (one key along the bottom). Returns the legend.
    """
    from matplotlib.lines import Line2D

    from posekit.plot.frames import AXIS_COLORS

    handles = [
        Line2D([], [], color=c, lw=2.0, label=f"{n} axis")
        for n, c in zip("xyz", AXIS_COLORS, strict=True)
    ]
    if hasattr(target, "get_proj"):  # one 3D axes
        return target.legend(handles=handles, loc="upper left", fontsize=fontsize, frameon=False)
    return target.legend(handles=handles, loc="lower center", ncol=3, fontsize=fontsize,
                         frameon=False)  # fmt: skip


def screen_points(ax: Axes3D, points: Any) -> np.ndarray:
    """Where the 3D ``points (k, 3)`` land on the axes' picture, ``(k, 2)`` in the projection's
    normalised units (after the limits and view are set): to check that two drawn things do
    not fall onto one another from the viewpoint."""
    from mpl_toolkits.mplot3d import proj3d

    p = _points3(points)
    x, y, _ = proj3d.proj_transform(p[:, 0], p[:, 1], p[:, 2], ax.get_proj())
    return np.column_stack([x, y])


def save(fig: Any, path: Any, *, dpi: float = 100.0) -> Path:
    """Write ``fig`` to ``path`` whole or not at all (an interrupted or failed save leaves no
    half-written file, and an existing one as it was); the format from the suffix
    (matplotlib's ``savefig.format`` without one, written at ``path`` itself), parents
    created; returns the path.

    ``fig``: a ``Figure``, or an axes (what the ``draw_*`` functions return: its figure is
    saved). Checked before anything is written or created: ``dpi`` a finite number > 0
    (``InputError``), a format matplotlib writes (``InputError`` listing them), ``path`` not
    a folder (``IsADirectoryError``).
    """
    import matplotlib
    from matplotlib.backend_bases import FigureCanvasBase, get_registered_canvas_class

    figure = _figure_of(fig)
    check_dpi(dpi)
    out = Path(path)
    kind = (out.suffix[1:] or str(matplotlib.rcParams["savefig.format"])).lower()
    if get_registered_canvas_class(kind) is None:
        known = ", ".join(sorted(FigureCanvasBase.get_supported_filetypes()))
        raise InputError(f"cannot save {out.name!r}: matplotlib writes no {kind!r} files "
                         f"(its formats: {known})")  # fmt: skip
    if out.is_dir():
        raise IsADirectoryError(errno.EISDIR, "expected a file name for the figure, got a folder",
                                str(out))  # fmt: skip
    out.parent.mkdir(parents=True, exist_ok=True)
    with replaced_atomically(out, suffix=out.suffix) as tmp:
        figure.savefig(tmp, dpi=dpi, format=kind)
    return out


def _figure_of(target: Any) -> Figure:
    """The ``Figure`` itself, or the one an axes (or a subfigure) belongs to; else TypeError."""
    from matplotlib.figure import Figure

    seen = target
    for _ in range(8):  # axes -> (sub)figure -> figure
        if isinstance(seen, Figure):
            return seen
        seen = getattr(seen, "figure", None)
    raise TypeError(
        f"expected a matplotlib Figure (or an axes of one) to save, got {type(target).__name__}"
    )


def check_dpi(dpi: Any) -> None:
    """Refuse a resolution that is not a finite number of dots per inch > 0."""
    number = isinstance(dpi, int | float | np.integer | np.floating) and not isinstance(dpi, bool)
    if not (number and np.isfinite(dpi) and dpi > 0):
        raise InputError(f"expected dpi as a finite number > 0 (dots per inch), got {dpi!r}")
