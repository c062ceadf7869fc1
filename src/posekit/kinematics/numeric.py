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
2 pi into the limits (revolute joints only, nearest ``q0``) and clipped into them; where that
moved a joint, the clipped joints are held while the others keep converging (at most
``max_iter`` more steps, each at least halving the error: a solution at a limit, or on a
redundant arm's self-motion inside them; :func:`._numeric_lm._accepted`), and it is accepted
only if FK then meets ``tol``. An attempt that has not converged in ``max_iter`` steps, whose
damping blew up, or whose solution lies outside the limits restarts from a random
configuration in the box of :meth:`Robot.random_q`, at most ``restarts`` times (then the
restarts that converged beyond the limits go on, in turn, with a projected LM in the limit
box, in the steps the attempts left: :func:`._numeric_lm._projected`; then, the best within
1e-4, a last resort goes on from the best attempt with a gentler damping:
:func:`._numeric_lm._patient`); restart ``r`` of target ``t`` is a function of
``(first_index + t, r)`` and the call's key only (:mod:`._numeric_seeds`), so every path
(numpy rounds, compiled, one target) returns the same solution, and so does a batch cut into
chunks, each called with its ``first_index`` (:func:`posekit.dask.ik`); an array
``first_index`` gives each target its own index, ``(first_index[t], r)``, wherever it stands
(``posekit ik --input``: a hash of the pose). Targets farther than the chain reaches
(:meth:`Robot.reach`, position masked in) are not iterated: ``"beyond_reach"``.

**Success is verified**: true only where the FK of the returned ``q`` is within ``tol`` of the
target in the masked components (metres for position, radians for rotation).

The parts: :mod:`._numeric_residual` (masks, residual, reach), :mod:`._numeric_lm` (the LM
attempt), :mod:`._numeric_restarts` (q0 and the restarts, numpy), :mod:`._numeric_compiled`
(the driver of the compiled solver), :mod:`._numeric_finish` (wrap, clip, ``q_ref``,
verification, the result), :mod:`._numeric_one` (one target); this module checks the input and
dispatches.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit._array import generator
from posekit._fast import kernel
from posekit._options import flag
from posekit.errors import InputError
from posekit.kinematics._numeric_compiled import _solve_compiled
from posekit.kinematics._numeric_finish import _batch_result, _finish, _toward_verified
from posekit.kinematics._numeric_one import _ik_one
from posekit.kinematics._numeric_residual import MASKS, _beyond, mask_weights, solver_weights
from posekit.kinematics._numeric_residual import _residual as _residual  # tests use it
from posekit.kinematics._numeric_restarts import _solve
from posekit.kinematics.results import NumericIKResult
from posekit.kinematics.targets import checked_target

if TYPE_CHECKING:
    from posekit.kinematics.chain import Robot

__all__ = ["COUNT_LIMIT", "MASKS", "NumericIKResult", "ik_numeric", "mask_weights"]


#: The most ``max_iter`` and ``restarts`` (each): a target then takes at most
#: ``2 · max_iter · (restarts + 1)`` ≈ 2e12 steps, counted exactly (the compiled solver counts
#: in float64, exact below 2**53, and reads both settings as int64: 2**63 restarts became none
#: there, silently, 2**64 steps a numba TypingError, and the numpy batch an OverflowError).
#: An attempt ends anyway at convergence or when its damping blows up (~30 steps).
COUNT_LIMIT = 10**6


#: ``first_index`` types read as an index per target (else one int, the first target's).
_INDEX_ARRAY = (np.ndarray, list, tuple)


def _check_params(tol: Any, max_iter: Any, restarts: Any, first_index: Any) -> float:
    """Validate the solver settings; returns ``tol`` as a float."""
    one_first = not isinstance(first_index, _INDEX_ARRAY)  # an array: _target_indices
    settings = (
        ("max_iter", max_iter, 1),
        ("restarts", restarts, 0),
        *((("first_index", first_index, 0),) if one_first else ()),
    )
    for name, value, low in settings:
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
            raise InputError(f"expected {name} as an integer >= {low}, got {value!r}")
    for name, value in (("max_iter", max_iter), ("restarts", restarts)):
        if value > COUNT_LIMIT:
            raise InputError(
                f"expected {name} <= {COUNT_LIMIT:,} (posekit.kinematics.numeric.COUNT_LIMIT; "
                f"an attempt stops at convergence or when its damping blows up, ~30 steps), "
                f"got {value!r}"
            )
    if one_first and first_index >= 2**62:  # target indices are 64-bit counters
        raise InputError(f"expected first_index < 2**62, got {first_index!r}")
    try:
        t = math.nan if isinstance(tol, bool | np.bool_ | str | bytes) else float(tol)
    except (TypeError, ValueError):
        t = math.nan
    if not (math.isfinite(t) and t > 0.0):
        raise InputError(f"expected tol as a finite number > 0 (metres and radians), got {tol!r}")
    return t


def _target_indices(first_index: Any, shape: tuple[int, ...]) -> int | np.ndarray:
    """``first_index`` as an int (target ``t`` draws index ``first_index + t``), or an array
    of integers in [0, 2**62) broadcast to the batch ``shape``, flattened: ``(N,)`` int64, the
    index of each target (``InputError`` naming ``first_index`` otherwise)."""
    if not isinstance(first_index, _INDEX_ARRAY):
        return int(first_index)
    try:
        a = np.asarray(first_index)
    except ValueError:  # a ragged list
        a = np.asarray(None)
    if a.dtype.kind not in "iu" or (a.size and not (a.min() >= 0 and a.max() < 2**62)):
        got = f"{a.min()} .. {a.max()}" if a.dtype.kind in "iu" else f"dtype {a.dtype}"
        raise InputError(
            "expected first_index as an integer >= 0 or an array of integers in [0, 2**62) "
            f"(an index per target), got {got}"
        )
    try:
        return np.broadcast_to(a, shape).astype(np.int64).reshape(-1)
    except ValueError:
        raise InputError(
            f"expected first_index of shape {a.shape} broadcast to the batch shape {shape}"
        ) from None


def _seed(rng: Any) -> bool:
    """``rng`` is an integer seed >= 0 (its restart key is then made only where a restart
    needs it: :func:`._numeric_seeds.restart_key`)."""
    return isinstance(rng, (int, np.integer)) and not isinstance(rng, bool) and bool(rng >= 0)


def _finite_ref(robot: Robot, q_ref: Any, degrees: bool) -> np.ndarray:
    """``q_ref`` as ``(..., n)``, finite (``InputError`` otherwise, as the closed forms')."""
    goal = robot.joint_array(q_ref, degrees, "q_ref")
    if not np.all(np.isfinite(goal)):
        unit = "degrees" if degrees else "radians"
        raise InputError(f"expected a finite q_ref ({unit}), got NaN or inf entries")
    return goal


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
    first_index: Any = 0,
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
        Finite; redundancy: a solved configuration then moves inside the task's null space
        toward ``q_ref`` (``_numeric_finish._toward``), staying verified and within the
        limits. Without it the damped steps already end near ``q0``.
    mask : {"position", "orientation"} or array_like (6,), optional
        Weights of the error in the twist order (omega, v); see :func:`mask_weights`. Only
        their ratios matter (scaled to a largest weight of 1; the solver weighs the position
        in units of the chain's size: :func:`._numeric_residual.solver_weights`).
    tol : float
        Success threshold (> 0), metres for position and radians for the rotation angle.
    max_iter : int
        Steps per attempt (1 .. ``COUNT_LIMIT`` = 10**6; as many again may follow a converged
        attempt outside the limits, the clipped joints held); restarts : int, random restarts
        per target (0 .. ``COUNT_LIMIT``).
    rng : numpy Generator, int or None
        Key of the restart configurations: an integer seed (its ``SeedSequence``), a
        Generator (one draw, only when a restart is needed) or None (fresh entropy); any
        other ``np.random.default_rng`` argument is turned into a Generator (what numpy
        refuses, a negative seed, and a bool: InputError naming ``rng``).
    first_index : int or array_like of int (...)
        The global index of the first target (>= 0; targets are counted in the flattened
        batch), so that a chunked call returns what one call over all targets returns: a chunk
        starting at row ``k`` of the whole, called with ``first_index=k`` and the same integer
        ``rng``, draws the same restarts for each target as the one call. Default 0. An array
        of integers in [0, 2**62), broadcast to the batch shape, gives each target its own
        index instead (its restarts are those of that index, wherever the target stands in
        the batch): e.g. a hash of the target, so that the same target gets the same
        restarts in any batch (``posekit ik --input``).
    degrees : bool, keyword-only
        Revolute joints of ``q0`` in degrees. The result stays in radians.

    Returns
    -------
    NumericIKResult
        Arrays of batch shape ``(...)``; numpy scalars (``reason`` a ``str``) for one target.
    """
    if not (hasattr(robot, "frames") and hasattr(robot, "joint_array")):  # was AttributeError
        raise TypeError(
            "expected robot as a posekit Robot (posekit.puma560(), Robot.from_urdf(...)), "
            f"got {type(robot).__name__}"
        )
    tol, degrees = _check_params(tol, max_iter, restarts, first_index), flag(degrees, "degrees")
    W = solver_weights(robot, mask_weights(mask))  # ratios, position in units of the size
    T = checked_target(X, robot.frames)
    q_start = np.zeros(robot.n) if q0 is None else robot.joint_array(q0, degrees, "q0")
    goal = (robot.n,) if q_ref is None else _finite_ref(robot, q_ref, degrees).shape
    try:
        shape = (
            () if T.ndim == 2 and q_start.ndim == 1 and len(goal) == 1
            else np.broadcast_shapes(T.shape[:-2], q_start.shape[:-1], goal[:-1])
        )  # fmt: skip
    except ValueError:
        raise InputError(
            f"expected target poses X (..., 4, 4), q0 (..., {robot.n}) and q_ref (..., "
            f"{robot.n}) with broadcastable batch shapes, got {T.shape}, {q_start.shape} and "
            f"{goal if q_ref is not None else 'none'}"
        ) from None
    if not (rng is None or isinstance(rng, np.random.Generator) or _seed(rng)):
        rng = generator(rng)  # an odd seed is refused now by name (None: entropy when needed)
    first = _target_indices(first_index, shape)
    if not shape:
        first = int(first) if isinstance(first, int) else int(first[0])
        return _ik_one(robot, T, q_start, q0 is not None, q_ref, W, tol, max_iter, restarts, rng,
                       degrees, first)  # fmt: skip
    T = np.broadcast_to(T, (*shape, 4, 4)).reshape(-1, 4, 4)
    q_start = np.broadcast_to(q_start, (*shape, robot.n)).reshape(-1, robot.n)
    finite = np.all(np.isfinite(T), axis=(-2, -1)) & np.all(np.isfinite(q_start), axis=-1)
    T = np.where(finite[:, None, None], T, np.eye(4))
    beyond = finite & _beyond(robot, T, tol, W) & bool(np.any(W[3:] > 0))
    q_start = np.where(finite[:, None], q_start, 0.0)
    ref = None if q0 is None else q_start
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        live = finite & ~beyond
        solve = kernel("chain_solve", T.size)  # batches >= 128 targets load it
        if solve is not None:
            q, steps, starts, ep, er = _solve_compiled(
                robot, solve, T, q_start, live, tol, max_iter, restarts, rng, ref, W, first
            )
            if q_ref is not None:
                q, ep, er = _toward_verified(robot, T, q, q_ref, degrees, shape, W, tol)
        else:
            q, steps, starts = _solve(
                robot, T, q_start, live, tol, max_iter, restarts, rng, ref, W, first
            )
            q, ep, er = _finish(robot, T, q, ref, q_ref, degrees, shape, W, tol)
    return _batch_result(robot, shape, q, steps, starts, ep, er, finite, beyond, tol)
