"""SO(3) Lie kernels: hat/vee, exp/log, adjoint, left/right Jacobians and their inverses.

Tangent vectors are rotation vectors ``ω (..., 3)`` (axis × angle, rad, ``θ = |ω|``); group
elements are matrices ``R (..., 3, 3)``. ``exp``/``log`` are :func:`posekit.ops.so3.exp` /
:func:`posekit.ops.so3.log` (the rotation-vector kernels; ``log`` returns ``θ ∈ [0, π]`` and at
``θ = π`` the representative with the first non-zero component positive).

Jacobians (Barfoot 2017, ch. 7; Solà et al. 2018, SO(3) appendix), ``W = hat(ω)``:

- ``exp(ω + δ) ≈ exp(ω) exp(J_r(ω) δ)`` and ``exp(ω + δ) ≈ exp(J_l(ω) δ) exp(ω)``;
- ``J_l(ω) = (sin θ/θ) I + ((1 − cos θ)/θ²) W + ((θ − sin θ)/θ³) ωωᵀ``, ``J_r(ω) = J_l(−ω) = J_l(ω)ᵀ``;
- ``J_l⁻¹(ω) = (θ/2)cot(θ/2) I − W/2 + ((1 − (θ/2)cot(θ/2))/θ²) ωωᵀ``, ``J_r⁻¹(ω) = J_l⁻¹(−ω)``.

The inverses are undefined at ``θ = 2πk`` (k ≥ 1), where ``J`` is singular: there they return
huge or non-finite entries, growing like ``1/|θ − 2πk|`` nearby. Inside ``θ < 2π`` (in particular
for every ``log`` output, ``θ ≤ π``) they are exact to a few ulp. Exact near 0 by series;
finite up to ``|ω| ≈ 1.3e154`` (``J_l → u uᵀ`` as θ grows), NaN beyond, where ``θ²`` overflows.
Every function checks the trailing shape (InputError: ``(..., 3)`` or ``(..., 3, 3)``).
``adjoint(R) = R`` (``Ad(R) ω = vee(R hat(ω) Rᵀ) = R ω``).
"""

from __future__ import annotations

import math

import numpy as np

from posekit._array import floats
from posekit.ops import _lie_coeffs as cf
from posekit.ops.so3 import exp, log

__all__ = [
    "DOF",
    "N",
    "ad",
    "adjoint",
    "exp",
    "hat",
    "jac_left",
    "jac_left_inv",
    "jac_right",
    "jac_right_inv",
    "log",
    "vee",
]


#: Tangent dimension k: vectors ``(..., 3)``, adjoints and Jacobians ``(..., 3, 3)``.
DOF = 3
#: Matrix size n of the group elements ``(..., 3, 3)``.
N = 3


def hat(w: np.ndarray) -> np.ndarray:
    """``ω (..., 3)`` -> skew ``W (..., 3, 3)`` with ``W p = ω × p``."""
    w = floats(w, "w")
    if w.shape[-1:] != (3,):
        raise cf.shape_error(w, (3,), "rotation vectors")
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    W = np.zeros(w.shape[:-1] + (3, 3))
    W[..., 0, 1], W[..., 0, 2], W[..., 1, 2] = -z, y, -x
    W[..., 1, 0], W[..., 2, 0], W[..., 2, 1] = z, -y, x
    return W


def vee(W: np.ndarray) -> np.ndarray:
    """``(..., 3, 3)`` -> ``(..., 3)``: the vector of the skew part ``(W − Wᵀ)/2``."""
    W = floats(W, "W")
    if W.shape[-2:] != (3, 3):
        raise cf.shape_error(W, (3, 3), "so(3) matrices")
    if W.ndim == 2:  # one, in Python floats (inf − inf is NaN there without numpy's warning)
        (_, w01, w02), (w10, _, w12), (w20, w21, _) = W.tolist()
        return np.array([0.5 * (w21 - w12), 0.5 * (w02 - w20), 0.5 * (w10 - w01)])
    return vee_rows(W)


def vee_rows(W: np.ndarray) -> np.ndarray:
    """:func:`vee` of a batch ``W (..., n, n)`` (its top-left 3×3 block) as a new ``(..., 3)``:
    three subtractions straight into the output's columns, then one halving in place (1.3x
    faster than stacking the differences: 7.6 µs against 9.8 at 10³, 1.15 ms against 1.38 at
    10⁵), so the errstate that keeps inf − inf (NaN) and an overflow quiet, ~0.9 µs, comes
    out of the saving."""
    out = np.empty(W.shape[:-2] + (3,))
    with np.errstate(invalid="ignore", over="ignore"):
        np.subtract(W[..., 2, 1], W[..., 1, 2], out=out[..., 0])
        np.subtract(W[..., 0, 2], W[..., 2, 0], out=out[..., 1])
        np.subtract(W[..., 1, 0], W[..., 0, 1], out=out[..., 2])
    out *= 0.5
    return out


