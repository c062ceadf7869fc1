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
at most, to a relative step ``TOL``). Every interval is then a cubic Hermite segment. The fit
runs in normalised time (:mod:`posekit.trajectory._spline_fit`: exact, any time scale works);
a rotation vector past ``MAX_TURN`` on an interval is refused.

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
from posekit.ops import so3
from posekit.trajectory._spline_fit import (  # noqa: F401  (_coeffs, _d_term, _rates: tests)
    MAX_ITER,
    MAX_RATIO,
    MAX_TURN,
    TOL,
    Fit,
    _coeffs,
    _d_term,
    _rates,
    fit,
    scale_exponent,
    unlike,
)

__all__ = ["MAX_ITER", "MAX_RATIO", "MAX_TURN", "TOL", "RotationSpline", "SE3Spline", "Slerp"]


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
    back = t[1:] <= t[:-1]  # compared, not subtracted: a difference may overflow
    if back.any():
        k = int(np.flatnonzero(back)[0])
        raise InputError(
            f"expected strictly increasing keyframe times, got times[{k + 1}] = "
            f"{digits(t[k + 1])} after times[{k}] = {digits(t[k])}"
        )
    if float(t[-1]) - float(t[0]) == math.inf:  # Python floats: inf, no warning
        raise InputError(
            f"expected keyframe times spanning a duration within float range, got "
            f"times[0] = {digits(t[0])} and times[-1] = {digits(t[-1])}"
        )
    t = t.copy()  # the spline's own knots: the caller's array may change, these may not
    t.flags.writeable = False
    return t


_ORDERS = np.repeat([1, 2, 3], 3)  # the power of the time scale in c, b, a


def _seconds_fit(fitted: Fit) -> bool:
    """Whether the cubics convert to seconds exactly: ``c 2^-e``, ``b 4^-e``, ``a 8^-e`` all
    inside float range and, scaled down, none of them below the normal range."""
    e = fitted.e
    if any(
        x > 0.0 and math.frexp(x)[1] - k * e > 1020
        for k, x in zip((1, 2, 3), fitted.top, strict=True)
    ):
        return False
    if e < 0:
        return True  # scaled up: nothing underflows
    m = np.abs(fitted.coef)
    least = float(np.min(m, where=m > 0.0, initial=math.inf))
    return least == math.inf or math.frexp(least)[1] - 3 * e > -1020


