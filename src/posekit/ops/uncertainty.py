"""Uncertain poses: 6×6 covariances propagated through SE(3) composition and inversion.

Convention (Barfoot & Furgale 2014, "Associating uncertainty with three-dimensional poses for
use in estimation problems", IEEE T-RO 30(3); pytransform3d's "globally uncertain"
transforms): a pose is ``X = exp(ε) X̄`` with ``ε ~ N(0, Σ)`` a **left** perturbation, a twist
in the reference frame, ordered **(ω, v)** as every posekit twist. (Barfoot orders (v, ω) = (ρ,
φ); the terms below are written on ``ad`` in posekit's order, so nothing is reordered.)

- Composition ``X_AC = X_AB X_BC`` of independent poses: first order
  ``Σ_AC = Σ_AB + Ad(X̄_AB) Σ_BC Ad(X̄_AB)ᵀ``; second order adds the paper's fourth-order
  terms (§III-C): ``(A₁ Σ₂' + Σ₂' A₁ᵀ + A₂' Σ₁ + Σ₁ A₂'ᵀ)/12 + B/4``.
- Inversion ``X⁻¹ = exp(−Ad(X̄⁻¹) ε) X̄⁻¹`` exactly: ``Σ' = Ad(X̄⁻¹) Σ Ad(X̄⁻¹)ᵀ``.

All functions take batches ``(..., 4, 4)`` / ``(..., 6, 6)`` and broadcast: the pose and the
covariance they return share one batch shape (element ``i`` of one belongs to element ``i`` of
the other).
"""

from __future__ import annotations

import numpy as np

from posekit._array import floats
from posekit._options import flag
from posekit.errors import InputError
from posekit.ops import se3, se3_lie

__all__ = ["compose", "compose_second_order_terms", "inverse", "paired"]


def _covariances(S: object, name: str) -> np.ndarray:
    """``S`` as float64 ``(..., 6, 6)``, or the refusal naming it (a bool mask was propagated
    as 0s and 1s, a (3, 3) was numpy's bare "mismatch in its core dimension")."""
    a = floats(S, name)
    if a.shape[-2:] != (6, 6):
        raise InputError(f"expected covariances {name} of shape (..., 6, 6), got {a.shape}")
    return a


def _sandwich(A: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``A S Aᵀ (..., 6, 6)``."""
    return np.matmul(np.matmul(A, S), np.swapaxes(A, -1, -2))


#: The generators ``ad(eᵢ) (6, 6, 6)`` of the algebra adjoint, (ω, v) order.
_AD = se3_lie.ad(np.eye(6))


def compose_second_order_terms(S1: np.ndarray, S2: np.ndarray) -> np.ndarray:
    """The fourth-order terms of Barfoot & Furgale 2014 (§III-C) ``(..., 6, 6)`` for ``Σ₁`` and
    ``Σ₂' = Ad(X̄₁) Σ₂ Ad(X̄₁)ᵀ``, in the (ω, v) order.

    They come from the BCH series ``ξ = ξ₁ + ξ₂ + ½ ad(ξ₁) ξ₂ + (ad(ξ₁)² ξ₂ + ad(ξ₂)² ξ₁)/12 +
    …``: ``(A₁ Σ₂ + Σ₂ A₁ᵀ + A₂ Σ₁ + Σ₁ A₂ᵀ)/12 + B/4`` with ``Aₖ = E[ad(ξₖ)²]`` (the paper's
    ``⟨⟨Σₖ⟩⟩``) and ``B = E[ad(ξ₁) Σ₂ ad(ξ₁)ᵀ]``. Both expectations are linear in ``Σ``, so they
    are summed exactly over the generators ``ad(eᵢ)`` (``Σᵢⱼ Σ[i, j] ad(eᵢ) … ad(eⱼ)``) instead
    of the paper's block formulas (the same numbers; no blocks to reorder from (v, ω)).
    """
    S1, S2 = _covariances(S1, "S1"), _covariances(S2, "S2")
    with np.errstate(invalid="ignore", over="ignore"):  # an inf or huge variance: quietly
        A1 = np.einsum("...ij,ikl,jlm->...km", S1, _AD, _AD)
        A2 = np.einsum("...ij,ikl,jlm->...km", S2, _AD, _AD)
        B = np.einsum("...ij,ikl,...lm,jnm->...kn", S1, _AD, S2, _AD)
        lin = np.matmul(A1, S2) + np.matmul(S2, np.swapaxes(A1, -1, -2))
        lin = lin + np.matmul(A2, S1) + np.matmul(S1, np.swapaxes(A2, -1, -2))
        return lin / 12.0 + B / 4.0


def compose(
    X1: np.ndarray, S1: np.ndarray, X2: np.ndarray, S2: np.ndarray, second_order: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """``X = X1 X2`` and its covariance ``(..., 6, 6)`` for independent left-perturbed poses
    (an infinite variance gives NaN entries, without warnings)."""
    S1, S2 = _covariances(S1, "S1"), _covariances(S2, "S2")
    second_order = flag(second_order, "second_order")
    with np.errstate(invalid="ignore", over="ignore"):
        S2p = _sandwich(se3_lie.adjoint(X1), S2)
        S = S1 + S2p
        if second_order:
            S = S + compose_second_order_terms(S1, S2p)
        S = 0.5 * (S + np.swapaxes(S, -1, -2))  # symmetric to the last bit
        return paired(np.matmul(X1, X2), S)


def inverse(X: np.ndarray, S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``X⁻¹`` and its covariance ``Ad(X⁻¹) Σ Ad(X⁻¹)ᵀ`` (exact for left perturbations)."""
    Xi = se3.inverse(X)
    S = _covariances(S, "S")
    with np.errstate(invalid="ignore", over="ignore"):  # an infinite variance: NaN, quietly
        S = _sandwich(se3_lie.adjoint(Xi), S)
        return paired(Xi, 0.5 * (S + np.swapaxes(S, -1, -2)))


def paired(X: np.ndarray, S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Poses ``X (..., 4, 4)`` and covariances ``S (..., 6, 6)`` broadcast to their common batch
    shape (fresh arrays where a batch grows): one covariance per pose, one pose per covariance."""
    batch = np.broadcast_shapes(X.shape[:-2], S.shape[:-2])
    if X.shape[:-2] != batch:
        X = np.broadcast_to(X, batch + X.shape[-2:]).copy()
    if S.shape[:-2] != batch:
        S = np.broadcast_to(S, batch + S.shape[-2:]).copy()
    return X, S
