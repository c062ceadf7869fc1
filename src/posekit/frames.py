"""``FrameGraph``: a tree of named frames joined by labelled ``SE3`` transforms.

Edges are stored as given (``X_AB`` with reference A and body B) together with their inverse,
so a lookup is a chain of matrix products. ``get("A", "C")`` returns ``X_AC`` labelled
``("A", "C")``, composed along the unique path. The graph is a tree: an edge that would close a
loop is refused (replace or remove an edge instead), so every answer is unambiguous.
Edges may hold batches (a pose per time step); lookups broadcast.

Edges may also be **stamped** (dynamic, tf2's buffer): ``add(X, stamps=t)`` merges samples
(in pieces, out of order; ``FrameGraph(buffer=n)`` keeps the newest ``n`` per edge) and
``get(a, c, at=t)`` interpolates every dynamic edge on the path at ``t`` (``method="slerp"``:
rotation geodesic and linear translation, as tf2; ``"screw"``: the SE(3) geodesic, as
pytransform3d), batched over ``t``. ``get(a, c, at=t, source_at=s, fixed=f)`` is tf2's time
travel ``X_af(t) X_fc(s)``. A time outside an edge's stamps raises
:class:`~posekit.errors.ExtrapolationError` unless ``extrapolate=`` seconds allow it
(:mod:`posekit._stamped`). Static edges hold at every time.
"""

from __future__ import annotations

import copy
import itertools
import math
from collections import deque
from collections.abc import Iterator
from typing import cast

import numpy as np

from posekit._graph_text import tree_text
from posekit._stamped import METHODS, StampedEdge, Step, chain_one, flat, matrix_flat, seconds
from posekit.errors import FrameError, InputError, digits
from posekit.groups import SE3
from posekit.groups._base import (
    DRIFT_LIMIT,
    FRESH_DRIFT,
    PRODUCT_DRIFT,
    check_frames,
    monogram,
)
from posekit.groups._labels import check_names, plain_name, unknown_frame
from posekit.ops import se3

__all__ = ["FrameGraph"]


