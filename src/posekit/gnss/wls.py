"""Weighted least squares of GNSS positioning: ranges, design rows, normal equations, one step.

The linearised pseudorange model at a receiver ``x (n, 3)`` with clock bias ``b (n,)`` (m):
``ρ_i ≈ ‖s_i − x‖ + b + H_i δ`` with the design rows ``H_i = [−u_iᵀ, 1]`` (``u_i`` the unit line
of sight from ``x`` to satellite ``i``), ``δ = (Δx, Δb)`` (Misra & Enge, *Global Positioning
System*, 2nd ed., §6.1.1; Kaplan & Hegarty, *Understanding GPS/GNSS*, 3rd ed., §2.4). A
weighted Gauss-Newton step solves the normal equations ``AᵀA δ = Aᵀy`` with ``A = √W H`` and
``y = √W (ρ − ρ̂)`` through the closed-form 4×4 LDLᵀ of :mod:`posekit.gnss._lsq4`, batched over
``n`` epochs. Shared by :func:`posekit.gnss.solve.solve_position` (Gauss-Newton, DOP), the
closed form of :mod:`posekit.gnss.bancroft` and :func:`posekit.gnss.spp`'s model loop; the
compiled twins are in :mod:`posekit._fast._gnss` (formulas in :mod:`posekit.ops._gnss`).

The helpers over a last axis of 3 or 4 are written out component by component: the same sums in
the same order as ``np.sum`` over that axis (bit for bit), ~10× faster on a short axis.
"""

from __future__ import annotations

import numpy as np

from posekit._fast import kernel
from posekit.gnss import _lsq4 as lsq4
from posekit.gnss._qr4 import lstsq_sorted
from posekit.ops import _gnss as _ops_gnss

__all__ = [
    "MAX_COND",
    "STIFF",
    "design",
    "finite3",
    "inverse_normal",
    "norm",
    "normal",
    "row_index",
    "weighted_rms",
    "wls_step",
]

# Hadamard's ratio of a step's normal equations below this: the step is redone by QR (the
# normal equations square the condition; measured on the 0759 runs and the synthetic sets:
# >= 2e-3, so the hot path never takes it; weights spanning > 1e8 and near-flat geometry do).
# Defined in ops._gnss, where the compiled step reads it too.
STIFF = _ops_gnss.STIFF
MAX_COND = 1e10  # tr N · tr N⁻¹ (within 16x of λ_max/λ_min for 4x4) above this: singular


def norm(d: np.ndarray) -> np.ndarray:
    """‖d‖ over a last axis of 3 or 4, written out: ~10x faster than ``np.sum(d * d, -1)`` on
    a short axis, and the same sum in the same order (bit for bit)."""
    s = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1] + d[..., 2] * d[..., 2]
    return np.sqrt(s + d[..., 3] * d[..., 3] if d.shape[-1] == 4 else s)


def finite3(S: np.ndarray) -> np.ndarray:
    """``np.isfinite(S).all(-1)`` for a last axis of 3, written out (no short-axis reduction)."""
    return np.isfinite(S[..., 0]) & np.isfinite(S[..., 1]) & np.isfinite(S[..., 2])


