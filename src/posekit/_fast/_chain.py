"""Compiled serial-chain kernels (numba, ``cache=True``): FK, Jacobians and the damped LM solver.

The twins of :mod:`posekit.kinematics.joints` / ``chain.py`` (FK and Jacobians) and of
:func:`posekit.kinematics._numeric_lm._attempt` (the Levenberg-Marquardt attempt: the same
residual, damping ``lambda + 0.3 E``, acceptance, 2 pi wrap into the limits and restart rule),
loaded by :func:`posekit._fast.kernel` through :mod:`posekit._fast._kernels` (the
registrations of :mod:`posekit.ops._scalar` in :mod:`posekit._fast._shared`, imported first,
make the rotation logarithm callable here: the one formula of ``so3.log``). Imported only there
(never directly): numba loads with it.

A chain is three float64 arrays (:meth:`posekit.kinematics.Robot._packed`):

* ``mats (2 n + 2, 4, 4)``: the base, then ``pre_i``, ``post_i`` of each joint, then the tool
  (rotation | translation in rows 0-2; ``[3, 0]`` its kind: 0 general, 1 identity, 2 a pure
  translation, which the kernel skips or shortens as the numpy kernel skips exact zeros);
* ``jp (n, 7)``: axis ``u0 u1 u2``, offset, prismatic (1.0 / 0.0), index of the coordinate axis
  (-1.0 for a general axis), its sign;
* ``lim (3, n)``: lower and upper limit, revolute (1.0 / 0.0).

The frame arithmetic (one joint, the forward pass, the Jacobians) is
:mod:`posekit._fast._chain_frame`, applied in the numpy kernel's order, so FK equals the
plain-float path to the rounding of ``cos``/``sin``. The FK and Jacobian loop of a batch
(:func:`_fk_blocks`) takes its sines and cosines from
:func:`posekit.ops._scalar_trig.sincos_poly` over blocks of configurations (SIMD, within 1 ulp;
libm's ``sincos`` was 60 % of the Puma's FK), so its frames are within a few ulp of the numpy
path's; one configuration (:func:`_fk_loop`) and the LM solver keep libm's: the numpy path's
bits, and the numpy solver's steps.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numba.extending import register_jitable

from posekit._fast import _chain_frame, _chain_step, _seeds, _shared  # noqa: F401  (_shared: _scalar's)
from posekit._fast._cache import cached_jit, formula_aware_cache
from posekit._fast._chain_frame import block_sincos, forward, forward_cs, jacobian
from posekit._fast._chain_step import TURN_LIMIT, _step, _wrap
from posekit._fast._seeds import stream, unit
from posekit._fast._shared import in_parts
from posekit.ops import _scalar, _scalar_trig
from posekit.ops._scalar import rotvec_from_matrix9

__all__ = ["KERNELS", "TURN_LIMIT"]

for _f in (_seeds.mix, _seeds.stream, _seeds.unit):  # the restarts' one formula, compiled
    register_jitable(_f)
formula_aware_cache(  # the loops inline the frame helpers and the formulas: an edit recompiles
    __file__,
    _chain_frame.__file__,
    _chain_step.__file__,
    _scalar.__file__,
    _seeds.__file__,
    _scalar_trig.__file__,
)
_jit = cached_jit(nogil=True, error_model="numpy")
#: Configurations per block of the FK loop: their joints' sines and cosines first, four angles
#: per SIMD step (:func:`block_sincos`), then the frames.
_FK_BLOCK = 256
# The numpy reference's constants (posekit.kinematics.numeric), passed in by the caller.


@_jit
def _fk_loop(mats: Any, jp: Any, q: Any, X: Any, J: Any, frame: int) -> None:
    """Rows of ``q (M, n)`` -> ``X (M, 4, 4)`` and (``frame >= 0``) ``J (M, 6, n)``, libm's
    sines and cosines: one configuration (a block's set-up costs ~0.1 us of its ~1)."""
    n = jp.shape[0]
    F, O, Wa = np.empty((3, 4)), np.empty((n, 3)), np.empty((n, 3))
    for m in range(q.shape[0]):
        forward(mats, jp, q, m, F, O, Wa)
        for r in range(3):  # written out, as in _fk_blocks (an inlined helper cost 25 %)
            for c in range(4):
                X[m, r, c] = F[r, c]
        X[m, 3, 0], X[m, 3, 1], X[m, 3, 2], X[m, 3, 3] = 0.0, 0.0, 0.0, 1.0
        if frame >= 0:
            jacobian(jp, F, O, Wa, frame, J, m)


@_jit
def _fk_blocks(mats: Any, jp: Any, q: Any, X: Any, J: Any, frame: int) -> None:
    """:func:`_fk_loop` over blocks of :data:`_FK_BLOCK` configurations, their sines and
    cosines first (:func:`block_sincos`: the polynomial, SIMD; 2x faster FK at 10³-10⁵)."""
    n, M = jp.shape[0], q.shape[0]
    B = min(_FK_BLOCK, M)
    F, O, Wa = np.empty((3, 4)), np.empty((n, 3)), np.empty((n, 3))
    W = np.empty((2 * n + 1) * B)  # the block's angles T, sines S and cosines C
    T, S, C = W[:B], W[B : (n + 1) * B], W[(n + 1) * B :]
    for m in range(M):
        if m % B == 0:
            block_sincos(jp, q, m, min(m + B, M), T, S, C)
        forward_cs(mats, jp, q, m, S, C, m % B, F, O, Wa)
        for r in range(3):
            for c in range(4):
                X[m, r, c] = F[r, c]
        X[m, 3, 0], X[m, 3, 1], X[m, 3, 2], X[m, 3, 3] = 0.0, 0.0, 0.0, 1.0
        if frame >= 0:
            jacobian(jp, F, O, Wa, frame, J, m)


@_jit
def _row_dot(T: Any, t: int, F: Any, i: int, j: int) -> float:
    """Entry ``(i, j)`` of ``R_T R^T``: row ``i`` of ``T[t]`` times row ``j`` of ``F``."""
    return T[t, i, 0] * F[j, 0] + T[t, i, 1] * F[j, 1] + T[t, i, 2] * F[j, 2]


@_jit
def _residual(
    mats: Any, jp: Any, q: Any, m: int, T: Any, t: int, W: Any, F: Any, O: Any, Wa: Any,
    e: Any, J: Any, jac: bool,
) -> tuple[float, float]:  # fmt: skip
    """Weighted residual ``e (6)`` and (``jac``) Jacobian ``J[0] (6, n)`` (base_aligned, rows
    times ``W``) of ``q[m]`` against ``T[t]``; returns the masked position and rotation errors."""
    forward(mats, jp, q, m, F, O, Wa)
    e[0], e[1], e[2] = rotvec_from_matrix9(  # log(R_T R^T)
        _row_dot(T, t, F, 0, 0), _row_dot(T, t, F, 0, 1), _row_dot(T, t, F, 0, 2),
        _row_dot(T, t, F, 1, 0), _row_dot(T, t, F, 1, 1), _row_dot(T, t, F, 1, 2),
        _row_dot(T, t, F, 2, 0), _row_dot(T, t, F, 2, 1), _row_dot(T, t, F, 2, 2),
    )  # fmt: skip
    for k in range(3):
        e[3 + k] = T[t, k, 3] - F[k, 3]
    u0, u1, u2 = (
        (e[0] if W[0] > 0 else 0.0),
        (e[1] if W[1] > 0 else 0.0),
        (e[2] if W[2] > 0 else 0.0),
    )
    u3, u4, u5 = (
        (e[3] if W[3] > 0 else 0.0),
        (e[4] if W[4] > 0 else 0.0),
        (e[5] if W[5] > 0 else 0.0),
    )
    ep = math.hypot(math.hypot(u3, u4), u5)
    er = math.hypot(math.hypot(u0, u1), u2)
    for k in range(6):
        e[k] *= W[k]
    if jac:
        _weighted_jacobian(jp, F, O, Wa, W, J)
    return ep, er


@_jit
def _weighted_jacobian(jp: Any, F: Any, O: Any, Wa: Any, W: Any, J: Any) -> None:
    """``J[0]``: the base_aligned Jacobian of the last :func:`forward`, rows times ``W``."""
    jacobian(jp, F, O, Wa, 1, J, 0)
    for k in range(6):
        for i in range(jp.shape[0]):
            J[0, k, i] *= W[k]


@_jit
def _attempt(
    mats: Any, jp: Any, lim: Any, T: Any, t: int, W: Any, q0: Any, ref: Any, has_ref: bool,
    tol: float, max_iter: int, consts: Any, q_out: Any, budget: int, down: float, up: float,
    grow: float,
) -> tuple[bool, float, int, bool]:  # fmt: skip
    """One LM attempt for ``T[t]`` from ``q0 (n,)`` (the rules of the numpy ``_attempt`` and
    ``_accepted``), at most ``budget`` steps, the damping times ``down`` after a successful
    step and times ``nu`` after a failed one (``nu = up``, times ``grow`` with each failure in
    a row): ``max_iter``, 0.1, 10, 1 (an attempt) or the last resort's (``_numeric_lm``'s
    ``_patient``). ``q_out`` gets the wrapped and clipped solution (success) or the last
    iterate; returns success, squared error, steps, converged beyond the limits (``q_out``
    then the converged iterate: :func:`_projected` may go on from it)."""
    lam0, lam_max, lam_min, w_e = consts[0], consts[1], consts[2], consts[3]
    n = jp.shape[0]
    F, O, Wa = np.empty((3, 4)), np.empty((n, 3)), np.empty((n, 3))
    e, J, e_n = np.empty(6), np.empty((1, 6, n)), np.empty(6)
    q, q_new, A, g = np.empty((1, n)), np.empty((1, n)), np.empty((n, n)), np.empty(n)
    c2, pin = np.empty((1, n)), np.zeros(n, dtype=np.bool_)
    for i in range(n):
        q[0, i] = q0[i]
    ep, er = _residual(mats, jp, q, 0, T, t, W, F, O, Wa, e, J, True)
    lam, nu, steps = lam0, up, 0
    while True:
        if ep <= tol and er <= tol:  # wrapped, clipped (polished at a limit): a solution?
            _wrap(q[0], ref, has_ref, lim, q_out, consts[9])
            moved = False
            for i in range(n):
                c = min(max(q_out[i], lim[0, i]), lim[1, i])
                pin[i] = c != q_out[i]
                moved = moved or pin[i]
                q_new[0, i] = c
            if not moved:
                return True, ep * ep + er * er, steps, False
            last = np.inf
            for it in range(max_iter + 1):  # numpy's _accepted, step by step
                ep_c, er_c = _residual(mats, jp, q_new, 0, T, t, W, F, O, Wa, e_n, J, True)
                if ep_c <= tol and er_c <= tol:  # at a limit: no restart needed
                    for i in range(n):
                        q_out[i] = q_new[0, i]
                    return True, ep_c * ep_c + er_c * er_c, steps, False
                err_c = ep_c * ep_c + er_c * er_c
                if it == max_iter or not err_c < consts[10] * last:  # no longer converging
                    break
                last = err_c
                for k in range(6):  # the clipped joints stay at their limits
                    for i in range(n):
                        if pin[i]:
                            J[0, k, i] = 0.0
                _step(J, e_n, lam0, q_new, c2, A, g)
                for i in range(n):
                    q_new[0, i] = min(max(c2[0, i], lim[0, i]), lim[1, i])
                steps += 1
            for i in range(n):
                q_out[i] = q[0, i]
            return False, ep * ep + er * er, steps, True  # outside the limits: restart
        if steps >= budget or lam > lam_max:
            break
        E2 = 0.0
        for k in range(6):
            E2 += e[k] * e[k]
        _step(J, e, lam + w_e * 0.5 * E2, q, q_new, A, g)
        ep_n, er_n = _residual(mats, jp, q_new, 0, T, t, W, F, O, Wa, e_n, J, False)
        E2_n = 0.0
        for k in range(6):
            E2_n += e_n[k] * e_n[k]
        if E2_n < E2:  # accepted: its Jacobian (from the FK just done; a rejected step needs none)
            _weighted_jacobian(jp, F, O, Wa, W, J)
            q, q_new, e, e_n = q_new, q, e_n, e  # swap buffers
            ep, er, lam, nu = ep_n, er_n, max(lam * down, lam_min), up
        else:
            lam, nu = lam * nu, nu * grow
        steps += 1
    for i in range(n):
        q_out[i] = q[0, i]
    return False, ep * ep + er * er, steps, False


@_jit
def _projected(
    mats: Any, jp: Any, lim: Any, T: Any, t: int, W: Any, c0: Any, tol: float, budget: int,
    consts: Any, q_out: Any,
) -> tuple[bool, int]:  # fmt: skip
    """``_numeric_lm._projected`` for ``T[t]`` from ``c0 (n,)`` (in the limit box), at most
    ``budget`` steps: a joint at a limit whose gradient ``J^T e`` points out of the box held
    there, each step clipped into it, Nielsen's damping (``consts[12]``), a step accepted
    where it lowers the squared error by the fraction ``consts[15]``. ``q_out`` gets the
    last iterate; returns whether it met ``tol``, steps."""
    lam0, lam_max, lam_min, w_e, rate = consts[0], consts[1], consts[2], consts[3], consts[12]
    n = jp.shape[0]
    F, O, Wa = np.empty((3, 4)), np.empty((n, 3)), np.empty((n, 3))
    e, J, Jh, e_n = np.empty(6), np.empty((1, 6, n)), np.empty((1, 6, n)), np.empty(6)
    q, q_new, A, g = np.empty((1, n)), np.empty((1, n)), np.empty((n, n)), np.empty(n)
    for i in range(n):
        q[0, i] = c0[i]
    ep, er = _residual(mats, jp, q, 0, T, t, W, F, O, Wa, e, J, True)
    ok = ep <= tol and er <= tol
    lam, nu, steps = lam0, rate, 0
    while not ok and lam <= lam_max and steps < budget:
        for i in range(n):
            s = 0.0
            for k in range(6):
                s += J[0, k, i] * e[k]
            hold = (q[0, i] <= lim[0, i] and s < 0.0) or (q[0, i] >= lim[1, i] and s > 0.0)
            for k in range(6):
                Jh[0, k, i] = 0.0 if hold else J[0, k, i]
        E2 = 0.0
        for k in range(6):
            E2 += e[k] * e[k]
        _step(Jh, e, lam + w_e * 0.5 * E2, q, q_new, A, g)
        for i in range(n):
            q_new[0, i] = min(max(q_new[0, i], lim[0, i]), lim[1, i])
        ep_n, er_n = _residual(mats, jp, q_new, 0, T, t, W, F, O, Wa, e_n, J, False)
        E2_n = 0.0
        for k in range(6):
            E2_n += e_n[k] * e_n[k]
        if E2_n < (1.0 - consts[15]) * E2:
            _weighted_jacobian(jp, F, O, Wa, W, J)
            q, q_new, e, e_n = q_new, q, e_n, e
            ep, er, lam, nu = ep_n, er_n, max(lam / rate, lam_min), rate
            ok = ep <= tol and er <= tol
        else:
            lam, nu = lam * nu, nu * 2.0
        steps += 1
    for i in range(n):
        q_out[i] = q[0, i]
    return ok, steps


@_jit
def _restart(box: Any, key: Any, t: int, r: int, out: Any) -> Any:
    """``out (n,)``: restart ``r`` of target ``t``, ``box[0] + box[1] * u`` with the uniforms of
    :mod:`posekit._fast._seeds` (``kinematics._numeric_seeds.restart_q``, compiled) for the
    global target index ``t + key[1]`` (``key (2,)``: the call's key, the first index), or
    ``key[2 + t]`` (``key (2 + N,)``: each target's own index, ``ik_numeric``'s array
    ``first_index``)."""
    g = key[2 + t] if key.shape[0] > 2 else np.uint64(t) + key[1]
    s = stream(key[0], g, np.uint64(r))
    for i in range(out.shape[0]):
        out[i] = box[0, i] + box[1, i] * unit(s, np.uint64(i + 1))
    return out


@register_jitable
def _keep(q: Any, ok: bool, err: float, q_out: Any, info: Any, t: int) -> bool:
    """An attempt's end for target ``t``: a success, or a failure with a smaller squared
    error ``err`` than the best so far (``info[t, 3]``), replaces ``q_out[t]`` by ``q``; a
    success marks the target solved. Returns ``ok``."""
    if ok or err < info[t, 3]:
        for i in range(q.shape[0]):
            q_out[t, i] = q[i]
        info[t, 3] = -1.0 if ok else err
    if ok:
        info[t, 0] = 1.0
    return ok


@_jit
def _solve(
    mats: Any, jp: Any, lim: Any, T: Any, W: Any, tid: Any, starts: Any, ref: Any, par: Any,
    q_out: Any, info: Any, box: Any, key: Any,
) -> None:  # fmt: skip
    """Attempts for each target ``t = tid[m]`` from ``starts[m, 0]``, ``starts[m, 1]``, ...,
    then from its restarts ``r = 1 .. par[8]`` (:func:`_restart` in ``box (2, n)``: lower
    bound, width; ``key (2,)`` uint64: the call's key, the global index of target 0; or
    ``(2 + N,)``, ``key[2 + t]`` the index of target ``t``) until
    one succeeds (the numpy solver's rules; a success, or a failure with a smaller error than
    the best so far, replaces ``q_out[t]``), then its
    finish (wrap nearest ``ref[t]``, clip, verify) where it succeeded, is not live or this is
    the last round.

    A target whose attempts all failed (the last round), the best within ``par[13]`` (squared
    error), gets the last resort (``_numeric_lm._patient``): :func:`_attempt` from its best
    iterate with the patient damping.

    ``par``: ``lambda0, lambda_max, lambda_min, w_E, tol, max_iter, has_ref, last, restarts,
    limit_tol, polish rate, patient steps per max_iter, patient damping rate, patient near,
    box steps per max_iter, box gain`` (the budget of the last resort:
    ``_numeric_lm.patient_budget``).
    Before it, a target whose attempts all failed (the last round) tries its restarts that
    converged beyond the limits, in turn, wrapped and clipped, with :func:`_projected` (at
    most ``par[14] * max_iter`` steps each, while its steps stay within ``max_iter (restarts +
    1)``: the numpy batch's ``_box_pass``).
    ``info (N, 8)`` per target, in and out: solved, steps, attempts made (all calls), best
    squared error, finished, verified position and rotation error, live."""
    n = jp.shape[0]
    q, w, s = np.empty(n), np.empty(n), np.empty(n)
    F, O, Wa = np.empty((3, 4)), np.empty((n, 3)), np.empty((n, 3))
    e, J = np.empty(6), np.empty((1, 6, n))
    tol, max_iter, has_ref = par[4], int(par[5]), par[6] > 0
    given = starts.shape[1]
    store = np.empty((8, n))  # the restarts converged beyond the limits (the box pass)
    for m in range(tid.shape[0]):
        t, stored = tid[m], 0
        for a in range(given + int(par[8]) if info[t, 7] > 0 else 0):
            q_a = starts[m, a] if a < given else _restart(box, key, t, a - given + 1, s)
            ok, err, k, out = _attempt(
                mats, jp, lim, T, t, W, q_a, ref[t], has_ref, tol, max_iter, par, q, max_iter,
                0.1, 10.0, 1.0,
            )  # fmt: skip
            info[t, 1] += k
            info[t, 2] += 1.0
            if _keep(q, ok, err, q_out, info, t):
                break
            if out and a >= given:  # a restart's (r >= 1), as the numpy batch keeps
                if stored == store.shape[0]:
                    grown = np.empty((2 * stored, n))
                    grown[:stored] = store
                    store = grown
                store[stored] = q
                stored += 1
        bound = max_iter * (int(par[8]) + 1)  # the attempts' budget: what they left
        for b in range(stored if info[t, 0] == 0 and par[7] > 0 else 0):  # the box pass
            budget = min(int(par[14]) * max_iter, bound - int(info[t, 1]))
            if budget <= 0:
                break
            _wrap(store[b], ref[t], has_ref, lim, w, par[9])
            for i in range(n):
                w[i] = min(max(w[i], lim[0, i]), lim[1, i])
            ok, k = _projected(mats, jp, lim, T, t, W, w, tol, budget, par, q)
            info[t, 1] += k
            if ok:
                _keep(q, True, -1.0, q_out, info, t)
                break
        last = info[t, 0] == 0 and par[7] > 0 and info[t, 7] > 0 and info[t, 3] <= par[13]
        if last:  # not from a best that met tol (beyond the limits: its polish failed)
            ep, er = _residual(mats, jp, q_out, t, T, t, W, F, O, Wa, e, J, False)
            last = not (ep <= tol and er <= tol)
        if last:
            for i in range(n):
                w[i] = q_out[t, i]
            budget = min(
                int(par[11]) * max_iter, 2 * max_iter * (int(par[8]) + 1) - int(info[t, 1])
            )
            rate = par[12]
            ok, err, k, _ = _attempt(
                mats, jp, lim, T, t, W, w, ref[t], has_ref, tol, max_iter, par, q, budget,
                1.0 / rate, rate, 2.0,
            )  # fmt: skip
            info[t, 1] += k
            _keep(q, ok, err, q_out, info, t)
        if info[t, 0] > 0 or par[7] > 0 or info[t, 7] == 0:
            _wrap(q_out[t], ref[t], has_ref, lim, w, par[9])
            for i in range(n):
                q_out[t, i] = min(max(w[i], lim[0, i]), lim[1, i])
            ep, er = _residual(mats, jp, q_out, t, T, t, W, F, O, Wa, e, J, False)
            info[t, 4], info[t, 5], info[t, 6] = 1.0, ep, er


def fk(chain: tuple[np.ndarray, ...], q: np.ndarray, frame: int) -> tuple[np.ndarray, Any]:
    """``q (M, n)`` finite -> ``X (M, 4, 4)`` and, for ``frame`` 0/1/2 (base, base_aligned,
    tool), ``J (M, 6, n)`` (``frame = -1``: no Jacobian, ``None``)."""
    mats, jp, _ = chain
    m = q.shape[0]
    X = np.empty((m, 4, 4))
    J = np.empty((m if frame >= 0 else 0, 6, jp.shape[0]))

    if m == 1:  # one configuration: no closure, no slices (~1 us of ~9)
        _fk_loop(mats, jp, q, X, J, frame)
        return X, (J if frame >= 0 else None)
    if "chain_fk" not in _READY:  # the first batch loads one configuration's kernel too
        _fk_loop(mats, jp, q[:1], X[:1], J[:1] if frame >= 0 else J, frame)
        _READY.add("chain_fk")
    if m < 2 * FK_PART:
        _fk_blocks(mats, jp, q, X, J, frame)
        return X, (J if frame >= 0 else None)

    def rows(lo: int, hi: int) -> None:
        _fk_blocks(mats, jp, q[lo:hi], X[lo:hi], J[lo:hi] if frame >= 0 else J, frame)

    in_parts(m, rows, FK_PART)
    return X, (J if frame >= 0 else None)


#: Rows per thread, at least, of :func:`fk` on idle cores (:func:`~posekit._fast._shared.in_parts`):
#: ~2.5 ms of a 6-joint chain's FK, ~4 with the Jacobian (a thread's start: ~0.1 ms).
FK_PART = 1 << 13


def ready(name: str) -> bool:
    """The kernel ``name`` has run in this process (compiled, or loaded from numba's disk
    cache): one element uses it only then, never paying that first cost itself."""
    if name in _READY:
        return True
    dispatcher: Any = {"chain_fk": _fk_loop, "chain_solve": _solve}[name]
    if dispatcher.signatures:  # costs ~10 us: asked once, remembered
        _READY.add(name)
    return name in _READY


_READY: set[str] = set()


KERNELS: dict[str, Callable[..., Any]] = {
    "chain_fk": fk,
    "chain_solve": _solve,
    "chain_ready": ready,
}