def adjoint(R: np.ndarray) -> np.ndarray:
    """``Ad(R) = R`` ``(..., 3, 3)`` (a copy)."""
    R = np.array(floats(R, "R"))  # (a copy)
    if R.shape[-2:] != (3, 3):
        raise cf.shape_error(R, (3, 3), "rotation matrices")
    return R


def ad(w: np.ndarray) -> np.ndarray:
    """The algebra adjoint ``ad(ω) = hat(ω)`` ``(..., 3, 3)``: ``ad(ω) η = ω × η``."""
    return hat(w)


def _assemble(w: np.ndarray, diag: np.ndarray, skew: np.ndarray, outer: np.ndarray) -> np.ndarray:
    """``diag I + skew W + outer ωωᵀ`` ``(..., 3, 3)`` for per-element coefficients ``(...)``."""
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    J = np.empty(w.shape[:-1] + (3, 3))
    ox, oy, oz = outer * x, outer * y, outer * z  # NaN anywhere in ω: NaN everywhere
    J[..., 0, 0] = diag + ox * x
    J[..., 1, 1] = diag + oy * y
    J[..., 2, 2] = diag + oz * z
    J[..., 0, 1] = ox * y - skew * z
    J[..., 1, 0] = ox * y + skew * z
    J[..., 0, 2] = ox * z + skew * y
    J[..., 2, 0] = ox * z - skew * y
    J[..., 1, 2] = oy * z - skew * x
    J[..., 2, 1] = oy * z + skew * x
    return J


def _s(w: np.ndarray) -> np.ndarray:
    w = floats(w, "w")
    return np.einsum("...i,...i->...", w, w)


Mat3 = list[list[float]]


def jac_one(
    w: list[float], inverse: bool, sign: float, coeffs: tuple[float, ...] | None = None
) -> Mat3:
    """One ``J_l`` (``sign = 1``) or ``J_r`` (``sign = −1``), or its inverse, in Python floats;
    ``coeffs``: :func:`posekit.ops._lie_coeffs.all_floats` of ``|ω|²`` where the caller has it."""
    x, y, z = w
    k = cf.all_floats(x * x + y * y + z * z, q=False) if coeffs is None else coeffs
    a, b, c, _, _, h, d = k
    diag, skew, outer = (h, -0.5 * sign, d) if inverse else (a, b * sign, c)
    ox, oy, oz = outer * x, outer * y, outer * z
    return [
        [diag + ox * x, ox * y - skew * z, ox * z + skew * y],
        [ox * y + skew * z, diag + oy * y, oy * z - skew * x],
        [ox * z - skew * y, oy * z + skew * x, diag + oz * z],
    ]


def _jac(w: np.ndarray, inverse: bool, sign: float) -> np.ndarray:
    w = floats(w, "w")
    if w.shape == (3,):  # one element in Python floats: ~10x faster than the array path
        c = w.tolist()
        ok = all(map(math.isfinite, c))  # NaN or inf: NaN, as the array path
        return np.array(jac_one(c, inverse, sign)) if ok else np.full((3, 3), np.nan)
    if w.shape[-1:] != (3,):
        raise cf.shape_error(w, (3,), "rotation vectors")
    s = _s(w)
    with np.errstate(invalid="ignore", over="ignore"):
        if inverse:
            return _assemble(w, cf.half_cot(s), np.full(s.shape, -0.5 * sign), cf.cotc(s))
        return _assemble(w, cf.sinc(s), sign * cf.cosc(s), cf.sinc3(s))


def jac_left(w: np.ndarray) -> np.ndarray:
    """``J_l(ω)`` ``(..., 3, 3)``: ``exp(ω + δ) ≈ exp(J_l(ω) δ) exp(ω)``."""
    return _jac(w, False, 1.0)


def jac_right(w: np.ndarray) -> np.ndarray:
    """``J_r(ω) = J_l(−ω) = J_l(ω)ᵀ`` ``(..., 3, 3)``: ``exp(ω + δ) ≈ exp(ω) exp(J_r(ω) δ)``."""
    return _jac(w, False, -1.0)


def jac_left_inv(w: np.ndarray) -> np.ndarray:
    """``J_l(ω)⁻¹`` ``(..., 3, 3)`` in closed form; undefined at ``|ω| = 2πk``, k ≥ 1."""
    return _jac(w, True, 1.0)


def jac_right_inv(w: np.ndarray) -> np.ndarray:
    """``J_r(ω)⁻¹ = J_l(−ω)⁻¹`` ``(..., 3, 3)``; undefined at ``|ω| = 2πk``, k ≥ 1."""
    return _jac(w, True, -1.0)