def design(S: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ranges ``(n, m)`` and Jacobian rows ``H (n, m, 4)`` = [−u, 1] at receiver ``x (n, 3)``."""
    d = S - x[:, None, :]
    r = norm(d)
    H = np.empty(d.shape[:-1] + (4,))
    H[..., :3] = -d / r[..., None]
    H[..., 3] = 1.0
    return r, H


def normal(A: np.ndarray) -> lsq4.Factor:
    """``AᵀA (n, 4, 4)`` factored (:mod:`posekit.gnss._lsq4`) with a cheap screen; singular
    ones are factored as I, so the algebra never sees inf or NaN from them.

    Screened out: det(AᵀA) / ∏ diag(AᵀA) ≤ 1e-24 (Hadamard's ratio: 1 for orthogonal columns,
    0 for dependent ones), or NaN. It only protects the solver; the geometry itself is judged
    by :func:`inverse_normal`'s condition number.
    """
    return lsq4.factor(A)


def inverse_normal(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(AᵀA)⁻¹ (n, 4, 4)`` and a condition-number rank test ``singular (n,)``.

    Singular means κ = tr(AᵀA) · tr((AᵀA)⁻¹) > 1e10 (or NaN): κ bounds λ_max/λ_min from above
    and exceeds it at most 16-fold for 4×4, so it fires for cond(A) beyond ~1e5 and is blind to
    the scale of the weights. Rows of singular ones are left as the inverse of I.
    """
    f = normal(A)
    Q = lsq4.inverse(f)
    cond = np.trace(f.N, axis1=-2, axis2=-1) * np.trace(Q, axis1=-2, axis2=-1)
    return Q, f.singular | ~(cond <= MAX_COND)


def weighted_rms(res: np.ndarray, W: np.ndarray) -> np.ndarray:
    """√(Σ w r² / Σ w) over the satellites: metres, whatever the scale of the weights."""
    return np.sqrt(np.sum(W * res * res, axis=-1) / np.sum(W, axis=-1))


def row_index(idx: np.ndarray, n: int) -> np.ndarray | slice:
    """``idx`` as an index, or ``slice(None)`` when it is every row (a view, not a copy)."""
    return slice(None) if idx.size == n else idx


def wls_step(
    S: np.ndarray, rho: np.ndarray, sw: np.ndarray, use: np.ndarray, x: np.ndarray, b: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """One weighted Gauss-Newton step ``(n, 4)`` and the singular screen ``(n,)``.

    Rows ``A = √w [−u, 1]`` (``u`` the unit line of sight from ``x (n, 3)`` to ``S (n, m, 3)``)
    and ``y = √w (ρ − ‖S − x‖ − b)``, both 0 where not ``use`` (``sw = √w`` must be 0 there);
    the step solves ``AᵀA δ = Aᵀy`` (:mod:`posekit.gnss._lsq4`, screened at Hadamard's ratio
    ``STIFF``); the screened epochs are redone by QR of the weighted rows where the unweighted
    geometry is regular (:func:`_stiff_step`: weights spanning > 1e8 are not degenerate
    geometry), and stay singular only where it is not. Written per component: no
    ``(n, m, 3)`` temporaries and no masked copies of the satellites. Compiled
    (:mod:`posekit._fast._gnss`) for 512 epochs and more, or whenever numba is loaded.
    """
    fast = kernel("gnss_wls_step", 4 * rho.shape[0])
    if fast is not None:
        dx, singular = fast(S, rho, sw, use, x, b)
    else:
        d = [S[..., k] - x[:, k, None] for k in range(3)]
        r = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        A = np.empty(rho.shape + (4,))
        for k in range(3):
            A[..., k] = np.where(use, -d[k] / r * sw, 0.0)
        A[..., 3] = sw
        y = np.where(use, (rho - r - b[:, None]) * sw, 0.0)
        f = lsq4.factor(A, STIFF)  # flat geometry, or ill-conditioned weights: f.singular
        dx = lsq4.solve(f, (np.swapaxes(A, -1, -2) @ y[..., None])[..., 0])
        singular = f.singular
    if singular.any():  # rare: degenerate geometry, or ill-conditioned weights (stiff)
        _stiff_step(S, rho, sw, use, x, b, dx, singular)
    return dx, singular


def _stiff_step(
    S: np.ndarray, rho: np.ndarray, sw: np.ndarray, use: np.ndarray, x: np.ndarray,
    b: np.ndarray, dx: np.ndarray, singular: np.ndarray,
) -> None:  # fmt: skip
    """The epochs the normal equations' screen refused, again: where the unweighted geometry
    passes :func:`inverse_normal`'s rank test (the one DOP applies), the step by QR of the
    weighted rows (:mod:`posekit.gnss._qr4`), written into ``dx`` and cleared in ``singular``;
    the others stay singular (the geometry, not the weights, is degenerate)."""
    i = np.flatnonzero(singular)
    u = use[i]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        r, H = design(S[i], x[i])
        H = np.where(u[..., None], H, 0.0)
        _, flat = inverse_normal(H)
        y = np.where(u, (rho[i] - r - b[i, None]) * sw[i], 0.0)
    ok = ~flat
    if not ok.any():
        return
    X, bad = lstsq_sorted(H[ok] * np.where(u[ok], sw[i][ok], 0.0)[..., None], y[ok, :, None])
    dx[i[ok]] = X[..., 0]
    singular[i[ok]] = bad
