"""Target poses for inverse kinematics: checked once, as :meth:`SE3.from_matrix` checks them."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from posekit._array import as_array
from posekit._fast import kernel
from posekit.errors import FrameError, NotARotationError
from posekit.groups import SE3
from posekit.ops import so3

__all__ = ["checked_target"]


def checked_target(X: Any, frames: tuple[str, str]) -> np.ndarray:
    """Target poses as float64 ``(..., 4, 4)``, checked as :meth:`SE3.from_matrix` checks them.

    An ``SE3`` is already valid (its labels must be ``frames`` when it has any). A raw array
    must have the bottom row ``(0, 0, 0, 1)`` and a rotation block within ``SE3.from_matrix``'s
    tolerance (``ValueError`` otherwise; small drift is projected onto the nearest rotation).
    Poses with NaN or inf entries pass unchanged (the solvers report them as ``"not_finite"``).
    A plain-float / componentwise pre-check lets exact transforms skip the full check.
    """
    if isinstance(X, SE3):
        if X.frames is not None and tuple(X.frames) != frames:
            raise FrameError(f"expected a target labelled {frames}, got {X.frames}")
        return X.as_matrix()
    m = as_array(X, (4, 4), "target poses X")
    if m.ndim == 2:
        r0, r1, r2, r3 = m.tolist()
        if r3 == [0.0, 0.0, 0.0, 1.0]:
            err, det = so3.orthonormality_error_and_det_one([r0[:3], r1[:3], r2[:3]])
            if err <= 1e-14 and det > 0:  # NaN compares False
                return m
        if not all(math.isfinite(v) for row in (r0, r1, r2, r3) for v in row):
            return m
        return _from_matrix(m)  # raises, or projects the drift
    with np.errstate(invalid="ignore", over="ignore"):
        exact = _rotation_blocks(m)
        exact &= (m[..., 3, 0] == 0.0) & (m[..., 3, 1] == 0.0) & (m[..., 3, 2] == 0.0)
        exact &= m[..., 3, 3] == 1.0
    if np.all(exact):
        return m
    finite = np.all(np.isfinite(m), axis=(-2, -1))
    if np.all(exact | ~finite):
        return m
    checked = _from_matrix(np.where(finite[..., None, None], m, np.eye(4)))
    return np.where(finite[..., None, None], checked, m)


def _from_matrix(m: np.ndarray) -> np.ndarray:
    """``SE3.from_matrix(m)``'s matrices; its refusal names the way in that ik takes (ik has
    no ``atol``: the targets built with ``SE3.from_matrix(X, atol=...)``)."""
    try:
        return SE3.from_matrix(m).as_matrix()
    except NotARotationError as e:
        raise NotARotationError(
            e.err, e.det, e.atol, e.index, e.group, "pass SE3.from_matrix(X, atol=...) as X"
        ) from None


def _rotation_blocks(m: np.ndarray) -> np.ndarray:
    """``(...)`` bool: the rotation block of ``m (..., 4, 4)`` orthonormal to 1e-14 with a
    positive determinant. The compiled check where the extra is loaded (1e5 poses: ~1 ms of
    the numpy expansion's ~11, a tenth of the Puma's compiled closed form on one core)."""
    fast = kernel("orthonormality", m.size)
    if fast is not None:
        ok: np.ndarray = fast(m[..., :3, :3], 1e-14)[1]
        return ok
    (a, b, c), (d, e, f), (g, h, i) = (tuple(m[..., k, j] for j in range(3)) for k in range(3))
    err = np.abs(a * a + d * d + g * g - 1.0)
    for t in (
        np.abs(b * b + e * e + h * h - 1.0),
        np.abs(c * c + f * f + i * i - 1.0),
        np.abs(a * b + d * e + g * h),
        np.abs(a * c + d * f + g * i),
        np.abs(b * c + e * f + h * i),
    ):
        np.maximum(err, t, out=err)
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    out: np.ndarray = (err <= 1e-14) & (det > 0)
    return out
