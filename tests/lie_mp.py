"""50-digit references for the Lie kernels (mpmath): the series definitions, not the closed forms.

``J_l(ξ) = Σ_k ad(ξ)^k / (k+1)!`` and ``J_r(ξ) = Σ_k (−ad(ξ))^k / (k+1)!`` (Barfoot 2017, eq. 7.80
and its SE(3) analogue), inverses by 50-digit Gaussian elimination; ``exp`` as ``Σ hat(ξ)^k/k!``.
"""

import mpmath as mp
import numpy as np

mp.mp.dps = 50


def _series(A: mp.matrix, shift: int) -> mp.matrix:
    """``Σ_k A^k / (k + shift)!`` until the terms fall below 1e-60 relative."""
    n = A.rows
    term = mp.eye(n)
    total = mp.eye(n) / mp.factorial(shift)
    k = 0
    while True:
        k += 1
        term = term * A
        add = term / mp.factorial(k + shift)
        total += add
        if mp.mnorm(add, 1) < mp.mpf("1e-60") * mp.mnorm(total, 1) and k > 5:
            return total


def to_mp(a: np.ndarray) -> mp.matrix:
    return mp.matrix([[mp.mpf(float(x)) for x in row] for row in np.atleast_2d(a)])


def to_np(M: mp.matrix) -> np.ndarray:
    return np.array([[float(M[i, j]) for j in range(M.cols)] for i in range(M.rows)])


def jacobians(ad: np.ndarray) -> dict[str, np.ndarray]:
    """``jac_left``, ``jac_right`` and their inverses from the algebra adjoint ``ad (k, k)``
    (its entries are exact in floats: sums of ± input components)."""
    A = to_mp(ad)
    Jl, Jr = _series(A, 1), _series(-A, 1)
    return {
        "jac_left": to_np(Jl),
        "jac_right": to_np(Jr),
        "jac_left_inv": to_np(mp.inverse(Jl)),
        "jac_right_inv": to_np(mp.inverse(Jr)),
    }


def expm(H: np.ndarray) -> np.ndarray:
    """``exp(H)`` at 50 digits, rounded to float64."""
    return to_np(_series(to_mp(H), 0))
