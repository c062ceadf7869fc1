"""One time-stamped edge of a :class:`posekit.frames.FrameGraph`: samples ``X_AB(t_k)``.

Samples arrive in pieces and out of order; they are merged sorted by stamp (a repeated stamp
takes the newest pose), and a buffer length keeps only the newest stamps. Between stamps a
pose is interpolated on the interval ``[t_k, t_{k+1}]`` with ``u = (t − t_k)/(t_{k+1} − t_k)``:

- ``"slerp"`` (tf2's choice): ``R = R_k exp(u φ_k)``, ``φ_k = log(R_kᵀ R_{k+1})`` (the
  quaternion slerp), and ``p = p_k + u (p_{k+1} − p_k)``;
- ``"screw"`` (pytransform3d's ScLERP): ``X = X_k exp(u ξ_k)``, ``ξ_k = log(X_k⁻¹ X_{k+1})``.

An exact stamp returns the stored pose exactly. Outside ``[t_0, t_K]`` an
:class:`~posekit.errors.ExtrapolationError` names the edge and its range, unless the time is
within ``extrapolate`` seconds of it (then the first or last interval is continued; a single
sample is held).

One time through a chain (:func:`chain_one`) runs in Python floats over a cached plan of the
path's edges (:class:`Step`): per dynamic edge a bisection in the stamps list, the
interpolation and the product with the chain so far, fused in one function; no small arrays.
The batched path (:meth:`StampedEdge.at`) is numpy over the times.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from typing import NamedTuple, TypeVar, cast

import numpy as np

from posekit._array import as_array
from posekit._stamped_flat import (
    Flat,
    compose_flat,
    flat,
    inverse_flat,
    matrix_flat,
    screw_flat,
    slerp_flat,
)
from posekit.errors import ExtrapolationError, InputError
from posekit.ops import se3, se3_lie, so3

__all__ = [
    "METHODS", "StampedEdge", "Step", "chain_one", "flat", "matrix_flat", "seconds",
]  # fmt: skip

METHODS = ("slerp", "screw")

T = TypeVar("T")

#: Stamps are below this in size (2**1023 s), so that an interval ``t_k+1 − t_k`` never overflows
_STAMP_LIMIT = 2.0**1023


def seconds(x: object, name: str) -> np.ndarray:
    """Times ``x`` as float64 seconds ``(...)`` (:func:`~posekit._array.as_array`); numpy
    ``datetime64`` as seconds since 1970-01-01T00:00 (``NaT``: NaN), ``timedelta64`` as
    seconds. Booleans are refused: ``True`` would silently be 1 s (a mask passed for the
    times, as ``extrapolate=True`` was refused for the same reason)."""
    a = x
    if isinstance(x, list | tuple):
        try:
            a = np.asarray(x)
        except ValueError:  # a ragged list: as_array below names it
            return as_array(x, (), name)
    if isinstance(a, bool | np.bool_):
        raise TypeError(f"expected {name} as seconds (numbers), got the bool {x!r}")
    if isinstance(a, np.ndarray | np.generic) and a.dtype.kind in "bMm":
        if a.dtype.kind == "b":
            raise TypeError(
                f"expected {name} as seconds (numbers), got booleans of shape {a.shape}"
            )
        return _datetime_seconds(a, name)
    return as_array(a, (), name)


def _datetime_seconds(a: np.ndarray | np.generic, name: str) -> np.ndarray:
    """numpy ``datetime64`` ``(...)`` as float64 seconds since the Unix epoch, ``timedelta64``
    as seconds (one rounding from its integer count; ``NaT`` is NaN)."""
    d = np.asarray(a)
    if d.dtype.kind == "M":
        d = d - np.datetime64(0, "s")
    try:
        return np.asarray(d / np.timedelta64(1, "s"), dtype=np.float64)
    except TypeError:  # a timedelta64 in months or years
        raise InputError(
            f"expected {name} as seconds: a timedelta64 in {d.dtype} has no fixed length in "
            "seconds (months and years differ)"
        ) from None


class Step(NamedTuple):
    """One edge of a path, for :func:`chain_one`: a dynamic ``edge`` (``forward``: stored in
    the path's direction), or a static one as ``fixed`` flat floats (``edge`` None)."""

    edge: StampedEdge | None
    forward: bool
    fixed: Flat


def chain_one(steps: Sequence[Step], t: float, method: str, extrapolate: float) -> Flat:
    """The composition along ``steps`` at one finite time ``t`` in Python floats (left to
    right, the same products as one :func:`compose_flat` per edge)."""
    out: Flat | None = None
    for edge, forward, X in steps:
        if edge is not None:
            stamps, Xs, ds, hs = edge.lists(method)
            if not stamps[0] - extrapolate <= t <= stamps[-1] + extrapolate:
                raise edge.refuse(t, extrapolate)
            i = bisect.bisect_right(stamps, t) - 1
            n = len(stamps)
            if i < 0:
                i = 0
            elif i == n - 1 and t > stamps[-1]:
                i = max(n - 2, 0)
            u = (t - stamps[i]) / hs[i] if n > 1 else 0.0
            if u == 0.0:
                X = Xs[i]
            elif method == "screw":
                X = screw_flat(Xs[i], ds[i], u)
            elif forward:  # the interpolation and the product in one go
                out = slerp_flat(Xs[i], ds[i], u, out)
                continue
            else:
                X = slerp_flat(Xs[i], ds[i], u)
            if not forward:
                X = inverse_flat(X)
        out = X if out is None else compose_flat(out, X)
    return cast(Flat, out)  # a path of two or more frames has an edge


def _tangents(Xa: np.ndarray, Xb: np.ndarray, method: str) -> np.ndarray:
    """The interval tangents ``(N, 6)`` from poses ``Xa`` to ``Xb`` ``(N, 4, 4)``: the screw
    ``log(Xa⁻¹ Xb)``, or ``(log(Ra⁻¹ Rb), pb − pa)`` (slerp)."""
    rel = se3.inverse(Xa) @ Xb
    if method == "screw":
        return se3_lie.log(rel)
    out = np.empty((len(Xa), 6))
    out[:, :3] = so3.log(rel[:, :3, :3])
    out[:, 3:] = Xb[:, :3, 3] - Xa[:, :3, 3]
    return out


def _insert(items: list[T], where: list[int], new: list[T]) -> None:
    """Insert ``new[i]`` before ``items[where[i]]`` (``where`` ascending), in place: one
    ``list.insert`` each for a few, else one pass over the tail from ``where[0]`` on."""
    if len(new) <= 8:
        for i, (w, x) in enumerate(zip(where, new, strict=True)):
            items.insert(w + i, x)
        return
    out: list[T] = []
    prev = where[0]
    for w, x in zip(where, new, strict=True):
        out += items[prev:w]
        out.append(x)
        prev = w
    out += items[prev:]
    items[where[0] :] = out


class StampedEdge:
    """Samples ``X_AB (K, 4, 4)`` at sorted ``stamps (K,)`` of one edge ``(A, B)``.

    Storage grows by doubling: samples newer than the last one (the streaming case, tf's) are
    appended in amortised O(1), and the interval tables and the single-time lists are extended
    by the new intervals only, so a stream of ``add`` and lookups costs O(K), not O(K²). The
    newest stamp again replaces its pose in place. Other samples (older, out of order, another
    repeated stamp) wait, in arrival order, and the next read merges them in one pass
    (:meth:`_merge`): a bisection each, the later samples moved up in place, and only the
    intervals next to a new or replaced sample computed again, in the tables and the lists.
    The live samples are ``[lo, hi)`` of the buffers; buffer index ``j`` is sample id
    ``base + j`` (ids only grow, so a cache knows what it covers; a merge patches the caches).
    """

    def __init__(self, frames: tuple[str, str], buffer: int | None) -> None:
        self.frames = frames
        self.buffer = buffer
        self._t, self._Xb = np.empty(0), np.empty((0, 4, 4))
        self._lo = self._hi = self._base = 0
        # method -> (h buffer, d buffer, first buffer index not yet final); aligned with _t
        self._tab: dict[str, tuple[np.ndarray, np.ndarray, int]] = {}
        # method -> (first id, stamps, poses, interval tables, lengths) as Python lists
        self._one: dict[
            str, tuple[int, list[float], list[Flat], list[list[float]], list[float]]
        ] = {}
        # samples not newer than the last, (poses, stamps) copies in arrival order, and their
        # count: merged by the next read (or once they are as many as the live samples)
        self._pending: list[tuple[np.ndarray, np.ndarray]] = []
        self._waiting = 0

    @property
    def stamps(self) -> np.ndarray:
        """The sorted stamps ``(K,)`` (a view: callers outside copy)."""
        if self._pending:
            self._merge()
        return self._t[self._lo : self._hi]

    @property
    def X(self) -> np.ndarray:
        """The samples ``(K, 4, 4)`` (a view)."""
        if self._pending:
            self._merge()
        return self._Xb[self._lo : self._hi]

    # --- building ----------------------------------------------------------------------
    def add(self, X: np.ndarray, stamps: object) -> None:
        """Merge samples ``X (K, 4, 4)`` (or one ``(4, 4)``) at ``stamps (K,)`` (or a scalar)."""
        t = seconds(stamps, "stamps")
        given = X.shape[:-2], t.shape  # for the message: the shapes as the caller gave them
        if X.ndim == 2:
            X = X[None]
        t = t.reshape(-1) if t.ndim == 0 else t
        if t.ndim != 1 or X.ndim != 3 or len(t) != len(X):
            raise InputError(
                f"expected one stamp per pose: poses of batch shape (K,) and stamps (K,), "
                f"got poses {given[0]} and stamps {given[1]}"
            )
        if not (np.abs(t) < _STAMP_LIMIT).all():  # then every interval t_k+1 − t_k is finite
            bad = t[~(np.abs(t) < _STAMP_LIMIT)][0]
            raise InputError(
                f"expected finite stamps below 2**1023 s in size (their differences stay finite), "
                f"got {float(bad)!r}"
            )
        if not np.all(np.isfinite(X)):
            raise InputError("expected finite poses for a stamped edge, got NaN or inf entries")
        if not len(t):
            return
        if self._hi == self._lo:
            return self._build(X, t)
        last = self._t[self._hi - 1]
        if t[0] > last and (len(t) == 1 or np.all(t[1:] > t[:-1])):  # one: no order check
            return self._append(X, t)  # newer than every waiting sample too: no stamp shared
        if len(t) == 1 and t[0] == last and not self._pending:  # tf2's repeated data
            return self._replace_last(X[0])
        top, n = t.max(), self._hi - self._lo
        if self.buffer is not None and n >= self.buffer and top < self._t[self._lo]:
            return  # all older than a full buffer keeps: dropped at once (nothing changes)
        self._pending.append((np.array(X, dtype=np.float64), np.array(t, dtype=np.float64)))
        self._waiting += len(t)
        if top > last or self._waiting >= max(64, n):  # waiting: none newer than the last
            self._merge()  # (then appends share no stamp with them); at most as many as live

    def _replace_last(self, X: np.ndarray) -> None:
        """A new pose for the newest stamp (newest wins), written over it in O(1): the last
        interval's tables are redone on the next lookup and the single-time lists patched,
        where a merge rebuilt every interval (11 ms a sample at 5000 stamps)."""
        hi = self._hi
        self._Xb[hi - 1] = X
        for method, (h, d, final) in self._tab.items():
            self._tab[method] = (h, d, min(final, hi - 2))  # interval hi-2 .. hi-1 not final
        for method, (first, stamps, Xs, ds, _) in self._one.items():
            if first + len(stamps) == self._base + hi:  # the lists hold the newest sample
                Xs[-1] = flat(X)
                if len(ds) > 1:
                    ds[-2] = self._tables(method)["d"][-2].tolist()

    def _build(self, X: np.ndarray, t: np.ndarray) -> None:
        """The first samples of an empty edge, sorted (newest wins on a repeated stamp: unique
        over the reversed order keeps the last one); beyond ``buffer`` the oldest dropped."""
        _, first = np.unique(t[::-1], return_index=True)
        keep = len(t) - 1 - first  # sorted by stamp
        if self.buffer is not None and len(keep) > self.buffer:
            keep = keep[-self.buffer :]
        self._base += self._hi  # fresh ids: no cache covers them
        self._t, self._Xb = t[keep], X[keep]
        self._lo, self._hi = 0, len(keep)
        self._tab.clear()
        self._one.clear()

    def _merge(self) -> None:
        """Merge the waiting samples (none newer than the last stamp): newest wins on a
        repeated stamp, a stamp already stored takes the new pose in place, the others are
        inserted after a bisection, the later samples (and their table rows) moved up (by
        memmoves, or one vectorised copy for more than 8). Only the intervals next to a
        changed sample are computed again, by the formulas of :meth:`_tables`, so tables and
        lists hold what a rebuild gives."""
        chunks, self._pending, self._waiting = self._pending, [], 0
        for method in list(self._tab):  # the caches up to the live samples first
            self._tables(method)
        for method in list(self._one):
            self.lists(method)
        t = np.concatenate([c[1] for c in chunks])
        X = np.concatenate([c[0] for c in chunks])
        _, first = np.unique(t[::-1], return_index=True)
        keep = len(t) - 1 - first  # sorted, the last arrival of each stamp
        t, X = t[keep], X[keep]
        lo, n = self._lo, self._hi - self._lo
        pos = np.searchsorted(self._t[lo : self._hi], t)
        same = self._t[lo + np.minimum(pos, n - 1)] == t
        old, Xold = pos[same], X[same]  # stored stamps: new poses in place
        self._Xb[lo + old] = Xold
        new = ~same
        t, X, pos = t[new], X[new], pos[new]
        k, at, put = len(t), old, pos  # at, put: the replaced and the inserted, new places
        if k:
            if self._hi + k > len(self._t):
                self._grow(k)
            lo, put = self._lo, pos + np.arange(k)
            bufs = (self._t, self._Xb, *(a for h, d, _ in self._tab.values() for a in (h, d)))
            if k <= 8:  # a few: each run of later samples moved up by slices (a memmove)
                ends = [*pos[1:].tolist(), n]
                for i in range(k - 1, -1, -1):
                    a, b = lo + int(pos[i]), lo + ends[i]
                    for buf in bufs:
                        buf[a + i + 1 : b + i + 1] = buf[a:b]
            else:
                j = np.arange(pos[0], n)
                moved = lo + j + np.searchsorted(pos, j, side="right")
                for buf in bufs:
                    buf[moved] = buf[lo + pos[0] : lo + n].copy()
            self._t[lo + put], self._Xb[lo + put] = t, X
            self._hi += k
            at = old + np.searchsorted(pos, old, side="right")
        hi = self._hi
        near = np.concatenate([at - 1, at, put - 1, put])
        rows = lo + np.unique(near[(near >= 0) & (near < hi - lo - 1)])
        for method, (h, d, _) in self._tab.items():
            h[rows] = self._t[rows + 1] - self._t[rows]
            d[rows] = _tangents(self._Xb[rows], self._Xb[rows + 1], method)
            h[hi - 1], d[hi - 1] = 1.0, 0.0
            self._tab[method] = (h, d, hi - 1)
        where, flats = pos.tolist(), [flat(x) for x in X] if self._one else []
        for method, (_, stamps, Xs, ds, hs) in self._one.items():
            for i, x in zip(old.tolist(), Xold, strict=True):
                Xs[i] = flat(x)
            blank: list[list[float]] = [[]] * k  # each computed below
            _insert(stamps, where, t.tolist())
            _insert(Xs, where, flats)
            _insert(ds, where, blank)
            _insert(hs, where, [1.0] * k)
            h, d, _ = self._tab[method]
            changed = zip((rows - lo).tolist(), d[rows].tolist(), h[rows].tolist(), strict=True)
            for i, tangent, length in changed:
                ds[i], hs[i] = tangent, length
            ds[-1], hs[-1] = d[hi - 1].tolist(), 1.0  # the padding (a sample after the last)
        if self.buffer is not None and hi - lo > self.buffer:
            self._lo = hi - self.buffer

    def _append(self, X: np.ndarray, t: np.ndarray) -> None:
        """Samples newer than the last, in order: written after it (the buffers double when
        full); beyond ``buffer`` the oldest leave the live range."""
        k = len(t)
        if self._hi + k > len(self._t):
            self._grow(k)
        self._t[self._hi : self._hi + k] = t
        self._Xb[self._hi : self._hi + k] = X
        self._hi += k
        if self.buffer is not None and self._hi - self._lo > self.buffer:
            self._lo = self._hi - self.buffer

    def _grow(self, k: int) -> None:
        """New buffers of twice the live samples and ``k`` more, the live part (and the final
        table entries) copied to their front. Old buffers are never written again."""
        lo, hi = self._lo, self._hi
        cap = max(2 * (hi - lo + k), 16)
        t, Xb = np.empty(cap), np.empty((cap, 4, 4))
        t[: hi - lo], Xb[: hi - lo] = self._t[lo:hi], self._Xb[lo:hi]
        for method, (h, d, final) in list(self._tab.items()):
            h2, d2 = np.empty(cap), np.empty((cap, 6))
            m = max(final, lo)
            h2[: m - lo], d2[: m - lo] = h[lo:m], d[lo:m]
            self._tab[method] = (h2, d2, m - lo)
        self._t, self._Xb = t, Xb
        self._base += lo
        self._lo, self._hi = 0, hi - lo

    # --- precomputed intervals ---------------------------------------------------------
    def _tables(self, method: str) -> dict[str, np.ndarray]:
        """``h (K,)`` the interval lengths and ``d (K, 6)`` the interval tangents (``(φ, Δp)``
        or the screw ``ξ``), the last row padding (``h = 1``, ``d = 0``); computed for the
        intervals not yet final only."""
        if self._pending:
            self._merge()
        lo, hi = self._lo, self._hi
        got = self._tab.get(method)
        if got is None:
            h, d, final = np.empty(len(self._t)), np.empty((len(self._t), 6)), lo
        else:
            h, d, final = got
        a = max(final, lo)
        if a < hi - 1:
            X = self._Xb[a:hi]
            h[a : hi - 1] = np.diff(self._t[a:hi])
            d[a : hi - 1] = _tangents(X[:-1], X[1:], method)
        h[hi - 1], d[hi - 1] = 1.0, 0.0  # padding for the last stamp (u = 0 there)
        self._tab[method] = (h, d, max(a, hi - 1))
        return {"h": h[lo:hi], "d": d[lo:hi]}

    def lists(self, method: str) -> tuple[list[float], list[Flat], list[list[float]], list[float]]:
        """Stamps, poses, interval tables and lengths as Python lists (the single-time path),
        extended by the samples added since the last call."""
        tab = self._tables(method)
        lo_id, hi_id = self._base + self._lo, self._base + self._hi
        got = self._one.get(method)
        if got is None or got[0] + len(got[1]) <= lo_id or got[0] > lo_id:
            one = (lo_id, self.stamps.tolist(), [flat(x) for x in self.X], tab["d"].tolist(),
                   tab["h"].tolist())  # fmt: skip
            self._one[method] = one
            return one[1:]
        first, stamps, Xs, ds, hs = got
        end = first + len(stamps)
        if end < hi_id:  # new samples: the old last interval is final now, then the new ones
            j = end - 1 - lo_id  # the old last sample, in the live range
            stamps.extend(self._t[self._lo + j + 1 : self._hi].tolist())
            Xs.extend(flat(x) for x in self._Xb[self._lo + j + 1 : self._hi])
            ds[-1:] = tab["d"][j:].tolist()
            hs[-1:] = tab["h"][j:].tolist()
        if first < lo_id:  # the oldest left the buffer: new lists (a caller may hold the old)
            m = lo_id - first
            stamps, Xs, ds, hs = stamps[m:], Xs[m:], ds[m:], hs[m:]
        self._one[method] = (lo_id, stamps, Xs, ds, hs)
        return stamps, Xs, ds, hs

    # --- lookups -----------------------------------------------------------------------
    def refuse(self, t: float, extrapolate: float) -> ExtrapolationError:
        """The error for a time ``t`` outside the stamps (beyond ``extrapolate`` seconds)."""
        return ExtrapolationError(
            self.frames, float(t), float(self.stamps[0]), float(self.stamps[-1]),
            len(self.stamps), extrapolate,
        )  # fmt: skip

    def at_one(self, t: float, method: str, extrapolate: float) -> Flat:
        """``X_AB(t)`` for one time, in Python floats; NaN for a NaN time."""
        if t != t:
            return (math.nan,) * 12
        return chain_one((Step(self, True, ()),), t, method, extrapolate)

    def at(self, t: np.ndarray, method: str, extrapolate: float) -> np.ndarray:
        """``X_AB(t)`` ``(..., 4, 4)`` for times ``t (...)``; NaN times give NaN poses."""
        tab = self._tables(method)
        stamps = self.stamps
        flat_t = t.ravel()
        lo, hi = stamps[0] - extrapolate, stamps[-1] + extrapolate
        outside = (flat_t < lo) | (flat_t > hi)
        if outside.any():
            raise self.refuse(float(flat_t[outside][0]), extrapolate)
        n = len(stamps)
        i = np.searchsorted(stamps, flat_t, side="right") - 1
        i = np.where((i == n - 1) & (flat_t > stamps[-1]), max(n - 2, 0), np.maximum(i, 0))
        Xi = self.X[i]
        if n == 1:
            u = np.where(np.isnan(flat_t), np.nan, 0.0)
            out = Xi.copy()
        elif extrapolate > 0:  # beyond the stamps u may overflow, or be infinite (t = ±inf)
            with np.errstate(over="ignore", invalid="ignore"):
                u = (flat_t - stamps[i]) / tab["h"][i]
                out = self._interpolate(Xi, tab["d"][i], u, method)
            out[~np.isfinite(u)] = np.nan  # an infinite time: a pose NaN whole, as one time
        else:
            u = (flat_t - stamps[i]) / tab["h"][i]
            out = self._interpolate(Xi, tab["d"][i], u, method)
        exact = u == 0.0
        out[exact] = Xi[exact]
        out[np.isnan(flat_t)] = np.nan
        return out.reshape(t.shape + (4, 4))

    @staticmethod
    def _interpolate(Xi: np.ndarray, d: np.ndarray, u: np.ndarray, method: str) -> np.ndarray:
        """``X_k exp(u ξ_k)`` (screw) or ``(R_k exp(u φ_k), p_k + u Δp_k)`` (slerp) ``(N, 4, 4)``
        for the interval starts ``Xi``, tangents ``d (N, 6)`` and fractions ``u (N,)``."""
        d = d * u[:, None]
        if method == "screw":
            return Xi @ se3_lie.exp(d)
        out = Xi.copy()
        out[:, :3, :3] = Xi[:, :3, :3] @ so3.exp(d[:, :3])
        out[:, :3, 3] += d[:, 3:]
        return out
