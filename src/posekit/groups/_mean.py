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
    ``|Σ wᵢ (Xᵢ ⊖ M)|`` over the means (rad; for SE3 divided by ``1 + |p_M|``)."""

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


def _scale(M: np.ndarray, k: int) -> np.ndarray:
    """``1 + |p|`` for rigid means (the step of a far-away pose is relative), 1 for rotations."""
    if M.shape[-1] == k:
        return np.ones(M.shape[:-2])
    return 1.0 + np.linalg.norm(M[..., :k, k], axis=-1)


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
            step = np.linalg.norm(delta, axis=-1) / _scale(M, cls._rot_n)
            it += 1
    M = cls._renormalize(M.copy())
    converged = not bool(np.any(step > tol))  # NaN elements: NaN means, counted as converged
    finite = step[np.isfinite(step)]
    last = float(finite.max()) if finite.size else (np.inf if it == 0 else float("nan"))
    return GeodesicMean(cls._unchecked(M, X._frames), it, converged, last)
