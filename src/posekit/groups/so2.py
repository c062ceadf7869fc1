"""``SO2``: a batch of planar rotations ``R(θ)``, stored as ``(..., 2, 2)`` matrices."""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit._array import as_array
from posekit.groups._base import Frames, MatrixGroup, check_frames, compose_frames
from posekit.ops import so2, so3

__all__ = ["SO2"]


class SO2(MatrixGroup):
    """Planar rotations (counter-clockwise positive, lecture "2D-Rotationsmatrix"), batched."""

    __slots__ = ()
    _n = 2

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
        R = as_array(matrix, (2, 2), "2D rotation matrices")
        with np.errstate(invalid="ignore", over="ignore"):
            E = np.matmul(np.swapaxes(R, -1, -2), R) - np.eye(2)
            err = np.max(np.abs(E), axis=(-2, -1))
            bad = (err > atol) | (np.linalg.det(R) <= 0)
        if np.any(bad):
            raise ValueError(
                f"expected 2D rotation matrices (orthonormal, det +1, |RᵀR − I| ≤ {atol:g}), "
                f"got |RᵀR − I| up to {float(np.nanmax(err)):.3g} or det ≤ 0"
            )
        return cls._unchecked(so2.matrix_from_angle(so2.angle_from_matrix(R)), check_frames(frames))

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
        if isinstance(other, MatrixGroup):
            return NotImplemented
        return self.apply(other)

    def apply(self, points: Any) -> np.ndarray:
        """Rotate ``(..., 2)`` points."""
        p = as_array(points, (2,), "2D points")
        return np.matmul(self._m, p[..., None])[..., 0]
