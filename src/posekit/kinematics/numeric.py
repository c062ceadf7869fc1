"""Numeric inverse kinematics for any chain: Levenberg-Marquardt with masks, batched.

Written against the public interface of :class:`posekit.kinematics.Robot` (``pose_and_jacobian``,
``qlim``, ``wrap``, ``within_limits``, ``random_q``, ``reach``). The lecture ("Rückwärtskinematik
Puma 560 (2)") proposes Newton's method on ``f(theta) - T = 0``. The residual is the twist-order
6-vector ``e = [log(R_T R(q)^T); p_T - p(q)]`` (radians, metres; base axes; ``log`` is
``posekit.ops.so3.log``), weighted by the ``mask`` ``W`` (6 weights in the order (omega, v);
``"position"`` = (0, 0, 0, 1, 1, 1), ``"orientation"`` = (1, 1, 1, 0, 0, 0)). Each step solves
``(J^T W^2 J + lambda' I) dq = J^T W^2 e`` with the ``base_aligned`` Jacobian (Levenberg 1944,
Marquardt 1963); ``lambda' = lambda + 0.3 E``, ``E = |W e|^2 / 2`` (after Sugihara 2011),
``lambda`` shrinking after a successful step and growing after a failed one, per candidate, so
singular starts (``q0 = 0`` on the Puma) are safe. A damped step is the smallest joint motion
that reduces the error, so a redundant arm (7 joints) converges to a solution near its start:
redundancy is resolved toward ``q0``.

Joint limits: steps are unconstrained (clipping to the box creates spurious minima on its faces:
measured 99.89 % instead of 99.99 % success on the Puma); a converged solution is shifted by
2 pi into the limits (revolute joints only, nearest ``q0``) and accepted only if it then lies
inside them. An attempt that has not converged in ``max_iter`` steps, whose damping blew up, or
whose solution lies outside the limits restarts from a random configuration in the limits
(:meth:`Robot.random_q`), at most ``restarts`` times. Targets farther than the chain reaches
(:meth:`Robot.reach`, position masked in) are not iterated: ``"beyond_reach"``.

**Success is verified**: true only where the FK of the returned ``q`` is within ``tol`` of the
target in the masked components (metres for position, radians for rotation).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit._fast import kernel
from posekit.errors import InputError
from posekit.kinematics.chain import _ready
from posekit.kinematics.results import _REASON, NumericIKResult, unbatch
from posekit.kinematics.targets import checked_target
from posekit.ops import so3

if TYPE_CHECKING:
    from posekit.kinematics.chain import Robot

__all__ = ["MASKS", "NumericIKResult", "ik_numeric", "mask_weights"]

_LAMBDA0 = 1e-6  # initial damping added to E (m^2, rad^2; a Puma's J^T J is ~0.01 .. 1)
_LAMBDA_MAX = 1e6  # damping beyond this means a local minimum: restart
_LAMBDA_MIN = 1e-12
_CAPACITY, _K_MAX = 2048, 16  # parallel random starts per round (see _solve_batch)
_W_E = 0.3  # weight of E in the damping (measured: fewest steps on the Puma)
_CONSTS = np.array([_LAMBDA0, _LAMBDA_MAX, _LAMBDA_MIN, _W_E])  # for the compiled solver
#: Named masks, twist order (omega, v).
MASKS = {
    "pose": (1.0, 1.0, 1.0, 1.0, 1.0, 1.0),
    "position": (0.0, 0.0, 0.0, 1.0, 1.0, 1.0),
    "orientation": (1.0, 1.0, 1.0, 0.0, 0.0, 0.0),
}


def mask_weights(mask: Any) -> np.ndarray:
    """``mask`` (``None``, a name of :data:`MASKS` or 6 weights >= 0 in the order (omega, v))
    as a float64 ``(6,)``; roboticstoolbox's ``(x, y, z, rx, ry, rz)`` is ``m[[3, 4, 5, 0, 1, 2]]``."""
    if mask is None:
        return np.ones(6)
    if isinstance(mask, str):
        if mask not in MASKS:
            raise InputError(f"expected mask in {tuple(MASKS)} or 6 weights, got {mask!r}")
        return np.array(MASKS[mask])
    try:
        w = np.array(mask, dtype=np.float64)
    except (TypeError, ValueError):
        w = np.full(0, np.nan)
    if w.shape != (6,) or not np.all(np.isfinite(w) & (w >= 0)) or not np.any(w > 0):
        raise InputError(
            "expected mask as 'position', 'orientation' or 6 finite weights >= 0, not all 0, "
            f"in the twist order (wx, wy, wz, vx, vy, vz), got {mask!r}"
        )
    return w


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