class FrameGraph:
    """Named frames and the transforms between them (a tree; lookups cached).

    >>> g = FrameGraph()
    >>> g.add(SE3.from_translation([1, 0, 0], frames=("world", "base")))
    >>> g.get("base", "world").frames
    ('base', 'world')
    """

    def __init__(self, *, buffer: int | None = None) -> None:
        count = isinstance(buffer, int | np.integer) and not isinstance(buffer, bool)
        if buffer is not None and (not count or buffer < 1):
            raise InputError(f"expected buffer as a number of stamps ≥ 1 or None, got {buffer!r}")
        buffer = None if buffer is None else int(buffer)
        self._edges: dict[tuple[str, str], np.ndarray] = {}  # (A, B) -> X_AB, both directions
        #: an edge's drift bound (EPS; groups._base), kept for the products: a static edge's
        #: SE3's; a dynamic edge's largest sample's plus one interpolation's rounding
        self._drifts: dict[frozenset[str], int] = {}
        self._stored: dict[frozenset[str], tuple[str, str]] = {}  # edge -> direction as given
        self._dynamic: dict[frozenset[str], StampedEdge] = {}  # stamped edges (not in _edges)
        self._adjacent: dict[str, list[str]] = {}
        self._paths: dict[tuple[str, str], tuple[str, ...]] = {}
        # (a, c) -> the path's edges for one time in Python floats (None: a static batch
        # edge, numpy then); cleared with any edge change but new samples of a dynamic edge
        self._plans: dict[tuple[str, str], tuple[Step, ...] | None] = {}
        self._buffer = buffer

    # --- building ----------------------------------------------------------------------
    def add(
        self, X: SE3, reference: str | None = None, body: str | None = None, *,
        stamps: object = None,
    ) -> None:  # fmt: skip
        """Add ``X_AB`` between ``reference`` A and ``body`` B (its own labels by default).

        Without ``stamps`` a static edge; raises :class:`FrameError` when the edge exists
        already (use :meth:`replace`) or would close a loop (the graph stays a tree).
        With ``stamps (K,)`` (``X`` of batch shape ``(K,)``, or one pose and one stamp) a
        dynamic edge, or more samples for an existing one (either direction; a repeated
        stamp takes the new pose; beyond the graph's ``buffer`` the oldest are dropped).
        """
        A, B = self._names(X, reference, body)
        if A == B:
            raise FrameError(f"an edge needs two different frames, got {A!r} twice")
        key = frozenset((A, B))
        if stamps is not None and key in self._dynamic:
            edge = self._dynamic[key]
            m = X._m if edge.frames == (A, B) else se3.inverse(X._m)
            edge.add(m, stamps)
            self._drifts[key] = max(self._drifts.get(key, 0), X._drift + PRODUCT_DRIFT)
            return
        if key in self._stored:
            how = (", dynamic: add(X, stamps=t) adds samples, replace(X) makes it static"
                   if key in self._dynamic else ", static: replace(X, stamps=t) makes it dynamic"
                   if stamps is not None else ": use replace() to move it")  # fmt: skip
            raise FrameError(f"{monogram((A, B))} is in the graph already{how}")
        if A in self._adjacent and B in self._adjacent and self._connected(A, B):
            loop = " -> ".join(self._path(A, B))
            raise FrameError(
                f"adding {monogram((A, B))} would close the loop {loop} -> {A}; the graph is a tree "
                "(remove or replace an edge on that path instead)"
            )
        if stamps is None:
            self._put(A, B, X)
        else:
            edge = self._new_edge(A, B, X, stamps)
            self._dynamic[key], self._stored[key] = edge, (A, B)
            self._drifts[key] = X._drift + PRODUCT_DRIFT
        self._adjacent.setdefault(A, []).append(B)
        self._adjacent.setdefault(B, []).append(A)
        self._paths.clear()
        self._plans.clear()

    def replace(
        self, X: SE3, reference: str | None = None, body: str | None = None, *,
        stamps: object = None,
    ) -> None:  # fmt: skip
        """Replace the transform of an existing edge (a joint moved); either direction may be
        given. With ``stamps`` the edge becomes dynamic with only these samples; without,
        static."""
        A, B = self._names(X, reference, body)
        key = frozenset((A, B))
        if key not in self._stored:
            raise FrameError(f"there is no edge between {A!r} and {B!r} to replace: use add()")
        if stamps is None:
            self._dynamic.pop(key, None)
            self._put(A, B, X)  # paths are unchanged: no cache to clear
            return
        edge = self._new_edge(A, B, X, stamps)
        self._drop_static(key)
        self._dynamic[key], self._stored[key] = edge, (A, B)
        self._drifts[key] = X._drift + PRODUCT_DRIFT

    def _new_edge(self, A: str, B: str, X: SE3, stamps: object) -> StampedEdge:
        """A dynamic edge ``(A, B)`` of the samples ``X`` at ``stamps`` (at least one)."""
        edge = StampedEdge((A, B), self._buffer)
        edge.add(X._m, stamps)
        if len(edge.stamps) == 0:
            raise InputError(
                f"expected at least one sample for the dynamic edge {monogram((A, B))}, got "
                "an empty batch"
            )
        return edge

    def remove(self, a: str, b: str) -> None:
        """Remove the edge between frames ``a`` and ``b``; frames left without edges disappear."""
        check_names(a, b)
        key = frozenset((a, b))
        if key not in self._stored:
            raise FrameError(f"there is no edge between {a!r} and {b!r} to remove")
        self._drop_static(key)
        self._dynamic.pop(key, None)
        del self._stored[key]
        for u, v in ((a, b), (b, a)):
            self._adjacent[u].remove(v)
            if not self._adjacent[u]:
                del self._adjacent[u]
        self._paths.clear()
        self._plans.clear()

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

    def _drop_static(self, key: frozenset[str]) -> None:
        old = self._stored.get(key)
        if old is not None and old in self._edges:
            del self._edges[old], self._edges[(old[1], old[0])]
        self._drifts.pop(key, None)
        self._plans.clear()

    def _put(self, A: str, B: str, X: SE3) -> None:
        self._drop_static(frozenset((A, B)))
        self._stored.pop(frozenset((A, B)), None)
        X_AB = X._m
        self._edges[(A, B)] = X_AB
        self._edges[(B, A)] = se3.inverse(X_AB)
        self._stored[frozenset((A, B))] = (A, B)
        self._drifts[frozenset((A, B))] = X._drift

    # --- queries -----------------------------------------------------------------------
    def get(
        self, a: str, c: str, at: object = None, *, source_at: object = None,
        fixed: str | None = None, method: str = "slerp", extrapolate: float = 0.0,
    ) -> SE3:  # fmt: skip
        """``X_ac`` labelled ``(a, c)``: the pose of frame c expressed in frame a.

        ``at``: time(s) ``(...)`` for the dynamic edges on the path (required when there are
        any); the result has batch shape ``(...)`` broadcast with the static edges'; a NaN
        time gives a NaN pose (on every path).
        ``source_at`` with ``fixed``: tf2's time travel, ``X_a,fixed(at) @ X_fixed,c(source_at)``.
        ``method``: ``"slerp"`` or ``"screw"`` between stamps; ``extrapolate``: seconds
        beyond an edge's stamps still answered (continuing its first or last interval).
        """
        if a.__class__ is not str or c.__class__ is not str:  # np.str_, Enum: the plain name
            a, c = plain_name(a), plain_name(c)
            check_names(a, c)
        if method not in METHODS:
            raise InputError(f"expected method='slerp' or 'screw', got {method!r}")
        try:  # seconds; a bool (as SE3.interpolate takes) would silently mean 1 s
            ex = math.nan if isinstance(extrapolate, bool | str) else float(extrapolate)
        except (TypeError, ValueError):  # a timedelta64 is seconds, as datetime64 times are
            td = isinstance(extrapolate, np.timedelta64)
            ex = float(seconds(extrapolate, "extrapolate")) if td else math.nan
        if not ex >= 0:
            raise InputError(
                f"expected extrapolate as seconds ≥ 0 (a number, not a bool), got {extrapolate!r}"
            )
        if source_at is not None or fixed is not None:
            if source_at is None or fixed is None or at is None:
                raise InputError("time travel needs at=, source_at= and fixed= together")
            X_af = self.get(a, fixed, at, method=method, extrapolate=ex)
            X_fc = self.get(fixed, c, source_at, method=method, extrapolate=ex)
            try:
                return X_af @ X_fc
            except InputError:
                raise InputError(
                    f"time travel {monogram((a, fixed))} @ {monogram((fixed, c))}: the lookups at= "
                    f"{X_af.shape} and source_at= {X_fc.shape} do not broadcast"
                ) from None
        if at.__class__ in (float, np.float64) or (at.__class__ is int and abs(at) < 2**1023):
            # one time: the float path (a larger int is as_array's refusal below)
            plan = self._plans.get((a, c), ()) or self._plan(a, c)
            if plan is not None:
                return self._one(plan, float(at), a, c, method, ex)
        path = self._path(a, c)
        t = None if at is None else seconds(at, "times at")
        if len(path) == 1:  # the identity, at every time of `at` (NaN at a NaN time)
            if t is None:
                return SE3._unchecked(np.eye(4), (a, c))
            eye = np.broadcast_to(np.eye(4), t.shape + (4, 4)).copy()
            eye[np.isnan(t)] = np.nan
            return SE3._unchecked(eye, (a, c))
        if t is not None:
            if t.ndim == 0:
                plan = self._plan(a, c)
                if plan is not None:
                    return self._one(plan, float(t), a, c, method, ex)
            return self._bounded(self._chain(path, t, method, ex), path)
        for u, v in itertools.pairwise(path):
            edge = self._dynamic.get(frozenset((u, v)))
            if edge is not None:
                raise FrameError(
                    f"{monogram(edge.frames)} on the path {' -> '.join(path)} is dynamic "
                    f"(stamps {digits(edge.stamps[0])} .. {digits(edge.stamps[-1])}): give at=time"
                )
        X = self._static_chain(path)
        return self._bounded(X.copy() if len(path) == 2 else X, path)

    def _static_chain(self, path: tuple[str, ...]) -> np.ndarray:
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
        return X

    def _plan(self, a: str, c: str) -> tuple[Step, ...] | None:
        """The cached steps from ``a`` to ``c`` for one time; None (numpy) where the path is
        one frame or a static edge holds a batch."""
        key = (a, c)
        if key in self._plans:
            return self._plans[key]
        path = self._path(a, c)
        steps: list[Step] | None = [] if len(path) > 1 else None
        for u, v in itertools.pairwise(path):
            edge = self._dynamic.get(frozenset((u, v)))
            if edge is not None:
                steps.append(Step(edge, edge.frames == (u, v), ()))  # type: ignore[union-attr]
                continue
            m = self._edges[(u, v)]
            if m.ndim != 2:
                steps = None
                break
            steps.append(Step(None, True, flat(m)))  # type: ignore[union-attr]
        plan = None if steps is None else tuple(steps)
        self._plans[key] = plan
        return plan

    def _one(self, plan: tuple[Step, ...], t: float, a: str, c: str, method: str, ex: float) -> SE3:
        """``X_ac`` at one time ``t`` along ``plan`` (NaN time: a NaN pose). A NaN pose is NaN
        whole, its last row too, as in a batch and in the groups (a NaN static edge, or an
        infinite time with ``extrapolate=inf``)."""
        if t == t and (r := chain_one(plan, t, method, ex))[0] == r[0]:
            return self._bounded(matrix_flat(r), self._paths.get((a, c)) or self._path(a, c))
        return SE3._unchecked(np.full((4, 4), np.nan), (a, c))

    def _bounded(self, X: np.ndarray, path: tuple[str, ...]) -> SE3:
        """``X`` (a fresh product along ``path``, or a copy of its one edge) labelled
        ``(path[0], path[-1])``, carrying the drift bound of groups' bookkeeping: the sum of
        its edges' (a dynamic edge's: its samples' largest, plus one interpolation) and one
        product's rounding per step. Where the bound passes ``DRIFT_LIMIT`` (paths of ~20 edges
        and more) the rotation is re-orthonormalised, as a long product of SE3s is."""
        drifts = self._drifts
        drift = PRODUCT_DRIFT * (len(path) - 2)
        for u, v in itertools.pairwise(path):
            drift += drifts.get(frozenset((u, v)), FRESH_DRIFT + PRODUCT_DRIFT)
        if drift > DRIFT_LIMIT:
            X, drift = SE3._renormalize(X), FRESH_DRIFT
        return SE3._unchecked(X, (path[0], path[-1]), drift)

    def _chain(self, path: tuple[str, ...], t: np.ndarray, method: str, ex: float) -> np.ndarray:
        X: np.ndarray | None = None
        for u, v in itertools.pairwise(path):
            edge = self._dynamic.get(frozenset((u, v)))
            if edge is not None:
                m = edge.at(t, method, ex)
                m = m if edge.frames == (u, v) else se3.inverse(m)
            else:
                m = self._edges[(u, v)]
            try:
                X = m if X is None else np.matmul(X, m)
            except ValueError:
                raise InputError(
                    f"the batches along {' -> '.join(path)} do not broadcast with times of "
                    f"shape {t.shape}"
                ) from None
        X = cast(np.ndarray, X)  # a path of two or more frames has an edge
        try:  # static edges only: still the batch shape of the times (broadcast)
            shape = np.broadcast_shapes(t.shape, X.shape[:-2])
        except ValueError:
            raise InputError(
                f"the batches along {' -> '.join(path)} {X.shape[:-2]} do not broadcast with "
                f"times of shape {t.shape}"
            ) from None
        out = np.array(np.broadcast_to(X, shape + X.shape[-2:]))  # a copy, never an edge's
        nan = np.isnan(t)
        if nan.any():  # a NaN time is a NaN pose, static edges too (as one time gives)
            out[np.broadcast_to(nan, shape)] = np.nan
        return out

    def stamps(self, a: str, b: str) -> np.ndarray:
        """The sorted stamps ``(K,)`` of the dynamic edge between ``a`` and ``b`` (a copy)."""
        check_names(a, b)
        edge = self._dynamic.get(frozenset((a, b)))
        if edge is None:
            kind = "static" if frozenset((a, b)) in self._stored else "missing"
            raise FrameError(f"the edge between {a!r} and {b!r} is {kind}, not dynamic")
        return edge.stamps.copy()

    @property
    def dynamic_edges(self) -> list[tuple[str, str]]:
        """Dynamic (stamped) edges as ``(reference, body)`` pairs."""
        return [e.frames for e in self._dynamic.values()]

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
        try:
            cached = self._paths.get(key)
        except TypeError:  # an unhashable name (a list): _check_known names it
            cached = None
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
            raise unknown_frame(name, list(self._adjacent))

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
        return tree_text(self)

    def __repr__(self) -> str:
        return f"FrameGraph(frames={self.frames!r})"

    def __copy__(self) -> FrameGraph:
        """``copy.copy``: an independent graph of the same edges (stamped edges copied; static
        transforms, never written in place, shared; caches start empty)."""
        new = FrameGraph(buffer=self._buffer)
        new._edges, new._drifts = dict(self._edges), dict(self._drifts)
        new._stored = dict(self._stored)
        new._dynamic = {key: copy.deepcopy(edge) for key, edge in self._dynamic.items()}
        new._adjacent = {name: list(v) for name, v in self._adjacent.items()}
        return new
