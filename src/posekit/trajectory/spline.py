"""C² splines through keyframes on SO(3) and SE(3), callable at any times in their range.

Construction (the one scipy's ``RotationSpline`` documents): on each interval
``[t_k, t_{k+1}]`` of length ``h_k``, ``R(t) = R_k exp(θ(τ))`` with ``τ = t − t_k`` and a cubic
``θ(τ) = c τ + b τ² + a τ³`` in the rotation vector, ``θ(h_k) = φ_k = log(R_kᵀ R_{k+1})``.
The body angular velocity is ``ω = J_r(θ) θ'`` (``J_r`` the right Jacobian of SO(3)) and
the body angular acceleration ``α = J_r(θ) θ'' + (dJ_r/dt) θ'``. The knot velocities ``ω_k``
are unknowns: ``c = ω_k``, ``θ'(h_k) = J_r(φ_k)⁻¹ ω_{k+1}``, and continuity of ``α`` at the
interior knots plus ``α = 0`` at both ends (natural; or, as scipy, the end velocities set to
the end chords ``φ/h``: ``boundary="chord"``) give a block-tridiagonal system,
linear except for the ``(dJ_r/dt) θ'`` term: solved by Newton's method (``MAX_ITER`` steps
at most, to a relative step ``TOL``). Every interval is then a cubic Hermite segment.

:class:`SE3Spline` is this rotation spline together with a cubic spline of the translation
with the same ends (``"natural"``: zero acceleration; ``"chord"``: the end velocities the end
chords), decoupled as ``ctraj(method="decoupled")``: C² in ``R`` and ``p``, through every
keyframe, with the rotation identical to :class:`RotationSpline`'s.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from posekit._array import as_array
from posekit.errors import InputError, digits
from posekit.groups import SE3, SO3
from posekit.groups._base import path_drift
from posekit.ops import so3, so3_lie

__all__ = ["MAX_ITER", "TOL", "RotationSpline", "SE3Spline", "Slerp"]

#: Newton steps allowed for the knot angular velocities.
MAX_ITER = 200
#: Convergence: the largest change of a knot velocity relative to the largest knot velocity.
TOL = 1e-14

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
    (``J_r = I − A hat(θ) + B hat(θ)²``); Taylor series for ``θ < 0.5``."""
    small = s < 0.25
    th = np.sqrt(np.where(small, 1.0, s))
    c, sn = np.cos(th), np.sin(th)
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


def _finite(m: np.ndarray) -> None:
    if not np.all(np.isfinite(m)):
        k = int(np.flatnonzero(~np.isfinite(m.reshape(len(m), -1)).all(axis=1))[0])
        raise InputError(f"expected finite keyframes, got NaN or inf in keyframe {k}")


def _keyframes(x: Any, kind: type[SO3] | type[SE3], name: str) -> None:
    """Refuse keyframes that are not a ``kind`` batch of shape ``(K,)``, saying what came."""
    if not isinstance(x, kind) or len(x.shape) != 1:
        got = f"shape {x.shape}" if isinstance(x, kind) else type(x).__name__
        raise InputError(f"expected {name} as an {kind.__name__} batch of shape (K,), got {got}")


def _knot_times(times: Any, count: int) -> np.ndarray:
    t = as_array(times, (), "times")
    if t.ndim != 1 or t.shape[0] != count or count < 2:
        raise InputError(
            f"expected times of shape ({count},) for {count} keyframes (at least 2), "
            f"got shape {t.shape}"
        )
    if not np.all(np.isfinite(t)):
        k = int(np.flatnonzero(~np.isfinite(t))[0])
        raise InputError(f"expected finite keyframe times, got times[{k}] = {t[k]}")
    if np.any(np.diff(t) <= 0):
        k = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise InputError(
            f"expected strictly increasing keyframe times, got times[{k + 1}] = "
            f"{digits(t[k + 1])} after times[{k}] = {digits(t[k])}"
        )
    t = t.copy()  # the spline's own knots: the caller's array may change, these may not
    t.flags.writeable = False
    return t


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
    raise InputError(
        "the rotation spline did not converge: consecutive keyframes turn too fast for "
        "their times (add keyframes or spread the times)"
    )


