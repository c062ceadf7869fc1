"""GNSS point positioning: receiver ECEF position and clock bias from satellites and pseudoranges.

The lecture: "aus den bekannten ECEF-Positionen von wenigstens 4 Satelliten und
Entfernungsmessungen zu den Satelliten wird die unbekannte ECEF-Position eines GPS-Empfängers
berechnet". Model: ``ρ_i = ‖s_i − x‖ + b`` with receiver position ``x`` (ECEF, m) and clock bias
``b = c·δt`` (m); four unknowns, so at least four satellites. Solved by Gauss-Newton (iterated
weighted least squares, e.g. Misra & Enge, *Global Positioning System*, §6.1; Kaplan & Hegarty,
*Understanding GPS*, §2.4), batched over epochs: the loop runs over Newton steps (bounded by
``max_iter``), never over epochs. Each step solves the weighted normal equations with a
rank test, so degenerate geometry is reported instead of raising.

Start: Bancroft's closed form (S. Bancroft, *An algebraic solution of the GPS equations*, IEEE
Trans. AES 21, 1985; Kaplan & Hegarty §2.4.2): with ``a_i = (s_i, ρ_i)``, ``y = (x, b)`` and the
Lorentz product ``⟨a, y⟩ = a·y (space) − a₄y₄``, the squared equations read
``½⟨a_i, a_i⟩ − ⟨a_i, y⟩ + ½⟨y, y⟩ = 0``: linear in ``y`` given ``Λ = ½⟨y, y⟩``, then a
quadratic in ``Λ``. Its two roots are two candidate fixes; the start is chosen among them by
the weighted RMS residual of the (unsquared) pseudorange equations, √(Σ w r² / Σ w):

* more than 4 usable satellites: the candidate with the smaller residual (the wrong root does
  not fit the redundant equations);
* exactly 4: the system is exactly determined, so a physical candidate (residual ≤
  ``max_residual``, in fact 0) is an exact solution. One exact: it. Two exact: the receiver is
  taken to be the one near the Earth (``|‖x‖ − a| ≤ 2000 km``: surface, aircraft, LEO) when
  the other is not; when both or neither are near, or when the candidates are not finite, the
  epoch is refused as ``"ambiguous_4_satellites"`` (pass ``x0``, a prior, to resolve it:
  Gauss-Newton then converges to the exact solution nearest ``x0``). When Bancroft's linear
  system is singular even after moving the origin, the epoch is refused as
  ``"degenerate_geometry"`` (as Gauss-Newton from any ``x0`` refuses it), not as ambiguous.

Gauss-Newton refines the start. After convergence a fix is refused as ``"large_residuals"``
when the weighted RMS residual exceeds ``max_residual`` (only possible with more than 4
satellites) and as ``"degenerate_geometry"`` when the normal matrix is rank-deficient
(condition number) or the GDOP exceeds ``max_gdop``.

DOP (unweighted, geometry only): ``Q = (HᵀH)⁻¹`` with rows ``H_i = [−u_iᵀ, 1]`` (``u_i`` the unit
line of sight); GDOP = √tr Q, PDOP = √(Q_xx+Q_yy+Q_zz), TDOP = √Q_bb, and HDOP = √(Q_ee+Q_nn),
VDOP = √Q_uu after rotating the position block into the local ENU frame at the fix.

Satellite positions must be in the same ECEF frame at the signal time (Earth rotation during
flight, ~20 m, is the caller's correction, as are ionosphere, troposphere and satellite clocks).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from posekit._array import as_array
from posekit._fast import kernel
from posekit.errors import InputError
from posekit.geodesy.ecef import geodetic_from_ecef
from posekit.geodesy.ellipsoid import WGS84, Ellipsoid
from posekit.geodesy.local import rotation_ecef_enu
from posekit.gnss import _lsq4 as lsq4

__all__ = ["DOP", "PositionFix", "solve_position"]

FloatOut = np.ndarray | np.float64  # a (...) field: an array, or a scalar for one epoch

# reasons: "" on success, else a snake_case identifier (the style of posekit.kinematics)
CONVERGED = ""
TOO_FEW = "too_few_satellites"
DEGENERATE = "degenerate_geometry"
NOT_CONVERGED = "not_converged"
NON_FINITE = "not_finite"
LARGE_RESIDUALS = "large_residuals"
AMBIGUOUS = "ambiguous_4_satellites"
INCONSISTENT = "inconsistent_pseudoranges"  # 4 satellites, and no position fits them (a blunder)
_NEAR_EARTH = 2.0e6  # |‖x‖ − a| (m) of a receiver near the Earth: surface, aircraft, LEO
_MAX_COND = 1e10  # tr N · tr N⁻¹ (within 16x of λ_max/λ_min for 4x4) above this: singular


@dataclass(frozen=True)
class DOP:
    """Dilution of precision, each ``(...)``: GDOP, PDOP, HDOP, VDOP (local ENU), TDOP.

    ``np.float64`` scalars for a single epoch (batch shape ``()``), arrays for a batch.
    """

    gdop: FloatOut
    pdop: FloatOut
    hdop: FloatOut
    vdop: FloatOut
    tdop: FloatOut


@dataclass(frozen=True)
class PositionFix:
    """Result of :func:`solve_position` for a batch of epochs ``(...)``.

    ``position (..., 3)`` ECEF m and ``clock_bias (...)`` m (NaN where ``success`` is False);
    ``residuals (..., m)`` = measured − predicted pseudorange at the fix; ``iterations (...)``
    Gauss-Newton steps taken; ``success (...)`` bool with ``reason (...)``: ``""`` on success,
    else a snake_case identifier, one of ``"too_few_satellites"`` (fewer than 4 with weight >
    0), ``"degenerate_geometry"``, ``"not_converged"``, ``"not_finite"`` (in a used satellite,
    its pseudorange or ``x0``), ``"large_residuals"``, ``"ambiguous_4_satellites"``. ``dop`` is
    inf where the geometry is rank-deficient (also with fewer than 4 usable satellites) and NaN
    where no geometry could be evaluated.

    For a single epoch (batch shape ``()``) the ``(...)`` fields are numpy scalars
    (``np.float64``, ``np.int64``, ``np.bool_``) and ``reason`` a Python ``str``; ``position``
    is ``(3,)`` and ``residuals`` ``(m,)``. Batches hold arrays.
    """

    position: np.ndarray
    clock_bias: FloatOut
    residuals: np.ndarray
    iterations: np.ndarray | np.int64
    success: np.ndarray | np.bool_
    reason: np.ndarray | str
    dop: DOP


def _inputs(
    sat_ecef: object, pseudorange: object, weights: object, x0: object
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None, tuple[int, ...]]:
    """Check shapes; broadcast to ``(n, m, 3)``, ``(n, m)``, ``(n, m)``, ``(n, 3)`` + batch."""
    S = as_array(sat_ecef, (3,), "satellite positions sat_ecef")
    rho = as_array(pseudorange, (), "pseudoranges")
    if S.ndim < 2 or rho.ndim < 1 or S.shape[-2] != rho.shape[-1]:
        raise InputError(
            "expected sat_ecef of shape (..., m, 3) and pseudorange of shape (..., m), "
            f"got {S.shape} and {rho.shape}"
        )
    m = S.shape[-2]
    if m < 4:
        raise InputError(
            f"need at least 4 satellites for position and clock bias (4 unknowns), got {m}"
        )
    W = np.ones(rho.shape) if weights is None else as_array(weights, (), "weights")
    if not np.all(np.isfinite(W) & (W >= 0)):
        raise InputError("expected finite, non-negative weights")
    top = np.max(W, axis=-1, keepdims=True)  # scale-free: 1e300 and 1e-300 weights work alike
    W = W / np.where(top > 0, top, 1.0)
    X0 = np.zeros(3) if x0 is None else as_array(x0, (3,), "x0")
    try:
        batch = np.broadcast_shapes(S.shape[:-2], rho.shape[:-1], W.shape[:-1], X0.shape[:-1])
    except ValueError:
        raise InputError(
            f"batch shapes do not broadcast: sat_ecef {S.shape}, pseudorange {rho.shape}, "
            f"weights {W.shape}, x0 {X0.shape}"
        ) from None
    n = int(np.prod(batch))
    return (
        np.broadcast_to(S, batch + (m, 3)).reshape(n, m, 3),
        np.broadcast_to(rho, batch + (m,)).reshape(n, m),
        np.broadcast_to(W, batch + (m,)).reshape(n, m),
        None if x0 is None else np.broadcast_to(X0, batch + (3,)).reshape(n, 3).copy(),
        batch,
    )


def _norm(d: np.ndarray) -> np.ndarray:
    """‖d‖ over a last axis of 3 or 4, written out: ~10x faster than ``np.sum(d * d, -1)`` on
    a short axis, and the same sum in the same order (bit for bit)."""
    s = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1] + d[..., 2] * d[..., 2]
    return np.sqrt(s + d[..., 3] * d[..., 3] if d.shape[-1] == 4 else s)


def _finite3(S: np.ndarray) -> np.ndarray:
    """``np.isfinite(S).all(-1)`` for a last axis of 3, written out (no short-axis reduction)."""
    return np.isfinite(S[..., 0]) & np.isfinite(S[..., 1]) & np.isfinite(S[..., 2])


def _lorentz(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The Lorentz product ⟨a, b⟩ = a·b (space) − a₄b₄ over the last axis (4), written out."""
    return (
        a[..., 0] * b[..., 0]
        + a[..., 1] * b[..., 1]
        + a[..., 2] * b[..., 2]
        - a[..., 3] * b[..., 3]
    )


