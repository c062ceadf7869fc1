"""Frames as triads: one pose, a set, a whole :class:`FrameGraph`, a transform chain.

A triad of ``X_AB`` is drawn in A's coordinates: three segments from the origin ``p_AB``
along the columns of ``R_AB`` (x red, y green, z blue), labelled with the body frame B.
Each segment's ``gid`` is ``"frame:<name>:<axis>"`` so a test or a caller can find it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from posekit.errors import FrameError, InputError
from posekit.frames import FrameGraph
from posekit.groups import SE3, SO3
from posekit.plot.axes import Axes3D, equal_aspect, express_in, new_axes

__all__ = ["AXIS_COLORS", "draw_chain", "draw_frame", "draw_frames", "draw_graph"]

#: Colours of the x, y and z axes of a triad (the usual red, green, blue).
AXIS_COLORS = ("tab:red", "tab:green", "tab:blue")


def as_pose(X: Any, what: str = "a pose") -> SE3:
    """An ``SE3`` (as given) or an ``SO3`` as a pure rotation (origin 0); else ``TypeError``."""
    if isinstance(X, SE3):
        return X
    if isinstance(X, SO3):
        return SE3.from_rotation(X)
    raise TypeError(f"expected {what} as an SE3 or SO3, got {type(X).__name__}")


def check_length(length: Any) -> None:
    """Refuse a triad length that is not a finite number > 0 (``None``: the default applies);
    a negative one would draw every axis reversed, NaN nothing at all."""
    if length is None:
        return
    if isinstance(length, bool) or not isinstance(length, int | float | np.integer | np.floating):
        raise TypeError(f"expected the triad length as a number, got {length!r}")
    if not (np.isfinite(length) and length > 0):
        raise InputError(f"expected a finite triad length > 0, got {length!r}")


def auto_length(origins: np.ndarray) -> float:
    """Triad length: a quarter of the origins' largest extent, 1 when they coincide."""
    pts = origins[np.all(np.isfinite(origins), axis=-1)]
    span = float(np.max(np.ptp(pts, axis=0))) if len(pts) > 1 else 0.0
    return 0.25 * span if span > 0 else 1.0


def shared_labels(origins: np.ndarray, names: Sequence[str | None]) -> list[str | None]:
    """One label per place: frames whose origins coincide (to 1e-9 of the largest coordinate,
    at least 1e-9) share one text, ``"S0, S1"``, on the first of them, instead of overprinting
    each other; more than three there are ``"R[0], R[1], …, R[39] (40 frames)"`` (a line, not
    every name across the figure). Linear in the number of frames (origins are binned, not
    compared pairwise)."""
    merged: list[str | None] = list(names)
    scale = 1e-9 * max(1.0, float(np.max(np.abs(origins), initial=0.0, where=np.isfinite(origins))))
    with np.errstate(invalid="ignore"):
        cells = np.round(np.asarray(origins, dtype=float) / scale)
    groups: dict[tuple[float, ...], list[int]] = {}
    for i, cell in enumerate(cells.tolist()):
        if not merged[i] or not all(map(math.isfinite, cell)):  # no label, or nowhere to share
            continue
        groups.setdefault(tuple(cell), []).append(i)
    for members in groups.values():
        if len(members) > 1:
            texts = [str(merged[i]) for i in members]
            merged[members[0]] = ", ".join(texts) if len(texts) <= 3 else (
                f"{texts[0]}, {texts[1]}, …, {texts[-1]} ({len(texts)} frames)"
            )  # fmt: skip
            for i in members[1:]:
                merged[i] = None
    return merged


def crowded_labels(
    origins: np.ndarray, texts: Sequence[str | None], near: float = 0.12
) -> list[bool]:
    """Which labels go below their origin: a label whose origin lies within ``near`` of the
    origins' extent of the previous label's (``S6`` next to ``S4, S5``) goes under it, on
    the other side, so the two never overprint."""
    pts = np.asarray(origins, dtype=float).reshape(-1, 3)
    finite = np.all(np.isfinite(pts), axis=1)
    span = float(np.max(np.ptp(pts[finite], axis=0))) if finite.sum() > 1 else 0.0
    below, last, last_below = [False] * len(pts), None, False
    for i, text in enumerate(texts):
        if not text or not finite[i]:
            continue
        if last is not None and np.linalg.norm(pts[i] - pts[last]) <= near * span:
            below[i] = not last_below
        last, last_below = i, below[i]
    return below


def _triad(
    ax: Axes3D,
    M: np.ndarray,
    name: str | None,
    length: float,
    linewidth: float,
    alpha: float,
    text: str | None = None,
    below: bool = False,
) -> None:
    """Three segments (gid ``frame:<name>:<axis>``) for one ``(4, 4)`` matrix (read only), and
    the label ``text`` (default ``name``; ``""`` draws none) at its origin, above it or, with
    ``below``, under it."""
    o = M[:3, 3]
    for j, (axis, color) in enumerate(zip("xyz", AXIS_COLORS, strict=True)):
        tip = o + length * M[:3, j]
        ax.plot(*np.stack([o, tip], axis=1), color=color, lw=linewidth, alpha=alpha,
                gid=f"frame:{name or ''}:{axis}")  # fmt: skip
    text = name if text is None else text
    if text:
        ax.text(o[0], o[1], o[2], f" {text}", fontsize=8, gid=f"label:{name or text}",
                va="top" if below else "bottom")  # fmt: skip


