"""Inverse kinematics along a Cartesian path: one continuous joint trajectory, with a report.

For a robot with a closed form (a ``robot.ik(X)`` that returns every branch with masks, as
:meth:`Puma560.ik`), all branches of all samples are solved in one batch; the walk then keeps
the current branch while it stays inside the limits, moves less than ``max_step`` (rad,
any joint) per sample and does not turn back where another branch goes straight on (two
branches cross at a singularity, where their labels swap), and elsewhere takes the in-limits
branch nearest (wrapped, max over joints) to the previous configuration; of several within
``max_step`` of it, the one nearest the straight continuation of the last two samples. A
change of branch with a small step is a continuous crossing (through a singularity); a
larger step is a jump, and it is *unavoidable* where the previous branch has no in-limits
solution. At a wrist singularity the angle the closed form leaves free (the Puma's theta4,
the UR's theta6) is taken from the last solution before it (``q_start`` before the first),
so it holds still along the self-motion instead of snapping to 0. Angles are unwrapped
along the path (no 2π jumps), then shifted per joint by a multiple of 2π to start nearest
``q_start`` (else to fit the joint limits on the most samples); after a jump, each joint
of the next piece takes the turn of its solved angle that fits the limits on most of the
piece (among equals, the one nearest the unwrapped path). Samples whose unwrapped angles leave
the limits are reported as ``"joint_limit"``.

Other robots use ``robot.ik_numeric`` sample by sample, each warm-started from the previous
solution (``restarts=0`` first, the solver's default restarts only where that fails, drawn
from ``rng``: by default the seed 0, so that a path comes out the same on every run). A jump
is unavoidable there only where the warm start failed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from posekit._array import as_array, generator
from posekit._options import flag
from posekit._record import ArrayRecord
from posekit.errors import InputError
from posekit.groups import SE3

__all__ = ["IKPathResult", "ik_path"]

_TWO_PI = 2.0 * math.pi
_STRAIGHT = 1e-9  # rad: a slot's deviation from its straight continuation that is no turn


@dataclass(frozen=True, eq=False)
class IKPathResult(ArrayRecord):
    """IK along ``T`` samples.

    Attributes
    ----------
    q : (T, n) joint angles, unwrapped along the path; NaN where no solution.
    success : (T,) a solution within the joint limits was found.
    branch : (T,) closed-form branch slot (``robot.ik`` order), -1 for none or numeric IK.
    reason : (T,) str: ``""``, the IK's reason (``"beyond_reach"``, ...), or
        ``"joint_limit"`` (the unwrapped angle left the limits).
    crossings : indices k where the branch changed between k−1 and k continuously.
    jumps : indices k where some joint moved more than ``max_step`` between k−1 and k.
    unavoidable : indices k of jumps where the previous branch had no in-limits solution
        (numeric IK: where the solve warm-started from sample k−1's solution failed, so
        that sample k's came from a restart; a jump from a warm start that converged is
        not counted, as a nearer solution may exist).
    singular : (T,) the chosen solution is near a singularity (closed form: any
        ``cond_*`` below ``singular_tol``; numeric: unknown, False).
    """

    q: np.ndarray
    success: np.ndarray
    branch: np.ndarray
    reason: np.ndarray
    crossings: np.ndarray
    jumps: np.ndarray
    unavoidable: np.ndarray
    singular: np.ndarray


def _dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Largest wrapped joint difference ``|a − b|`` (rad) over the last axis (exact for
    ``|a − b| ≤ 5π``, as for angles within limits narrower than 5π: in place, no remainder;
    wider differences take the remainder formula)."""
    d = np.subtract(a, b)
    np.abs(d, out=d)
    if d.size and np.fmax.reduce(d, axis=None) > 5.0 * math.pi:  # fmax: NaN rows (no branch)
        # do not hide the wide rows (np.max would be NaN, and NaN > 5π False)
        return np.max(np.abs(np.remainder(a - b + math.pi, _TWO_PI) - math.pi), axis=-1)
    e = d - _TWO_PI
    np.abs(e, out=e)
    np.minimum(d, e, out=d)
    e -= _TWO_PI  # |(|a−b| − 2π)| − 2π: the 4π representative, where |a − b| ≥ 2π
    np.abs(e, out=e)
    np.minimum(d, e, out=d)
    return np.max(d, axis=-1)