def _design(S: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ranges ``(n, m)`` and Jacobian rows ``H (n, m, 4)`` = [−u, 1] at receiver ``x (n, 3)``."""
    d = S - x[:, None, :]
    r = _norm(d)
    H = np.empty(d.shape[:-1] + (4,))
    H[..., :3] = -d / r[..., None]
    H[..., 3] = 1.0
    return r, H


def _normal(A: np.ndarray) -> lsq4.Factor:
    """``AᵀA (n, 4, 4)`` factored (:mod:`posekit.gnss._lsq4`) with a cheap screen; singular
    ones are factored as I, so the algebra never sees inf or NaN from them.

    Screened out: det(AᵀA) / ∏ diag(AᵀA) ≤ 1e-24 (Hadamard's ratio: 1 for orthogonal columns,
    0 for dependent ones), or NaN. It only protects the solver; the geometry itself is judged
    by :func:`_inverse_normal`'s condition number.
    """
    return lsq4.factor(A)


def _inverse_normal(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(AᵀA)⁻¹ (n, 4, 4)`` and a condition-number rank test ``singular (n,)``.

    Singular means κ = tr(AᵀA) · tr((AᵀA)⁻¹) > 1e10 (or NaN): κ bounds λ_max/λ_min from above
    and exceeds it at most 16-fold for 4×4, so it fires for cond(A) beyond ~1e5 and is blind to
    the scale of the weights. Rows of singular ones are left as the inverse of I.
    """
    f = _normal(A)
    Q = lsq4.inverse(f)
    cond = np.trace(f.N, axis1=-2, axis2=-1) * np.trace(Q, axis1=-2, axis2=-1)
    return Q, f.singular | ~(cond <= _MAX_COND)


def _weighted_rms(res: np.ndarray, W: np.ndarray) -> np.ndarray:
    """√(Σ w r² / Σ w) over the satellites: metres, whatever the scale of the weights."""
    return np.sqrt(np.sum(W * res * res, axis=-1) / np.sum(W, axis=-1))


def _bancroft_roots(
    S: np.ndarray, rho: np.ndarray, W: np.ndarray, c: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Both closed-form candidates ``x (n, 2, 3)``, ``b (n, 2)`` and ``singular (n,)``.

    ``B = [s_i − c, ρ_i]`` (the equations are invariant under moving the origin to ``c``)
    and ``α_i = ½⟨a_i, a_i⟩``; weighted least squares gives ``M y = u + Λ v`` with
    ``u = B⁺α``, ``v = B⁺1``, and ``Λ = ½⟨y, y⟩`` solves ``⟨v,v⟩Λ² + 2(⟨u,v⟩ − 1)Λ + ⟨u,u⟩ = 0``
    (a negative discriminant, from noise, is clamped to 0; the stable pair of roots).
    Compiled (:mod:`posekit._fast._gnss`) as :func:`_wls_step`.
    """
    fast = kernel("gnss_bancroft_roots", 4 * rho.shape[0])
    if fast is not None:
        return fast(S, rho, W, c)
    B = np.concatenate([S - c[:, None, :], rho[..., None]], -1)  # (n, m, 4)
    alpha = 0.5 * _lorentz(B, B)
    Q, singular = _inverse_normal(B * np.sqrt(W)[..., None])
    BtW = np.swapaxes(B * W[..., None], -1, -2)
    uv = Q @ (BtW @ np.stack([alpha, np.ones_like(alpha)], -1))  # (n, 4, 2)
    u, v = uv[..., 0], uv[..., 1]
    a2 = _lorentz(v, v)
    b2 = _lorentz(u, v) - 1.0
    c2 = _lorentz(u, u)
    q = -(b2 + np.copysign(np.sqrt(np.maximum(b2 * b2 - a2 * c2, 0.0)), b2))
    lam = np.stack([q / a2, c2 / q], -1)  # (n, 2)
    w = u[:, None, :] + lam[..., None] * v[:, None, :]  # (n, 2, 4) = M y for each root
    return w[..., :3] + c[:, None, :], -w[..., 3], singular


def _bancroft(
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
    x, b, singular = _bancroft_roots(S, rho, W, np.zeros((n, 3)))
    redo = np.flatnonzero(singular & np.isfinite(rho).all(-1) & _finite3(S).all(-1))
    if redo.size:
        B = np.concatenate([S[redo], rho[redo][..., None]], -1) * np.sqrt(W[redo])[..., None]
        g = np.linalg.eigh(np.swapaxes(B, -1, -2) @ B)[1][:, :3, 0]  # null vector, space part
        norm = np.sqrt(np.sum(g * g, axis=-1, keepdims=True))
        c = np.where(norm > 1e-3, 1e7 * g / norm, np.array([1e7, 0.0, 0.0]))
        x[redo], b[redo], singular[redo] = _bancroft_roots(S[redo], rho[redo], W[redo], c)
    ranges = _norm(S[:, None] - x[:, :, None])  # (n, 2, m)
    rms = _weighted_rms(rho[:, None] - ranges - b[..., None], W[:, None])
    fits = rms <= max_residual
    off_surface = np.abs(_norm(x) - ell.a)
    both = fits.all(-1)  # with 4 satellites: two exact solutions, the prior decides
    near = off_surface <= _NEAR_EARTH
    pick = np.argmin(np.where(rms >= 0, rms, np.inf), -1)  # more than 4: the better fit
    exact = np.sum(W > 0, axis=-1) == 4
    pick = np.where(exact & both, np.argmin(off_surface, -1), pick)
    rows = np.arange(n)
    x0, b0 = x[rows, pick], b[rows, pick]
    ok = ~singular & np.isfinite(x0).all(-1) & np.isfinite(b0)
    inconsistent = exact & ~singular & ok & ~fits.any(-1)
    unverified = exact & ~singular & ~inconsistent & (~ok | (both & (near[:, 0] == near[:, 1])))
    return x0, b0, ok, unverified, exact & singular, inconsistent


def solve_position(
    sat_ecef: object,
    pseudorange: object,
    *,
    x0: object = None,
    weights: object = None,
    max_iter: int = 20,
    tol: float = 1e-4,
    max_gdop: float = 100.0,
    max_residual: float = 1e3,
    ellipsoid: Ellipsoid = WGS84,
) -> PositionFix:
    """Receiver position and clock bias from ``m ≥ 4`` satellites, batched over epochs.

    Parameters
    ----------
    sat_ecef : array_like, shape (..., m, 3)
        Satellite ECEF positions (m) at signal transmission, Earth-rotation corrected.
    pseudorange : array_like, shape (..., m)
        Measured pseudoranges (m).
    x0 : array_like, shape (..., 3), optional
        Starting position (clock bias 0), used as given (a prior: with exactly 4 satellites
        the fix is the exact solution Gauss-Newton reaches from it). By default Bancroft's
        closed form (see the module docstring for which of its two roots is taken).
    weights : array_like, shape (..., m), optional
        Least-squares weights (e.g. 1/σ²); 0 excludes a satellite in that epoch.
    max_iter, tol : int, float
        Gauss-Newton stops when the step (position and clock, m) is below ``tol``.
    max_gdop : float
        Geometry with a larger GDOP counts as degenerate (``success=False``). Default 100.
    max_residual : float
        Largest accepted weighted RMS residual √(Σ w r² / Σ w) in metres (default 1 km, far
        above code noise and far below the residuals of a wrong root); beyond it the fix is
        refused as ``"large_residuals"``. With exactly 4 usable satellites the fix is exactly
        determined (residuals 0) and this cannot fire.
    ellipsoid : Ellipsoid
        For the local ENU axes of HDOP and VDOP, and the near-Earth rule of 4 satellites.

    Returns
    -------
    PositionFix
        Position, clock bias, residuals, iterations, success and reason per epoch, and DOP;
        numpy scalars (``reason`` a ``str``) for a single epoch.

    Raises
    ------
    ValueError
        Wrong shapes, fewer than 4 satellites in the arrays, negative or non-finite weights.
    """
    _check_settings(max_iter, tol, max_gdop, max_residual)
    S, rho, W, x, batch = _inputs(sat_ecef, pseudorange, weights, x0)
    usable = W > 0
    finite = _finite3(S) & np.isfinite(rho)
    reason = np.full(rho.shape[0], NOT_CONVERGED, dtype=object)
    reason[np.sum(usable, axis=-1) < 4] = TOO_FEW
    bad_x0 = np.zeros(rho.shape[0], bool) if x is None else ~np.all(np.isfinite(x), axis=-1)
    reason[np.any(usable & ~finite, axis=-1) | bad_x0] = NON_FINITE
    # unusable satellites get weight 0 and finite dummy values, so NaN never enters the algebra
    S_eff = np.where(usable[..., None], S, np.array([2.0e7, 0.0, 0.0]))
    rho_eff = np.where(usable, rho, 0.0)
    W_eff = np.where(usable, W, 0.0)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        if x is None:
            start = _bancroft(S_eff, rho_eff, W_eff, max_residual, ellipsoid)
            x, b, ok, ambiguous, singular4, inconsistent = start
            x[~ok], b[~ok] = 0.0, 0.0  # Bancroft's system singular: start at the Earth's centre
            reason[ambiguous & (reason == NOT_CONVERGED)] = AMBIGUOUS
            reason[inconsistent & (reason == NOT_CONVERGED)] = INCONSISTENT
            reason[singular4 & (reason == NOT_CONVERGED)] = DEGENERATE
        else:
            b, singular4 = np.zeros(rho.shape[0]), np.zeros(rho.shape[0], bool)
        iterations = _gauss_newton(S_eff, rho_eff, W_eff, usable, x, b, reason, max_iter, tol)
        dop, singular = _dop(S_eff, x, usable, ellipsoid)
        for v in vars(dop).values():
            v[singular4] = np.nan  # refused before any point was reached: nothing to judge
        r = rho_eff - _norm(S_eff - x[:, None, :]) - b[:, None]
        rms = _weighted_rms(r, W_eff)
    # near-singular geometry either "converges" to an ill-determined point or crawls along the
    # null direction of H: both are reported as degenerate (rank test, or GDOP too large)
    iterated = (reason == CONVERGED) | (reason == NOT_CONVERGED)
    reason[(reason == CONVERGED) & ~(rms <= max_residual)] = LARGE_RESIDUALS
    reason[iterated & (singular | ~(dop.gdop <= max_gdop))] = DEGENERATE
    return _result(S, rho, x, b, iterations, reason, dop, batch)


def _check_settings(max_iter: Any, tol: Any, max_gdop: Any, max_residual: Any) -> None:
    """The solver's settings, refused with a clear message (as ``ik_numeric`` does)."""
    if isinstance(max_iter, bool) or not isinstance(max_iter, int | np.integer) or max_iter < 1:
        raise InputError(f"expected max_iter as an integer >= 1, got {max_iter!r}")
    for name, value in (("tol", tol), ("max_gdop", max_gdop), ("max_residual", max_residual)):
        if not isinstance(value, int | float | np.floating | np.integer) or not value > 0:
            raise InputError(f"expected {name} > 0, got {value!r}")


def _gauss_newton(
    S: np.ndarray,
    rho: np.ndarray,
    W: np.ndarray,
    usable: np.ndarray,
    x: np.ndarray,
    b: np.ndarray,
    reason: np.ndarray,
    max_iter: int,
    tol: float,
) -> np.ndarray:
    """Iterate the epochs still marked ``"not_converged"``; updates ``x``, ``b`` and ``reason``.

    Each step solves ``min ‖√W (H δ − (ρ − ρ̂))‖`` by the normal equations (GPS geometry is
    well conditioned, cond(H) ~ 10..100; degenerate ones are caught) over the active epochs.
    Rows of unusable satellites are zeroed (a zero range there would give NaN in H).
    Returns the number of steps ``(n,)``.
    """
    sw = np.sqrt(W)
    iterations = np.zeros(rho.shape[0], dtype=np.int64)
    active = reason == NOT_CONVERGED
    for _ in range(max_iter):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        at = _rows(idx, rho.shape[0])
        dx, singular = _wls_step(S[at], rho[at], sw[at], usable[at], x[at], b[at])
        dx[singular] = 0.0
        x[idx] += dx[:, :3]
        b[idx] += dx[:, 3]
        iterations[idx[~singular]] += 1
        done = (_norm(dx) <= tol) & ~singular
        reason[idx[singular]] = DEGENERATE
        reason[idx[done]] = CONVERGED
        active[idx[singular | done]] = False
    return iterations


def _rows(idx: np.ndarray, n: int) -> np.ndarray | slice:
    """``idx`` as an index, or ``slice(None)`` when it is every row (a view, not a copy)."""
    return slice(None) if idx.size == n else idx


def _wls_step(
    S: np.ndarray, rho: np.ndarray, sw: np.ndarray, use: np.ndarray, x: np.ndarray, b: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """One weighted Gauss-Newton step ``(n, 4)`` and the singular screen ``(n,)``.

    Rows ``A = √w [−u, 1]`` (``u`` the unit line of sight from ``x (n, 3)`` to ``S (n, m, 3)``)
    and ``y = √w (ρ − ‖S − x‖ − b)``, both 0 where not ``use`` (``sw = √w`` must be 0 there);
    the step solves ``AᵀA δ = Aᵀy`` (:mod:`posekit.gnss._lsq4`). Written per component: no
    ``(n, m, 3)`` temporaries and no masked copies of the satellites. Compiled
    (:mod:`posekit._fast._gnss`) for 512 epochs and more, or whenever numba is loaded.
    """
    fast = kernel("gnss_wls_step", 4 * rho.shape[0])
    if fast is not None:
        return fast(S, rho, sw, use, x, b)
    d = [S[..., k] - x[:, k, None] for k in range(3)]
    r = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    A = np.empty(rho.shape + (4,))
    for k in range(3):
        A[..., k] = np.where(use, -d[k] / r * sw, 0.0)
    A[..., 3] = sw
    y = np.where(use, (rho - r - b[:, None]) * sw, 0.0)
    f = _normal(A)  # rank-deficient (or NaN) geometry: f.singular
    return lsq4.solve(f, (np.swapaxes(A, -1, -2) @ y[..., None])[..., 0]), f.singular


def _dop(
    S: np.ndarray, x: np.ndarray, usable: np.ndarray, ellipsoid: Ellipsoid
) -> tuple[DOP, np.ndarray]:
    """Unweighted DOP at ``x`` over the usable satellites (ENU axes at the geodetic fix), and
    the rank test ``singular (n,)``; DOP is inf where singular. Compiled as :func:`_wls_step`
    (the ENU axes from the numpy path)."""
    fast = kernel("gnss_dop", 4 * x.shape[0])
    if fast is not None:
        R = rotation_ecef_enu(geodetic_from_ecef(x, ellipsoid=ellipsoid))
        dops, sing = fast(S, x, usable, R)
        return DOP(*dops), sing
    _, H = _design(S, x)
    Q, singular = _inverse_normal(np.where(usable[..., None], H, 0.0))  # (HᵀH)⁻¹
    Q[singular] = np.inf
    R_ECEF_ENU = rotation_ecef_enu(geodetic_from_ecef(x, ellipsoid=ellipsoid))
    Q_enu = R_ECEF_ENU.swapaxes(-1, -2) @ Q[:, :3, :3] @ R_ECEF_ENU
    diag = np.diagonal(Q, axis1=-2, axis2=-1)
    dops = (
        np.sum(diag, axis=-1),
        np.sum(diag[:, :3], axis=-1),
        Q_enu[:, 0, 0] + Q_enu[:, 1, 1],
        Q_enu[:, 2, 2],
        diag[:, 3],
    )
    return DOP(*(np.sqrt(np.where(singular, np.inf, d)) for d in dops)), singular


def _result(
    S: np.ndarray,
    rho: np.ndarray,
    x: np.ndarray,
    b: np.ndarray,
    iterations: np.ndarray,
    reason: np.ndarray,
    dop: DOP,
    batch: tuple[int, ...],
) -> PositionFix:
    """Blank failed epochs (no silently wrong fix) and reshape everything to the batch."""
    success = reason == CONVERGED
    shown = success | (
        reason == LARGE_RESIDUALS
    )  # residuals at the converged point find the outlier
    with np.errstate(invalid="ignore"):
        residuals = rho - _norm(S - x[:, None, :]) - b[:, None]
    residuals = np.where(shown[:, None], residuals, np.nan)
    x = np.where(success[:, None], x, np.nan)
    b = np.where(success, b, np.nan)
    meaningful = success | (reason == DEGENERATE) | (reason == TOO_FEW)  # inf or large there
    shaped = DOP(
        *(_unbatch(np.where(meaningful, v, np.nan).reshape(batch)) for v in vars(dop).values())
    )
    return PositionFix(
        position=x.reshape(batch + (3,)),
        clock_bias=_unbatch(b.reshape(batch)),
        residuals=residuals.reshape(batch + rho.shape[-1:]),
        iterations=_unbatch(iterations.reshape(batch)),
        success=_unbatch(success.reshape(batch)),
        reason=_unbatch(reason.astype(str).reshape(batch)),
        dop=shaped,
    )


def _unbatch(x: np.ndarray) -> Any:
    """A 0-d array (a single epoch) as its numpy scalar, a ``str`` for a reason."""
    if x.ndim:
        return x
    return str(x) if x.dtype.kind == "U" else x[()]
