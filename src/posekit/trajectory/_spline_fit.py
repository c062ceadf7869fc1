"""The fit behind :mod:`posekit.trajectory.spline`: the knot angular velocities of the C² rotation
spline (block-tridiagonal system, Newton's method on its ``(dJ_r/dt) θ'`` term) and the
interval cubics, solved in normalised time.

Normalised time: the intervals are divided by ``2^e``, the power of two that brings the longest
into ``[1, 2)``. Every equation is homogeneous in time (a velocity scales as ``1/2^e``, an
acceleration as ``1/4^e``), and multiplying by a power of two is exact, so the fit is the one
in seconds bit for bit wherever that one stays inside float range, and it works at any time
scale (intervals of 1e-160 s had ``1/h³`` past float range, spans of 1e300 s ``h²``). The
cubics are kept in normalised time; callers scale ``τ`` by ``2^-e`` and the rates back.
"""

from __future__ import annotations

import math

import numpy as np

from posekit.errors import InputError, digits
from posekit.ops import so3_lie

__all__ = ["MAX_ITER", "MAX_RATIO", "MAX_TURN", "TOL", "Fit", "fit", "scale_exponent", "unlike"]

#: Newton steps allowed for the knot angular velocities.
MAX_ITER = 200
#: Convergence: the largest change of a knot velocity relative to the largest knot velocity.
TOL = 1e-14
#: The largest rotation vector (rad) a spline interval may reach: ``2^36`` rad carries a
#: rounding error of ``2^36 · 2^-52 ≈ 1.5e-5`` rad, past it the rotations would be noise (a
#: 1e-50 s interval beside 1 s ones turns ~1e49 rad there).
MAX_TURN = 2.0**36

_NS = 10
_A = [(-1) ** k / math.factorial(2 * k + 2) for k in range(_NS)]
_B = [(-1) ** k / math.factorial(2 * k + 3) for k in range(_NS)]
_DA = [k * c for k, c in enumerate(_A)][1:]
_DB = [k * c for k, c in enumerate(_B)][1:]


def _series(s: np.ndarray, coeffs: list[float]) -> np.ndarray:
    out = np.full(s.shape, coeffs[-1])
    for c in reversed(coeffs[:-1]):
        out = out * s + c
    return out