def _rowmax(d: np.ndarray) -> np.ndarray:
    """``max(d, axis=-1)`` of ``d (N, n)`` as n − 1 column maxima (numpy's reduction over a
    short last axis is ~6x slower); NaN propagates as in ``np.max``."""
    r = np.maximum(d[:, 0], d[:, 1]) if d.shape[1] > 1 else d[:, 0].copy()
    for j in range(2, d.shape[1]):
        np.maximum(r, d[:, j], out=r)
    return r


def _over(a: np.ndarray, b: np.ndarray, max_step: float) -> np.ndarray:
    """``(N,)`` bool: the wrapped step ``_dist(a, b)`` exceeds ``max_step`` (or is NaN), for
    ``a, b (N, n)``. The raw ``max |a − b|`` bounds the wrapped one from above, so only rows
    where it is over ``max_step`` need the wrapped distance (the same answer as ``_dist``)."""
    d = np.subtract(a, b)
    np.abs(d, out=d)
    with np.errstate(invalid="ignore"):
        over = ~(_rowmax(d) <= max_step)
        rows = np.flatnonzero(over)
        if rows.size:
            over[rows] = ~(_dist(a[rows], b[rows]) <= max_step)
    return over


def _targets(robot: Any, X: Any) -> Any:
    if isinstance(X, list | tuple) and X and all(isinstance(x, SE3) for x in X):
        X = SE3.stack(X)  # a list of poses: one path (labels must agree)
    m = X._m if isinstance(X, SE3) else as_array(X, (4, 4), "a path of poses X")
    if m.ndim != 3 or m.shape[-2:] != (4, 4):
        raise InputError(
            f"expected a path of poses (T, 4, 4) or an SE3 of shape (T,), got {m.shape}"
        )
    return X if isinstance(X, SE3) else m


def _turns_back(q: np.ndarray, ok: np.ndarray, b: int) -> np.ndarray:
    """``(T,)`` bool: samples ``t >= 2`` where another in-limits slot lies nearer the straight
    continuation ``2 q[t-1, b] - q[t-2, b]`` of slot ``b`` than half of ``b``'s own distance
    to it: ``b`` turns back where two slots cross (a singularity, where the closed form's
    labels swap) and the other slot goes on. Only rows where a joint of ``b`` turns (off its
    continuation by over ``_STRAIGHT`` rad and over a quarter of its own step; turning back
    at a crossing, about twice the step) are compared: on a smooth path, a few."""
    out = np.zeros(len(q), dtype=bool)
    if len(q) < 3:
        return out
    qb = q[:, b]
    ahead = 2.0 * qb[1:-1] - qb[:-2]
    with np.errstate(invalid="ignore"):
        off = np.abs(np.remainder(qb[2:] - ahead + math.pi, _TWO_PI) - math.pi)
        step = np.abs(np.remainder(qb[2:] - qb[1:-1] + math.pi, _TWO_PI) - math.pi)
        turn = np.any((off > _STRAIGHT) & (off > 0.25 * step), axis=1)  # NaN: a break already
        rows = np.flatnonzero(turn)
        own = np.max(off[rows], axis=1)
        if rows.size:
            other = _dist(q[rows + 2], ahead[rows, None, :])  # (r, 8)
            other[~ok[rows + 2]] = np.inf
            other[:, b] = np.inf
            out[rows + 2] = np.min(other, axis=1) < 0.5 * own
    return out


def _walk(q: np.ndarray, ok: np.ndarray, start: np.ndarray | None, max_step: float) -> np.ndarray:
    """Branch slot per sample (-1: none); loops only over samples where a choice is needed.
    A branch's breaks (out of limits, or a step over ``max_step``) are found only for the
    branches the walk takes (usually one of eight)."""
    T = len(q)
    breaks: dict[int, np.ndarray] = {}

    def bad_at(b: int) -> np.ndarray:
        got = breaks.get(b)
        if got is None:
            bad = ~ok[:, b]
            qb = np.ascontiguousarray(q[:, b])  # one strided copy, then contiguous passes
            bad[1:] |= _over(qb[1:], qb[:-1], max_step)
            bad |= _turns_back(q, ok, b)
            got = breaks[b] = np.flatnonzero(bad)
        return got

    choice = np.full(T, -1)
    b, prev, t = -1, start, 0
    while t < T:
        if b >= 0:
            j = bad_at(b)
            k = int(np.searchsorted(j, t))
            s = int(j[k]) if k < len(j) else T
            choice[t:s] = b
            if s > t:
                prev, t = q[s - 1, b], s
            if t >= T:
                break
        cand = ok[t]
        if not cand.any():
            choice[t], b, t = -1, -1, t + 1
            continue
        if prev is None:
            b = int(np.argmax(cand))  # the first in-limits branch
        else:  # nearest the last sample; of several continuous ones, nearest its continuation
            d = np.where(cand, _dist(q[t], prev), np.inf)
            near = d <= max_step
            if t >= 2 and choice[t - 1] >= 0 and choice[t - 2] >= 0 and near.sum() > 1:
                ahead = 2.0 * q[t - 1, choice[t - 1]] - q[t - 2, choice[t - 2]]
                d = np.where(near, _dist(q[t], ahead), np.inf)
            b = int(np.argmin(d))
        choice[t], prev, t = b, q[t, b], t + 1
    return choice


