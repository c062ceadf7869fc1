"""The printed tree of a :class:`posekit.frames.FrameGraph` (``str(graph)``): each connected
group from a frame that is nobody's body, each edge noted with the direction it is stored in,
whether it is static or dynamic (with its stamps) and its batch shape."""

from __future__ import annotations

from typing import TYPE_CHECKING

from posekit.errors import digits
from posekit.groups._labels import monogram

if TYPE_CHECKING:
    from posekit.frames import FrameGraph

__all__ = ["tree_text"]


def tree_text(graph: FrameGraph) -> str:
    """Every group of ``graph`` as a tree drawn with box characters."""
    lines: list[str] = []
    for group in graph.components():
        root = _root(graph, group)
        lines.append(root)
        _draw(graph, root, lines)
    return "\n".join(lines) if lines else "FrameGraph (empty)"


def _root(graph: FrameGraph, group: set[str]) -> str:
    """A frame of ``group`` that is nobody's body (else the first added)."""
    members = [f for f in graph._adjacent if f in group]
    bodies = {b for (_, b) in graph._stored.values() if b in group}
    return next((f for f in members if f not in bodies), members[0])


def _draw(graph: FrameGraph, root: str, lines: list[str]) -> None:
    # iterative depth-first walk (no recursion limit on long chains)
    stack: list[tuple[str, str, str, bool]] = []
    adjacent, stored_as, dynamic = graph._adjacent, graph._stored, graph._dynamic

    def push_children(u: str, parent: str | None, indent: str) -> None:
        children = [v for v in adjacent[u] if v != parent]
        for i, v in reversed(list(enumerate(children))):
            stack.append((v, u, indent, i == len(children) - 1))

    push_children(root, None, "")
    while stack:
        v, u, indent, last = stack.pop()
        key = frozenset((u, v))
        stored = stored_as[key]
        note = "" if stored == (u, v) else f"  (stored as {monogram(stored)})"
        edge = dynamic.get(key)
        if edge is not None:
            t = edge.stamps
            count = f"{len(t)} stamp" + ("" if len(t) == 1 else "s")
            note += f"  [dynamic: {count}, {digits(t[0])} .. {digits(t[-1])}]"
        else:
            shape = graph._edges[stored].shape[:-2]
            note += "  [static]" if dynamic else ""
            note += f"  [batch {shape}]" if shape else ""
        lines.append(f"{indent}{'└── ' if last else '├── '}{v}{note}")
        push_children(v, u, indent + ("    " if last else "│   "))
