"""Numeric inverse kinematics for any DH chain: damped Newton (Levenberg-Marquardt), batched.

The lecture ("Rückwärtskinematik Puma 560 (2)") proposes Newton's method on
``f(theta) - T = 0``. Here the residual is the 6-vector ``e = [p_T - p(q); log(R_T R(q)^T)]``
(metres, radians; both in the base frame; ``log`` is ``posekit.ops.so3.log``) and each step solves
``(J^T J + lambda I) dq = J^T e`` with the geometric Jacobian ``J`` (Levenberg 1944,
Marquardt 1963); ``lambda`` shrinks after a successful step and grows after a failed one,
element by element, so singular starts such as ``q0 = 0`` on the Puma (theta5 = 0) are safe.
Joint limits: the steps themselves are unconstrained (clipping to the limit box creates
spurious local minima on its faces: measured 99.89 % instead of 99.99 % success on the Puma);
a converged solution is shifted by multiples of 2 pi into the limits (the legal
representative nearest ``q0``, or nearest the unshifted value without ``q0``; joints without
limits are left unshifted) and accepted only if it then lies inside them. An attempt that
has not converged after ``max_iter`` steps, whose damping blew up (a local minimum), or whose
solution lies outside the limits restarts from a
uniformly random configuration within the limits, at most ``restarts`` times. Damping is
``lambda + 0.3 E`` with ``E = |e|^2 / 2`` (after Sugihara 2011), ``lambda`` adapted per element.

Targets farther from the base origin than the chain can reach (``sum_i hypot(a_i, d_i)`` plus
the tool's offset: each link moves the origin by ``d_i z_(i-1) + a_i x_i`` with ``z_(i-1)``
perpendicular to ``x_i``) are not iterated at all and report ``"beyond_reach"``.

**Success is verified**: ``success`` is true only where the forward kinematics of the
returned ``q`` is within ``tol`` of the target in metres (position) and in radians (rotation
angle). Nothing loops without bound: at most ``max_iter * (restarts + 1)`` steps per target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.errors import InputError
from posekit.kinematics._numeric_one import _residual as _residual_one
from posekit.kinematics._numeric_one import near_one, solve_one
from posekit.kinematics.dh import checked_target
from posekit.ops import so3

if TYPE_CHECKING:
    from posekit.kinematics.dh import DHRobot

__all__ = ["NumericIKResult", "ik_numeric"]

#: A ``(...)`` result field: an array for a batch, a numpy scalar (``str``) for one target.
BoolOut = np.ndarray | np.bool_
IntOut = np.ndarray | np.int64
FloatOut = np.ndarray | np.float64
StrOut = np.ndarray | str

_LAMBDA0 = 1e-6  # initial damping added to E (m^2, rad^2; the Puma's J^T J is ~0.01 .. 1)
_LAMBDA_MAX = 1e6  # damping beyond this means a local minimum: restart
_LAMBDA_MIN = 1e-12
_CAPACITY, _K_MAX = 2048, 16  # parallel random starts per round (see _solve_batch)
_W_E = 0.3  # weight of E = |e|^2 / 2 in the damping (measured: fewest steps on the Puma)


@dataclass(frozen=True)
class NumericIKResult:
    """Numeric IK outcome for targets of batch shape ``(...)``.

    Attributes
    ----------
    q : (..., n) the solution, within the joint limits (each angle the legal 2 pi
        representative nearest ``q0``, or nearest the unshifted value without ``q0``); on
        failure the best attempt, clipped into the limits (its errors are those of the
        clipped configuration); for ``"beyond_reach"`` targets ``q0`` shifted and clipped.
    success : (...) FK of ``q`` is within ``tol`` of the target in m and rad.
    iterations : (...) Newton/LM steps taken, restarts included.
    restarts : (...) random restarts used.
    pos_error : (...) m, ``|p_T - p(q)|``; rot_error : (...) rad, angle of ``R_T R(q)^T``.
    reason : (...) str: ``""`` on success, else a snake_case identifier: ``"beyond_reach"``
        (farther from the base than
        the chain reaches; not iterated), ``"not_converged"`` (steps and restarts used up:
        unreachable, or outside the limits), ``"not_finite"`` (NaN or inf in the target or
        q0). :meth:`Puma560.ik_numeric` refines ``"not_converged"`` with the closed form's
        reason (``"inside_shoulder_cylinder"``, ``"beyond_reach"``,
        ``"no_branch_within_limits"``) where it has one.
    tol : float used.

    For a single target (batch shape ``()``) the ``(...)`` fields are numpy scalars
    (``np.bool_``, ``np.int64``, ``np.float64``) and ``reason`` a Python ``str``; ``q`` is
    ``(n,)``. Batches hold arrays. Angles are radians, whatever ``degrees`` was.
    """

    q: np.ndarray
    success: BoolOut
    iterations: IntOut
    restarts: IntOut
    pos_error: FloatOut
    rot_error: FloatOut
    reason: StrOut
    tol: float


_REASON = "<U24"


def unbatch(x: np.ndarray) -> Any:
    """A 0-d array as its numpy scalar (a ``str`` for strings); other arrays unchanged."""
    if x.ndim:
        return x
    return str(x) if x.dtype.kind == "U" else x[()]


def _check_params(tol: Any, max_iter: Any, restarts: Any) -> float:
    """Validate the solver settings; returns ``tol`` as a float."""
    for name, value, low in (("max_iter", max_iter, 1), ("restarts", restarts, 0)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
            raise InputError(f"expected {name} as an integer >= {low}, got {value!r}")
    try:
        t = float(tol)
    except (TypeError, ValueError):
        t = math.nan
    if not (math.isfinite(t) and t > 0.0):
        raise InputError(f"expected tol as a finite number > 0 (metres and radians), got {tol!r}")
    return t


def _reach(robot: DHRobot) -> float:
    """Upper bound of the tool origin's distance from the base origin (m)."""
    reach = sum(math.hypot(a, d) for a, d in zip(robot._a, robot._d, strict=True))
    if robot.tool is not None:
        reach += math.hypot(*robot.tool[:3, 3].tolist())
    return reach * (1.0 + 1e-12)