def draw_frame(
    X: Any,
    ax: Any = None,
    *,
    label: str | None = None,
    length: float | None = None,
    linewidth: float = 2.0,
    alpha: float = 1.0,
    fit: bool = True,
) -> Axes3D:
    """Draw one frame ``X_AB`` (an SE3 or SO3 of batch shape ``()``) as a labelled triad.

    Parameters
    ----------
    X : SE3 or SO3, one element, finite (NaN or inf: ``InputError``); an SO3 is drawn at the
        origin.
    ax : 3D axes, optional (a new figure when ``None``).
    label : the text at the origin; default the body frame name ``X.frames[1]`` (none when
        unlabelled). ``""`` draws no text.
    length : axis length in the drawing's units (default 1).
    fit : rescale the axes to everything drawn (:func:`equal_aspect`).

    Returns the axes.
    """
    X = as_pose(X, "the frame")
    check_length(length)
    if X.shape != ():
        raise InputError(f"draw_frame draws one frame, got a batch of shape {X.shape}: "
                         "use draw_frames")  # fmt: skip
    M = X.as_matrix()
    if not np.all(np.isfinite(M)):  # one frame: NaN would draw nothing, not a frame
        raise InputError("draw_frame expected a finite pose, got NaN or inf (draw_frames skips "
                         "such elements of a batch)")  # fmt: skip
    ax = new_axes(ax)
    express_in(ax, X.frames[0] if X.frames else None)
    name = label if label is not None else (X.frames[1] if X.frames else None)
    _triad(ax, M, name, 1.0 if length is None else length, linewidth, alpha)
    return equal_aspect(ax) if fit else ax


def _poses(frames: Any) -> tuple[np.ndarray, list[str | None], str | None]:
    """Matrices ``(k, 4, 4)``, default labels and a common reference from a batch or a list."""
    if isinstance(frames, (SE3, SO3)):
        X = as_pose(frames)
        M = X.as_matrix().reshape(-1, 4, 4)
        child = X.frames[1] if X.frames else None
        names: list[str | None] = [child] if X.shape == () else [  # X[i] or X[i, j]: the index
            None if child is None else f"{child}[{', '.join(map(str, i))}]"
            for i in np.ndindex(X.shape)
        ]  # fmt: skip
        return M, names, X.frames[0] if X.frames else None
    if isinstance(frames, (str, bytes)) or not isinstance(frames, Sequence):
        raise TypeError(f"expected frames as an SE3/SO3 batch or a list of them, "
                        f"got {type(frames).__name__}")  # fmt: skip
    poses = [as_pose(X, f"frames[{i}]") for i, X in enumerate(frames)]
    if any(X.shape != () for X in poses):
        raise InputError("expected a list of single frames (batch shape ()), got batches: "
                         "pass one batched SE3 instead")  # fmt: skip
    refs = {X.frames[0] for X in poses if X.frames}
    if len(refs) > 1:
        raise FrameError(
            f"expected frames expressed in one reference frame, got {sorted(refs)}: express "
            "them in one frame first (a FrameGraph does this: draw_graph)"
        )
    M = np.stack([X.as_matrix() for X in poses]) if poses else np.zeros((0, 4, 4))
    names = [X.frames[1] if X.frames else None for X in poses]
    return M, names, refs.pop() if len(refs) == 1 else None


def draw_frames(
    frames: Any,
    ax: Any = None,
    *,
    labels: Sequence[str] | None = None,
    length: float | None = None,
    linewidth: float = 1.5,
    fit: bool = True,
) -> Axes3D:
    """Draw a set of frames: a batched SE3/SO3 (any batch shape) or a list of single ones.

    Labels default to each body frame name (``name[i]`` for the elements of a labelled
    batch, ``name[i, j]`` for a batch of shape ``(m, n)``: the index that picks the element).
    ``length`` defaults to a quarter of the origins' extent. Returns the axes.
    """
    M, names, ref = _poses(frames)
    check_length(length)
    if labels is not None:
        if len(labels) != len(M):
            raise InputError(f"expected {len(M)} labels (one per frame), got {len(labels)}")
        names = list(labels)
    ax = new_axes(ax)
    express_in(ax, ref)
    size = auto_length(M[:, :3, 3]) if length is None else length
    texts = shared_labels(M[:, :3, 3], names)
    below = crowded_labels(M[:, :3, 3], texts)
    for m, name, text, low in zip(M, names, texts, below, strict=True):
        _triad(ax, m, name, size, linewidth, 1.0, text or "", low)
    return equal_aspect(ax) if fit else ax


