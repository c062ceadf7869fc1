"""posekit.gnss._lsq4: the closed-form 4×4 normal equations against numpy's LAPACK."""

from __future__ import annotations

import numpy as np

from posekit.gnss import _lsq4 as lsq4


def _designs(rng, n=2000, m=9):
    """GPS-like rows [−u, 1] scaled by √w, plus rows with a wide spread of conditioning."""
    u = rng.standard_normal((n, m, 3))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    A = np.concatenate([-u, np.ones((n, m, 1))], -1) * rng.uniform(0.1, 3.0, (n, m, 1))
    A[: n // 4] *= 10.0 ** rng.uniform(-30, 30, (n // 4, 1, 1))  # any scale
    return A


def test_solve_and_inverse_equal_lapack():
    rng = np.random.default_rng(15)
    A = _designs(rng)
    N = np.swapaxes(A, -1, -2) @ A
    b = rng.standard_normal((A.shape[0], 4)) * np.diagonal(N, axis1=-2, axis2=-1)
    f = lsq4.factor(A)
    assert not f.singular.any()
    x_ref = np.linalg.solve(N, b[..., None])[..., 0]
    Q_ref = np.linalg.inv(N)
    scale = np.sqrt(np.diagonal(Q_ref, axis1=-2, axis2=-1))  # the size of each unknown
    cond = np.linalg.cond(N)[:, None]
    x = lsq4.solve(f, b)
    assert np.all(np.abs(x - x_ref) <= 1e-15 * cond * (np.abs(x_ref) + scale * np.abs(b).max()))
    Q = lsq4.inverse(f)
    np.testing.assert_array_equal(Q, np.swapaxes(Q, -1, -2))  # symmetric by construction
    err = np.abs(Q - Q_ref) / np.sqrt(np.abs(np.einsum("nii,njj->nij", Q_ref, Q_ref)))
    assert np.all(err <= 1e-15 * cond[..., None])
    # the factors reproduce N: L D Lᵀ
    l10, l20, l30, l21, l31, l32 = f.l
    one, zero = np.ones_like(l10), np.zeros_like(l10)
    L = np.stack(
        [
            np.stack([one, zero, zero, zero], -1),
            np.stack([l10, one, zero, zero], -1),
            np.stack([l20, l21, one, zero], -1),
            np.stack([l30, l31, l32, one], -1),
        ],
        -2,
    )
    LDLt = L @ (np.stack(f.d, -1)[:, :, None] * np.swapaxes(L, -1, -2))
    # backward stable: |L D Lᵀ − N| ≤ c ε √(N_ii N_jj)
    # (Higham, *Accuracy and Stability of Numerical Algorithms*, ch. 10)
    dn = np.diagonal(N, axis1=-2, axis2=-1)
    assert np.all(np.abs(LDLt - N) <= 1e-14 * np.sqrt(dn[:, :, None] * dn[:, None, :]))


def test_singular_and_nan_rows_are_screened_and_factored_as_identity():
    rng = np.random.default_rng(16)
    A = _designs(rng, n=6, m=5)
    A[0, :, 2] = A[0, :, 0]  # two equal columns: dependent
    A[1, 3:] = 0.0
    A[1, :3, 3] = 0.0  # three satellites' rows left (rank 3)
    A[2, 0, 0] = np.nan
    A[3] = 0.0  # nothing at all
    A_in = A.copy()
    f = lsq4.factor(A)
    np.testing.assert_array_equal(A, A_in)  # the input is not modified
    assert f.singular.tolist() == [True, True, True, True, False, False]
    np.testing.assert_array_equal(f.N[:4], np.broadcast_to(np.eye(4), (4, 4, 4)))
    b = np.arange(24.0).reshape(6, 4)
    np.testing.assert_array_equal(lsq4.solve(f, b)[:4], b[:4])  # I x = b
    np.testing.assert_array_equal(lsq4.inverse(f)[:4], np.broadcast_to(np.eye(4), (4, 4, 4)))
    assert np.isfinite(lsq4.solve(f, b)).all() and np.isfinite(lsq4.inverse(f)).all()
