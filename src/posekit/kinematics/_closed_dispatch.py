"""Which path solves a closed form: one pose in Python floats, a batch compiled, else numpy.

:func:`solve` runs the per-pose formulas of :mod:`posekit.kinematics._closed_form` directly
for a single pose (no numpy call per field), and their compiled loop for a batch when the
compiled extra is in use (``posekit._fast.kernel("closed_form", size)``; a large batch in
parts on the idle cores, each part the same loop); it returns None where the numpy batch
kernel (the reference) must serve. Angles within ``LIMIT_TOL`` outside a limit are set onto
it afterwards (:func:`snap_to_limits`, as the numpy paths do).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from posekit._fast import kernel
from posekit.kinematics import _closed_form as cf
from posekit.kinematics._chain_limits import TURN_LIMIT, snap_to_limits
from posekit.kinematics.results import LIMIT_TOL, ClosedFormIKResult, unbatch

__all__ = ["limits", "solve"]

_REASONS = np.array(cf.REASONS, dtype="<U24")
#: Poses per thread, at least, of a compiled batch on idle cores (``posekit._fast``'s
#: ``in_parts``): ~3.5 ms of the Puma's 8 branches (a thread's start: ~0.1 ms).
PART = 2048


def limits(qlim: np.ndarray) -> tuple[np.ndarray, ...]:
    """The joint limits as the formulas take them: widened by ``LIMIT_TOL`` and cut to
    ``+-TURN_LIMIT`` (the 2 pi rule's box: an unbounded joint, a DH table without limits, is
    legal there; its inf crashed the one-pose wrap with a ``q_ref``, OverflowError), and those
    cut to [-pi, pi] (``lo, hi, flo, fhi``, contiguous)."""
    lo = np.ascontiguousarray(np.maximum(qlim[0] - LIMIT_TOL, -TURN_LIMIT))
    hi = np.ascontiguousarray(np.minimum(qlim[1] + LIMIT_TOL, TURN_LIMIT))
    return lo, hi, np.maximum(lo, -np.pi), np.minimum(hi, np.pi)


def solve(
    pose: Callable[..., Any], rows: Callable[..., None], T: np.ndarray, consts: tuple[float, ...],
    qlim: np.ndarray, lim: tuple[np.ndarray, ...], ref: np.ndarray | None,
    result: type[ClosedFormIKResult] = ClosedFormIKResult,
) -> ClosedFormIKResult | None:  # fmt: skip
    """``T (..., 4, 4)`` checked targets (base and tool removed), ``ref`` None or of the
    batch shape of ``T`` (or ``(6,)`` for one pose), prepared as the numpy path prepares it;
    ``lim`` from :func:`limits`; ``result`` the robot's result type (its branch labels)."""
    if T.ndim == 2:
        return _one(pose, T, consts, qlim, lim, ref, result)
    loop = kernel("closed_form", T.size)
    if loop is None:
        return None
    return _batch(loop(rows, cf.LEAVES), T, consts, qlim, lim, ref, result)


def _one(
    pose: Callable[..., Any], T: np.ndarray, consts: tuple[float, ...], qlim: np.ndarray,
    lim: tuple[np.ndarray, ...], ref: np.ndarray | None, result: type[ClosedFormIKResult],
) -> ClosedFormIKResult:  # fmt: skip
    q, valid, within = [0.0] * 48, [False] * 8, [False] * 8
    singw, condw = [False] * 8, [0.0] * 8
    lo, hi, flo, fhi = (x.tolist() for x in lim)
    r = None if ref is None else ref.tolist()
    out = pose(T.ravel().tolist(), consts, lo, hi, flo, fhi, r, r is not None, q, valid, within,
               singw, condw)  # fmt: skip
    reach, code, dist, sing_s, sing_e, cond_s, cond_e = out
    fl, bo = np.array(q + condw), np.array(valid + within + singw)  # two arrays, views of them
    snap_to_limits(fl[:48].reshape(8, 6), qlim)
    f, b = np.float64, np.bool_
    return result.of(
        q=fl[:48].reshape(8, 6), valid=bo[:8], within_limits=bo[8:16], reachable=b(reach),
        reason=cf.REASONS[code], distance=f(dist), singular_shoulder=b(sing_s),
        singular_elbow=b(sing_e), singular_wrist=bo[16:], cond_shoulder=f(cond_s),
        cond_elbow=f(cond_e), cond_wrist=fl[48:], qlim=qlim,
    )  # fmt: skip


def _batch(
    loop: Callable[..., None], T: np.ndarray, consts: tuple[float, ...], qlim: np.ndarray,
    lim: tuple[np.ndarray, ...], ref: np.ndarray | None, result: type[ClosedFormIKResult],
) -> ClosedFormIKResult:  # fmt: skip
    lead = T.shape[:-2]
    n = int(np.prod(lead))
    rows = np.ascontiguousarray(T, dtype=np.float64).reshape(n, 16)
    r = np.zeros((1, 6)) if ref is None else np.ascontiguousarray(ref).reshape(-1, 6)
    q = np.empty((n, 48))
    valid, within, singw = (np.empty((n, 8), dtype=np.bool_) for _ in range(3))
    condw, vals = np.empty((n, 8)), np.empty((n, 3))
    code, flags = np.empty(n, dtype=np.int64), np.empty((n, 3), dtype=np.bool_)
    lo, hi, flo, fhi = lim
    one = r.shape[0] == 1

    def part(a: int, b: int) -> None:  # rows [a, b): one thread's share on idle cores
        loop(rows[a:b], consts, lo, hi, flo, fhi, r if one else r[a:b], ref is not None, q[a:b],
             valid[a:b], within[a:b], singw[a:b], condw[a:b], code[a:b], flags[a:b],
             vals[a:b])  # fmt: skip

    split = kernel("in_parts")
    if split is None:
        part(0, n)
    else:
        split(n, part, PART)
    snap_to_limits(q.reshape(n, 8, 6), qlim)
    u = unbatch

    def v(x: np.ndarray) -> Any:
        return u(x.reshape(lead))

    def b8(x: np.ndarray) -> np.ndarray:
        return x.reshape((*lead, 8))

    return result(
        q=q.reshape((*lead, 8, 6)), valid=b8(valid), within_limits=b8(within),
        reachable=v(flags[:, 0]), reason=v(_REASONS[code]), distance=v(vals[:, 0]),
        singular_shoulder=v(flags[:, 1]), singular_elbow=v(flags[:, 2]),
        singular_wrist=b8(singw), cond_shoulder=v(vals[:, 1]), cond_elbow=v(vals[:, 2]),
        cond_wrist=b8(condw), qlim=qlim,
    )  # fmt: skip
