"""GNSS point positioning: receiver ECEF position and clock bias from satellites and pseudoranges.

The lecture: "aus den bekannten ECEF-Positionen von wenigstens 4 Satelliten und
Entfernungsmessungen zu den Satelliten wird die unbekannte ECEF-Position eines GPS-Empfängers
berechnet". Model: ``ρ_i = ‖s_i − x‖ + b`` with receiver position ``x`` (ECEF, m) and clock bias
``b = c·δt`` (m); four unknowns, so at least four satellites. Solved by Gauss-Newton (iterated
weighted least squares, e.g. Misra & Enge, *Global Positioning System*, §6.1; Kaplan & Hegarty,
*Understanding GPS*, §2.4), batched over epochs: the loop runs over Newton steps (bounded by
``max_iterations``), never over epochs. Each step solves the weighted normal equations with a
rank test, so degenerate geometry is reported instead of raising.

DOP (unweighted, geometry only): ``Q = (HᵀH)⁻¹`` with rows ``H_i = [−u_iᵀ, 1]`` (``u_i`` the unit
line of sight); GDOP = √tr Q, PDOP = √(Q_xx+Q_yy+Q_zz), TDOP = √Q_bb, and HDOP = √(Q_ee+Q_nn),
VDOP = √Q_uu after rotating the position block into the local ENU frame at the fix.

Satellite positions must be in the same ECEF frame at the signal time (Earth rotation during
flight, ~20 m, is the caller's correction, as are ionosphere, troposphere and satellite clocks).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from posekit._array import as_array
from posekit.geodesy.ecef import geodetic_from_ecef
from posekit.geodesy.ellipsoid import WGS84, Ellipsoid
from posekit.geodesy.local import rotation_ecef_enu

__all__ = ["DOP", "PositionFix", "solve_position"]

CONVERGED = "converged"
TOO_FEW = "fewer than 4 usable satellites (weight > 0)"
DEGENERATE = "degenerate geometry"
NOT_CONVERGED = "did not converge"
NON_FINITE = "non-finite input"


@dataclass(frozen=True)
class DOP:
    """Dilution of precision, each ``(...)``: GDOP, PDOP, HDOP, VDOP (local ENU), TDOP."""

    gdop: np.ndarray
    pdop: np.ndarray
    hdop: np.ndarray
    vdop: np.ndarray
    tdop: np.ndarray


@dataclass(frozen=True)
class PositionFix:
    """Result of :func:`solve_position` for a batch of epochs ``(...)``.

    ``position (..., 3)`` ECEF m and ``clock_bias (...)`` m (NaN where ``success`` is False);
    ``residuals (..., m)`` = measured − predicted pseudorange at the fix; ``iterations (...)``
    Gauss-Newton steps taken; ``success (...)`` bool with ``reason (...)`` one of
    ``"converged"``, ``"fewer than 4 usable satellites (weight > 0)"``,
    ``"degenerate geometry"``, ``"did not converge"``, ``"non-finite input"``.
    """

    position: np.ndarray
    clock_bias: np.ndarray
    residuals: np.ndarray
    iterations: np.ndarray
    success: np.ndarray
    reason: np.ndarray
    dop: DOP


def _inputs(
    sat_ecef: object, pseudorange: object, weights: object, x0: object
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, tuple[int, ...]]:
    """Check shapes; broadcast to ``(n, m, 3)``, ``(n, m)``, ``(n, m)``, ``(n, 3)`` + batch."""
    S = as_array(sat_ecef, (3,), "satellite positions sat_ecef")
    rho = as_array(pseudorange, (), "pseudoranges")
    if S.ndim < 2 or rho.ndim < 1 or S.shape[-2] != rho.shape[-1]:
        raise ValueError(
            "expected sat_ecef of shape (..., m, 3) and pseudorange of shape (..., m), "
            f"got {S.shape} and {rho.shape}"
        )
    m = S.shape[-2]
    if m < 4:
        raise ValueError(
            f"need at least 4 satellites for position and clock bias (4 unknowns), got {m}"
        )
    W = np.ones(rho.shape) if weights is None else as_array(weights, (), "weights")
    if not np.all(np.isfinite(W) & (W >= 0)):
        raise ValueError("expected finite, non-negative weights")
    X0 = np.zeros(3) if x0 is None else as_array(x0, (3,), "x0")
    try:
        batch = np.broadcast_shapes(S.shape[:-2], rho.shape[:-1], W.shape[:-1], X0.shape[:-1])
    except ValueError:
        raise ValueError(
            f"batch shapes do not broadcast: sat_ecef {S.shape}, pseudorange {rho.shape}, "
            f"weights {W.shape}, x0 {X0.shape}"
        ) from None
    n = int(np.prod(batch))
    return (
        np.broadcast_to(S, batch + (m, 3)).reshape(n, m, 3),
        np.broadcast_to(rho, batch + (m,)).reshape(n, m),
        np.broadcast_to(W, batch + (m,)).reshape(n, m),
        np.broadcast_to(X0, batch + (3,)).reshape(n, 3).copy(),  # the iterate, written to
        batch,
    )


def _design(S: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ranges ``(n, m)`` and Jacobian rows ``H (n, m, 4)`` = [−u, 1] at receiver ``x (n, 3)``."""
    d = S - x[:, None, :]
    r = np.sqrt(np.sum(d * d, axis=-1))
    H = np.empty(d.shape[:-1] + (4,))
    H[..., :3] = -d / r[..., None]
    H[..., 3] = 1.0
    return r, H


