"""``SE2``: a batch of planar rigid transforms, stored as ``(..., 3, 3)`` homogeneous matrices."""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit._array import as_array
from posekit.groups._base import (
    Frames,
    MatrixGroup,
    check_bottom_row,
    check_frames,
    compose_frames,
    frames_from_parts,
    is_point_operand,
    map_frame,
)
from posekit.groups.points import Points, Vectors, _Located
from posekit.groups.so2 import SO2
from posekit.ops import se2, so3

__all__ = ["SE2"]


class SE2(MatrixGroup):
    """``X_AB = Tl(t) R̃(θ) = [[R(θ), t], [0, 1]]`` (lecture, 2D), batched."""

    __slots__ = ()
    _n = 3
    _rot_n = 2

    def __init__(
        self, rotation: Any = None, translation: Any = None, *, frames: Frames | None = None
    ):
        if rotation is None:
            R = np.eye(2)
        elif isinstance(rotation, SO2):
            R = rotation._m
        elif np.ndim(rotation) == 0 or np.shape(rotation)[-2:] != (2, 2):
            R = SO2.from_angle(rotation)._m  # an angle (or angles) in radians
        else:
            R = SO2.from_matrix(rotation)._m
        t = np.zeros(2) if translation is None else as_array(translation, (2,), "2D translations")
        self._m = se2.from_rt(R, t)
        part = rotation._frames if isinstance(rotation, SO2) else None
        self._frames = frames_from_parts(part, frames, "rotation")

    @classmethod
    def from_xytheta(
        cls,
        x: Any,
        y: Any = None,
        theta: Any = None,
        *,
        degrees: bool = False,
        frames: Frames | None = None,
    ) -> SE2:
        """From position ``(x, y)`` and heading ``θ`` (each broadcasting), or from one ``(..., 3)``
        array of (x, y, θ) as :meth:`as_xytheta` returns it."""
        if y is None and theta is None:
            xyt = as_array(x, (3,), "(x, y, theta)")
            x, y, theta = xyt[..., 0], xyt[..., 1], xyt[..., 2]
        elif y is None or theta is None:
            raise TypeError("from_xytheta takes x, y and theta, or one (..., 3) array of all three")
        th = as_array(theta, (), "theta")
        X = se2.from_xytheta(
            as_array(x, (), "x"), as_array(y, (), "y"), np.deg2rad(th) if degrees else th
        )
        return cls._unchecked(X, check_frames(frames))

    @classmethod
    def from_matrix(
        cls, matrix: Any, *, frames: Frames | None = None, atol: float = so3.DEFAULT_ATOL
    ) -> SE2:
        """From homogeneous ``(..., 3, 3)``; bottom row ``(0, 0, 1)`` and rotation block checked."""
        X = as_array(matrix, (3, 3), "2D homogeneous transforms")
        finite = check_bottom_row(X, atol)
        R = SO2.from_matrix(X[..., :2, :2], atol=atol)._m
        out = se2.from_rt(R, X[..., :2, 2])
        out[~finite] = np.nan
        return cls._unchecked(out, check_frames(frames))

    @classmethod
    def from_translation(cls, translation: Any, *, frames: Frames | None = None) -> SE2:
        """A pure translation ``(..., 2)``."""
        t = as_array(translation, (2,), "2D translations")
        return cls._unchecked(se2.from_rt(np.eye(2), t), check_frames(frames))

    @classmethod
    def from_rotation(cls, rotation: Any, *, frames: Frames | None = None) -> SE2:
        """A pure rotation (an ``SO2`` or ``(..., 2, 2)``)."""
        R = rotation._m if isinstance(rotation, SO2) else SO2.from_matrix(rotation)._m
        return cls._unchecked(se2.from_rt(R, np.zeros(2)), check_frames(frames))

    @property
    def rotation(self) -> SO2:
        """``R_AB`` as an ``SO2`` with the same labels."""
        return SO2._unchecked(self._m[..., :2, :2].copy(), self._frames)

    @property
    def translation(self) -> np.ndarray:
        """``t (..., 2)``."""
        return self._m[..., :2, 2].copy()

    def as_xytheta(self, *, degrees: bool = False) -> np.ndarray:
        """``(..., 3)``: x, y and heading θ in ``(−π, π]``."""
        th = self.rotation.as_angle(degrees=degrees)
        return np.concatenate([self._m[..., :2, 2], th[..., None]], axis=-1)

    def inv(self) -> SE2:
        """Closed form ``[[Rᵀ, −Rᵀt], [0, 1]]``; labels swap."""
        f = self._frames
        return SE2._unchecked(se2.inverse(self._m), None if f is None else (f[1], f[0]))

    def __matmul__(self, other: Any) -> Any:
        if type(other) is SE2:
            return SE2._unchecked(
                np.matmul(self._m, other._m), compose_frames(self._frames, other._frames)
            )
        if not is_point_operand(other):
            return NotImplemented  # a scalar, another group, ...: `@` only composes or applies
        return self.apply(other)

    def apply(self, points: Any) -> Any:
        """Points ``(..., 2)``: rotated and translated; :class:`Points`/:class:`Vectors` (2D) are
        frame-checked, and vectors are only rotated."""
        if isinstance(points, _Located):
            frame = map_frame(self._frames, points)
            if type(points) is Vectors:
                return Vectors._wrap(se2.apply_vectors(self._m, points.coords(2)), frame)
            return Points._wrap(se2.apply(self._m, points.coords(2)), frame)
        return se2.apply(self._m, as_array(points, (2,), "2D points"))

    def apply_vectors(self, vectors: Any) -> Any:
        """Free vectors ``(..., 2)``: rotated only."""
        if isinstance(vectors, Points):
            raise TypeError(
                "apply_vectors() rotates free vectors, got Points: use apply() for positions"
            )
        if isinstance(vectors, Vectors):
            return self.apply(vectors)
        return se2.apply_vectors(self._m, as_array(vectors, (2,), "2D vectors"))
