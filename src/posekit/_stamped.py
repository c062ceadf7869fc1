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
from typing import NamedTuple, cast

import numpy as np

from posekit._array import as_array
from posekit.errors import ExtrapolationError, InputError
from posekit.ops import se3, se3_lie, so3
from posekit.ops._scalar import exp_matrix9, quat_from_rotvec_scaled
from posekit.ops._scalar_lie import se3_exp12

__all__ = ["METHODS", "StampedEdge", "Step", "chain_one", "seconds"]

METHODS = ("slerp", "screw")

Flat = tuple[float, ...]  # r00 r01 r02 r10 r11 r12 r20 r21 r22 px py pz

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


def flat(X: np.ndarray) -> Flat:
    """A ``(4, 4)`` transform as 12 Python floats (rotation rows, then translation)."""
    r = X.tolist()
    return (*r[0][:3], *r[1][:3], *r[2][:3], r[0][3], r[1][3], r[2][3])


def compose_flat(a: Flat, b: Flat) -> Flat:
    """``a @ b`` on flat transforms, in Python floats (~1 µs)."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8, ax, ay, az = a
    b0, b1, b2, b3, b4, b5, b6, b7, b8, bx, by, bz = b
    return (
        a0 * b0 + a1 * b3 + a2 * b6, a0 * b1 + a1 * b4 + a2 * b7, a0 * b2 + a1 * b5 + a2 * b8,
        a3 * b0 + a4 * b3 + a5 * b6, a3 * b1 + a4 * b4 + a5 * b7, a3 * b2 + a4 * b5 + a5 * b8,
        a6 * b0 + a7 * b3 + a8 * b6, a6 * b1 + a7 * b4 + a8 * b7, a6 * b2 + a7 * b5 + a8 * b8,
        a0 * bx + a1 * by + a2 * bz + ax, a3 * bx + a4 * by + a5 * bz + ay,
        a6 * bx + a7 * by + a8 * bz + az,
    )  # fmt: skip


def inverse_flat(a: Flat) -> Flat:
    """``a⁻¹ = (Rᵀ, −Rᵀ p)`` on a flat transform."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8, x, y, z = a
    return (
        a0, a3, a6, a1, a4, a7, a2, a5, a8,
        -(a0 * x + a3 * y + a6 * z), -(a1 * x + a4 * y + a7 * z), -(a2 * x + a5 * y + a8 * z),
    )  # fmt: skip


def matrix_flat(a: Flat) -> np.ndarray:
    r0, r1, r2, r3, r4, r5, r6, r7, r8, x, y, z = a
    return np.array(((r0, r1, r2, x), (r3, r4, r5, y), (r6, r7, r8, z), (0.0, 0.0, 0.0, 1.0)))


def _slerp_flat(r: Flat, d: list[float], u: float, left: Flat | None = None) -> Flat:
    """``left @ (R exp(u φ), p + u Δp)`` with ``d = (φ, Δp)`` (``left`` None: the pose itself),
    in Python floats (Rodrigues with ``exp(ψ) = I + a hat(ψ) + b hat(ψ)²``, ``a = sin θ/θ``,
    ``b = (1 − cos θ)/θ²``; series below ``θ² = 1e-8``, truncation < 1e-17). The product
    with ``left`` is :func:`compose_flat`'s, operation for operation."""
    x, y, z = u * d[0], u * d[1], u * d[2]
    s = x * x + y * y + z * z
    if s < 1e-8:
        a, b = 1.0 - s / 6.0, 0.5 - s / 24.0
    elif s <= 1.7976931348623157e308:  # the largest float: θ² did not overflow
        th = math.sqrt(s)
        a, b = math.sin(th) / th, (1.0 - math.cos(th)) / s
    else:  # θ² overflowed (|u φ| > 1e154) or u is infinite: far beyond the stamps
        return _slerp_far(r, d, u, left)
    bxy, bxz, byz = b * x * y, b * x * z, b * y * z
    ax, ay, az = a * x, a * y, a * z
    e0, e4, e8 = 1.0 - b * (y * y + z * z), 1.0 - b * (x * x + z * z), 1.0 - b * (x * x + y * y)
    e1, e3, e2, e6, e5, e7 = bxy - az, bxy + az, bxz + ay, bxz - ay, byz - ax, byz + ax
    r0, r1, r2, r3, r4, r5, r6, r7, r8, px, py, pz = r
    b0, b1, b2 = (
        r0 * e0 + r1 * e3 + r2 * e6,
        r0 * e1 + r1 * e4 + r2 * e7,
        r0 * e2 + r1 * e5 + r2 * e8,
    )
    b3, b4, b5 = (
        r3 * e0 + r4 * e3 + r5 * e6,
        r3 * e1 + r4 * e4 + r5 * e7,
        r3 * e2 + r4 * e5 + r5 * e8,
    )
    b6, b7, b8 = (
        r6 * e0 + r7 * e3 + r8 * e6,
        r6 * e1 + r7 * e4 + r8 * e7,
        r6 * e2 + r7 * e5 + r8 * e8,
    )
    bx, by, bz = px + u * d[3], py + u * d[4], pz + u * d[5]
    if left is None:
        return (b0, b1, b2, b3, b4, b5, b6, b7, b8, bx, by, bz)
    a0, a1, a2, a3, a4, a5, a6, a7, a8, qx, qy, qz = left
    return (
        a0 * b0 + a1 * b3 + a2 * b6, a0 * b1 + a1 * b4 + a2 * b7, a0 * b2 + a1 * b5 + a2 * b8,
        a3 * b0 + a4 * b3 + a5 * b6, a3 * b1 + a4 * b4 + a5 * b7, a3 * b2 + a4 * b5 + a5 * b8,
        a6 * b0 + a7 * b3 + a8 * b6, a6 * b1 + a7 * b4 + a8 * b7, a6 * b2 + a7 * b5 + a8 * b8,
        a0 * bx + a1 * by + a2 * bz + qx, a3 * bx + a4 * by + a5 * bz + qy,
        a6 * bx + a7 * by + a8 * bz + qz,
    )  # fmt: skip