def _graph_root(graph: FrameGraph) -> str:
    bodies = {b for _, b in graph.edges}
    return next((f for f in graph.frames if f not in bodies), graph.frames[0])


def draw_graph(
    graph: FrameGraph,
    root: str | None = None,
    ax: Any = None,
    *,
    at: object = None,
    length: float | None = None,
    linewidth: float = 1.5,
    fit: bool = True,
) -> Axes3D:
    """Draw every frame of ``graph`` connected to ``root``, expressed in ``root``.

    Each frame ``F`` is the triad of ``graph.get(root, F, at=at)``; a thin dashed grey line
    joins each edge's reference origin to its body origin (``gid`` ``"edge:<A>:<B>"``).
    ``root`` defaults to a frame that is no edge's body. ``at``: one finite time for the
    stamped edges (required when there are any; NaN is an ``InputError``). Edges must hold
    single poses (a batched edge, or many times, raises ``ValueError``). Returns the axes.
    """
    if not isinstance(graph, FrameGraph):
        raise TypeError(f"expected a FrameGraph, got {type(graph).__name__}")
    if len(graph) == 0:
        raise InputError("the FrameGraph is empty: nothing to draw")
    check_length(length)
    if isinstance(at, float | np.floating) and not np.isfinite(at):  # stamped frames nowhere
        raise InputError(f"expected one finite time at=, got {at!r}")
    root = _graph_root(graph) if root is None else root
    group = next(g for g in graph.components() if root in g) if root in graph else set()
    names = [f for f in graph.frames if f in group] or [root]
    poses = [graph.get(root, f, at) for f in names]  # FrameError for an unknown root
    batched = [f for f, X in zip(names, poses, strict=True) if X.shape != ()]
    if batched:
        raise InputError(f"draw_graph draws one pose per frame, got batches for {batched}")
    origins = {f: X.translation for f, X in zip(names, poses, strict=True)}
    ax = new_axes(ax)
    express_in(ax, root)
    for A, B in graph.edges:
        if A in origins and B in origins:
            seg = np.stack([origins[A], origins[B]], axis=1)
            ax.plot(*seg, color="0.5", lw=0.8, ls="--", gid=f"edge:{A}:{B}")
    draw_frames(poses, ax, length=length, linewidth=linewidth, fit=False)
    return equal_aspect(ax) if fit else ax


def draw_chain(
    transforms: Sequence[Any],
    ax: Any = None,
    *,
    labels: Sequence[str] | None = None,
    length: float | None = None,
    linewidth: float = 1.5,
    fit: bool = True,
) -> Axes3D:
    """Draw the chain ``X_01, X_12, ..., X_(n-1)n`` composed left to right.

    Draws the start frame and every partial product ``X_0i = X_01 @ ... @ X_(i-1)i`` as a
    triad, and joins the origins by a black line (``gid`` ``"chain"``). Composition uses
    ``@``, so labelled transforms must chain (``FrameError`` otherwise). ``labels``: ``n + 1``
    names, default the labels' frame names (else ``"0"``, ``"1"``, ...). SO3 elements are pure
    rotations. Returns the axes.
    """
    if isinstance(transforms, (SE3, SO3)) or not isinstance(transforms, Sequence):
        raise TypeError("expected the chain as a sequence of single SE3/SO3 transforms, "
                        f"got {type(transforms).__name__}")  # fmt: skip
    steps = [as_pose(X, f"transforms[{i}]") for i, X in enumerate(transforms)]
    check_length(length)
    if not steps:
        raise InputError("expected at least one transform in the chain, got none")
    if any(X.shape != () for X in steps):
        raise InputError("expected single transforms (batch shape ()) in the chain")
    first = steps[0].frames[0] if steps[0].frames else None
    partial = [SE3.identity(frames=(first, first)) if first else SE3.identity()]
    for X in steps:
        try:
            partial.append(partial[-1] @ X)
        except FrameError as exc:
            raise FrameError(
                f"the chain does not compose at step {len(partial) - 1}: {exc}"
            ) from None
    # each frame's name from its own step's labels (partial products of mixed chains lose them)
    names = [steps[0].frames[0] if steps[0].frames else "0"] + [
        X.frames[1] if X.frames else str(i) for i, X in enumerate(steps, 1)
    ]
    if labels is not None:
        if len(labels) != len(partial):
            raise InputError(f"expected {len(partial)} labels (start frame + one per "
                             f"transform), got {len(labels)}")  # fmt: skip
        names = list(labels)
    ax = new_axes(ax)
    express_in(ax, first)
    origins = np.stack([X.translation for X in partial])
    ax.plot(*origins.T, color="k", lw=1.0, marker="o", ms=3, gid="chain")
    draw_frames(partial, ax, labels=names, length=length, linewidth=linewidth, fit=False)
    return equal_aspect(ax) if fit else ax