class _Cubic:
    """Piecewise cubics on knots ``t (N+1,)`` from a :class:`~._spline_fit.Fit`, coefficients
    stored transposed ``(9, N+1)`` (rows c, b, a of 3 each; a zero padding column for the last
    knot: exact there), so a gather by interval gives contiguous rows for the elementwise
    evaluation. In seconds where the fit's cubics convert exactly (``c 2^-e``, ``b 4^-e``,
    ``a 8^-e``: no overflow, no underflow) and no rate can pass float range: then ``e = 0``,
    evaluated as before the fit was normalised, at no cost. Otherwise in normalised time
    ``u = τ · 2^-e``, the rates brought back to seconds by :meth:`rate` (exact)."""

    def __init__(self, t: np.ndarray, fitted: Fit) -> None:
        self.t, self.e, self._risky = t, fitted.e, fitted.risky
        flat = fitted.coef.reshape(len(fitted.coef), 9)
        if self.e and not any(self._risky) and _seconds_fit(fitted):
            flat, self.e = np.ldexp(flat, -self.e * _ORDERS), 0
        self.coef = np.ascontiguousarray(np.concatenate([flat, np.zeros((1, 9))]).T)

    def locate(
        self, tq: Any, order: int = 0
    ) -> tuple[tuple[int, ...], np.ndarray, np.ndarray, np.ndarray]:
        """Shape of ``tq``, flat interval index and normalised ``u``, gathered coefficients
        ``(9, M)``; the last knot belongs to the padding column for values (exact keyframe)
        and to the last interval for derivatives. Times outside the knots: InputError; NaN:
        NaN."""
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
        if self.e:
            tau = np.ldexp(tau, -self.e)
        return tq.shape, i, tau, np.take(self.coef, i, axis=1)

    def rate(self, x: np.ndarray, order: int, i: np.ndarray, what: str) -> np.ndarray:
        """A ``order``-th derivative ``x (M, 3)`` in normalised time, in seconds: ``x ·
        2^{-order·e}``. Where one may pass float range (``Fit.risky``) it is checked: one past
        it is an InputError naming its interval (at 1e-160 s intervals α ≈ 1e320 rad/s²)."""
        k = -order * self.e
        if not k:
            return x
        if not self._risky[order - 1]:
            return np.ldexp(x, k)
        with np.errstate(over="ignore"):
            y = np.ldexp(x, k)
        bad = np.isinf(y).any(axis=-1) & np.isfinite(x).all(axis=-1)
        if bad.any():
            j = int(i[np.flatnonzero(bad)[0]])
            raise InputError(
                f"the {what} between times[{j}] = {digits(self.t[j])} and times[{j + 1}] = "
                f"{digits(self.t[j + 1])} is past float range (keyframes "
                f"{digits(self.t[j + 1] - self.t[j])} s apart)"
            )
        return y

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
        self._cubic = _Cubic(self.times, fit(self.times, phi, True, _chord(boundary)))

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
        w = self._cubic.rate(w, 1, i, "angular velocity")
        return self._express(w, i, th, frame).reshape(shape + (3,))

    def angular_acceleration(self, t: Any, frame: str = "body") -> np.ndarray:
        """``α = dω/dt (..., 3)`` rad/s² at times ``t`` (the same in body and space frame up to
        the rotation ``R``, as ``ω × ω = 0``)."""
        shape, i, tau, k = self._cubic.locate(t, 2)
        th = _Cubic.value(tau, k, 0)
        _, a = _rates(th.T, _Cubic.value(tau, k, 1).T, _Cubic.value(tau, k, 2).T)
        a = self._cubic.rate(a, 2, i, "angular acceleration")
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
        with np.errstate(over="ignore", invalid="ignore"):
            dp = np.diff(p, axis=0)
        if not np.all(np.isfinite(dp)):
            k = int(np.flatnonzero(~np.isfinite(dp).all(axis=1))[0])
            raise InputError(
                f"expected keyframe translations whose differences are within float range, "
                f"got {p[k].tolist()} then {p[k + 1].tolist()} (keyframes {k}, {k + 1})"
            )
        self._cubic = _Cubic(
            self.times, fit(self.times, dp, False, _chord(boundary), "translation")
        )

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
        shape, i, tau, k = self._cubic.locate(t, 1)
        v = self._cubic.rate(_Cubic.value(tau, k, 1).T, 1, i, "linear velocity")
        return np.ascontiguousarray(v).reshape(shape + (3,))

    def linear_acceleration(self, t: Any) -> np.ndarray:
        """``d²p/dt² (..., 3)`` in the reference frame."""
        shape, i, tau, k = self._cubic.locate(t, 2)
        a = self._cubic.rate(_Cubic.value(tau, k, 2).T, 2, i, "linear acceleration")
        return np.ascontiguousarray(a).reshape(shape + (3,))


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
        h = np.diff(self.times)
        e = scale_exponent(h)
        hn = np.ldexp(h, -e)
        unlike(self.times, h, hn)
        coef = np.zeros((len(h), 3, 3))
        with np.errstate(over="ignore"):  # φ/h of 5e-324 s beside 1e300 s
            coef[:, 0] = phi / hn[:, None]  # a linear "cubic": θ = (φ/h) τ
        if not np.all(np.isfinite(coef)):
            k = int(np.flatnonzero(~np.isfinite(coef).all(axis=(1, 2)))[0])
            unlike(self.times, h, np.where(np.arange(len(h)) == k, 0.0, hn))
        self._cubic = _Cubic(self.times, Fit(coef, e, hn))

    def __call__(self, t: Any) -> SO3:
        shape, i, tau, k = self._cubic.locate(t)
        R = _rotate_exp(np.take(self._Rt, i, axis=1), k[0:3] * tau)
        return SO3._unchecked(R.reshape(shape + (3, 3)), self._frames, self._drift)