def _revolute(robot: Any) -> np.ndarray:
    """``(n,)`` bool: the revolute joints (all of them for a robot that does not say)."""
    rev = getattr(robot, "revolute", None)
    return np.ones(len(robot.qlim[0]), dtype=bool) if rev is None else np.asarray(rev, dtype=bool)


def _unwrap(
    q: np.ndarray, robot: Any, q_start: np.ndarray | None, max_step: float | None = None
) -> np.ndarray:
    """Unwrap the revolute joints of the valid rows along the path, then shift each by 2πk
    (k ∈ −1, 0, 1): to start nearest ``q_start`` if given, else to fit the limits on the most
    samples. Prismatic joints (metres) are left as they are.

    With ``max_step``, a step of a revolute joint over it (wrapped: a jump) starts a new
    piece, and every piece after the first (the first too without ``q_start``) takes, per
    joint, the turn of its solved angles (``q``, ±1 turn) that fits the limits on most of
    its samples (among equals, the one nearest the unwrapped path). Unwrapping across a jump
    carried the turns before it and put reachable samples out of their limits (a Puma
    joint 4 at 269° for −91°: "joint_limit")."""
    good = ~np.isnan(q).any(axis=1)
    if not good.any():
        return q
    rev = _revolute(robot)
    u = q[good]  # a copy
    if len(u) > 1 and np.max(np.abs(np.diff(u[:, rev], axis=0)), initial=0.0) >= math.pi:
        u[:, rev] = np.unwrap(u[:, rev], axis=0)  # else unwrap adds 0
    k = np.array([0.0, -1.0, 1.0])  # preferred in this order on a tie
    lo, hi = robot.qlim[0] - 1e-12, robot.qlim[1] + 1e-12
    if q_start is not None:  # the robot is at q_start: start nearest it, within the limits
        cand = u[0][:, None] + _TWO_PI * k  # (a solution at a limit, 3.2 rad from q_start,
        far = np.abs(cand - q_start[:, None])  # was moved a turn out of it: "joint_limit")
        legal = (cand >= lo[:, None]) & (cand <= hi[:, None])
        pick = np.argmin(np.where(legal, far, far + 1e300), axis=1)
        u += np.where(rev, _TWO_PI * k[pick], 0.0)
    first = 1 if q_start is not None else 0  # the pieces that choose their turn
    starts = np.zeros(1, dtype=np.intp)
    if max_step is not None and len(u) > 1 and rev.any():
        starts = np.concatenate(
            [starts, np.flatnonzero(_over(u[1:, rev], u[:-1, rev], max_step)) + 1]
        )
    if len(starts) > first:
        u = _fit_pieces(u, q[good], starts, first, rev, k, lo, hi)
    if good.all():
        return u
    out = q.copy()
    out[good] = u
    return out