def _fit(h: np.ndarray, phi: np.ndarray, lie: bool, chord: bool = False) -> np.ndarray:
    """Interval cubics ``(N, 3, 3)`` (rows c, b, a) through increments ``phi (N, 3)``; ``lie``:
    on SO(3) (Jacobians and Newton's method on the ``D`` term), else a cubic spline in R³."""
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


class _Cubic:
    """Piecewise cubics on knots ``t (N+1,)``, coefficients stored transposed ``(9, N+1)``
    (rows c, b, a of 3 each; a zero padding column for the last knot: exact there), so a
    gather by interval gives contiguous rows for the elementwise evaluation."""

    def __init__(self, t: np.ndarray, coef: np.ndarray) -> None:
        self.t = t
        flat = coef.reshape(len(coef), 9)
        self.coef = np.ascontiguousarray(np.concatenate([flat, np.zeros((1, 9))]).T)

    def locate(
        self, tq: Any, order: int = 0
    ) -> tuple[tuple[int, ...], np.ndarray, np.ndarray, np.ndarray]:
        """Shape of ``tq``, flat interval index and ``τ``, gathered coefficients ``(9, M)``;
        the last knot belongs to the padding column for values (exact keyframe) and to the
        last interval for derivatives. Times outside the knots: InputError; NaN: NaN."""
        tq = as_array(tq, (), "times t")
        flat = tq.ravel()
        lo, hi = self.t[0], self.t[-1]
        if flat.size and not (flat.min() >= lo and flat.max() <= hi):
            out = flat[(flat < lo) | (flat > hi)]
            if out.size:
                raise InputError(
                    f"expected times within [{digits(lo)}, {digits(hi)}], got {digits(out[0])}"
                )
        i = np.searchsorted(self.t, flat, side="right") - 1
        i = np.minimum(i, len(self.t) - (2 if order else 1))
        i = np.maximum(i, 0)  # NaN times sort last: any interval, τ stays NaN
        tau = flat - self.t[i]
        return tq.shape, i, tau, np.take(self.coef, i, axis=1)

    @staticmethod
    def value(tau: np.ndarray, k: np.ndarray, order: int) -> np.ndarray:
        """Value (``order`` 0), first or second derivative, rows ``(3, M)``."""
        c, b, a = k[0:3], k[3:6], k[6:9]
        if order == 0:
            return tau * (c + tau * (b + tau * a))
        if order == 1:
            return c + tau * (2.0 * b + tau * 3.0 * a)
        return 2.0 * b + 6.0 * a * tau


