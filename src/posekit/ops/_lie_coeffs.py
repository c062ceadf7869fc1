"""The scalar coefficients of the Lie kernels as functions of ``s = θ²`` ``(...)``, exact near 0.

Each is a closed form evaluated on a safe ``θ`` and, where ``s`` is below a threshold, its Taylor
series (Horner in ``s``) chosen by ``np.where`` -- never a 0/0. Series thresholds and lengths keep
the truncation below 1e-17 relative; above them the closed forms lose at most a few ulp
(measured against mpmath: ≤ 7 for ``cotc`` at ``s`` in [1, 2], ≤ 3 for the others; ``q2`` and
``q3`` take their series up to ``s = 6``, where the closed forms' cancellation has fallen from
~20 and ~90 ulp at ``s = 1``). The closed forms divide by ``θ`` one factor at a time, so no
``θ⁴`` or ``θ⁵`` overflows before ``θ²`` does (``|ω| > 1.3e154``: NaN).
Sources: Barfoot, *State Estimation for Robotics* (2017), ch. 7 (SO(3)/SE(3) Jacobians, Q);
the Bernoulli series of ``x cot x`` (Abramowitz & Stegun 4.3.70).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from posekit.errors import InputError

__all__ = [
    "all_floats",
    "cosc",
    "cotc",
    "half_cot",
    "horner",
    "q2",
    "q3",
    "shape_error",
    "sinc",
    "sinc3",
    "v_nan",
]

_TINY = 1e-6  # series of the benign coefficients (sin θ/θ, (1−cos θ)/θ²): 3 terms suffice
_SMALL = 1.0  # series of the cancelling ones: 10 terms at s < 1
# q2 and q3 cancel harder (their closed forms lose ~20 and ~90 ulp at s just above 1, still
# ~5 and ~14 at s = 2..4): series up to s = 6 (θ ≈ 2.45), where the closed forms are within
# ~1.3 and ~2.7 ulp; 12 terms keep the truncation below 1e-18 relative there
_Q_SMALL = 6.0


def _fact(n: int) -> float:
    return float(math.factorial(n))


_SINC = [(-1) ** j / _fact(2 * j + 1) for j in range(3)]
_COSC = [(-1) ** j / _fact(2 * j + 2) for j in range(3)]
_SINC3 = [(-1) ** j / _fact(2 * j + 3) for j in range(10)]
_Q2 = [(-1) ** j / _fact(2 * j + 4) for j in range(12)]
_Q3 = [(-1) ** j * (j + 1) / _fact(2 * j + 5) for j in range(12)]
# |B_2n| / (2n)!, n = 1..10: the series of (1 − (θ/2) cot(θ/2)) / θ² in s = θ²
_COTC = [
    1 / 12,
    1 / 720,
    1 / 30240,
    1 / 1209600,
    1 / 47900160,
    691 / 1307674368000,
    1 / 74724249600,
    3617 / 10670622842880000,
    43867 / 5109094217170944000,
    174611 / 802857662698291200000,
]
_HALF_COT = [1.0] + [-c for c in _COTC]
_Q23_REV = tuple(zip(reversed(_Q2[:-1]), reversed(_Q3[:-1]), strict=True))  # one Horner loop


def shape_error(a: np.ndarray, trailing: tuple[int, ...], what: str) -> InputError:
    """The InputError of an array ``a`` whose shape is not ``(..., *trailing)`` (the kernels
    test ``a.shape[-n:] != trailing`` inline, ~0.07 µs, and build this only when it fails)."""
    dims = ", ".join(map(str, trailing))
    return InputError(f"expected {what} of shape (..., {dims}), got shape {a.shape}")


def nan_where(x: np.ndarray, core: int, out: np.ndarray) -> np.ndarray:
    """``out`` with every element whose input ``x`` (``core`` trailing axes) has a NaN or an
    inf set wholly to NaN (NaN in, NaN out -- not a half-finite adjoint, nor one mixing ±inf
    with the NaN of ``inf · 0``); modifies ``out``."""
    bad = ~np.isfinite(x).all(axis=tuple(range(-core, 0)))
    if bad.any():
        out[bad] = np.nan
    return out


def v_nan(out: np.ndarray) -> np.ndarray:
    """``out (..., k)`` of a log with ``v`` set wholly NaN where it has a NaN or inf (a
    non-finite translation: ``ω`` stays, as the rotation does; ``J⁻¹ t`` of an inf ``t`` is
    ±inf beside NaN); modifies ``out``."""
    with np.errstate(invalid="ignore", over="ignore"):
        if np.isfinite(out.sum()):  # the usual case: one pass over the small output
            return out
        v = out[..., 1 if out.shape[-1] == 3 else 3 :]
        v[~np.isfinite(v).all(axis=-1)] = np.nan
    return out


def horner(s: np.ndarray | float, coeffs: Sequence[float]) -> np.ndarray | float:
    """``Σ coeffs[j] s^j`` by Horner's rule (works on arrays and on Python floats)."""
    acc: np.ndarray | float = coeffs[-1]
    for c in reversed(coeffs[:-1]):
        acc = acc * s + c
    return acc


