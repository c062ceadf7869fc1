"""``FrameGraph``: a tree of named frames joined by labelled ``SE3`` transforms.

Edges are stored as given (``X_AB`` with reference A and body B) together with their inverse,
so a lookup is a chain of matrix products. ``get("A", "C")`` returns ``X_AC`` labelled
``("A", "C")``, composed along the unique path. The graph is a tree: an edge that would close a
loop is refused (replace or remove an edge instead), so every answer is unambiguous.
Edges may hold batches (a pose per time step); lookups broadcast.
"""

from __future__ import annotations

import difflib
import itertools
from collections import deque
from collections.abc import Iterator
from typing import cast

import numpy as np

from posekit.errors import FrameError, InputError
from posekit.groups import SE3
from posekit.groups._base import check_frames, monogram
from posekit.ops import se3

__all__ = ["FrameGraph"]


class FrameGraph:
    """Named frames and the transforms between them (a tree; lookups cached).

    >>> g = FrameGraph()
    >>> g.add(SE3.from_translation([1, 0, 0], frames=("world", "base")))
    >>> g.get("base", "world").frames
    ('base', 'world')
    """

    def __init__(self) -> None:
        self._edges: dict[tuple[str, str], np.ndarray] = {}  # (A, B) -> X_AB, both directions
        self._stored: dict[frozenset[str], tuple[str, str]] = {}  # edge -> direction as given
        self._adjacent: dict[str, list[str]] = {}
        self._paths: dict[tuple[str, str], tuple[str, ...]] = {}

    # --- building ----------------------------------------------------------------------
    def add(self, X: SE3, reference: str | None = None, body: str | None = None) -> None:
        """Add ``X_AB`` between ``reference`` A and ``body`` B (its own labels by default).

        Raises :class:`FrameError` when the edge exists already (use :meth:`replace`) or would
        close a loop (the graph stays a tree).
        """
        A, B = self._names(X, reference, body)
        if A == B:
            raise FrameError(f"an edge needs two different frames, got {A!r} twice")
        if frozenset((A, B)) in self._stored:
            raise FrameError(
                f"{monogram((A, B))} is in the graph already: use replace() to move it"
            )
        if A in self._adjacent and B in self._adjacent and self._connected(A, B):
            loop = " -> ".join(self._path(A, B))
            raise FrameError(
                f"adding {monogram((A, B))} would close the loop {loop} -> {A}; the graph is a tree "
                "(remove or replace an edge on that path instead)"
            )
        self._put(A, B, X)
        self._adjacent.setdefault(A, []).append(B)
        self._adjacent.setdefault(B, []).append(A)
        self._paths.clear()

    def replace(self, X: SE3, reference: str | None = None, body: str | None = None) -> None:
        """Replace the transform of an existing edge (a joint moved); either direction may be given."""
        A, B = self._names(X, reference, body)
        if frozenset((A, B)) not in self._stored:
            raise FrameError(f"there is no edge between {A!r} and {B!r} to replace: use add()")
        self._put(A, B, X)  # paths are unchanged: no cache to clear

    def remove(self, a: str, b: str) -> None:
        """Remove the edge between frames ``a`` and ``b``; frames left without edges disappear."""
        if frozenset((a, b)) not in self._stored:
            raise FrameError(f"there is no edge between {a!r} and {b!r} to remove")
        del self._stored[frozenset((a, b))], self._edges[(a, b)], self._edges[(b, a)]
        for u, v in ((a, b), (b, a)):
            self._adjacent[u].remove(v)
            if not self._adjacent[u]:
                del self._adjacent[u]
        self._paths.clear()

    def _names(self, X: SE3, reference: str | None, body: str | None) -> tuple[str, str]:
        if not isinstance(X, SE3):
            raise TypeError(f"expected an SE3 transform, got {type(X).__name__}")
        if reference is None and body is None:
            if X.frames is None:
                raise FrameError(
                    "unlabelled transform: give SE3(..., frames=(reference, body)) or add(X, 'A', 'B')"
                )
            return X.frames
        names = cast(tuple[str, str], check_frames((reference, body)))
        if X.frames is not None and X.frames != names:
            raise FrameError(
                f"the transform is labelled {monogram(X.frames)} but was added as {monogram(names)}"
            )
        return names

    def _put(self, A: str, B: str, X: SE3) -> None:
        old = self._stored.pop(frozenset((A, B)), None)
        if old is not None:
            del self._edges[old], self._edges[(old[1], old[0])]
        X_AB = X._m
        self._edges[(A, B)] = X_AB
        self._edges[(B, A)] = se3.inverse(X_AB)
        self._stored[frozenset((A, B))] = (A, B)

    # --- queries -----------------------------------------------------------------------
    def get(self, a: str, c: str) -> SE3:
        """``X_ac`` labelled ``(a, c)``: the pose of frame c expressed in frame a."""
        path = self._path(a, c)
        if len(path) == 1:
            return SE3._unchecked(np.eye(4), (a, c))
        edges = self._edges
        X = edges[(path[0], path[1])]
        for u, v in itertools.pairwise(path[1:]):
            try:
                X = np.matmul(X, edges[(u, v)])
            except ValueError:
                shapes = ", ".join(
                    f"{p}->{q} {edges[(p, q)].shape[:-2]}" for p, q in itertools.pairwise(path)
                )
                raise InputError(
                    f"the batches along {' -> '.join(path)} do not broadcast: {shapes}"
                ) from None
        return SE3._unchecked(X.copy() if len(path) == 2 else X, (a, c))

    def __getitem__(self, key: tuple[str, str]) -> SE3:
        """``graph["A", "C"]`` is ``graph.get("A", "C")``."""
        if not isinstance(key, tuple) or len(key) != 2:
            raise TypeError(f'expected graph["reference", "body"], got graph[{key!r}]')
        return self.get(*key)

    def path(self, a: str, c: str) -> list[str]:
        """Frame names from ``a`` to ``c`` along the tree (a new list; cached until the graph changes)."""
        return list(self._path(a, c))

    def _path(self, a: str, c: str) -> tuple[str, ...]:
        key = (a, c)
        cached = self._paths.get(key)
        if cached is not None:
            return cached
        self._check_known(a)
        self._check_known(c)
        parent: dict[str, str | None] = {a: None}
        todo = deque([a])
        while todo and c not in parent:
            u = todo.popleft()
            for v in self._adjacent.get(u, ()):
                if v not in parent:
                    parent[v] = u
                    todo.append(v)
        if c not in parent:
            groups = "; ".join("{" + ", ".join(sorted(g)) + "}" for g in self.components())
            raise FrameError(f"no path from {a!r} to {c!r}: the graph has separate groups {groups}")
        route = [c]
        while route[-1] != a:
            route.append(parent[route[-1]])  # type: ignore[arg-type]
        path = tuple(reversed(route))
        self._paths[key] = path
        return path

    def _connected(self, a: str, c: str) -> bool:
        try:
            self._path(a, c)
        except FrameError:
            return False
        return True

    def _check_known(self, name: str) -> None:
        if not isinstance(name, str):
            raise TypeError(f"expected a frame name (str), got {name!r}")
        if name not in self._adjacent:
            close = difflib.get_close_matches(name, list(self._adjacent), n=3, cutoff=0.5)
            hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
            known = ", ".join(sorted(self._adjacent)) or "none yet"
            raise FrameError(f"unknown frame {name!r}{hint} (frames: {known})")

    def components(self) -> list[set[str]]:
        """The connected groups of frames."""
        seen: set[str] = set()
        out = []
        for start in self._adjacent:
            if start in seen:
                continue
            group, todo = {start}, [start]
            while todo:
                for v in self._adjacent[todo.pop()]:
                    if v not in group:
                        group.add(v)
                        todo.append(v)
            seen |= group
            out.append(group)
        return out

    @property
    def frames(self) -> list[str]:
        """All frame names, in the order they were first added."""
        return list(self._adjacent)

    @property
    def edges(self) -> list[tuple[str, str]]:
        """Edges as given to :meth:`add` / :meth:`replace`: ``(reference, body)`` pairs."""
        return list(self._stored.values())

    def __contains__(self, name: object) -> bool:
        return name in self._adjacent

    def __iter__(self) -> Iterator[str]:
        return iter(list(self._adjacent))

    def __len__(self) -> int:
        return len(self._adjacent)

    def __str__(self) -> str:
        lines: list[str] = []
        for group in self.components():
            root = self._root(group)
            lines.append(root)
            self._draw(root, lines)
        return "\n".join(lines) if lines else "FrameGraph (empty)"

    def __repr__(self) -> str:
        return f"FrameGraph(frames={self.frames!r})"

    def _root(self, group: set[str]) -> str:
        """A frame of ``group`` that is nobody's body (else the first added), for printing."""
        members = [f for f in self._adjacent if f in group]
        bodies = {b for (_, b) in self._stored.values() if b in group}
        return next((f for f in members if f not in bodies), members[0])

    def _draw(self, root: str, lines: list[str]) -> None:
        # iterative depth-first walk (no recursion limit on long chains)
        stack: list[tuple[str, str, str, bool]] = []

        def push_children(u: str, parent: str | None, indent: str) -> None:
            children = [v for v in self._adjacent[u] if v != parent]
            for i, v in reversed(list(enumerate(children))):
                stack.append((v, u, indent, i == len(children) - 1))

        push_children(root, None, "")
        while stack:
            v, u, indent, last = stack.pop()
            stored = self._stored[frozenset((u, v))]
            shape = self._edges[stored].shape[:-2]
            note = "" if stored == (u, v) else f"  (stored as {monogram(stored)})"
            note += f"  [batch {shape}]" if shape else ""
            lines.append(f"{indent}{'└── ' if last else '├── '}{v}{note}")
            push_children(v, u, indent + ("    " if last else "│   "))
