"""SO(2) Lie kernels: hat/vee, exp/log, adjoint and Jacobians (all trivial: SO(2) is abelian).

Tangent convention: an angle as a 1-vector ``θ (..., 1)`` (rad, counter-clockwise), so every
group's tangent is ``(..., k)`` and its Jacobians and adjoint ``(..., k, k)`` (here ``k = 1``;
from plain angles ``(...)`` use ``theta[..., None]``). Group elements: ``R (..., 2, 2)``.
``log`` returns ``θ ∈ (−π, π]``; ``Ad(R) = J_l = J_r = J_l⁻¹ = J_r⁻¹ = 1`` (NaN for a NaN or
infinite angle, as ``exp`` gives).
"""

from __future__ import annotations

import numpy as np

from posekit._array import floats
from posekit.ops._lie_coeffs import shape_error
from posekit.ops.so2 import angle_from_matrix, matrix_from_angle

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


#: Tangent dimension k: vectors ``(..., 1)``, adjoints and Jacobians ``(..., 1, 1)``.
DOF = 1
#: Matrix size n of the group elements ``(..., 2, 2)``.
N = 2


def hat(theta: np.ndarray) -> np.ndarray:
    """``θ (..., 1)`` -> ``[[0, −θ], [θ, 0]] (..., 2, 2)``."""
    a = floats(theta, "theta")
    if a.shape[-1:] != (1,):
        raise shape_error(a, (1,), "SO(2) tangent vectors")
    t = a[..., 0]
    W = np.zeros(t.shape + (2, 2))
    W[..., 1, 0] = t
    W[..., 0, 1] = -t
    return W


def vee(W: np.ndarray) -> np.ndarray:
    """``(..., 2, 2)`` -> ``(..., 1)``: ``(W₁₀ − W₀₁)/2``."""
    W = floats(W, "W")
    if W.shape[-2:] != (2, 2):
        raise shape_error(W, (2, 2), "so(2) matrices")
    if W.ndim == 2:  # one, in Python floats: inf − inf is NaN without numpy's warning
        (_, w01), (w10, _) = W.tolist()
        return np.array([0.5 * (w10 - w01)])
    return (0.5 * (W[..., 1, 0] - W[..., 0, 1]))[..., None]


def exp(theta: np.ndarray) -> np.ndarray:
    """``θ (..., 1)`` -> ``R(θ) (..., 2, 2)``."""
    t = floats(theta, "theta")
    if t.shape[-1:] != (1,):
        raise shape_error(t, (1,), "SO(2) tangent vectors")
    return matrix_from_angle(t[..., 0])


def log(R: np.ndarray) -> np.ndarray:
    """``R (..., 2, 2)`` -> ``θ (..., 1)`` in ``(−π, π]``."""
    R = floats(R, "R")
    if R.shape[-2:] != (2, 2):
        raise shape_error(R, (2, 2), "rotation matrices")
    return np.asarray(angle_from_matrix(R))[..., None]


def _ones(batch: tuple[int, ...]) -> np.ndarray:
    return np.ones(batch + (1, 1))


def adjoint(R: np.ndarray) -> np.ndarray:
    """``Ad(R) = 1`` ``(..., 1, 1)``; NaN where ``R`` has a NaN or inf."""
    R = floats(R, "R")
    if R.shape[-2:] != (2, 2):
        raise shape_error(R, (2, 2), "rotation matrices")
    bad = ~np.isfinite(R).all(axis=(-2, -1))
    return np.where(bad[..., None, None], np.nan, _ones(R.shape[:-2]))


def ad(theta: np.ndarray) -> np.ndarray:
    """The algebra adjoint ``ad(θ) = 0`` ``(..., 1, 1)`` (SO(2) is abelian); NaN/inf give NaN."""
    t = floats(theta, "theta")
    if t.shape[-1:] != (1,):
        raise shape_error(t, (1,), "SO(2) tangent vectors")
    return np.where(np.isfinite(t)[..., None], 0.0, np.nan)


def _jac(theta: np.ndarray) -> np.ndarray:
    t = floats(theta, "theta")  # NaN or ±inf (no point of the group): NaN
    if t.shape[-1:] != (1,):
        raise shape_error(t, (1,), "SO(2) tangent vectors")
    return np.where(np.isfinite(t)[..., None], _ones(t.shape[:-1]), np.nan)


def jac_left(theta: np.ndarray) -> np.ndarray:
    """``J_l(θ) = 1`` ``(..., 1, 1)``."""
    return _jac(theta)


def jac_right(theta: np.ndarray) -> np.ndarray:
    """``J_r(θ) = 1`` ``(..., 1, 1)``."""
    return _jac(theta)


def jac_left_inv(theta: np.ndarray) -> np.ndarray:
    """``J_l(θ)⁻¹ = 1`` ``(..., 1, 1)``."""
    return _jac(theta)


def jac_right_inv(theta: np.ndarray) -> np.ndarray:
    """``J_r(θ)⁻¹ = 1`` ``(..., 1, 1)``."""
    return _jac(theta)
