"""``SE3``: a batch of rigid transforms, stored packed as homogeneous ``(..., 4, 4)`` matrices.

A labelled ``SE3`` with frames ``("A", "B")`` is ``X_AB`` = the lecture's ``T_B^A``:
``p_A = X_AB p_B``. One packed 4×4 is stored (not rotation + translation) because a single
stacked matmul composes it fastest and every extra small-array call costs ~1 µs (measured).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit._array import as_array
from posekit.errors import InputError
from posekit.groups._base import (
    Frames,
    MatrixGroup,
    batch_mismatch,
    check_bottom_row,
    check_frames,
    check_same_group,
    compose_frames,
    frames_from_parts,
    is_point_operand,
    map_frame,
    same_frames,
)
from posekit.groups.points import Points, Vectors, _Located
from posekit.groups.so3 import SO3, _aligned
from posekit.ops import align, se3, so3

__all__ = ["SE3"]


def _rotation_matrix(rotation: Any) -> np.ndarray:
    if isinstance(rotation, SO3):
        return rotation._m
    if isinstance(rotation, MatrixGroup):
        raise TypeError(
            f"expected an SO3 or (..., 3, 3) rotation matrices, got {type(rotation).__name__}"
        )
    R = np.asarray(rotation) if not isinstance(rotation, np.ndarray) else rotation
    if R.dtype.kind in "fiub" and R.shape[-2:] == (4, 4):
        raise InputError(
            "SE3(rotation, translation) takes a (..., 3, 3) rotation; "
            "for a (..., 4, 4) homogeneous matrix use SE3.from_matrix(M)"
        )
    return SO3.from_matrix(rotation)._m


class SE3(MatrixGroup):
    """Rigid transforms ``X_AB = [[R_AB, p_AB], [0, 1]]``, batched; ``a @ b`` composes (frames
    checked), ``X @ points`` / ``apply`` maps points (rotated and translated), ``apply_vectors``
    maps free vectors (rotated only)."""

    __slots__ = ()
    _n = 4
    _rot_n = 3

    def __init__(
        self, rotation: Any = None, translation: Any = None, *, frames: Frames | None = None
    ):
        R = np.eye(3) if rotation is None else _rotation_matrix(rotation)
        t = np.zeros(3) if translation is None else as_array(translation, (3,), "translations")
        self._m = se3.from_rt(R, t)
        part = rotation._frames if isinstance(rotation, SO3) else None
        self._frames = frames_from_parts(part, frames, "rotation")

    @classmethod
    def from_matrix(
        cls, matrix: Any, *, frames: Frames | None = None, atol: float = so3.DEFAULT_ATOL
    ) -> SE3:
        """From homogeneous ``(..., 4, 4)``: bottom row ``(0, 0, 0, 1)``, rotation block checked
        (and projected) as in :meth:`SO3.from_matrix`."""
        X = as_array(matrix, (4, 4), "homogeneous transforms")
        finite = check_bottom_row(X, atol)
        R = SO3.from_matrix(X[..., :3, :3], atol=atol)._m
        out = se3.from_rt(R, X[..., :3, 3])
        out[~finite] = np.nan  # NaN/inf anywhere (the bottom row too): a NaN transform
        return cls._unchecked(out, check_frames(frames))

    @classmethod
    def from_translation(cls, translation: Any, *, frames: Frames | None = None) -> SE3:
        """The lecture's ``Tl(t)``: a pure translation ``(..., 3)``."""
        return cls._unchecked(
            se3.translation(as_array(translation, (3,), "translations")), check_frames(frames)
        )

    @classmethod
    def from_rotation(cls, rotation: Any, *, frames: Frames | None = None) -> SE3:
        """The lecture's homogeneous rotation ``R̃``; an ``SO3``'s labels are kept unless given."""
        frames = frames_from_parts(
            rotation._frames if isinstance(rotation, SO3) else None, frames, "rotation"
        )
        return cls._unchecked(
            se3.homogeneous_rotation(_rotation_matrix(rotation)), check_frames(frames)
        )

    @classmethod
    def rx(cls, angle: Any, *, degrees: bool = False, frames: Frames | None = None) -> SE3:
        """The homogeneous ``R̃(x, θ)`` (a pure rotation)."""
        return cls.from_rotation(SO3.rx(angle, degrees=degrees), frames=frames)

    @classmethod
    def ry(cls, angle: Any, *, degrees: bool = False, frames: Frames | None = None) -> SE3:
        """The homogeneous ``R̃(y, θ)``."""
        return cls.from_rotation(SO3.ry(angle, degrees=degrees), frames=frames)

    @classmethod
    def rz(cls, angle: Any, *, degrees: bool = False, frames: Frames | None = None) -> SE3:
        """The homogeneous ``R̃(z, θ)``."""
        return cls.from_rotation(SO3.rz(angle, degrees=degrees), frames=frames)

    @classmethod
    def from_euler(
        cls,
        angles: Any,
        seq: str,
        translation: Any = None,
        *,
        convention: str | None = None,
        degrees: bool = False,
        frames: Frames | None = None,
    ) -> SE3:
        """The lecture's ``T(zy'x'', ψ, θ, φ, t) = [[R(zy'x'', ψ, θ, φ), t], [0, 1]]`` for any of
        the 24 Euler conventions (see :meth:`SO3.from_euler`); ``translation (..., 3)``."""
        R = SO3.from_euler(angles, seq, convention=convention, degrees=degrees)
        return cls(R, translation, frames=frames)

    @classmethod
    def random(
        cls,
        shape: int | tuple[int, ...] = (),
        *,
        rng: Any = None,
        scale: float = 1.0,
        frames: Frames | None = None,
    ) -> SE3:
        """Uniform random rotations with standard-normal translations times ``scale``."""
        gen = np.random.default_rng(rng)
        R = SO3.random(shape, rng=gen)._m
        return cls._unchecked(
            se3.from_rt(R, scale * gen.standard_normal(R.shape[:-2] + (3,))), check_frames(frames)
        )

    # --- parts -------------------------------------------------------------------------
    @property
    def rotation(self) -> SO3:
        """``R_AB`` as an ``SO3`` with the same labels."""
        return SO3._unchecked(self._m[..., :3, :3].copy(), self._frames)

    @property
    def translation(self) -> np.ndarray:
        """``p_AB (..., 3)``: B's origin expressed in A."""
        return self._m[..., :3, 3].copy()

    # --- group operations --------------------------------------------------------------
    def inv(self) -> SE3:
        """Closed form ``X_BA = [[Rᵀ, −Rᵀ p], [0, 1]]``; labels swap."""
        f = self._frames
        return SE3._unchecked(se3.inverse(self._m), None if f is None else (f[1], f[0]))

    def __matmul__(self, other: Any) -> Any:
        if type(other) is SE3:
            X_AB, X_BC = self._m, other._m
            f_AB, f_BC = self._frames, other._frames
            if f_AB is None or f_BC is None:
                frames = None  # an unlabelled operand: labels dropped, never invented
            elif f_AB[1] == f_BC[0]:
                frames = (f_AB[0], f_BC[1])
            else:
                frames = compose_frames(f_AB, f_BC)  # raises FrameError with the fix
            try:
                X_AC = np.matmul(X_AB, X_BC)
            except ValueError:
                raise batch_mismatch("compose", self.shape, other.shape) from None
            return SE3._unchecked(X_AC, frames)
        if not is_point_operand(other):
            return NotImplemented  # a scalar, another group, ...: `@` only composes or applies
        return self.apply(other)

    def apply(self, points: Any) -> Any:
        """Points in B -> in A: ``p_A = R_AB p_B + p_AB``.

        ``(..., 3)`` arrays are points; :class:`Points` are checked to be expressed in B and
        come back expressed in A; :class:`Vectors` are only rotated.
        """
        if isinstance(points, _Located):
            frame = map_frame(self._frames, points)
            if type(points) is Vectors:
                return Vectors._wrap(se3.apply_vectors(self._m, points.coords(3)), frame)
            return Points._wrap(se3.apply(self._m, points.coords(3)), frame)
        p_B = as_array(points, (3,), "points")
        try:
            return se3.apply(self._m, p_B)
        except ValueError:
            raise batch_mismatch("apply", self.shape, p_B.shape[:-1]) from None

    def apply_vectors(self, vectors: Any) -> Any:
        """Free vectors ``(..., 3)`` (directions, velocities): rotated only, ``v_A = R_AB v_B``."""
        if isinstance(vectors, Points):
            raise TypeError(
                "apply_vectors() rotates free vectors, got Points: use apply() for positions"
            )
        if isinstance(vectors, Vectors):
            return self.apply(vectors)
        return se3.apply_vectors(self._m, as_array(vectors, (3,), "vectors"))

    def interpolate(self, other: SE3, t: Any) -> SE3:
        """Rotation by slerp, translation linearly, ``t`` broadcasting (0 -> self, 1 -> other)."""
        check_same_group(self, other, "interpolate()")
        frames = same_frames(self._frames, other._frames, "interpolate")
        tt = as_array(t, (), "t")
        R = SO3._unchecked(self._m[..., :3, :3]).slerp(SO3._unchecked(other._m[..., :3, :3]), tt)._m
        p0, p1 = self._m[..., :3, 3], other._m[..., :3, 3]
        p = p0 + tt[..., None] * (p1 - p0)
        return SE3._unchecked(se3.from_rt(R, p), frames)

    # --- alignment (kernels in posekit.ops.align) --------------------------------------
    @classmethod
    def align_points(cls, a: Any, b: Any, weights: Any = None, with_scale: bool = False) -> Any:
        """``X_AB`` minimising ``Σ wᵢ |aᵢ − X bᵢ|²`` (Kabsch), or with a scale (Umeyama 1991).

        ``a``, ``b``: ``(N, 3)`` arrays or :class:`Points` (labelled A and B: the result is
        labelled ``(A, B)``, so ``a ≈ X.apply(b)``). ``with_scale=True`` returns ``(X, s)``
        with ``a ≈ X.apply(s * b)`` = ``s R b + t``. Weights finite, non-negative. Fewer than
        two distinct points: rotation identity; collinear points: the shortest rotation
        between the lines. Not batched.
        """
        (a, b), frames = _aligned(a, b)
        R, t, s = align.align_points(a, b, weights, with_scale)
        X = cls._unchecked(se3.from_rt(R, t), frames)
        return (X, s) if with_scale else X