def _branch(
    s: np.ndarray, threshold: float, coeffs: Sequence[float], closed: Callable[[np.ndarray], Any]
) -> np.ndarray:
    s = np.asarray(s, dtype=np.float64)
    small = s < threshold
    theta = np.sqrt(np.where(small, 1.0, s))  # safe θ: the closed form never sees 0
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        out = closed(theta)
    if small.any():
        with np.errstate(over="ignore", invalid="ignore"):  # the series at the large s is unused
            out = np.where(small, horner(s, coeffs), out)
    return np.asarray(out)


def sinc(s: np.ndarray) -> np.ndarray:
    """``sin θ / θ``."""
    return _branch(s, _TINY, _SINC, lambda t: np.sin(t) / t)


def cosc(s: np.ndarray) -> np.ndarray:
    """``(1 − cos θ) / θ² = 2 (sin(θ/2)/θ)²`` (the half-angle form has no cancellation)."""
    return _branch(s, _TINY, _COSC, lambda t: 2.0 * (np.sin(0.5 * t) / t) ** 2)


def sinc3(s: np.ndarray) -> np.ndarray:
    """``(θ − sin θ) / θ³``."""
    return _branch(s, _SMALL, _SINC3, lambda t: (t - np.sin(t)) / t / (t * t))


def half_cot(s: np.ndarray) -> np.ndarray:
    """``(θ/2) cot(θ/2)``; 0 at θ = π, a pole at θ = 2π (the inverse Jacobians' singularity)."""
    return _branch(s, _SMALL, _HALF_COT, lambda t: 0.5 * t / np.tan(0.5 * t))


def cotc(s: np.ndarray) -> np.ndarray:
    """``(1 − (θ/2) cot(θ/2)) / θ²`` (pole at θ = 2π)."""
    return _branch(s, _SMALL, _COTC, lambda t: (1.0 - 0.5 * t / np.tan(0.5 * t)) / (t * t))


def q2(s: np.ndarray) -> np.ndarray:
    """``(θ² + 2 cos θ − 2) / (2θ⁴)`` (Barfoot's second Q coefficient)."""
    return _branch(
        s, _Q_SMALL, _Q2, lambda t: (t * t + 2.0 * np.cos(t) - 2.0) / (t * t) / (2.0 * t * t)
    )


def q3(s: np.ndarray) -> np.ndarray:
    """``(2θ − 3 sin θ + θ cos θ) / (2θ⁵)`` (Barfoot's third Q coefficient)."""
    return _branch(
        s,
        _Q_SMALL,
        _Q3,
        lambda t: (2.0 * t - 3.0 * np.sin(t) + t * np.cos(t)) / t / (t * t) / (2.0 * t * t),
    )


def all_floats(s: float, q: bool = True) -> tuple[float, float, float, float, float, float, float]:
    """The seven coefficients of one ``s = θ²`` in Python floats, same branches as the arrays:
    ``sinc, cosc, sinc3, q2, q3, half_cot, cotc``; all NaN for a NaN or infinite ``s``
    (``q=False``: ``q2`` and ``q3`` are NaN, not computed -- the SO(3) Jacobians need neither)."""
    if not math.isfinite(s):
        return (math.nan,) * 7
    t = math.sqrt(s)
    if s < _TINY:
        a, b = float(horner(s, _SINC)), float(horner(s, _COSC))
    else:
        a, b = math.sin(t) / t, 2.0 * (math.sin(0.5 * t) / t) ** 2
    if s < _SMALL:
        c, h = float(horner(s, _SINC3)), float(horner(s, _HALF_COT))
        d = float(horner(s, _COTC))
    else:
        h = 0.5 * t / math.tan(0.5 * t)
        c, d = (t - math.sin(t)) / t / s, (1.0 - h) / s
    if not q:
        return a, b, c, math.nan, math.nan, h, d
    if s < _Q_SMALL:  # both series in one loop (the one-element SE(3) Jacobian's hot spot)
        q2, q3 = _Q2[-1], _Q3[-1]
        for k2, k3 in _Q23_REV:
            q2, q3 = q2 * s + k2, q3 * s + k3
        return a, b, c, q2, q3, h, d
    sn, cs = math.sin(t), math.cos(t)  # divided one factor at a time: t⁴, t⁵ overflow at 1e77
    return (
        a,
        b,
        c,
        (s + 2.0 * cs - 2.0) / s / (2.0 * s),
        (2.0 * t - 3.0 * sn + t * cs) / t / s / (2.0 * s),
        h,
        d,
    )
