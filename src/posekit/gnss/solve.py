"""GNSS point positioning: receiver ECEF position and clock bias from satellites and pseudoranges.

The lecture: "aus den bekannten ECEF-Positionen von wenigstens 4 Satelliten und
Entfernungsmessungen zu den Satelliten wird die unbekannte ECEF-Position eines GPS-Empfängers
berechnet". Model: ``ρ_i = ‖s_i − x‖ + b`` with receiver position ``x`` (ECEF, m) and clock bias
``b = c·δt`` (m); four unknowns, so at least four satellites. Solved by Gauss-Newton (iterated
weighted least squares, e.g. Misra & Enge, *Global Positioning System*, §6.1; Kaplan & Hegarty,
*Understanding GPS*, §2.4), batched over epochs: the loop runs over Newton steps (bounded by
``max_iter``), never over epochs. Each step solves the weighted normal equations with a
rank test, so degenerate geometry is reported instead of raising; a step they cannot solve
well (weights spanning more than ~1e8) is redone by QR, and only the unweighted geometry
decides "degenerate" (weights of any spread, :mod:`posekit.gnss._qr4`).

Start: Bancroft's closed form (:mod:`posekit.gnss.bancroft`, where the rule that picks one of
its two roots is written down): with more than 4 usable satellites the root that fits the
redundant equations; with exactly 4 both may be exact, and when the near-Earth rule cannot
decide the epoch is refused as ``"ambiguous_4_satellites"`` (pass ``x0``, a prior, to resolve
it: Gauss-Newton then converges to the exact solution nearest ``x0``). When Bancroft's linear
system is singular even after moving the origin, the epoch is refused as
``"degenerate_geometry"`` (as Gauss-Newton from any ``x0`` refuses it), not as ambiguous. The
steps and the normal equations: :mod:`posekit.gnss.wls`.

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
from posekit._record import ArrayRecord
from posekit.errors import InputError
from posekit.geodesy.ecef import _check_ellipsoid, geodetic_from_ecef
from posekit.geodesy.ellipsoid import WGS84, Ellipsoid
from posekit.geodesy.local import rotation_ecef_enu
from posekit.gnss.bancroft import bancroft
from posekit.gnss.wls import (
    design,
    finite3,
    inverse_normal,
    norm,
    row_index,
    weighted_rms,
    wls_step,
)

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


@dataclass(frozen=True, eq=False)
class DOP(ArrayRecord):
    """Dilution of precision, each ``(...)``: GDOP, PDOP, HDOP, VDOP (local ENU), TDOP.

    ``np.float64`` scalars for a single epoch (batch shape ``()``), arrays for a batch.
    """

    gdop: FloatOut
    pdop: FloatOut
    hdop: FloatOut
    vdop: FloatOut
    tdop: FloatOut


@dataclass(frozen=True, eq=False)
class PositionFix(ArrayRecord):
    """Result of :func:`solve_position` for a batch of epochs ``(...)``.

    ``position (..., 3)`` ECEF m and ``clock_bias (...)`` m (NaN where ``success`` is False);
    ``residuals (..., m)`` = measured − predicted pseudorange at the fix; ``iterations (...)``
    Gauss-Newton steps taken; ``success (...)`` bool with ``reason (...)``: ``""`` on success,
    else a snake_case identifier, one of ``"too_few_satellites"`` (fewer than 4 with weight >
    0), ``"degenerate_geometry"``, ``"not_converged"``, ``"not_finite"`` (in a used satellite,
    its pseudorange or ``x0``), ``"large_residuals"``, ``"ambiguous_4_satellites"``,
    ``"inconsistent_pseudoranges"`` (4 satellites that no position fits). ``dop`` is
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
    if W.ndim and W.shape[-1] not in (1, m):
        raise InputError(
            f"expected weights of shape (..., m) for m = {m} pseudoranges, got {W.shape}"
        )
    if not np.all(np.isfinite(W) & (W >= 0)):
        raise InputError("expected finite, non-negative weights")
    top = np.max(W, axis=-1, keepdims=True)  # scale-free: 1e300 and 1e-300 weights work alike
    scaled = W / np.where(top > 0, top, 1.0)
    if np.count_nonzero(scaled) != np.count_nonzero(W):  # a ratio under 1e-308 underflowed:
        scaled = np.where(W > 0, np.maximum(scaled, np.finfo(float).tiny), 0.0)  # still used
    W = scaled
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
        closed form (:mod:`posekit.gnss.bancroft` says which of its two roots is taken).
    weights : array_like, shape (..., m), optional
        Least-squares weights (e.g. 1/σ²); 0 excludes a satellite in that epoch. Scale-free
        and of any spread: a tiny relative weight (1e-17, 1e-300) means "almost ignore",
        never degenerate geometry (such steps are solved by QR). With exactly 4 usable
        satellites the fix is exact and the weights do not change it.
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
    TypeError
        An ``ellipsoid`` that is not an :class:`~posekit.geodesy.Ellipsoid`.
    """
    _check_settings(max_iter, tol, max_gdop, max_residual)
    _check_ellipsoid(ellipsoid)
    S, rho, W, x, batch = _inputs(sat_ecef, pseudorange, weights, x0)
    usable = W > 0
    # exactly 4 usable satellites: a square system, whose solution the weights do not change;
    # unit weights there, so that only the geometry can make it singular (a relative weight of
    # 1e-10 made Bancroft's weighted system, 1e-16 the Gauss-Newton step, look singular)
    W = np.where((np.sum(usable, axis=-1) == 4)[:, None], usable.astype(float), W)
    finite = finite3(S) & np.isfinite(rho)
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
            start = bancroft(S_eff, rho_eff, W_eff, max_residual, ellipsoid)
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
        r = rho_eff - norm(S_eff - x[:, None, :]) - b[:, None]
        rms = weighted_rms(r, W_eff)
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
        real = isinstance(value, int | float | np.floating | np.integer)
        if isinstance(value, bool) or not real or not value > 0:  # True is no GDOP of 1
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
    well conditioned, cond(H) ~ 10..100; degenerate ones are caught; stiff weights are redone
    by QR, :func:`posekit.gnss.wls.wls_step`) over the active epochs.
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
        at = row_index(idx, rho.shape[0])
        dx, singular = wls_step(S[at], rho[at], sw[at], usable[at], x[at], b[at])
        dx[singular] = 0.0
        x[idx] += dx[:, :3]
        b[idx] += dx[:, 3]
        iterations[idx[~singular]] += 1
        done = (norm(dx) <= tol) & ~singular
        reason[idx[singular]] = DEGENERATE
        reason[idx[done]] = CONVERGED
        active[idx[singular | done]] = False
    return iterations


def _dop(
    S: np.ndarray, x: np.ndarray, usable: np.ndarray, ellipsoid: Ellipsoid
) -> tuple[DOP, np.ndarray]:
    """Unweighted DOP at ``x`` over the usable satellites (ENU axes at the geodetic fix), and
    the rank test ``singular (n,)``; DOP is inf where singular. Compiled as
    :func:`posekit.gnss.wls.wls_step` is (the ENU axes from the numpy path)."""
    fast = kernel("gnss_dop", 4 * x.shape[0])
    if fast is not None:
        R = rotation_ecef_enu(geodetic_from_ecef(x, ellipsoid=ellipsoid))
        dops, sing = fast(S, x, usable, R)
        return DOP(*dops), sing
    _, H = design(S, x)
    Q, singular = inverse_normal(np.where(usable[..., None], H, 0.0))  # (HᵀH)⁻¹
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
    with np.errstate(invalid="ignore", over="ignore"):  # a 1e200 m satellite: inf, blanked
        residuals = rho - norm(S - x[:, None, :]) - b[:, None]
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