def _beyond(robot: DHRobot, T: np.ndarray, tol: float) -> np.ndarray:
    """``(...)`` bool: the targets ``T (..., 4, 4)`` lie beyond the chain's reach (+ tol)."""
    p = T[..., :3, 3]
    if robot.base is not None:
        p = (p - robot.base[:3, 3]) @ robot.base[:3, :3]
    with np.errstate(over="ignore", invalid="ignore"):
        dist = np.hypot(np.hypot(p[..., 0], p[..., 1]), p[..., 2])
        return np.asarray(dist > _reach(robot) + tol)


def _beyond_one(robot: DHRobot, p: tuple[float, ...], tol: float) -> bool:
    """:func:`_beyond` for one target position ``p`` in plain floats."""
    if robot.base is not None:
        B = robot._base_cols
        d = [p[k] - B[3][k] for k in range(3)]
        p = tuple(B[j][0] * d[0] + B[j][1] * d[1] + B[j][2] * d[2] for j in range(3))
    return math.hypot(p[0], p[1], p[2]) > _reach(robot) + tol


def _residual(
    robot: DHRobot, q: np.ndarray, Tc: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Residual ``e (M, 6)``, Jacobian ``(M, 6, n)``, position and angle errors ``(M,)``.

    ``q (M, n)``; ``Tc (4, 3, M)``: the target's columns ``n, o, a, p``. The rotation part is
    ``log(R_T R^T)`` by :func:`posekit.ops.so3.log` (through the quaternion: accurate near 0
    and near π, where the trace formula loses half the digits), with
    ``R_T R^T = sum_k t_k r_k^T`` over the columns ``r_k`` of ``R`` and ``t_k`` of ``R_T``.
    """
    J, (x, y, z, p) = robot._jacobian_cf(robot._chain(q, keep=True))
    e_p = Tc[3] - p
    R_err = np.einsum("kim,kjm->mij", Tc[:3], np.stack([x, y, z]))
    e = np.empty((R_err.shape[0], 6))
    e[:, :3] = e_p.T
    w = so3.log(R_err)  # callers hold errstate(ignore): NaN candidates stay quiet
    e[:, 3:] = w
    w0, w1, w2 = w.T
    return (
        e,
        np.moveaxis(J, -1, 0),
        np.hypot(np.hypot(e_p[0], e_p[1]), e_p[2]),
        np.hypot(np.hypot(w0, w1), w2),
    )


def _wrap_near(q: np.ndarray, qlim: np.ndarray, ref: np.ndarray | None) -> np.ndarray:
    """Shift each angle by a multiple of 2 pi into its limits, the representative nearest
    ``ref`` (``None``: nearest ``q`` itself, so an angle in its limits stays); joints without
    limits are unchanged. Where no representative is legal the result lies outside."""
    lo, hi = qlim[0], qlim[1]
    two_pi = 2 * np.pi
    r = q if ref is None else ref
    with np.errstate(invalid="ignore", over="ignore"):
        c = q + two_pi * np.round((r - q) / two_pi)
        c = np.where(c > hi, c - two_pi * np.ceil((c - hi) / two_pi), c)
        c = np.where(c < lo, c + two_pi * np.ceil((lo - c) / two_pi), c)
    return np.where(np.isfinite(lo) | np.isfinite(hi), c, q)


def _random_q(robot: DHRobot, rng: np.random.Generator, m: int) -> np.ndarray:
    return rng.uniform(robot._qlim_box[0], robot._qlim_box[1], size=(m, robot.n))


def _attempt(
    robot: DHRobot,
    T: np.ndarray,
    q: np.ndarray,
    tid: np.ndarray,
    tol: float,
    max_iter: int,
    ref: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """At most ``max_iter`` LM steps for candidates ``q (M, n)`` aiming at targets ``tid``.

    A candidate stops when it converges (then shifted by 2 pi into the limits, nearest
    ``ref[tid]`` or its unshifted value; ``ok`` if that is legal), when its damping blows up
    (a local minimum), or when a sibling candidate of the same target has succeeded. Returns
    ``q``, ``ok (M,)``, squared error, steps taken.
    """
    q = q.copy()
    e, J, ep, er = _residual(robot, q, T[:, :, tid])
    lam = np.full(len(q), _LAMBDA0)
    ok = np.zeros(len(q), dtype=bool)
    steps = np.zeros(len(q), dtype=np.int64)
    won = np.zeros(T.shape[-1], dtype=bool)  # per target: some candidate succeeded
    idx = np.arange(len(q))
    eye = np.eye(robot.n)
    for it in range(max_iter + 1):
        conv = (ep[idx] <= tol) & (er[idx] <= tol)
        c_idx = idx[conv]
        w = _wrap_near(q[c_idx], robot.qlim, None if ref is None else ref[tid[c_idx]])
        legal = np.all((w >= robot.qlim[0]) & (w <= robot.qlim[1]), axis=-1)
        good = idx[conv][legal]
        q[good], ok[good] = w[legal], True
        won[tid[good]] = True
        idx = idx[~conv & (lam[idx] <= _LAMBDA_MAX) & ~won[tid[idx]]]
        if not idx.size or it == max_iter:
            break
        Jt = np.swapaxes(J[idx], -1, -2)
        damp = lam[idx] + _W_E * 0.5 * np.sum(e[idx] ** 2, axis=-1)  # Sugihara: lambda + w E
        A = Jt @ J[idx] + damp[:, None, None] * eye
        q_new = q[idx] + np.linalg.solve(A, Jt @ e[idx, :, None])[..., 0]
        e_n, J_n, ep_n, er_n = _residual(robot, q_new, T[:, :, tid[idx]])
        better = np.sum(e_n * e_n, axis=-1) < np.sum(e[idx] ** 2, axis=-1)
        acc = idx[better]
        q[acc], e[acc], J[acc], ep[acc], er[acc] = (
            q_new[better], e_n[better], J_n[better], ep_n[better], er_n[better]
        )  # fmt: skip
        lam[idx] = np.where(better, np.maximum(lam[idx] * 0.1, _LAMBDA_MIN), lam[idx] * 10.0)
        steps[idx] += 1
    return q, ok, ep * ep + er * er, steps


def _solve_batch(
    robot: DHRobot, T: np.ndarray, q0: np.ndarray, live: np.ndarray, tol: float,
    max_iter: int, restarts: int, gen: np.random.Generator, ref: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Attempts in rounds: q0 first, then random starts for the targets still unsolved.

    A round gives each unsolved target ``k`` parallel random starts, ``k`` growing as
    fewer targets remain (``_CAPACITY`` candidates per round, at most ``_K_MAX`` each), so the
    last hard targets do not run step after step alone. Returns ``q``, steps, starts used.
    """
    N = q0.shape[0]
    q_out, best = q0.copy(), np.full(N, np.inf)
    steps, starts = np.zeros(N, dtype=np.int64), np.zeros(N, dtype=np.int64)
    solved = ~live
    tid, q = np.flatnonzero(live), q0[live]
    while tid.size:
        q, ok, err, n = _attempt(robot, T, q, tid, tol, max_iter, ref)
        np.add.at(steps, tid, n)
        err = np.where(ok, -1.0, err)  # a success beats any failure
        order = np.lexsort((err, tid))
        t_first, i_first = np.unique(tid[order], return_index=True)
        pick = order[i_first]
        better = err[pick] < best[t_first]
        q_out[t_first[better]], best[t_first[better]] = q[pick[better]], err[pick[better]]
        solved[t_first[ok[pick]]] = True
        left = t_first[~solved[t_first] & (starts[t_first] < restarts)]
        k = np.clip(_CAPACITY // max(left.size, 1), 1, _K_MAX)
        k = np.minimum(k, restarts - starts[left])
        starts[left] += k
        tid = np.repeat(left, k)
        q = _random_q(robot, gen, tid.size)
    return q_out, steps, starts


def ik_numeric(
    robot: DHRobot,
    X: Any,
    *,
    q0: Any = None,
    tol: float = 1e-10,
    max_iter: int = 30,
    restarts: int = 50,
    rng: Any = None,
    degrees: bool = False,
) -> NumericIKResult:
    """Solve ``fk(q) = X`` numerically for any :class:`DHRobot`, batched over targets.

    Parameters
    ----------
    robot : DHRobot
    X : SE3 or array_like (..., 4, 4)
        Target tool poses in the robot's reference frame.
    q0 : array_like (..., n), optional
        Start configuration(s), broadcast against the targets; default zeros. A converged
        answer takes, joint by joint, the legal 2 pi representative nearest ``q0``.
    tol : float
        Success threshold (> 0), metres for position and radians for the rotation angle.
    max_iter : int
        Steps per attempt (>= 1); restarts : int, random restarts per target after the
        first attempt (>= 0). Invalid settings raise ``ValueError``.
    rng : numpy Generator, int or None
        Source of the restart configurations (``np.random.default_rng(rng)``).
    degrees : bool, keyword-only
        ``q0`` in degrees. The result stays in radians (``np.degrees(res.q)``), like every
        result object of posekit.

    Returns
    -------
    NumericIKResult
        Arrays of batch shape ``(...)``; numpy scalars (``reason`` a ``str``) for one target.
    """
    tol = _check_params(tol, max_iter, restarts)
    T = checked_target(X, robot._frames)
    q_start = np.zeros(robot.n) if q0 is None else robot._q(q0, degrees, "q0")
    if T.ndim == 2 and q_start.ndim == 1:
        return _one(robot, T, q_start, q0 is not None, tol, max_iter, restarts, rng)
    try:
        shape = np.broadcast_shapes(T.shape[:-2], q_start.shape[:-1])
    except ValueError:
        raise InputError(
            f"expected target poses X (..., 4, 4) and q0 (..., {robot.n}) with broadcastable "
            f"batch shapes, got {T.shape} and {q_start.shape}"
        ) from None
    T = np.broadcast_to(T, (*shape, 4, 4)).reshape(-1, 4, 4)
    q_start = np.broadcast_to(q_start, (*shape, robot.n)).reshape(-1, robot.n)
    finite = np.all(np.isfinite(T), axis=(-2, -1)) & np.all(np.isfinite(q_start), axis=-1)
    T = np.where(finite[:, None, None], T, np.eye(4))
    beyond = finite & _beyond(robot, T, tol)
    T = np.ascontiguousarray(np.moveaxis(T[:, :3, :], 0, -1).transpose(1, 0, 2))  # (4, 3, N)
    q_start = np.where(finite[:, None], q_start, 0.0)
    ref = None if q0 is None else q_start
    gen = np.random.default_rng(rng)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        live = finite & ~beyond
        q, steps, starts = _solve_batch(
            robot, T, q_start, live, tol, max_iter, restarts, gen, ref
        )  # fmt: skip
        q = np.clip(_wrap_near(q, robot.qlim, ref), robot.qlim[0], robot.qlim[1])
        _, _, ep, er = _residual(robot, q, T)  # verify what is returned
    success = finite & (ep <= tol) & (er <= tol)
    reason = np.where(
        success,
        "",
        np.where(beyond, "beyond_reach", np.where(finite, "not_converged", "not_finite")),
    )
    nan = np.where(finite, 0.0, np.nan)
    return NumericIKResult(
        q=(q + nan[:, None]).reshape((*shape, robot.n)),
        success=unbatch(success.reshape(shape)),
        iterations=unbatch(steps.reshape(shape)),
        restarts=unbatch(starts.reshape(shape)),
        pos_error=unbatch((ep + nan).reshape(shape)),
        rot_error=unbatch((er + nan).reshape(shape)),
        reason=unbatch(reason.astype(_REASON).reshape(shape)),
        tol=float(tol),
    )


def _one(
    robot: DHRobot, T: np.ndarray, q0: np.ndarray, has_q0: bool, tol: float, max_iter: int,
    restarts: int, rng: Any,
) -> NumericIKResult:  # fmt: skip
    """One target through the plain-float solver (same algorithm, ~10x less overhead)."""
    Tc = [tuple(c) for c in T[:3, :].T.tolist()]
    finite = bool(np.isfinite(T).all()) and all(math.isfinite(v) for v in q0)  # bottom row too
    q, it, rs = [math.nan] * robot.n, 0, 0
    ep = er = math.nan
    beyond = finite and _beyond_one(robot, Tc[3], tol)
    ref = q0.tolist() if has_q0 else None
    if beyond:
        q = near_one(robot, q0.tolist(), ref)
    elif finite:
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            q, _, it, rs = solve_one(
                robot,
                Tc,
                q0.tolist(),
                ref,
                tol,
                max_iter,
                restarts,
                rng,
                _LAMBDA0,
                _LAMBDA_MIN,
                _LAMBDA_MAX,
                _W_E,
            )
    if finite:
        q = [min(max(v, lo), hi) for v, lo, hi in zip(q, robot._lo, robot._hi, strict=True)]
        _, _, ep, er = _residual_one(robot, q, Tc)  # verify what is returned
    ok = ep <= tol and er <= tol
    reason = "" if ok else "beyond_reach" if beyond else "not_converged" if finite else "not_finite"
    return NumericIKResult(
        q=np.array(q), success=np.bool_(ok), iterations=np.int64(it), restarts=np.int64(rs),
        pos_error=np.float64(ep), rot_error=np.float64(er), reason=reason, tol=float(tol),
    )  # fmt: skip