def _vectors(rows: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    return np.ascontiguousarray(rows.T).reshape(shape + (3,))


def _rotate_exp(Rk: np.ndarray, th: np.ndarray) -> np.ndarray:
    """``R_k exp(θ)`` ``(M, 3, 3)`` from gathered ``R_k`` rows ``(9, M)`` and ``θ (3, M)``,
    elementwise (Rodrigues, ``exp(θ) = I + A hat(θ) + B hat(θ)²`` with ``A = sin θ/θ``,
    ``B = (1 − cos θ)/θ²``; Taylor terms for ``θ² < 1e-4``, error < 1e-17): numpy's stacked
    3×3 matmul is several times slower than these 27 products."""
    x, y, z = th
    s = x * x + y * y + z * z
    small = s < 1e-4
    if small.any():
        r = np.sqrt(np.where(small, 1.0, s))
        A = np.where(small, 1.0 - s / 6.0 * (1.0 - s / 20.0), np.sin(r) / r)
        B = np.where(small, 0.5 - s / 24.0 * (1.0 - s / 30.0), (1.0 - np.cos(r)) / r**2)
    else:
        r = np.sqrt(s)
        A = np.sin(r) / r
        B = (1.0 - np.cos(r)) / s
    bx, by, bz = B * x, B * y, B * z
    ax, ay, az = A * x, A * y, A * z
    d = 1.0 - B * s
    E = (
        (d + bx * x, bx * y - az, bx * z + ay),
        (bx * y + az, d + by * y, by * z - ax),
        (bx * z - ay, by * z + ax, d + bz * z),
    )
    out = np.empty((len(x), 3, 3))
    tmp = np.empty(len(x))
    for i in range(3):
        r0, r1, r2 = Rk[3 * i], Rk[3 * i + 1], Rk[3 * i + 2]
        for j in range(3):
            o = out[:, i, j]
            np.multiply(r0, E[0][j], out=tmp)
            tmp += r1 * E[1][j]
            tmp += r2 * E[2][j]
            o[...] = tmp
    return out


def _chord(boundary: str) -> bool:
    if boundary not in ("natural", "chord"):
        raise InputError(f"expected boundary='natural' or 'chord', got {boundary!r}")
    return boundary == "chord"


class _Keyframed:
    """What the three paths share: read-only knot ``times`` and ``frames`` (rebinding
    ``spline.times`` was accepted, and the spline went on evaluating the old knots), a repr."""

    _times: np.ndarray
    _frames: tuple[str, str] | None

    @property
    def times(self) -> np.ndarray:
        """The keyframe times ``(K,)``, increasing (a read-only array)."""
        return self._times

    @property
    def frames(self) -> tuple[str, str] | None:
        """The keyframes' labels ``(reference, body)``, carried by every value (or None)."""
        return self._frames

    def __repr__(self) -> str:
        t, f = self._times, self._frames
        where = "" if f is None else f", frames={f!r}"
        return f"{type(self).__name__}({len(t)} keyframes, t in [{digits(t[0])}, {digits(t[-1])}]{where})"


class RotationSpline(_Keyframed):
    """C² rotation spline through keyframes ``rotations (K,)`` at ``times (K,)`` (module doc).

    ``boundary="natural"``: zero angular acceleration at both ends; ``"chord"``: the end
    angular velocities are the first and last chords ``φ/h`` (scipy's ``RotationSpline``).

    ``spline(t)`` gives an :class:`SO3` of ``t``'s shape (labels of the keyframes);
    :meth:`angular_velocity` and :meth:`angular_acceleration` give ``(..., 3)`` in the body
    frame (``frame="space"`` rotates them into the reference frame: ``R ω``).
    """

    def __init__(self, times: Any, rotations: SO3, *, boundary: str = "natural") -> None:
        _keyframes(rotations, SO3, "rotations")
        _finite(rotations._m)
        self._times = _knot_times(times, len(rotations))
        self._frames = rotations.frames
        self._drift = path_drift(rotations._drift)
        self._R = np.concatenate([rotations._m, rotations._m[-1:]])
        self._Rt = np.ascontiguousarray(self._R.reshape(-1, 9).T)  # (9, K+1) for gathers
        phi = so3.log(np.swapaxes(rotations._m[:-1], -1, -2) @ rotations._m[1:])
        h = np.diff(self.times)
        self._cubic = _Cubic(self.times, _fit(h, phi, True, _chord(boundary)))

    def _matrix(self, t: Any) -> np.ndarray:
        shape, i, tau, k = self._cubic.locate(t)
        R = _rotate_exp(np.take(self._Rt, i, axis=1), _Cubic.value(tau, k, 0))
        return R.reshape(shape + (3, 3))

    def __call__(self, t: Any) -> SO3:
        return SO3._unchecked(self._matrix(t), self._frames, self._drift)

    def angular_velocity(self, t: Any, frame: str = "body") -> np.ndarray:
        """``ω (..., 3)`` rad/s at times ``t``."""
        shape, i, tau, k = self._cubic.locate(t, 1)
        th = _Cubic.value(tau, k, 0)
        (w,) = _rates(th.T, _Cubic.value(tau, k, 1).T, None)
        return self._express(w, i, th, frame).reshape(shape + (3,))

    def angular_acceleration(self, t: Any, frame: str = "body") -> np.ndarray:
        """``α = dω/dt (..., 3)`` rad/s² at times ``t`` (the same in body and space frame up to
        the rotation ``R``, as ``ω × ω = 0``)."""
        shape, i, tau, k = self._cubic.locate(t, 2)
        th = _Cubic.value(tau, k, 0)
        _, a = _rates(th.T, _Cubic.value(tau, k, 1).T, _Cubic.value(tau, k, 2).T)
        return self._express(a, i, th, frame).reshape(shape + (3,))

    def _express(self, x: np.ndarray, i: np.ndarray, th: np.ndarray, frame: str) -> np.ndarray:
        if frame == "body":
            return x
        if frame == "space":
            R = _rotate_exp(np.take(self._Rt, i, axis=1), th)
            return np.einsum("mij,mj->mi", R, x)
        raise InputError(f"expected frame='body' or 'space', got {frame!r}")


class SE3Spline(_Keyframed):
    """C² spline through poses ``poses (K,)`` at ``times (K,)``: :class:`RotationSpline` for
    the rotation and a cubic spline for the translation, both with the ends ``boundary``
    (natural: zero accelerations; chord: the end velocities the end chords; module doc).

    ``spline(t)`` gives an :class:`SE3`; angular rates as :class:`RotationSpline`
    (body frame by default); :meth:`linear_velocity` / :meth:`linear_acceleration` are
    ``dp/dt``, ``d²p/dt²`` in the reference frame.
    """

    def __init__(self, times: Any, poses: SE3, *, boundary: str = "natural") -> None:
        _keyframes(poses, SE3, "poses")
        _finite(poses._m)
        R = SO3._unchecked(np.ascontiguousarray(poses._m[:, :3, :3]), poses.frames, poses._drift)
        self._rotation = RotationSpline(times, R, boundary=boundary)
        self._times, self._frames = self._rotation.times, poses.frames
        p = poses._m[:, :3, 3]
        self._p = np.concatenate([p, p[-1:]])
        dp = np.diff(p, axis=0)
        self._cubic = _Cubic(self.times, _fit(np.diff(self.times), dp, False, _chord(boundary)))

    @property
    def rotation(self) -> RotationSpline:
        """The rotation part, a :class:`RotationSpline` through the keyframes' rotations."""
        return self._rotation

    def __call__(self, t: Any) -> SE3:
        R = self._rotation._matrix(t)
        shape, i, tau, k = self._cubic.locate(t)
        X = np.zeros(R.shape[:-2] + (4, 4))
        X[..., :3, :3] = R
        X[..., :3, 3] = self._p[i].reshape(shape + (3,)) + _vectors(_Cubic.value(tau, k, 0), shape)
        X[..., 3, 3] = 1.0
        return SE3._unchecked(X, self._frames, self._rotation._drift)

    def angular_velocity(self, t: Any, frame: str = "body") -> np.ndarray:
        """See :meth:`RotationSpline.angular_velocity`."""
        return self._rotation.angular_velocity(t, frame)

    def angular_acceleration(self, t: Any, frame: str = "body") -> np.ndarray:
        """See :meth:`RotationSpline.angular_acceleration`."""
        return self._rotation.angular_acceleration(t, frame)

    def linear_velocity(self, t: Any) -> np.ndarray:
        """``dp/dt (..., 3)`` in the reference frame."""
        shape, _, tau, k = self._cubic.locate(t, 1)
        return _vectors(_Cubic.value(tau, k, 1), shape)

    def linear_acceleration(self, t: Any) -> np.ndarray:
        """``d²p/dt² (..., 3)`` in the reference frame."""
        shape, _, tau, k = self._cubic.locate(t, 2)
        return _vectors(_Cubic.value(tau, k, 2), shape)


class Slerp(_Keyframed):
    """Piecewise slerp through keyframes ``rotations (K,)`` at ``times (K,)``: on
    ``[t_k, t_{k+1}]``, ``R = R_k exp(u φ_k)`` with ``u = (t − t_k)/h_k`` (scipy's ``Slerp``);
    C⁰ only (the angular velocity jumps at the keyframes). Exact at every keyframe."""

    def __init__(self, times: Any, rotations: SO3) -> None:
        _keyframes(rotations, SO3, "rotations")
        _finite(rotations._m)
        self._times = _knot_times(times, len(rotations))
        self._frames = rotations.frames
        self._drift = path_drift(rotations._drift)
        R = np.concatenate([rotations._m, rotations._m[-1:]])
        self._Rt = np.ascontiguousarray(R.reshape(-1, 9).T)
        phi = so3.log(np.swapaxes(rotations._m[:-1], -1, -2) @ rotations._m[1:])
        h = np.diff(self.times)[:, None]
        coef = np.zeros((len(h), 3, 3))
        coef[:, 0] = phi / h  # a linear "cubic": θ = (φ/h) τ
        self._cubic = _Cubic(self.times, coef)

    def __call__(self, t: Any) -> SO3:
        shape, i, tau, k = self._cubic.locate(t)
        R = _rotate_exp(np.take(self._Rt, i, axis=1), k[0:3] * tau)
        return SO3._unchecked(R.reshape(shape + (3, 3)), self._frames, self._drift)