def _beyond(robot: Robot, T: np.ndarray, tol: float) -> np.ndarray:
    """``(N,)`` bool: the target positions lie beyond the chain's reach (+ tol)."""
    p = T[..., :3, 3]
    if robot.base is not None:
        p = (p - robot.base[:3, 3]) @ robot.base[:3, :3]
    with np.errstate(over="ignore", invalid="ignore"):
        dist = np.hypot(np.hypot(p[..., 0], p[..., 1]), p[..., 2])
        return np.asarray(dist > robot.reach() + tol)


def _residual(
    robot: Robot, q: np.ndarray, T: np.ndarray, W: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Weighted residual ``W e (M, 6)``, weighted Jacobian ``(M, 6, n)``, and the masked
    position and rotation errors ``(M,)`` (m, rad) of ``q (M, n)`` against ``T (M, 4, 4)``."""
    X, J = robot.pose_and_jacobian(q, frame="base_aligned")
    e = np.empty((len(q), 6))
    R_err = T[:, :3, :3] @ np.swapaxes(X[:, :3, :3], -1, -2)  # R_T R^T
    e[:, :3] = so3.log(R_err[0] if len(q) == 1 else R_err)  # one: the ops plain-float path
    e[:, 3:] = T[:, :3, 3] - X[:, :3, 3]
    used = e * (W > 0)
    ep = np.hypot(np.hypot(used[:, 3], used[:, 4]), used[:, 5])  # no overflow for huge p
    er = np.hypot(np.hypot(used[:, 0], used[:, 1]), used[:, 2])
    return e * W, J * W[:, None], ep, er


def _attempt(
    robot: Robot, T: np.ndarray, q: np.ndarray, tid: np.ndarray, tol: float, max_iter: int,
    ref: np.ndarray | None, W: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """At most ``max_iter`` LM steps for candidates ``q (M, n)`` aiming at targets ``tid``.

    A candidate stops when it converges (then wrapped into the limits nearest ``ref[tid]``;
    ``ok`` if that is legal), when its damping blows up, or when a sibling candidate of the
    same target has succeeded. Returns ``q``, ``ok (M,)``, squared error, steps taken.
    """
    q = q.copy()
    e, J, ep, er = _residual(robot, q, T[tid], W)
    lam = np.full(len(q), _LAMBDA0)
    ok = np.zeros(len(q), dtype=bool)
    steps = np.zeros(len(q), dtype=np.int64)
    won = np.zeros(len(T), dtype=bool)
    idx = np.arange(len(q))
    eye = np.eye(robot.n)
    for it in range(max_iter + 1):
        conv = (ep[idx] <= tol) & (er[idx] <= tol)
        c_idx = idx[conv]
        if c_idx.size:
            w = robot.wrap(q[c_idx], ref=None if ref is None else ref[tid[c_idx]])
            legal = robot.within_limits(w)
            good = c_idx[legal]
            q[good], ok[good] = w[legal], True
            won[tid[good]] = True
        idx = idx[~conv & (lam[idx] <= _LAMBDA_MAX) & ~won[tid[idx]]]
        if not idx.size or it == max_iter:
            break
        Jt = np.swapaxes(J[idx], -1, -2)
        damp = lam[idx] + _W_E * 0.5 * np.sum(e[idx] ** 2, axis=-1)
        A = Jt @ J[idx] + damp[:, None, None] * eye
        q_new = q[idx] + np.linalg.solve(A, Jt @ e[idx, :, None])[..., 0]
        e_n, J_n, ep_n, er_n = _residual(robot, q_new, T[tid[idx]], W)
        better = np.sum(e_n * e_n, axis=-1) < np.sum(e[idx] ** 2, axis=-1)
        acc = idx[better]
        q[acc], e[acc], J[acc], ep[acc], er[acc] = (
            q_new[better], e_n[better], J_n[better], ep_n[better], er_n[better]
        )  # fmt: skip
        lam[idx] = np.where(better, np.maximum(lam[idx] * 0.1, _LAMBDA_MIN), lam[idx] * 10.0)
        steps[idx] += 1
    return q, ok, ep * ep + er * er, steps


def _solve_batch(
    robot: Robot, T: np.ndarray, q0: np.ndarray, live: np.ndarray, tol: float,
    max_iter: int, restarts: int, gen: np.random.Generator, ref: np.ndarray | None,
    W: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Attempts in rounds: q0 first, then random starts for the targets still unsolved.

    A round gives each unsolved target ``k`` parallel random starts, ``k`` growing as fewer
    targets remain (``_CAPACITY`` candidates per round, at most ``_K_MAX`` each). Returns
    ``q``, steps, starts used.
    """
    N = q0.shape[0]
    q_out, best = q0.copy(), np.full(N, np.inf)
    steps, starts = np.zeros(N, dtype=np.int64), np.zeros(N, dtype=np.int64)
    solved = ~live
    tid, q = np.flatnonzero(live), q0[live]
    while tid.size:
        q, ok, err, n = _attempt(robot, T, q, tid, tol, max_iter, ref, W)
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
        q = robot.random_q(gen, tid.size)
    return q_out, steps, starts


def _solve_one(
    robot: Robot, T: np.ndarray, q0: np.ndarray, tol: float, max_iter: int, restarts: int,
    rng: Any, ref: np.ndarray | None, W: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`_solve_batch` for ONE target: the same steps, damping, acceptance and limit
    rules, restarts one at a time (a single start usually suffices: no parallel siblings to
    pay for); one configuration runs the chain's plain-float kernel. The generator
    ``np.random.default_rng(rng)`` is made at the first restart (entropy costs ~50 us)."""
    gen: np.random.Generator | None = None
    T1 = T[None]
    q = q0
    e, J, ep, er = (v[0] for v in _residual(robot, q[None], T1, W))
    best, best_err = q, np.inf
    lam, att, steps, starts = _LAMBDA0, 0, 0, 0
    eye = np.eye(robot.n)
    while True:
        if ep <= tol and er <= tol:
            w = robot.wrap(q, ref=ref)
            if robot.within_limits(w):
                return w[None], np.array([steps]), np.array([starts])
            att = max_iter  # a solution outside the limits: restart
        if att >= max_iter or lam > _LAMBDA_MAX:
            if ep * ep + er * er < best_err:
                best, best_err = q, ep * ep + er * er
            if starts >= restarts:
                return best[None], np.array([steps]), np.array([starts])
            gen = np.random.default_rng(rng) if gen is None else gen
            q = robot.random_q(gen)
            e, J, ep, er = (v[0] for v in _residual(robot, q[None], T1, W))
            lam, att, starts = _LAMBDA0, 0, starts + 1
            continue
        E2 = float(e @ e)
        A = J.T @ J + (lam + _W_E * 0.5 * E2) * eye
        q_new = q + np.linalg.solve(A, J.T @ e)
        e_n, J_n, ep_n, er_n = (v[0] for v in _residual(robot, q_new[None], T1, W))
        if float(e_n @ e_n) < E2:
            q, e, J, ep, er, lam = q_new, e_n, J_n, ep_n, er_n, max(lam * 0.1, _LAMBDA_MIN)
        else:
            lam *= 10.0
        steps, att = steps + 1, att + 1


def _solve_compiled(
    robot: Robot, solve: Any, T: np.ndarray, q0: np.ndarray, live: np.ndarray, tol: float,
    max_iter: int, restarts: int, rng: Any, ref: np.ndarray | None, W: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`_solve_one` and the finish (wrap, clip, verify) for every target, compiled
    (:func:`posekit._fast._chain._solve`): q0 first; then, for the targets still unsolved,
    their ``restarts`` random starts drawn at once (target by target, as :func:`_solve_one`
    draws them: one target gets exactly its restarts) and tried in turn until one succeeds.
    Returns ``q (N, n)``, steps, starts used, verified position and rotation errors."""
    mats, jp, lim = robot._packed()
    N = len(T)
    q, q0 = q0.copy(), q0.copy()  # writable C arrays: the kernel's one compiled signature
    info = np.zeros((N, 8))
    info[:, 3], info[:, 7] = np.inf, live
    par = np.array([_LAMBDA0, _LAMBDA_MAX, _LAMBDA_MIN, _W_E, tol, max_iter, ref is not None,
                    restarts == 0])  # fmt: skip
    R = q0 if ref is None else ref.copy()
    solve(mats, jp, lim, T, W, np.arange(N), q0[:, None], R, par, q, info)
    starts = np.zeros(N, dtype=np.int64)
    tid = np.flatnonzero(info[:, 4] == 0)
    if tid.size:  # q0 failed: the restarts
        par[7] = 1.0
        gen = np.random.default_rng(rng)
        solve(mats, jp, lim, T, W, tid, robot.random_q(gen, (tid.size, restarts)), R, par, q, info)
        starts[tid] = info[tid, 2]
    return q, info[:, 1].astype(np.int64), starts, info[:, 5], info[:, 6]


def _toward(
    robot: Robot, T: np.ndarray, q: np.ndarray, q_ref: np.ndarray, W: np.ndarray, tol: float,
    rounds: int = 12,
) -> np.ndarray:  # fmt: skip
    """Move solved configurations toward ``q_ref`` inside the task's null space.

    Each round tries ``q + alpha N (q_ref - q)`` with ``N = I - J^+ J`` (the joint motions that
    leave the weighted task unchanged to first order; Liegeois 1977), pulls it back onto the
    task with three Gauss-Newton steps ``J^+ e``, and keeps it only if it is still verified
    within ``tol``, within the limits and nearer ``q_ref``; otherwise ``alpha`` halves.
    """
    q = q.copy()
    _, _, ep, er = _residual(robot, q, T, W)
    active = (ep <= tol) & (er <= tol) & robot.within_limits(q)
    alpha = np.where(active, 1.0, 0.0)
    eye = np.eye(robot.n)
    for _ in range(rounds):
        idx = np.flatnonzero(alpha > 1e-3)
        if not idx.size:
            break
        _, J, _, _ = _residual(robot, q[idx], T[idx], W)
        N = eye - np.linalg.pinv(J) @ J
        c = q[idx] + alpha[idx, None] * (N @ (q_ref[idx] - q[idx])[..., None])[..., 0]
        for _ in range(3):
            e_c, J_c, _, _ = _residual(robot, c, T[idx], W)
            c = c + (np.linalg.pinv(J_c) @ e_c[..., None])[..., 0]
        _, _, ep_c, er_c = _residual(robot, c, T[idx], W)
        nearer = np.linalg.norm(c - q_ref[idx], axis=-1) < np.linalg.norm(
            q[idx] - q_ref[idx], axis=-1
        )
        good = (ep_c <= tol) & (er_c <= tol) & robot.within_limits(c) & nearer
        q[idx[good]] = c[good]
        alpha[idx[~good]] *= 0.5
    return q


def _solve(
    robot: Robot, T: np.ndarray, q0: np.ndarray, live: np.ndarray, tol: float, max_iter: int,
    restarts: int, rng: Any, ref: np.ndarray | None, W: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The numpy solver for ``T (N, 4, 4)`` (one target: :func:`_solve_one`). Returns
    ``q (N, n)``, steps, starts."""
    if len(T) == 1 and live[0]:
        r = None if ref is None else ref[0]
        return _solve_one(robot, T[0], q0[0], tol, max_iter, restarts, rng, r, W)
    gen = np.random.default_rng(rng)
    return _solve_batch(robot, T, q0, live, tol, max_iter, restarts, gen, ref, W)


def _finish(
    robot: Robot, T: np.ndarray, q: np.ndarray, ref: np.ndarray | None, q_ref: Any,
    degrees: bool, shape: tuple[int, ...], W: np.ndarray, tol: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """``q (N, n)`` wrapped into the limits nearest ``ref`` and clipped, moved toward
    ``q_ref`` (:func:`_toward`) if given; returns it and its verified errors ``ep, er``."""
    q = np.clip(robot.wrap(q, ref=ref), robot.qlim[0], robot.qlim[1])
    if q_ref is not None:
        return _toward_verified(robot, T, q, q_ref, degrees, shape, W, tol)
    _, _, ep, er = _residual(robot, q, T, W)  # verify what is returned
    return q, ep, er


def _toward_verified(
    robot: Robot, T: np.ndarray, q: np.ndarray, q_ref: Any, degrees: bool,
    shape: tuple[int, ...], W: np.ndarray, tol: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`_toward` ``q_ref`` (numpy, after either solver), then the verified errors."""
    goal = robot.joint_array(q_ref, degrees, "q_ref")
    goal = np.broadcast_to(goal, (*shape, robot.n)).reshape(-1, robot.n)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        q = _toward(robot, T, q, goal, W, tol)
        _, _, ep, er = _residual(robot, q, T, W)  # verify what is returned
    return q, ep, er


def _ik_one(
    robot: Robot, T: np.ndarray, q0: np.ndarray, given: bool, q_ref: Any, W: np.ndarray,
    tol: float, max_iter: int, restarts: int, rng: Any, degrees: bool,
) -> NumericIKResult:  # fmt: skip
    """:func:`ik_numeric` for one target ``T (4, 4)`` from ``q0 (n,)`` (``given``: q0 was
    passed): the batch rules on a batch of one, without its small-array calls."""
    finite = all(map(math.isfinite, T.ravel().tolist())) and all(map(math.isfinite, q0.tolist()))
    if not finite:
        T, q0 = np.eye(4), np.zeros(robot.n)
    beyond = finite and bool(W[3] or W[4] or W[5]) and _beyond_one(robot, T, tol)
    live = finite and not beyond
    T1 = np.array(T[None])  # contiguous and writable: the compiled kernels' one layout
    fast = kernel("chain_solve", 0)  # only once loaded and run by a batch (chain._ready)
    fast = fast if fast is not None and _ready("chain_solve") else None
    if fast is not None:
        ref = q0[None] if given else None
        qs, st, ss, ep, er = _solve_compiled(
            robot, fast, T1, q0[None], np.array([live]), tol, max_iter, restarts, rng, ref, W
        )
        if q_ref is not None:
            qs, ep, er = _toward_verified(robot, T1, qs, q_ref, degrees, (1,), W, tol)
        q, steps, starts, e_p, e_r = qs[0], int(st[0]), int(ss[0]), float(ep[0]), float(er[0])
    else:
        ref = q0[None] if given else None
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            qs, st, ss = _solve(robot, T1, q0[None], np.array([live]), tol, max_iter, restarts,
                                rng, ref, W)  # fmt: skip
            qs, ep, er = _finish(robot, T1, qs, ref, q_ref, degrees, (1,), W, tol)
        q, steps, starts, e_p, e_r = qs[0], int(st[0]), int(ss[0]), float(ep[0]), float(er[0])
    success = finite and e_p <= tol and e_r <= tol
    reason = (
        "" if success else "beyond_reach" if beyond else "not_converged" if finite else "not_finite"
    )
    nan = 0.0 if finite else math.nan
    return NumericIKResult(
        q=q + nan, success=np.bool_(success), iterations=np.int64(steps),
        restarts=np.int64(starts), pos_error=np.float64(e_p + nan),
        rot_error=np.float64(e_r + nan), reason=reason, tol=float(tol),
    )  # fmt: skip


def _seed(rng: Any) -> bool:
    """``rng`` is an integer seed >= 0 (valid for ``np.random.default_rng``, which is then
    called only where a restart needs it: making a generator costs ~20 us)."""
    return isinstance(rng, (int, np.integer)) and not isinstance(rng, bool) and bool(rng >= 0)


def _beyond_one(robot: Robot, T: np.ndarray, tol: float) -> bool:
    """:func:`_beyond` of one target in Python floats."""
    (_, _, _, p0), (_, _, _, p1), (_, _, _, p2) = T[:3].tolist()
    if robot.base is not None:
        (r00, r01, r02, b0), (r10, r11, r12, b1), (r20, r21, r22, b2) = robot.base[:3].tolist()
        d0, d1, d2 = p0 - b0, p1 - b1, p2 - b2
        p0, p1, p2 = (
            d0 * r00 + d1 * r10 + d2 * r20,
            d0 * r01 + d1 * r11 + d2 * r21,
            d0 * r02 + d1 * r12 + d2 * r22,
        )
    return math.hypot(math.hypot(p0, p1), p2) > robot.reach() + tol


def ik_numeric(
    robot: Robot,
    X: Any,
    *,
    q0: Any = None,
    q_ref: Any = None,
    mask: Any = None,
    tol: float = 1e-10,
    max_iter: int = 30,
    restarts: int = 50,
    rng: Any = None,
    degrees: bool = False,
) -> NumericIKResult:
    """Solve ``fk(q) = X`` numerically for any :class:`Robot`, batched over targets.

    Parameters
    ----------
    robot : Robot
    X : SE3 or array_like (..., 4, 4)
        Target tool poses in the robot's reference frame.
    q0 : array_like (..., n), optional
        Start configuration(s), broadcast against the targets; default zeros. A converged
        answer takes, joint by joint, the legal 2 pi representative nearest ``q0``.
    q_ref : array_like (..., n), optional
        Redundancy: a solved configuration then moves inside the task's null space toward
        ``q_ref`` (:func:`_toward`), staying verified and within the limits. Without it the
        damped steps already end near ``q0``.
    mask : {"position", "orientation"} or array_like (6,), optional
        Weights of the error in the twist order (omega, v); see :func:`mask_weights`.
    tol : float
        Success threshold (> 0), metres for position and radians for the rotation angle.
    max_iter : int
        Steps per attempt (>= 1); restarts : int, random restarts per target (>= 0).
    rng : numpy Generator, int or None
        Source of the restart configurations (``np.random.default_rng(rng)``).
    degrees : bool, keyword-only
        Revolute joints of ``q0`` in degrees. The result stays in radians.

    Returns
    -------
    NumericIKResult
        Arrays of batch shape ``(...)``; numpy scalars (``reason`` a ``str``) for one target.
    """
    tol = _check_params(tol, max_iter, restarts)
    W = mask_weights(mask)
    T = checked_target(X, robot.frames)
    q_start = np.zeros(robot.n) if q0 is None else robot.joint_array(q0, degrees, "q0")
    try:
        shape = (
            () if T.ndim == 2 and q_start.ndim == 1
            else np.broadcast_shapes(T.shape[:-2], q_start.shape[:-1])
        )  # fmt: skip
    except ValueError:
        raise InputError(
            f"expected target poses X (..., 4, 4) and q0 (..., {robot.n}) with broadcastable "
            f"batch shapes, got {T.shape} and {q_start.shape}"
        ) from None
    if not (rng is None or isinstance(rng, np.random.Generator) or _seed(rng)):
        rng = np.random.default_rng(rng)  # an odd seed is checked now (None: entropy when needed)
    if not shape:
        return _ik_one(robot, T, q_start, q0 is not None, q_ref, W, tol, max_iter, restarts, rng,
                       degrees)  # fmt: skip
    T = np.broadcast_to(T, (*shape, 4, 4)).reshape(-1, 4, 4)
    q_start = np.broadcast_to(q_start, (*shape, robot.n)).reshape(-1, robot.n)
    finite = np.all(np.isfinite(T), axis=(-2, -1)) & np.all(np.isfinite(q_start), axis=-1)
    T = np.where(finite[:, None, None], T, np.eye(4))
    beyond = finite & _beyond(robot, T, tol) & bool(np.any(W[3:] > 0))
    q_start = np.where(finite[:, None], q_start, 0.0)
    ref = None if q0 is None else q_start
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        live = finite & ~beyond
        solve = kernel("chain_solve", T.size)  # batches >= 128 targets load it
        if solve is not None:
            q, steps, starts, ep, er = _solve_compiled(
                robot, solve, T, q_start, live, tol, max_iter, restarts, rng, ref, W
            )
            if q_ref is not None:
                q, ep, er = _toward_verified(robot, T, q, q_ref, degrees, shape, W, tol)
        else:
            q, steps, starts = _solve(robot, T, q_start, live, tol, max_iter, restarts, rng, ref, W)
            q, ep, er = _finish(robot, T, q, ref, q_ref, degrees, shape, W, tol)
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
