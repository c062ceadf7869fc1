"""Bancroft's closed-form start of GNSS positioning: both roots, and the rule that picks one.

S. Bancroft, *An algebraic solution of the GPS equations*, IEEE Trans. AES 21 (1985) 56-59;
Kaplan & Hegarty, *Understanding GPS/GNSS*, 3rd ed., §2.4.2. With ``a_i = (s_i, ρ_i)``,
``y = (x, b)`` and the Lorentz product ``⟨a, y⟩ = a·y (space) − a₄y₄``, the squared pseudorange
equations ``ρ_i = ‖s_i − x‖ + b`` read ``½⟨a_i, a_i⟩ − ⟨a_i, y⟩ + ½⟨y, y⟩ = 0``: linear in ``y``
given ``Λ = ½⟨y, y⟩``, then a quadratic in ``Λ``. Its two roots are two candidate fixes; the
start is chosen among them by the weighted RMS residual of the (unsquared) pseudorange
equations, √(Σ w r² / Σ w):

* more than 4 usable satellites: the candidate with the smaller residual (the wrong root does
  not fit the redundant equations);
* exactly 4: the system is exactly determined, so a physical candidate (residual ≤
  ``max_residual``, in fact 0) is an exact solution. One exact: it. Two exact: the receiver is
  taken to be the one near the Earth (``|‖x‖ − a| ≤ 2000 km``: surface, aircraft, LEO) when
  the other is not; when both or neither are near, or when the candidates are not finite, the
  epoch is flagged ``unverified`` (:func:`posekit.gnss.solve.solve_position` refuses it as
  ``"ambiguous_4_satellites"``; a prior ``x0`` resolves it). When Bancroft's linear system is
  singular even after moving the origin, the epoch is flagged ``singular4`` (degenerate
  geometry, as Gauss-Newton from any ``x0`` finds), not as ambiguous.

Used by :func:`posekit.gnss.solve.solve_position` and :func:`posekit.gnss.spp`; the roots are
compiled in :mod:`posekit._fast._gnss` (formulas in :mod:`posekit.ops._gnss`).
"""

from __future__ import annotations

import numpy as np

from posekit._fast import kernel
from posekit.geodesy.ellipsoid import Ellipsoid
from posekit.gnss._qr4 import lstsq_sorted
from posekit.gnss.wls import finite3, inverse_normal, norm, weighted_rms

__all__ = ["NEAR_EARTH", "bancroft", "bancroft_roots", "lorentz"]

NEAR_EARTH = 2.0e6  # |‖x‖ − a| (m) of a receiver near the Earth: surface, aircraft, LEO


