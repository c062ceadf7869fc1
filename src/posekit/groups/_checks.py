"""The batch path of every validating constructor (``from_matrix`` of all four groups): one
elementwise pass (:func:`posekit.ops.checks.matrix_errors`), then NaN elements, refusals and the
projection of rounding drift, so every stored rotation block is orthonormal to ~2e-15."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from posekit._array import EPS, as_array, check_atol, first_index
from posekit.errors import InputError, index_text
from posekit.ops import checks, so2, so3

__all__ = ["PROJECT_ABOVE", "check_bottom_row", "validated_copy"]

#: Matrices farther than this from orthonormal (max |RᵀR − I|) are projected on input, so every
#: stored matrix is orthonormal to ~2e-15.
PROJECT_ABOVE = 8 * EPS

#: ``refuse(err, det, atol, index)`` builds the group's own "not a rotation" error
#: (``index``: the batch index of the first refused element, None for a single matrix).
Refuse = Callable[[float, float, float, "tuple[int, ...] | None"], InputError]


def _project3(R: np.ndarray) -> np.ndarray:
    """Rounding drift: one Newton step; anything larger: the SVD polar factor."""
    err = so3.orthonormality_error(R)
    step = err <= so3.POLAR_STEP_BELOW
    out = np.empty_like(R)
    out[step] = so3.polar_step(R[step])
    out[~step] = so3.project(R[~step])
    return out


def validated_copy(
    matrix: Any, n: int, k: int, atol: float, name: str, refuse: Refuse
) -> np.ndarray:
    """A float64 copy of ``matrix (..., n, n)`` with a ``k × k`` rotation block, checked.

    Elements with a NaN or inf entry become all-NaN; a rotation block farther than ``atol``
    from orthonormal (or with ``det ≤ 0``) raises ``refuse(...)``; a bottom row farther than
    ``atol`` from ``(0, …, 0, 1)`` raises :class:`InputError` (a nearer one is stored as
    exactly ``(0, …, 0, 1)``); blocks within ``atol`` but beyond :data:`PROJECT_ABOVE` are
    projected onto the nearest rotation.
    """
    atol = check_atol(atol)
    M = np.array(as_array(matrix, (n, n), name), dtype=np.float64, copy=True)
    single = M.ndim == 2
    if single:
        M = M[None]
    e = checks.matrix_errors(M, k)
    err, det, hom = e[..., 0], e[..., 1], e[..., 2]
    nan_el = ~(np.isfinite(err) & np.isfinite(hom))
    if nan_el.any():  # non-finite entries (NaN elements) or an overflow (refused below)
        nan_el[nan_el] = ~np.isfinite(M[nan_el]).all(axis=(-2, -1))
    with np.errstate(invalid="ignore"):
        bad_hom = ~(hom <= atol) & ~nan_el  # NaN from finite entries (an overflow): refused
        bad_rot = ~((err <= atol) & (det > 0)) & ~nan_el
    if n > k and bad_hom.any():
        i = first_index(bad_hom)
        row = np.array2string(M[i][-1], precision=6, separator=", ")
        want = "(" + ", ".join(["0"] * k + ["1"]) + ")"
        raise InputError(
            f"expected homogeneous transforms with bottom row {want}, got {row}"
            + index_text(None if single else i)
        )
    if bad_rot.any():
        i = first_index(bad_rot)
        raise refuse(float(err[i]), float(det[i]), atol, None if single else i)
    if n > k:  # accepted within atol: stored exactly, as the one-matrix path of SE3 stores it
        M[..., k, :k] = 0.0
        M[..., k, k] = 1.0
    M[nan_el] = np.nan
    with np.errstate(invalid="ignore"):
        drifted = err > PROJECT_ABOVE
    if drifted.any():
        R = M[drifted][:, :k, :k]
        M[drifted, :k, :k] = _project3(R) if k == 3 else so2.renormalize(R)
    return M[0] if single else M


def check_bottom_row(X: np.ndarray, atol: float) -> np.ndarray:
    """Refuse homogeneous matrices ``(..., n, n)`` whose bottom row is not ``(0, …, 0, 1)``.

    Returns the ``(...)`` mask of elements that are entirely finite; the others are to become NaN.
    """
    atol = check_atol(atol)
    n = X.shape[-1]
    if X.ndim == 2:  # one matrix in Python floats
        rows = X.tolist()
        total = sum(rows[0]) + sum(rows[1]) + sum(rows[2]) + (sum(rows[3]) if n == 4 else 0.0)
        if total - total != 0.0 and not all(math.isfinite(c) for row in rows for c in row):
            return np.asarray(False)  # (a finite sum: every entry finite, 0.3 µs less)
        last = rows[-1]
        if all(abs(c - (1.0 if k == n - 1 else 0.0)) <= atol for k, c in enumerate(last)):
            return np.asarray(True)
    finite = np.isfinite(X).all(axis=(-2, -1))
    expected = np.eye(n)[-1]
    with np.errstate(invalid="ignore"):
        err = np.where(finite, np.max(np.abs(X[..., -1, :] - expected), axis=-1), 0.0)
    if np.any(err > atol):
        i = np.unravel_index(np.argmax(err), err.shape) if err.ndim else ()
        row = np.array2string(X[i][-1], precision=6, separator=", ")
        want = "(" + ", ".join(["0"] * (n - 1) + ["1"]) + ")"
        raise InputError(f"expected homogeneous transforms with bottom row {want}, got {row}")
    return finite
