"""The geodesic (Karcher) mean of SO3 / SE3 batches, by Gauss–Newton on ⊖, written once.

``M = argmin Σ wᵢ |Xᵢ ⊖ M|²`` (``Xᵢ ⊖ M = log(M⁻¹ Xᵢ)``): start at the chordal mean (rotation
block projected from ``Σ wᵢ Rᵢ``, translation ``Σ wᵢ pᵢ``), then ``M ← M exp(Σ wᵢ (Xᵢ ⊖ M))``
until the step is below ``tol`` or after ``max_iterations`` (Pennec 2006; Hartley, Trumpf,
Dai, Li 2013, "Rotation averaging", §6). Unique where the elements lie within a ball of
radius π/2 (rotation angle); beyond that the iteration still stops, ``converged`` says how.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Generic, TypeVar

import numpy as np

from posekit.errors import InputError
from posekit.groups._base import MatrixGroup
from posekit.ops import align, so3

__all__ = ["GeodesicMean", "geodesic_mean"]

G = TypeVar("G", bound=MatrixGroup)


@dataclass(frozen=True)
class GeodesicMean(Generic[G]):
    """The result of ``geodesic_mean``: the ``mean``, the Gauss–Newton ``iterations`` run,
    whether every mean ``converged`` (last step ≤ tol) and that last ``step``: the largest
    ``|δ| = |Σ wᵢ (Xᵢ ⊖ M)|`` over the means (rad; for SE3 the larger of ``|δω|`` in rad and
    ``|δv| / (1 + |p_M|)``). A NaN mean (a NaN among its inputs) does not hold back
    ``converged`` and is left out of ``step`` (NaN where every mean is NaN)."""

    mean: G
    iterations: int
    converged: bool
    step: float


def _gather(m: np.ndarray, w: np.ndarray | None, axes: tuple[int, ...]) -> Any:
    """``m (..., n, n)`` with the averaged batch axes moved last and flattened: ``(rest, N, n, n)``;
    weights likewise ``(rest, N)``, normalised to sum 1 per mean."""
    nb = m.ndim - 2
    keep = [i for i in range(nb) if i not in axes]
    order = keep + list(axes)
    rest = tuple(m.shape[i] for i in keep)
    X = m.transpose(order + [nb, nb + 1]).reshape(rest + (-1,) + m.shape[-2:])
    if w is None:
        W = np.full(X.shape[:-2], 1.0 / X.shape[-3])
    else:
        W = np.broadcast_to(w, m.shape[:-2]).transpose(order).reshape(X.shape[:-2])
        W = W / W.sum(axis=-1, keepdims=True)
    return X, W


def _start(X: np.ndarray, W: np.ndarray, k: int) -> np.ndarray:
    """The chordal start ``(rest, n, n)``: projected weighted sum of the rotation blocks (and
    the weighted mean translation)."""
    M = np.einsum("...i,...ijk->...jk", W, X)
    M[..., :k, :k] = so3.project(M[..., :k, :k])
    return M


def _norm(a: np.ndarray) -> np.ndarray:
    """``|a|`` over the last axis without overflow (``np.linalg.norm`` squares: inf past 1e154)."""
    m = np.abs(a).max(axis=-1)
    safe = np.where((m > 0) & np.isfinite(m), m, 1.0)
    n = safe * np.sqrt(np.einsum("...i,...i->...", a / safe[..., None], a / safe[..., None]))
    return np.where(np.isfinite(m) & (m > 0), n, m)  # 0 stays 0, inf inf, NaN NaN


def _step(delta: np.ndarray, M: np.ndarray, k: int) -> np.ndarray:
    """The size of a Gauss–Newton step ``δ`` from ``M``: ``|δ|`` (rad) for rotations; for rigid
    means the larger of ``|δω|`` (rad) and ``|δv| / (1 + |p_M|)`` -- the translation relative
    (``p_M`` is only as sharp as ``eps |p_M|``), the rotation never (it converges as the
    rotations' own mean does, wherever the origin lies)."""
    if M.shape[-1] == k:
        return _norm(delta)
    rot, lin = _norm(delta[..., :-k]), _norm(delta[..., -k:])
    return np.maximum(rot, lin / (1.0 + _norm(M[..., :k, k])))  # NaN stays NaN


def geodesic_mean(
    X: G, weights: Any, axis: Any, max_iterations: int, tol: float
) -> GeodesicMean[G]:
    """Karcher mean of the batch ``X`` over ``axis`` (see the module docstring)."""
    if isinstance(max_iterations, bool | np.bool_) or not (
        isinstance(max_iterations, int | np.integer) and max_iterations >= 0
    ):
        raise InputError(f"expected max_iterations as an int ≥ 0, got {max_iterations!r}")
    if isinstance(tol, bool | np.bool_) or not (
        isinstance(tol, float | int | np.floating | np.integer) and tol >= 0
    ):
        raise InputError(f"expected tol as a number ≥ 0, got {tol!r}")
    max_iterations, tol = int(max_iterations), float(tol)
    cls = type(X)
    axes = align.mean_axes(X.shape, axis)
    w = None if weights is None else align.mean_weights(weights, X.shape, axes)
    Xs, W = _gather(X._m, w, axes)
    with np.errstate(invalid="ignore"):
        M = _start(Xs, W, cls._rot_n)
        step, it = np.full(M.shape[:-2], np.inf), 0
        while it < max_iterations and np.any(step > tol):
            D = cls._log(cls._compose(cls._inverse(M)[..., None, :, :], Xs))
            delta = np.einsum("...i,...ik->...k", W, D)
            M = cls._compose(M, cls._exp(delta))
            step = _step(delta, M, cls._rot_n)
            it += 1
    M = cls._renormalize(M.copy())
    converged = not bool(np.any(step > tol))  # NaN elements: NaN means, counted as converged
    finite = step[np.isfinite(step)]
    last = float(finite.max()) if finite.size else (np.inf if it == 0 else float("nan"))
    return GeodesicMean(cls._unchecked(M, X._frames), it, converged, last)