def lorentz(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The Lorentz product ⟨a, b⟩ = a·b (space) − a₄b₄ over the last axis (4), written out."""
    return (
        a[..., 0] * b[..., 0]
        + a[..., 1] * b[..., 1]
        + a[..., 2] * b[..., 2]
        - a[..., 3] * b[..., 3]
    )


def bancroft_roots(
    S: np.ndarray, rho: np.ndarray, W: np.ndarray, c: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Both closed-form candidates ``x (n, 2, 3)``, ``b (n, 2)`` and ``singular (n,)``.

    ``B = [s_i − c, ρ_i]`` (the equations are invariant under moving the origin to ``c``)
    and ``α_i = ½⟨a_i, a_i⟩``; weighted least squares gives ``M y = u + Λ v`` with
    ``u = B⁺α``, ``v = B⁺1``, and ``Λ = ½⟨y, y⟩`` solves ``⟨v,v⟩Λ² + 2(⟨u,v⟩ − 1)Λ + ⟨u,u⟩ = 0``
    (a negative discriminant, from noise, is clamped to 0; the stable pair of roots).
    Compiled in :mod:`posekit._fast._gnss`, as :func:`posekit.gnss.wls.wls_step` is.
    """
    fast = kernel("gnss_bancroft_roots", 4 * rho.shape[0])
    if fast is not None:
        x, b, singular = fast(S, rho, W, c)
    else:
        B = np.concatenate([S - c[:, None, :], rho[..., None]], -1)  # (n, m, 4)
        alpha = 0.5 * lorentz(B, B)
        Q, singular = inverse_normal(B * np.sqrt(W)[..., None])
        BtW = np.swapaxes(B * W[..., None], -1, -2)
        uv = Q @ (BtW @ np.stack([alpha, np.ones_like(alpha)], -1))  # (n, 4, 2)
        x, b = _roots(uv, c)
    if singular.any():  # rare: degenerate geometry, or weights spanning > 1e16 (stiff)
        _stiff_roots(S, rho, W, c, x, b, singular)
    return x, b, singular


def _roots(uv: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both candidates ``x (n, 2, 3)``, ``b (n, 2)`` from ``u, v = uv[..., 0], uv[..., 1]``."""
    u, v = uv[..., 0], uv[..., 1]
    a2 = lorentz(v, v)
    b2 = lorentz(u, v) - 1.0
    c2 = lorentz(u, u)
    q = -(b2 + np.copysign(np.sqrt(np.maximum(b2 * b2 - a2 * c2, 0.0)), b2))
    lam = np.stack([q / a2, c2 / q], -1)  # (n, 2)
    w = u[:, None, :] + lam[..., None] * v[:, None, :]  # (n, 2, 4) = M y for each root
    return w[..., :3] + c[:, None, :], -w[..., 3]


def _stiff_roots(
    S: np.ndarray, rho: np.ndarray, W: np.ndarray, c: np.ndarray, x: np.ndarray,
    b: np.ndarray, singular: np.ndarray,
) -> None:  # fmt: skip
    """The epochs whose weighted system looked singular, again: where the unweighted one
    passes the rank test, ``u, v`` by QR of the weighted rows (:mod:`posekit.gnss._qr4`, stable
    for weights of any spread), written into ``x``, ``b`` and cleared in ``singular``."""
    i = np.flatnonzero(singular)
    use = W[i] > 0
    B = np.concatenate([S[i] - c[i, None, :], rho[i, :, None]], -1)
    with np.errstate(invalid="ignore", over="ignore"):
        _, flat = inverse_normal(np.where(use[..., None], B, 0.0))
    ok = ~flat
    if not ok.any():
        return
    B, sw = B[ok], np.sqrt(W[i[ok]])
    alpha = 0.5 * lorentz(B, B)
    uv, bad = lstsq_sorted(
        B * sw[..., None], sw[..., None] * np.stack([alpha, np.ones_like(alpha)], -1)
    )
    x[i[ok]], b[i[ok]] = _roots(uv, c[i[ok]])
    singular[i[ok]] = bad


def bancroft(
    S: np.ndarray, rho: np.ndarray, W: np.ndarray, max_residual: float, ell: Ellipsoid
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Closed-form start ``x (n, 3)``, ``b (n,)``, flags ``ok``, ``unverified``, ``singular4``,
    ``inconsistent`` (exactly 4 satellites and neither root fits their ranges: a blunder).

    First with the origin at the Earth's centre; where that is singular (satellites in one
    plane through the centre: one orbital plane) again with the origin 10,000 km off that plane
    (along B's null vector). ``unverified``: exactly 4 satellites, a regular system, and the
    rule of the module docstring cannot tell which exact solution is the receiver. ``ok`` is
    False where the system stays singular (or the start is not finite); ``singular4``:
    exactly 4 satellites and the system stays singular (degenerate geometry).
    """
    n = S.shape[0]
    x, b, singular = bancroft_roots(S, rho, W, np.zeros((n, 3)))
    redo = np.flatnonzero(singular & np.isfinite(rho).all(-1) & finite3(S).all(-1))
    if redo.size:
        B = np.concatenate([S[redo], rho[redo][..., None]], -1) * np.sqrt(W[redo])[..., None]
        N = np.swapaxes(B, -1, -2) @ B
        finite = np.isfinite(N).all(axis=(-2, -1))  # finite but absurd (1e200 m) overflows:
        redo, N = redo[finite], N[finite]  # that epoch stays singular (eigh would raise)
    if redo.size:
        g = np.linalg.eigh(N)[1][:, :3, 0]  # null vector, space part
        g_len = np.sqrt(np.sum(g * g, axis=-1, keepdims=True))
        c = np.where(g_len > 1e-3, 1e7 * g / g_len, np.array([1e7, 0.0, 0.0]))
        x[redo], b[redo], singular[redo] = bancroft_roots(S[redo], rho[redo], W[redo], c)
    ranges = norm(S[:, None] - x[:, :, None])  # (n, 2, m)
    rms = weighted_rms(rho[:, None] - ranges - b[..., None], W[:, None])
    fits = rms <= max_residual
    off_surface = np.abs(norm(x) - ell.a)
    both = fits.all(-1)  # with 4 satellites: two exact solutions, the prior decides
    near = off_surface <= NEAR_EARTH
    pick = np.argmin(np.where(rms >= 0, rms, np.inf), -1)  # more than 4: the better fit
    exact = np.sum(W > 0, axis=-1) == 4
    pick = np.where(exact & both, np.argmin(off_surface, -1), pick)
    rows = np.arange(n)
    x0, b0 = x[rows, pick], b[rows, pick]
    ok = ~singular & np.isfinite(x0).all(-1) & np.isfinite(b0)
    inconsistent = exact & ~singular & ok & ~fits.any(-1)
    unverified = exact & ~singular & ~inconsistent & (~ok | (both & (near[:, 0] == near[:, 1])))
    return x0, b0, ok, unverified, exact & singular, inconsistent