def _fit_pieces(
    u: np.ndarray, raw: np.ndarray, starts: np.ndarray, first: int, rev: np.ndarray,
    k: np.ndarray, lo: np.ndarray, hi: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """Pieces ``starts[first:]`` of the unwrapped path ``u`` moved, per revolute joint, to
    the turn of the solved angles ``raw`` at their start (±1, as ``k``) with the most samples
    in ``[lo, hi]`` (among equals, the nearest ``u``) (module doc; :func:`_unwrap`)."""
    size = np.diff(np.concatenate([starts, [len(u)]]))
    turns = np.rint((u[starts] - raw[starts]) / _TWO_PI)  # (P, n): u's turns off the solution
    base = u - _TWO_PI * np.repeat(turns, size, axis=0)  # each piece from its solved start
    cand = base[None] + _TWO_PI * k[:, None, None]  # (3, T, n)
    inside = ((cand >= lo) & (cand <= hi)).astype(np.intp)
    fit = np.add.reduceat(inside, starts, axis=1)  # (3, P, n)
    off = np.abs(k[:, None, None] - turns[None])  # turns away from the unwrapped path
    pick = np.argmin(np.where(fit == fit.max(axis=0), off, np.inf), axis=0)  # (P, n)
    moved = base + _TWO_PI * np.repeat(k[pick], size, axis=0)
    rows = slice(int(starts[first]), None)
    out = u.copy()
    out[rows, rev] = moved[rows, rev]
    return out


def _indices(mask: np.ndarray) -> np.ndarray:
    return np.flatnonzero(mask)


def _follow_wrist(
    robot: Any, X: Any, res: Any, q: np.ndarray, ok: np.ndarray, choice: np.ndarray,
    q_start: np.ndarray | None, max_step: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Samples with a wrist-singular slot solved again with ``q_ref`` = the solution of the
    last non-singular sample before them (``q_start`` before the first), so the free angle
    (the Puma's theta4, the UR's theta6; else 0) holds still along the self-motion; then the
    walk again. Without a reference (no earlier solution, no ``q_start``) a sample stays."""
    sing = np.asarray(res.singular_wrist).any(axis=-1)
    if not sing.any():
        return q, ok, choice
    T = len(q)
    rows = np.arange(T)
    sel = q[rows, np.maximum(choice, 0)]
    anchor = (choice >= 0) & ~sing
    last = np.maximum.accumulate(np.where(anchor, rows, -1))  # the last anchor at or before
    before = np.concatenate([[-1], last[:-1]])
    has = before >= 0
    ref = sel[np.maximum(before, 0)]
    if q_start is not None:
        ref[~has] = q_start
        has[:] = True
    idx = np.flatnonzero(sing & has)
    if idx.size == 0:
        return q, ok, choice
    m = X._m if isinstance(X, SE3) else X
    again = robot.ik(SE3._unchecked(m[idx], X.frames) if isinstance(X, SE3) else m[idx],
                     q_ref=ref[idx])  # fmt: skip
    q, ok = q.copy(), ok.copy()
    q[idx], ok[idx] = np.asarray(again.q), np.asarray(again.within_limits)
    return q, ok, _walk(q, ok, q_start, max_step)


def _closed_form(
    robot: Any, X: Any, q_start: np.ndarray | None, max_step: float, tol: float
) -> IKPathResult:
    res = robot.ik(X)
    q, ok = np.asarray(res.q), np.asarray(res.within_limits)
    choice = _walk(q, ok, q_start, max_step)
    q, ok, choice = _follow_wrist(robot, X, res, q, ok, choice, q_start, max_step)
    T = len(q)
    rows = np.arange(T)
    found = choice >= 0
    sel = np.where(found[:, None], q[rows, np.maximum(choice, 0)], np.nan)
    qu = _unwrap(sel, robot, q_start, max_step)
    within = np.asarray(robot.within_limits(np.where(found[:, None], qu, 0.0)))
    reason = np.asarray(np.broadcast_to(res.reason, (T,))).astype("<U24")
    reason[found & ~within] = "joint_limit"
    prev, cur = choice[:-1], choice[1:]
    both = (prev >= 0) & (cur >= 0)
    jump = both & _over(sel[1:], sel[:-1], max_step)
    change = both & (prev != cur)
    prev_ok = ok[rows[1:], np.maximum(prev, 0)]
    cw = np.asarray(res.cond_wrist)[rows, np.maximum(choice, 0)]
    ce = np.broadcast_to(np.asarray(res.cond_elbow), (T,))
    cs = np.broadcast_to(np.asarray(res.cond_shoulder), (T,))
    singular = found & ((cw < tol) | (ce < tol) | (cs < tol))
    return IKPathResult(
        q=qu, success=found & within, branch=choice, reason=reason,
        crossings=_indices(change & ~jump) + 1, jumps=_indices(jump) + 1,
        unavoidable=_indices(jump & ~prev_ok) + 1, singular=singular,
    )  # fmt: skip


def _numeric(
    robot: Any, X: Any, q_start: np.ndarray | None, max_step: float, rng: Any
) -> IKPathResult:
    m = X._m if isinstance(X, SE3) else X
    T, n = len(m), len(robot.qlim[0])
    q = np.full((T, n), np.nan)
    reason = np.full(T, "", dtype="<U24")
    prev = np.zeros(n) if q_start is None else q_start
    restarted = np.zeros(T, dtype=bool)  # the warm start from the previous solution failed
    for k in range(T):
        target = SE3._unchecked(m[k], X.frames) if isinstance(X, SE3) else m[k]
        r = robot.ik_numeric(target, q0=prev, restarts=0)
        if not r.success:  # sample k draws the restarts of target k of one call with rng
            restarted[k] = True
            r = robot.ik_numeric(target, q0=prev, rng=rng, first_index=k)
        if r.success:
            q[k] = prev = r.q
        reason[k] = r.reason
    found = ~np.isnan(q).any(axis=1)
    qu = _unwrap(q, robot, q_start, max_step)
    within = np.asarray(robot.within_limits(np.where(found[:, None], qu, 0.0)))
    reason[found & ~within] = "joint_limit"
    with np.errstate(invalid="ignore"):  # unwrapped: the plain step (metres for prismatic)
        jump = np.max(np.abs(np.diff(qu, axis=0)), axis=-1, initial=0.0) > max_step
    return IKPathResult(
        q=qu, success=found & within, branch=np.full(T, -1), reason=reason,
        crossings=np.zeros(0, dtype=int), jumps=_indices(jump) + 1,
        unavoidable=_indices(jump & restarted[1:]) + 1, singular=np.zeros(T, dtype=bool),
    )  # fmt: skip


def ik_path(
    robot: Any, X: Any, q_start: Any = None, *, max_step: float = 0.5,
    singular_tol: float = 1e-3, degrees: bool = False, rng: Any = 0,
) -> IKPathResult:  # fmt: skip
    """Joint angles ``(T, n)`` along poses ``X (T,)``, continuous where the path allows.

    Parameters
    ----------
    robot : a robot with ``fk``, ``qlim``, ``within_limits`` and ``ik`` (closed form, all
        branches) or ``ik_numeric``.
    X : SE3 of shape (T,) or array (T, 4, 4)
        Target tool poses along the path (e.g. :func:`posekit.trajectory.ctraj`).
    q_start : (n,), optional
        Configuration to start nearest to (else the first in-limits branch at the start).
    max_step : float
        Largest joint motion (rad) between samples that counts as continuous.
    singular_tol : float
        ``cond_*`` threshold of the closed-form result below which a sample is singular.
    degrees : bool
        ``q_start`` in degrees (the result is in radians).
    rng : int, numpy Generator or None
        Restart key of the numeric fallback (``ik_numeric``'s ``rng``); the default 0 gives
        the same path on every run, None fresh entropy. Unused by a closed form.

    Returns
    -------
    IKPathResult (module doc for the rules and the report).
    """
    m, degrees = _targets(robot, X), flag(degrees, "degrees")
    start = None
    if q_start is not None:  # non-numbers: as_array's TypeError naming q_start
        start = as_array(q_start, (), "q_start").reshape(-1)
        if start.shape != (len(robot.qlim[0]),) or not np.all(np.isfinite(start)):
            raise InputError(
                f"expected a finite q_start of shape ({len(robot.qlim[0])},), got {start.shape}"
            )
        start = np.where(_revolute(robot), np.radians(start), start) if degrees else start
    for name, v in (("max_step", max_step), ("singular_tol", singular_tol)):
        if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
            raise TypeError(f"expected {name} as a number, got {v!r}")
    if not (max_step > 0 and singular_tol >= 0):
        raise InputError(
            f"expected max_step > 0 and singular_tol ≥ 0, got {max_step}, {singular_tol}"
        )
    if callable(getattr(robot, "ik", None)):
        return _closed_form(robot, m, start, float(max_step), float(singular_tol))
    return _numeric(robot, m, start, float(max_step), _restart_rng(rng))


def _restart_rng(rng: Any) -> Any:
    """``rng`` as ``ik_numeric`` takes it: None, a Generator or a seed >= 0 as given; any
    other ``np.random.default_rng`` argument as one Generator for the whole path."""
    seed = isinstance(rng, int | np.integer) and not isinstance(rng, bool) and rng >= 0
    if rng is None or seed or isinstance(rng, np.random.Generator):
        return rng
    return generator(rng)  # refusals as InputError
