"""Batched 4×4 normal equations in closed form: ``AᵀA = L D Lᵀ``, solve, determinant, inverse.

The positioning unknowns are always four (position and clock), so the normal matrix
``N = AᵀA (n, 4, 4)`` is factored entry by entry (the LDLᵀ form of Cholesky's method, no square
roots; Golub & Van Loan, *Matrix Computations*, 4th ed., §4.1-4.2) with every operation a
vector operation over the ``n`` epochs. For thousands of 4×4 systems this is ~10× faster than
``np.linalg.solve``/``inv``/``det``, which call LAPACK once per matrix. ``N`` is symmetric
positive semi-definite (a Gram matrix), where LDLᵀ without pivoting is backward stable.

Singular screen (as before with ``np.linalg.det``): Hadamard's ratio ``det N / ∏ N_kk =
∏ d_k / ∏ N_kk ≤ 1e-24`` (1 for orthogonal columns, 0 for dependent ones), or NaN. Rows found
singular are factored as the identity, so callers never see inf or NaN from them.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from posekit.ops._gnss import SCREEN

__all__ = ["Factor", "factor", "inverse", "solve"]


class Factor(NamedTuple):
    """``N = L D Lᵀ`` of ``n`` matrices: ``N (n, 4, 4)`` (identity where singular), the pivots
    ``d`` (four ``(n,)``), the strict lower part ``l`` = (l10, l20, l30, l21, l31, l32) and the
    screen ``singular (n,)``."""

    N: np.ndarray
    d: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    l: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    singular: np.ndarray


def factor(A: np.ndarray, screen: float = SCREEN) -> Factor:
    """``AᵀA`` of ``A (n, m, 4)`` factored as ``L D Lᵀ``, with the singular screen: Hadamard's
    ratio not above ``screen``."""
    N = np.swapaxes(A, -1, -2) @ A
    n00, n10, n20, n30 = N[:, 0, 0], N[:, 1, 0], N[:, 2, 0], N[:, 3, 0]
    n11, n21, n31 = N[:, 1, 1], N[:, 2, 1], N[:, 3, 1]
    n22, n32, n33 = N[:, 2, 2], N[:, 3, 2], N[:, 3, 3]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        l10, l20, l30 = n10 / n00, n20 / n00, n30 / n00
        d1 = n11 - l10 * n10
        u21, u31 = n21 - l20 * n10, n31 - l30 * n10
        l21, l31 = u21 / d1, u31 / d1
        d2 = n22 - l20 * n20 - l21 * u21
        u32 = n32 - l30 * n20 - l31 * u21
        l32 = u32 / d2
        d3 = n33 - l30 * n30 - l31 * u31 - l32 * u32
        det = n00 * d1 * d2 * d3
        singular = ~(det > screen * (n00 * n11 * n22 * n33))
    if singular.any():
        N[singular] = np.eye(4)
        n00, d1, d2, d3 = (np.where(singular, 1.0, v) for v in (n00, d1, d2, d3))
        l10, l20, l30, l21, l31, l32 = (
            np.where(singular, 0.0, v) for v in (l10, l20, l30, l21, l31, l32)
        )
    return Factor(N, (n00, d1, d2, d3), (l10, l20, l30, l21, l31, l32), singular)


def solve(f: Factor, b: np.ndarray) -> np.ndarray:
    """``x (n, 4)`` with ``N x = b`` for ``b (n, 4)``: forward, diagonal, back substitution."""
    d0, d1, d2, d3 = f.d
    l10, l20, l30, l21, l31, l32 = f.l
    b0, b1, b2, b3 = b[:, 0], b[:, 1], b[:, 2], b[:, 3]
    z1 = b1 - l10 * b0
    z2 = b2 - l20 * b0 - l21 * z1
    z3 = b3 - l30 * b0 - l31 * z1 - l32 * z2
    x = np.empty(b.shape)
    x[:, 3] = z3 / d3
    x[:, 2] = z2 / d2 - l32 * x[:, 3]
    x[:, 1] = z1 / d1 - l21 * x[:, 2] - l31 * x[:, 3]
    x[:, 0] = b0 / d0 - l10 * x[:, 1] - l20 * x[:, 2] - l30 * x[:, 3]
    return x


def inverse(f: Factor) -> np.ndarray:
    """``N⁻¹ (n, 4, 4) = L⁻ᵀ D⁻¹ L⁻¹``, with ``M = L⁻¹`` written out (unit lower triangular)."""
    d0, d1, d2, d3 = f.d
    l10, l20, l30, l21, l31, l32 = f.l
    m10, m21, m32 = -l10, -l21, -l32
    m20 = -(l20 + l21 * m10)
    m31 = -(l31 + l32 * m21)
    m30 = -(l30 + l31 * m10 + l32 * m20)
    i0, i1, i2, i3 = 1.0 / d0, 1.0 / d1, 1.0 / d2, 1.0 / d3
    Q = np.empty(f.N.shape)
    Q[:, 3, 3] = i3
    Q[:, 3, 2] = Q[:, 2, 3] = m32 * i3
    Q[:, 3, 1] = Q[:, 1, 3] = m31 * i3
    Q[:, 3, 0] = Q[:, 0, 3] = m30 * i3
    Q[:, 2, 2] = i2 + m32 * m32 * i3
    Q[:, 2, 1] = Q[:, 1, 2] = m21 * i2 + m32 * m31 * i3
    Q[:, 2, 0] = Q[:, 0, 2] = m20 * i2 + m32 * m30 * i3
    Q[:, 1, 1] = i1 + m21 * m21 * i2 + m31 * m31 * i3
    Q[:, 1, 0] = Q[:, 0, 1] = m10 * i1 + m21 * m20 * i2 + m31 * m30 * i3
    Q[:, 0, 0] = i0 + m10 * m10 * i1 + m20 * m20 * i2 + m30 * m30 * i3
    return Q