def _coeffs(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``A = (1−cos θ)/θ²``, ``B = (θ−sin θ)/θ³`` and their derivatives in ``s = θ²``
    (``J_r = I − A hat(θ) + B hat(θ)²``); Taylor series for ``θ < 0.5``, evaluated only there
    (at θ² = 1e100 it overflowed, then was discarded); all small: no closed form, none: no
    series. Each coefficient in turn, its temporaries freed before the next (holding all four
    closed forms at once made a batch of 10⁵ times 30% slower: fresh pages)."""
    small = s < 0.25  # NaN: the closed form, NaN
    if small.all():
        return _series(s, _A), _series(s, _B), _series(s, _DA), _series(s, _DB)
    th = np.sqrt(np.where(small, 1.0, s))
    c, sn = np.cos(th), np.sin(th)
    if not small.any():
        return (
            (1.0 - c) / th**2,
            (th - sn) / th**3,
            (th * sn - 2.0 + 2.0 * c) / (2.0 * th**4),
            ((1.0 - c) * th - 3.0 * th + 3.0 * sn) / (2.0 * th**5),
        )
    s = np.where(small, s, 0.0)
    A = np.where(small, _series(s, _A), (1.0 - c) / th**2)
    B = np.where(small, _series(s, _B), (th - sn) / th**3)
    dA = np.where(small, _series(s, _DA), (th * sn - 2.0 + 2.0 * c) / (2.0 * th**4))
    dB = np.where(small, _series(s, _DB), ((1.0 - c) * th - 3.0 * th + 3.0 * sn) / (2.0 * th**5))
    return A, B, dA, dB


def _rates(th: np.ndarray, thd: np.ndarray, thdd: np.ndarray | None) -> tuple[np.ndarray, ...]:
    """Body angular velocity ``J_r(θ) θ'`` and, with ``θ''``, acceleration ``J_r θ'' + D``
    where ``D = d/dε J_r(θ + ε θ') θ'`` = ``2(θ·θ')(−A' θ×θ' + B' θ×(θ×θ')) + B θ'×(θ×θ')``."""
    A, B, dA, dB = _coeffs(np.einsum("...i,...i->...", th, th))
    A, B, dA, dB = A[..., None], B[..., None], dA[..., None], dB[..., None]
    cx = np.cross(th, thd)
    w = thd - A * cx + B * np.cross(th, cx)
    if thdd is None:
        return (w,)
    cx2 = np.cross(th, thdd)
    dot = 2.0 * np.einsum("...i,...i->...", th, thd)[..., None]
    D = dot * (-dA * cx + dB * np.cross(th, cx)) + B * np.cross(thd, cx)
    return w, thdd - A * cx2 + B * np.cross(th, cx2) + D


def _hermite(phi: np.ndarray, c: np.ndarray, v: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Cubic ``c τ + b τ² + a τ³`` with value ``phi`` and slope ``v`` at ``τ = h``: rows
    ``(c, b, a)`` stacked ``(N, 3, k)``."""
    h = h[:, None]
    b = (3.0 * phi - (2.0 * c + v) * h) / (h * h)
    a = ((v + c) * h - 2.0 * phi) / (h * h * h)
    return np.stack([c, b, a], axis=1)


def _block_solve(L: np.ndarray, Dg: np.ndarray, U: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Block-tridiagonal ``L_k x_{k−1} + Dg_k x_k + U_k x_{k+1} = r_k`` (block Thomas)."""
    n = len(r)
    S_inv = np.empty_like(Dg)
    C = np.empty_like(U)
    d = np.empty_like(r)
    S_inv[0] = np.linalg.inv(Dg[0])
    C[0], d[0] = S_inv[0] @ U[0], S_inv[0] @ r[0]
    for k in range(1, n):
        S_inv[k] = np.linalg.inv(Dg[k] - L[k] @ C[k - 1])
        C[k] = S_inv[k] @ U[k]
        d[k] = S_inv[k] @ (r[k] - L[k] @ d[k - 1])
    x = np.empty_like(r)
    x[-1] = d[-1]
    for k in range(n - 2, -1, -1):
        x[k] = d[k] - C[k] @ x[k + 1]
    return x


def _system(
    h: np.ndarray, J: np.ndarray, M: np.ndarray, chord: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Blocks of the knot-velocity system (module doc); rows 0 and N: the natural ends
    (``α = 0``) or, ``chord``, the end velocities fixed to ``φ/h`` of the end intervals."""
    n = len(h) + 1
    eye = np.eye(3)
    L, Dg, U = np.zeros((n, 3, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3, 3))
    hi = (1.0 / h)[:, None, None]
    L[1:-1], U[1:-1] = 2.0 * hi[:-1] * J[:-1], 2.0 * hi[1:] * M[1:]
    Dg[1:-1] = 4.0 * (hi[:-1] + hi[1:]) * eye
    if chord:
        Dg[0] = Dg[-1] = eye
    else:
        Dg[0], U[0] = 2.0 * eye, M[0]
        L[-1], Dg[-1] = J[-1], 2.0 * eye
    return L, Dg, U


def _rhs(h: np.ndarray, phi: np.ndarray, Dend: np.ndarray, chord: bool) -> np.ndarray:
    r = np.empty((len(h) + 1, 3))
    h2 = (h * h)[:, None]
    r[1:-1] = 6.0 * phi[:-1] / h2[:-1] + 6.0 * phi[1:] / h2[1:] - Dend[:-1]
    if chord:
        r[0], r[-1] = phi[0] / h[0], phi[-1] / h[-1]
    else:
        r[0] = 3.0 * phi[0] / h[0]
        r[-1] = 3.0 * phi[-1] / h[-1] - 0.5 * h[-1] * Dend[-1]
    return r


def _d_term(phi: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The ``(dJ_r/dt) θ'`` term ``D (N, 3)`` at the interval ends (``θ = φ``, ``θ' = v``,
    ``θ'' = 0``; :func:`_rates`) and its Jacobian ``∂D/∂v (N, 3, 3)``: with ``c = φ×v``,
    ``D = 2(φ·v)(−A' c + B' φ×c) + B v×c``, so ``∂D/∂v = 2(−A' c + B' φ×c) φᵀ +
    2(φ·v)(−A' [φ]× + B' [φ]×²) + B([v]×[φ]× − [c]×)``."""
    A, B, dA, dB = _coeffs(np.einsum("...i,...i->...", phi, phi))
    A, B, dA, dB = A[:, None, None], B[:, None, None], dA[:, None, None], dB[:, None, None]
    c = np.cross(phi, v)
    g = -dA[:, :, 0] * c + dB[:, :, 0] * np.cross(phi, c)
    dot = 2.0 * np.einsum("ni,ni->n", phi, v)[:, None]
    D = dot * g + B[:, :, 0] * np.cross(v, c)
    P, V, C = so3_lie.hat(phi), so3_lie.hat(v), so3_lie.hat(c)
    dD = 2.0 * g[:, :, None] * phi[:, None, :] + dot[:, :, None] * (-dA * P + dB * (P @ P))
    return D, dD + B * (V @ P - C)


def _block_apply(L: np.ndarray, Dg: np.ndarray, U: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``L_k x_{k−1} + Dg_k x_k + U_k x_{k+1}`` (the block-tridiagonal product)."""
    y = np.einsum("kij,kj->ki", Dg, x)
    y[1:] += np.einsum("kij,kj->ki", L[1:], x[:-1])
    y[:-1] += np.einsum("kij,kj->ki", U[:-1], x[1:])
    return y


def _newton(
    h: np.ndarray, phi: np.ndarray, M: np.ndarray, blocks: tuple[np.ndarray, ...],
    w: np.ndarray, chord: bool,
) -> np.ndarray:  # fmt: skip
    """Knot velocities ``w`` with ``A w = r(D(w))`` (module doc), by Newton's method from the
    linear solution ``w``. ``D_k`` depends on ``w_{k+1}`` alone and enters row ``k + 1`` (and
    the natural end row ``N`` with ``h/2``), so the Jacobian is ``A`` with only its diagonal
    blocks changed: one block-tridiagonal solve per step. A fixed-point iteration on ``D``
    (scipy's) diverges where keyframes turn fast for their spacing (2 rad in 0.1 s beside
    1 s intervals); Newton converges there, quadratically."""
    L, Dg, U = blocks
    for _ in range(MAX_ITER):
        D, dD = _d_term(phi, np.einsum("nij,nj->ni", M, w[1:]))
        F = _block_apply(L, Dg, U, w) - _rhs(h, phi, D, chord)
        dDM = dD @ M
        Jd = Dg.copy()
        Jd[1:-1] += dDM[:-1]
        if not chord:
            Jd[-1] += 0.5 * h[-1] * dDM[-1]
        step = _block_solve(L, Jd, U, F)
        if not np.all(np.isfinite(step)):
            break  # diverged (an overflow): no spline near the linear solution
        w = w - step
        if np.max(np.abs(step)) <= TOL * max(float(np.max(np.abs(w))), 1e-300):
            return w
    raise _DivergedError


def _fit(h: np.ndarray, phi: np.ndarray, lie: bool, chord: bool) -> np.ndarray:
    """Interval cubics ``(N, 3, 3)`` on intervals ``h`` (normalised, :func:`fit`)."""
    if lie:
        J, M = so3_lie.jac_right(phi), so3_lie.jac_right_inv(phi)
    else:
        J = M = np.broadcast_to(np.eye(3), (len(h), 3, 3))
    L, Dg, U = _system(h, J, M, chord)
    w = _block_solve(L, Dg, U, _rhs(h, phi, np.zeros_like(phi), chord))
    if lie:
        w = _newton(h, phi, M, (L, Dg, U), w, chord)
    v = np.einsum("nij,nj->ni", M, w[1:])
    return _hermite(phi, w[:-1], v, h)


class _DivergedError(Exception):
    """Newton's method (or the linear solve before it) found no finite knot velocities."""


class Fit:
    """Interval cubics ``coef (N, 3, 3)`` (rows c, b, a) in normalised time ``u = τ · 2^-e``
    on normalised intervals ``h`` (all ``< 2``), and what bounds them: ``top`` (3,), at least
    ``|c|``, ``|b|``, ``|a|`` on every interval; ``turn``, at least ``|θ|`` on every interval;
    ``risky``: whether ``|θ'| · 2^-e`` or ``|α| · 4^-e`` may come near float range (else no
    rate in seconds can overflow)."""

    def __init__(self, coef: np.ndarray, e: int, h: np.ndarray) -> None:
        self.coef, self.e, self.h = coef, e, h
        # component maxima summed: ≥ the 1-norm (≥ the length) of every c, b, a
        c, b, a = (float(x) for x in np.abs(coef).max(axis=0).sum(axis=1))
        self.top = (c, b, a)
        # with h < 2: |θ| ≤ |c|h + |b|h² + |a|h³, |θ'| ≤ |c| + 2|b|h + 3|a|h², |θ''| ≤ 2|b| + 6|a|h
        self.turn = 2.0 * c + 4.0 * b + 8.0 * a
        rate = c + 4.0 * b + 12.0 * a
        # |α| ≤ |θ''| + |D| with |D| ≤ |θ'|² (A', B', B of _coeffs bounded; a 4x margin)
        acc = 4.0 * b + 12.0 * a + 4.0 * rate * rate
        self.risky = (_past(rate, -e), _past(acc, -2 * e))

    def turns(self) -> np.ndarray:
        """``|c|h + |b|h² + |a|h³`` per interval (≥ its largest ``|θ|``)."""
        n = np.abs(self.coef).sum(axis=-1)
        h = self.h
        return h * (n[:, 0] + h * (n[:, 1] + h * n[:, 2]))


def _past(bound: float, k: int) -> bool:
    """Whether ``bound · 2^k`` may come within 2^16 of float range (or is not finite)."""
    return not math.isfinite(bound) or (bound > 0.0 and math.frexp(bound)[1] + k > 1008)


def scale_exponent(h: np.ndarray) -> int:
    """``e`` with the longest interval ``max(h) · 2^-e`` in ``[1, 2)``."""
    return int(np.frexp(np.max(h))[1]) - 1


def fit(
    t: np.ndarray, phi: np.ndarray, lie: bool, chord: bool = False, what: str = "rotation"
) -> Fit:
    """Interval cubics through increments ``phi (N, 3)`` at knots ``t (N+1,)``; ``lie``: on
    SO(3) (Jacobians and Newton's method on the ``D`` term), else a cubic spline in R³. Knots
    whose normalised intervals still overflow the fit (a ratio past ~1e100), where Newton's
    method finds no spline, or whose rotation vector would pass :data:`MAX_TURN`: InputError
    naming the knots."""
    h = np.diff(t)
    e = scale_exponent(h)
    hn = np.ldexp(h, -e)
    unlike(t, h, hn, "MAX_RATIO")
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            coef = _fit(hn, phi, lie, chord)
            if not np.all(np.isfinite(coef)):
                raise _DivergedError
            out = Fit(coef, e, hn)
    except (_DivergedError, np.linalg.LinAlgError):
        if lie:
            raise InputError(
                f"the rotation spline did not converge: consecutive keyframes turn too fast "
                f"for their times (add keyframes or spread the times); "
                f"{_fastest(t, h, phi, 'rad')}"
            ) from None
        raise InputError(
            f"the {what} spline overflows: keyframes too far apart for their times "
            f"(spread the times); {_fastest(t, h, phi, 'm')}"
        ) from None
    turn = out.turns() if lie and not out.turn <= MAX_TURN else np.zeros(1)
    if not np.max(turn) <= MAX_TURN:
        k = int(np.argmax(turn))
        raise InputError(
            f"the rotation spline would turn {turn[k]:.3g} rad between times[{k}] = "
            f"{digits(t[k])} and times[{k + 1}] = {digits(t[k + 1])}, more than MAX_TURN = "
            f"2^36 rad (its rotation vector would carry rounding errors over 1e-5 rad): an interval of "
            f"{digits(h[k])} s beside {_beside(h, k)}; spread the times or drop a keyframe"
        )
    return out


#: The largest ratio of the longest keyframe interval to the shortest a spline fit takes: past
#: it ``1/h³`` of the shortest, in normalised time, is past float range (Slerp: any ratio
#: within float range).
MAX_RATIO = 2.0**340


def unlike(t: np.ndarray, h: np.ndarray, hn: np.ndarray, limit: str = "float range") -> None:
    """Refuse intervals whose ratio to the longest is past ``limit`` (float range: ``hn`` 0
    for them; ``"MAX_RATIO"``: ``hn`` under ``1/MAX_RATIO``), naming both intervals."""
    least = 0.0 if limit == "float range" else 1.0 / MAX_RATIO
    if hn.min() > least:
        return
    k, j = int(np.argmin(hn)), int(np.argmax(hn))
    bound = limit if limit == "float range" else "MAX_RATIO = 2^340 (2.2e102)"
    raise InputError(
        f"expected keyframe intervals whose ratios are within {bound}, got "
        f"{digits(h[k])} s between times[{k}] = {digits(t[k])} and times[{k + 1}] = "
        f"{digits(t[k + 1])} beside {digits(h[j])} s between times[{j}] and times[{j + 1}] "
        f"(spread the short one or drop a keyframe)"
    )


def _beside(h: np.ndarray, k: int) -> str:
    near = [f"{digits(h[j])} s" for j in (k - 1, k + 1) if 0 <= j < len(h)]
    return " and ".join(near) if near else "none"


def _fastest(t: np.ndarray, h: np.ndarray, phi: np.ndarray, unit: str) -> str:
    """The interval moving fastest for its length (``|φ|/h`` compared as ``|φ|_∞ / h'``, in
    normalised time, so that nothing overflows)."""
    size = np.abs(phi).max(axis=1)
    with np.errstate(divide="ignore", over="ignore"):
        k = int(np.argmax(size / np.ldexp(h, -scale_exponent(h))))
    return (
        f"the fastest: {size[k]:.3g} {unit} in {digits(h[k])} s between times[{k}] = "
        f"{digits(t[k])} and times[{k + 1}] = {digits(t[k + 1])} (beside {_beside(h, k)})"
    )
