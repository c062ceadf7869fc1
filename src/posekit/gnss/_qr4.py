"""Weighted least squares with 4 unknowns whose weights span any range: Householder QR.

The normal equations ``AᵀA δ = Aᵀy`` of :mod:`posekit.gnss._lsq4` square the condition of
``A = √W H``: weights that span more than ~1e16 (one satellite at 1, the others at 1e-17)
make ``AᵀA`` numerically rank-deficient although the problem is regular (a weighted least
squares solution is unique whenever ``H`` of the used satellites has rank 4, for any positive
weights) and tiny relative weights only mean "almost ignore". Householder QR of ``A`` itself,
with the rows sorted by decreasing norm, is stable for such "stiff" weights (Powell & Reid
1969; Cox & Higham, *Stability of Householder QR factorization for weighted least squares
problems*, 1998; Björck, *Numerical Methods for Least Squares Problems*, §4.4.7).

Used only where the normal equations' screen fired (rare: the fast path is unchanged) and the
unweighted geometry passes the rank test, so the verdict "degenerate" is the geometry's, never
the weights'. Batched over epochs (LAPACK's QR once per epoch, on those epochs only).
"""

from __future__ import annotations

import numpy as np

__all__ = ["lstsq_sorted"]


def lstsq_sorted(A: np.ndarray, Y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``X (k, 4, p)`` minimising ``‖A X − Y‖`` for ``A (k, m, 4)``, ``Y (k, m, p)``, ``m ≥ 4``,
    and ``bad (k,)`` where the triangular factor has a zero pivot (or anything is not finite).

    Rows sorted by decreasing norm, then ``A = Q R`` and ``R X = Qᵀ Y`` by back substitution.
    """
    with np.errstate(over="ignore"):  # (an absurd 1e200 m row: inf, sorted first; finite
        order = np.argsort(-np.sum(A * A, axis=-1), axis=-1, kind="stable")  # check below)
    A = np.take_along_axis(A, order[..., None], axis=1)
    Y = np.take_along_axis(Y, order[..., None], axis=1)
    finite = np.isfinite(A).all(axis=(-2, -1)) & np.isfinite(Y).all(axis=(-2, -1))
    A = np.where(finite[:, None, None], A, 0.0)
    Q, R = np.linalg.qr(A)
    Z = np.swapaxes(Q, -1, -2) @ np.where(finite[:, None, None], Y, 0.0)  # (k, 4, p)
    X = np.empty(Z.shape)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for i in range(3, -1, -1):
            s = Z[:, i] - np.sum(R[:, i, i + 1 :, None] * X[:, i + 1 :], axis=1)
            X[:, i] = s / R[:, i, i, None]
    bad = ~finite | ~np.isfinite(X).all(axis=(-2, -1))
    return np.where(bad[:, None, None], 0.0, X), bad