def _normal(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``AᵀA (n, 4, 4)`` and a rank test; singular ones are replaced by I so LAPACK never raises.

    Singular means det(AᵀA) / ∏ diag(AᵀA) ≤ 1e-24, i.e. σ_min/σ_max of A below ~1e-12
    (Hadamard's ratio: 1 for orthogonal columns, 0 for dependent ones).
    """
    N = np.swapaxes(A, -1, -2) @ A
    diag = np.diagonal(N, axis1=-2, axis2=-1)
    singular = ~(np.linalg.det(N) > 1e-24 * np.prod(diag, axis=-1))
    N[singular] = np.eye(4)
    return N, singular


def solve_position(
    sat_ecef: object,
    pseudorange: object,
    *,
    x0: object = None,
    weights: object = None,
    max_iterations: int = 20,
    tol: float = 1e-4,
    max_gdop: float = 1e6,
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
        Starting position; the Earth's centre by default (fine for receivers on or near Earth).
    weights : array_like, shape (..., m), optional
        Least-squares weights (e.g. 1/σ²); 0 excludes a satellite in that epoch.
    max_iterations, tol : int, float
        Gauss-Newton stops when the step (position and clock, m) is below ``tol``.
    max_gdop : float
        Geometry with a larger GDOP counts as degenerate (``success=False``).

    Returns
    -------
    PositionFix
        Position, clock bias, residuals, iterations, success and reason per epoch, and DOP.

    Raises
    ------
    ValueError
        Wrong shapes, fewer than 4 satellites in the arrays, negative or non-finite weights.
    """
    S, rho, W, x, batch = _inputs(sat_ecef, pseudorange, weights, x0)
    usable = W > 0
    finite = np.all(np.isfinite(S), axis=-1) & np.isfinite(rho)
    reason = np.full(rho.shape[0], NOT_CONVERGED, dtype=object)
    reason[np.sum(usable, axis=-1) < 4] = TOO_FEW
    reason[np.any(usable & ~finite, axis=-1) | ~np.all(np.isfinite(x), axis=-1)] = NON_FINITE
    # unusable satellites get a harmless dummy row (weight 0), so NaN never enters the algebra
    S_eff = np.where(usable[..., None], S, x[:, None, :] + np.array([2.0e7, 0.0, 0.0]))
    rho_eff = np.where(usable, rho, 0.0)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        b, iterations = _gauss_newton(S_eff, rho_eff, np.sqrt(W), x, reason, max_iterations, tol)
        dop = _dop(S_eff, x, usable, ellipsoid)
    # near-singular geometry either "converges" to an ill-determined point or crawls along the
    # null direction of H: both are reported as degenerate when the GDOP there is too large
    iterated = (reason == CONVERGED) | (reason == NOT_CONVERGED)
    reason[iterated & ~(dop.gdop <= max_gdop)] = DEGENERATE
    return _result(S, rho, x, b, iterations, reason, dop, batch)


def _gauss_newton(
    S: np.ndarray,
    rho: np.ndarray,
    sw: np.ndarray,
    x: np.ndarray,
    reason: np.ndarray,
    max_iterations: int,
    tol: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Iterate the epochs still marked "did not converge"; updates ``x`` and ``reason``.

    Each step solves ``min ‖√W (H δ − (ρ − ρ̂))‖`` by the normal equations (GPS geometry is
    well conditioned, cond(H) ~ 10..100; degenerate ones are caught) over the active epochs.
    Returns the clock bias ``(n,)`` and the number of steps ``(n,)``.
    """
    b = np.zeros(rho.shape[0])
    iterations = np.zeros(rho.shape[0], dtype=np.int64)
    active = reason == NOT_CONVERGED
    for _ in range(max_iterations):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        r, H = _design(S[idx], x[idx])
        A = H * sw[idx][..., None]
        y = (rho[idx] - r - b[idx][:, None]) * sw[idx]
        N, singular = _normal(A)  # rank-deficient (or NaN) geometry
        dx = np.linalg.solve(N, (np.swapaxes(A, -1, -2) @ y[..., None]))[..., 0]
        dx[singular] = 0.0
        x[idx] += dx[:, :3]
        b[idx] += dx[:, 3]
        iterations[idx[~singular]] += 1
        done = (np.sqrt(np.sum(dx * dx, axis=-1)) <= tol) & ~singular
        reason[idx[singular]] = DEGENERATE
        reason[idx[done]] = CONVERGED
        active[idx[singular | done]] = False
    return b, iterations


def _dop(S: np.ndarray, x: np.ndarray, usable: np.ndarray, ellipsoid: Ellipsoid) -> DOP:
    """Unweighted DOP at ``x`` over the usable satellites; ENU axes at the geodetic fix."""
    _, H = _design(S, x)
    N, singular = _normal(H * usable[..., None])
    Q = np.linalg.inv(N)  # (HᵀH)⁻¹
    Q[singular] = np.inf
    R_ECEF_ENU = rotation_ecef_enu(geodetic_from_ecef(x, ellipsoid=ellipsoid))
    Q_enu = R_ECEF_ENU.swapaxes(-1, -2) @ Q[:, :3, :3] @ R_ECEF_ENU
    diag = np.diagonal(Q, axis1=-2, axis2=-1)
    return DOP(
        gdop=np.sqrt(np.sum(diag, axis=-1)),
        pdop=np.sqrt(np.sum(diag[:, :3], axis=-1)),
        hdop=np.sqrt(Q_enu[:, 0, 0] + Q_enu[:, 1, 1]),
        vdop=np.sqrt(Q_enu[:, 2, 2]),
        tdop=np.sqrt(diag[:, 3]),
    )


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
    x = np.where(success[:, None], x, np.nan)
    b = np.where(success, b, np.nan)
    with np.errstate(invalid="ignore"):
        residuals = rho - np.sqrt(np.sum((S - x[:, None, :]) ** 2, axis=-1)) - b[:, None]
    meaningful = success | (reason == DEGENERATE) | (reason == TOO_FEW)  # inf or large there
    shaped = DOP(*(np.where(meaningful, v, np.nan).reshape(batch) for v in vars(dop).values()))
    return PositionFix(
        position=x.reshape(batch + (3,)),
        clock_bias=b.reshape(batch),
        residuals=residuals.reshape(batch + rho.shape[-1:]),
        iterations=iterations.reshape(batch),
        success=success.reshape(batch),
        reason=reason.astype(str).reshape(batch),
        dop=shaped,
    )
