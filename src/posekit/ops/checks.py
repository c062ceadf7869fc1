"""Elementwise validity checks of rotation and homogeneous matrices (the batch path of every
validating constructor: ``SO3/SE3/SO2/SE2.from_matrix``).

Written entry by entry over contiguous component rows (no stacked ``RᵀR`` matmul, no LAPACK
``det``) and blocked over the batch (:func:`posekit._array.blocked`): ~10x cheaper than
``np.matmul(Rᵀ, R)`` plus ``np.linalg.det`` on 10⁶ matrices (measured in ``benchmarks/``).
"""

from __future__ import annotations

import numpy as np

from posekit._array import blocked
from posekit._options import flag

__all__ = ["matrix_errors", "nan_where_rotation_not_finite"]


def nan_where_rotation_not_finite(
    R: np.ndarray, X: np.ndarray, checked: bool = False
) -> np.ndarray:
    """``X (..., n, n)`` with every element whose rotation ``R (..., k, k)`` (broadcasting
    against ``X``'s batch) has a NaN or inf entry set wholly to NaN; modifies ``X`` (one
    element: may return a new all-NaN array). ``checked``: ``R`` are the object layer's
    rotations, finite or NaN throughout, so one entry of each tells."""
    if checked is not True and checked is not False:  # (two identity tests: the hot path)
        checked = flag(checked, "checked")
    if checked:
        if R.ndim == 2:
            r = R.item(0)
            return X if r == r else np.full(X.shape, np.nan)
        X[np.broadcast_to(np.isnan(R[..., 0, 0]), X.shape[:-2])] = np.nan
        return X
    if R.ndim == 2:  # one rotation: its sum in Python floats (no warning for inf − inf), 4x faster
        total = sum(R.ravel().tolist())
        if total - total == 0.0:
            return X
    if not np.isfinite(R).all():  # one pass; per element only in the rare non-finite case
        bad = ~np.isfinite(R).all(axis=(-2, -1))
        X[np.broadcast_to(bad, X.shape[:-2])] = np.nan
    return X


def matrix_errors(M: np.ndarray, k: int) -> np.ndarray:
    """``(..., 3)``: ``max |RᵀR − I|``, ``det R`` and the homogeneous error of ``M``.

    ``M (..., n, n)`` holds a rotation block ``R = M[..., :k, :k]`` with ``k`` = 2 or 3 and
    ``n = k`` (a rotation) or ``n = k + 1`` (a homogeneous transform). The third column is
    ``max |bottom row − (0, …, 0, 1)|`` (0 for a rotation), made NaN where a translation entry
    is NaN or inf (``t · 0`` is 0 for every finite ``t``, NaN otherwise: no overflow). A NaN or
    inf rotation entry makes the first column NaN or inf; so does an overflow (|entry| > 1e154).
    """
    n = M.shape[-1]
    kernel = _block3 if k == 3 else _block2
    return blocked(lambda m, out: kernel(m, n, out), M, 2, (3,))


def _rows(M: np.ndarray) -> np.ndarray:
    """A block ``(m, n, n)`` as contiguous component rows ``(n·n, m)`` (one transposing copy)."""
    n = M.shape[-1]
    return np.ascontiguousarray(M.reshape(-1, n * n).T)


def _homogeneous(c: np.ndarray, n: int, k: int) -> np.ndarray:
    """Bottom-row error plus the translation probe (NaN where a translation entry is not finite)."""
    if n == k:
        return np.zeros(c.shape[1])
    bottom = [c[k * n + j] for j in range(n)]
    err = np.abs(bottom[-1] - 1.0)
    for b in bottom[:-1]:
        np.maximum(err, np.abs(b), out=err)
    for r in range(k):
        err += c[r * n + k] * 0.0
    return err


def _block3(M: np.ndarray, n: int, out: np.ndarray) -> None:
    c = _rows(M)
    a, b, cc, d, e, f, g, h, i = (c[r * n + j] for r in range(3) for j in range(3))
    err = np.abs(a * a + d * d + g * g - 1.0)
    for term in (
        b * b + e * e + h * h - 1.0,
        cc * cc + f * f + i * i - 1.0,
        a * b + d * e + g * h,
        a * cc + d * f + g * i,
        b * cc + e * f + h * i,
    ):
        np.maximum(err, np.abs(term), out=err)
    out[:, 0] = err
    out[:, 1] = a * (e * i - f * h) - b * (d * i - f * g) + cc * (d * h - e * g)
    out[:, 2] = _homogeneous(c, n, 3)


def _block2(M: np.ndarray, n: int, out: np.ndarray) -> None:
    c = _rows(M)
    a, b, d, e = c[0], c[1], c[n], c[n + 1]
    err = np.abs(a * a + d * d - 1.0)
    np.maximum(err, np.abs(b * b + e * e - 1.0), out=err)
    np.maximum(err, np.abs(a * b + d * e), out=err)
    out[:, 0] = err
    out[:, 1] = a * e - b * d
    out[:, 2] = _homogeneous(c, n, 2)
