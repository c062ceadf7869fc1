"""``SO2``: a batch of planar rotations ``R(θ)``, stored as ``(..., 2, 2)`` matrices."""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit._array import as_array, check_atol
from posekit.errors import InputError
from posekit.groups._base import (
    Frames,
    MatrixGroup,
    check_frames,
    compose_frames,
    is_point_operand,
    map_frame,
)
from posekit.groups.points import _Located
from posekit.ops import so2, so3

__all__ = ["SO2"]


class SO2(MatrixGroup):
    """Planar rotations (counter-clockwise positive, lecture "2D-Rotationsmatrix"), batched."""

    __slots__ = ()
    _n = 2
    _rot_n = 2

    def __init__(self, angle: Any = 0.0, *, degrees: bool = False, frames: Frames | None = None):
        other = SO2.from_angle(angle, degrees=degrees, frames=frames)
        self._m = other._m
        self._frames = other._frames

    @classmethod
    def from_angle(cls, angle: Any, *, degrees: bool = False, frames: Frames | None = None) -> SO2:
        """From angles ``(...)``."""
        a = as_array(angle, (), "angles")
        return cls._unchecked(
            so2.matrix_from_angle(np.deg2rad(a) if degrees else a), check_frames(frames)
        )

    @classmethod
    def from_matrix(
        cls, matrix: Any, *, frames: Frames | None = None, atol: float = so3.DEFAULT_ATOL
    ) -> SO2:
        """From ``(..., 2, 2)`` rotation matrices, checked to ``atol`` and re-orthonormalised."""
        atol = check_atol(atol)
        R = np.array(as_array(matrix, (2, 2), "2D rotation matrices"), dtype=np.float64, copy=True)
        finite = np.isfinite(R).all(axis=(-2, -1))
        R[~finite] = np.nan  # NaN/inf anywhere: a NaN rotation
        err = so2.orthonormality_error(R)
        with np.errstate(invalid="ignore", over="ignore"):
            det = np.linalg.det(R)
            bad = (err > atol) | (det <= 0)
        if np.any(bad):
            i = np.unravel_index(np.argmax(bad), bad.shape) if bad.ndim else ()
            raise InputError(
                f"expected 2D rotation matrices (orthonormal, det +1, |RᵀR − I| ≤ {atol:g}), "
                f"got |RᵀR − I| = {float(err[i]):.3g}, det = {float(det[i]):.6g}; "
                "pass atol= to accept rounded data, or use SO2.nearest(M) to project any matrix"
            )
        return cls._unchecked(so2.project(R), check_frames(frames))

    @classmethod
    def nearest(cls, matrix: Any, *, frames: Frames | None = None) -> SO2:
        """The rotation closest to ``matrix (..., 2, 2)`` in the Frobenius norm."""
        return cls._unchecked(
            so2.project(as_array(matrix, (2, 2), "matrices")), check_frames(frames)
        )

    def as_angle(self, *, degrees: bool = False) -> np.ndarray:
        """Angles ``(...)`` in ``(−π, π]``."""
        a = so2.angle_from_matrix(self._m)
        return np.rad2deg(a) if degrees else a

    def inv(self) -> SO2:
        """Transpose; labels swap."""
        f = self._frames
        return SO2._unchecked(
            np.swapaxes(self._m, -1, -2).copy(), None if f is None else (f[1], f[0])
        )

    def __matmul__(self, other: Any) -> Any:
        if type(other) is SO2:
            return SO2._unchecked(
                np.matmul(self._m, other._m), compose_frames(self._frames, other._frames)
            )
        if not is_point_operand(other):
            return NotImplemented  # a scalar, another group, ...: `@` only composes or applies
        return self.apply(other)

    def apply(self, points: Any) -> Any:
        """Rotate ``(..., 2)`` points or vectors; :class:`Points`/:class:`Vectors` frame-checked."""
        if isinstance(points, _Located):
            frame = map_frame(self._frames, points)
            return type(points)._wrap(so2.apply(self._m, points.coords(2)), frame)
        return so2.apply(self._m, as_array(points, (2,), "2D points"))
