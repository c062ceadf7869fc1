"""Uncertain poses: 6×6 covariances propagated through SE(3) composition and inversion.

Convention (Barfoot & Furgale 2014, "Associating uncertainty with three-dimensional poses for
use in estimation problems", IEEE T-RO 30(3); pytransform3d's "globally uncertain"
transforms): a pose is ``X = exp(ε) X̄`` with ``ε ~ N(0, Σ)`` a **left** perturbation, a twist
in the reference frame, ordered **(ω, v)** as every posekit twist. (Barfoot orders (v, ω) = (ρ,
φ); the formulas below are his, with the blocks renamed: ``Σ_ωω = Σ[:3, :3]``, ``Σ_ωv =
Σ[:3, 3:]``, ``Σ_vv = Σ[3:, 3:]``.)

- Composition ``X_AC = X_AB X_BC`` of independent poses: first order
  ``Σ_AC = Σ_AB + Ad(X̄_AB) Σ_BC Ad(X̄_AB)ᵀ`` (his eq. 55 truncated); second order adds his
  fourth-order terms (§III-C): ``(A₁ Σ₂' + Σ₂' A₁ᵀ + A₂' Σ₁ + Σ₁ A₂'ᵀ)/12 + B/4``.
- Inversion ``X⁻¹ = exp(−Ad(X̄⁻¹) ε) X̄⁻¹`` exactly: ``Σ' = Ad(X̄⁻¹) Σ Ad(X̄⁻¹)ᵀ``.

All functions take batches ``(..., 4, 4)`` / ``(..., 6, 6)`` and broadcast.
"""

from __future__ import annotations

import numpy as np

from posekit.ops import se3, se3_lie

__all__ = ["compose", "compose_second_order_terms", "inverse"]


def _sandwich(A: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``A S Aᵀ (..., 6, 6)``."""
    return np.matmul(np.matmul(A, S), np.swapaxes(A, -1, -2))


def _angle(A: np.ndarray) -> np.ndarray:
    """Barfoot's ``⟨A⟩ = −tr(A) I + A`` for ``(..., 3, 3)``."""
    return A - np.trace(A, axis1=-2, axis2=-1)[..., None, None] * np.eye(3)


def _double(S: np.ndarray) -> np.ndarray:
    """Barfoot's ``⟨⟨Σ⟩⟩ (..., 6, 6)`` in the (ω, v) order: ``[[⟨−Σ_ωω⟩, 0],
    [⟨−(Σ_vω + Σ_vωᵀ)⟩, ⟨−Σ_ωω⟩]]`` (his ``[[⟨−Σ_φφ⟩, ⟨−(Σ_ρφ + Σ_ρφᵀ)⟩], [0, ⟨−Σ_φφ⟩]]``
    with rows and columns reordered)."""
    w = _angle(-S[..., :3, :3])
    vw = S[..., 3:, :3]
    out = np.zeros(S.shape)
    out[..., :3, :3] = w
    out[..., 3:, 3:] = w
    out[..., 3:, :3] = _angle(-(vw + np.swapaxes(vw, -1, -2)))
    return out


def _b(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Barfoot's ``B(A, B) = ⟨A⟩⟨B⟩ + ⟨BA⟩`` for ``(..., 3, 3)``."""
    return np.matmul(_angle(A), _angle(B)) + _angle(np.matmul(B, A))


def compose_second_order_terms(S1: np.ndarray, S2: np.ndarray) -> np.ndarray:
    """The fourth-order terms of Barfoot & Furgale 2014 (§III-C) ``(..., 6, 6)`` for ``Σ₁`` and
    ``Σ₂' = Ad(X̄₁) Σ₂ Ad(X̄₁)ᵀ``, both in the (ω, v) order."""
    A1, A2 = _double(S1), _double(S2)
    # Barfoot's ρ = v (rows/cols 3:), φ = ω (rows/cols :3); Σ_ρφ = Σ[3:, :3]
    p1, r1, q1 = S1[..., :3, :3], S1[..., 3:, 3:], S1[..., 3:, :3]
    p2, r2, q2 = S2[..., :3, :3], S2[..., 3:, 3:], S2[..., 3:, :3]
    qT1, qT2 = np.swapaxes(q1, -1, -2), np.swapaxes(q2, -1, -2)
    B_rr = _b(p1, r2) + _b(qT1, q2) + _b(q1, qT2) + _b(r1, p2)
    B_rp = _b(p1, qT2) + _b(qT1, p2)
    B_pp = _b(p1, p2)
    B = np.empty(np.broadcast_shapes(S1.shape, S2.shape))
    B[..., :3, :3] = B_pp
    B[..., 3:, 3:] = B_rr
    B[..., 3:, :3] = B_rp
    B[..., :3, 3:] = np.swapaxes(B_rp, -1, -2)
    lin = np.matmul(A1, S2) + np.matmul(S2, np.swapaxes(A1, -1, -2))
    lin += np.matmul(A2, S1) + np.matmul(S1, np.swapaxes(A2, -1, -2))
    return lin / 12.0 + B / 4.0


def compose(
    X1: np.ndarray, S1: np.ndarray, X2: np.ndarray, S2: np.ndarray, second_order: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """``X = X1 X2`` and its covariance ``(..., 6, 6)`` for independent left-perturbed poses."""
    S2p = _sandwich(se3_lie.adjoint(X1), S2)
    S = S1 + S2p
    if second_order:
        S = S + compose_second_order_terms(S1, S2p)
    S = 0.5 * (S + np.swapaxes(S, -1, -2))  # symmetric to the last bit
    return np.matmul(X1, X2), S


def inverse(X: np.ndarray, S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``X⁻¹`` and its covariance ``Ad(X⁻¹) Σ Ad(X⁻¹)ᵀ`` (exact for left perturbations)."""
    Xi = se3.inverse(X)
    S = _sandwich(se3_lie.adjoint(Xi), S)
    return Xi, 0.5 * (S + np.swapaxes(S, -1, -2))