def _slerp_far(r: Flat, d: list[float], u: float, left: Flat | None) -> Flat:
    """:func:`_slerp_flat` where ``θ² = |u φ|²`` overflows (an extrapolation far beyond the
    stamps, ``extrapolate=`` large): the rotation by ops.so3's one-matrix exp, which takes θ
    without squaring, as the batched path does. A pose that is not finite there (an infinite
    time, a translation past float range) is NaN whole, as a NaN time gives."""
    x, y, z = u * d[0], u * d[1], u * d[2]
    e = exp_matrix9(*quat_from_rotvec_scaled(x, y, z))  # NaN for a non-finite vector
    R, p = r[:9], (r[9] + u * d[3], r[10] + u * d[4], r[11] + u * d[5])
    X = compose_flat((*R, 0.0, 0.0, 0.0), (*e, 0.0, 0.0, 0.0))[:9] + p
    if not all(map(math.isfinite, X)):
        return (math.nan,) * 12
    return X if left is None else compose_flat(left, X)


def _screw_flat(r: Flat, d: list[float], u: float) -> Flat:
    """``X exp(u ξ)`` with ``d = ξ = (ω, v)``, in Python floats: the SE(3) exponential's
    one-element formula (:func:`posekit.ops._scalar_lie.se3_exp12`, NaN where it overflows)."""
    e = se3_exp12(*(u * k for k in d))
    return compose_flat(
        r, (e[0], e[1], e[2], e[4], e[5], e[6], e[8], e[9], e[10], e[3], e[7], e[11])
    )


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
                X = _screw_flat(Xs[i], ds[i], u)
            elif forward:  # the interpolation and the product in one go
                out = _slerp_flat(Xs[i], ds[i], u, out)
                continue
            else:
                X = _slerp_flat(Xs[i], ds[i], u)
            if not forward:
                X = inverse_flat(X)
        out = X if out is None else compose_flat(out, X)
    return cast(Flat, out)  # a path of two or more frames has an edge


class StampedEdge:
    """Samples ``X_AB (K, 4, 4)`` at sorted ``stamps (K,)`` of one edge ``(A, B)``.

    Storage grows by doubling: samples newer than the last one (the streaming case, tf's) are
    appended in amortised O(1), and the interval tables and the single-time lists are extended
    by the new intervals only, so a stream of ``add`` and lookups costs O(K), not O(K²). The
    newest stamp again replaces its pose in place; other samples (older, out of order, another
    repeated stamp) are merged by a sort and rebuild them.
    The live samples are ``[lo, hi)`` of the buffers; buffer index ``j`` is sample id
    ``base + j`` (ids only grow, so a cache knows what it covers).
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

    @property
    def stamps(self) -> np.ndarray:
        """The sorted stamps ``(K,)`` (a view: callers outside copy)."""
        return self._t[self._lo : self._hi]

    @property
    def X(self) -> np.ndarray:
        """The samples ``(K, 4, 4)`` (a view)."""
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
        if self._hi > self._lo:
            last = self._t[self._hi - 1]
            if t[0] > last and (len(t) == 1 or np.all(t[1:] > t[:-1])):  # one: no order check
                return self._append(X, t)
            if len(t) == 1 and t[0] == last:  # the newest stamp again (tf2's repeated data)
                return self._replace_last(X[0])
        self._merge(X, t)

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

    def _merge(self, X: np.ndarray, t: np.ndarray) -> None:
        """Sort the new samples in (newest wins on a repeated stamp); caches start again.
        Samples all older than a full buffer keeps are dropped at once (nothing changes)."""
        full = self.buffer is not None and self._hi - self._lo >= self.buffer
        if full and t.max() < self._t[self._lo]:
            return
        stamps_all = np.concatenate([self.stamps, t])
        X_all = np.concatenate([self.X, X])
        # newest wins on a repeated stamp: unique over the reversed order keeps the last one
        rev = stamps_all[::-1]
        _, first = np.unique(rev, return_index=True)
        keep = len(stamps_all) - 1 - first  # sorted by stamp
        if self.buffer is not None and len(keep) > self.buffer:
            keep = keep[-self.buffer :]  # oldest stamps dropped
        self._base += self._hi  # fresh ids: no cache covers them
        self._t, self._Xb = stamps_all[keep], X_all[keep]
        self._lo, self._hi = 0, len(keep)
        self._tab.clear()
        self._one.clear()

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
            rel = se3.inverse(X[:-1]) @ X[1:]
            if method == "screw":
                d[a : hi - 1] = se3_lie.log(rel)
            else:
                d[a : hi - 1, :3] = so3.log(rel[:, :3, :3])
                d[a : hi - 1, 3:] = X[1:, :3, 3] - X[:-1, :3, 3]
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
