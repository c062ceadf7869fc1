"""``SO2``: a batch of planar rotations ``R(θ)``, stored as ``(..., 2, 2)`` matrices."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from posekit._array import as_array, check_atol
from posekit._options import flag
from posekit.errors import InputError, NotARotationError
from posekit.groups._base import Frames, check_frames, transpose
from posekit.groups._checks import PROJECT_ABOVE, validated_copy
from posekit.groups._derived import RotationGroup
from posekit.ops import so2, so2_lie, so3

__all__ = ["SO2"]


def _not_a_rotation(
    err: float, det: float, atol: float, index: tuple[int, ...] | None
) -> NotARotationError:
    return NotARotationError(err, det, atol, index, group="SO2")


_NESTED = (np.ndarray, list, tuple)  # what may hold (..., 2, 2) matrices (a tuple: quicker)


def _matrix_shaped(x: Any) -> bool:
    """Whether the array or list ``x`` ends in a ``(2, 2)`` axis pair (a ragged list does not:
    ``from_angle`` says what is wrong with it)."""
    if isinstance(x, np.ndarray):
        return x.shape[-2:] == (2, 2)
    try:
        return np.shape(x)[-2:] == (2, 2)
    except ValueError:
        return False


def checked_one(M: np.ndarray, atol: float) -> np.ndarray | None:
    """The ``(2, 2)`` block of ONE matrix ``M`` checked as :func:`validated_copy` checks a
    batch, in Python floats (~25 µs less): ``max |RᵀR − I|`` by the same operations as
    ``ops.checks``, ``NotARotationError`` beyond ``atol`` or at ``det ≤ 0``, re-scaled
    (``ops.so2.renormalize``) beyond ``PROJECT_ABOVE``; None where an entry is not finite."""
    (a, b), (d, e) = M[:2, :2].tolist()
    if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(d) and math.isfinite(e)):
        return None
    err = max(abs(a * a + d * d - 1.0), abs(b * b + e * e - 1.0), abs(a * b + d * e))
    det = a * e - b * d
    if err != err:  # finite entries whose squares overflow: refused, as in a batch
        err = math.inf
    if not (err <= atol and det > 0):
        raise _not_a_rotation(err, det, atol, None)
    R = np.array(((a, b), (d, e)))
    return so2.renormalize(R) if err > PROJECT_ABOVE else R


def _abs_angle(R: np.ndarray) -> np.ndarray:
    return np.abs(so2.angle_from_matrix(R))


class SO2(RotationGroup):
    """Planar rotations (counter-clockwise positive, lecture "2D-Rotationsmatrix"), batched.

    ``SO2(angle)`` takes angles ``(...)`` in radians (``degrees=True`` for degrees), ``SO2(S)``
    the rotations of an ``SO2``, and ``SO2(M)`` with ``M (..., 2, 2)`` rotation matrices (as
    ``from_matrix``, checked; as ``SE2``'s first argument reads them): angles of a batch shape
    ending in ``(2, 2)`` go through ``SO2.from_angle``.
    """

    __slots__ = ()
    _n = 2
    _rot_n = 2
    _dof = 1
    _point_name = "2D points"
    # the group's minimum (kernels; the derived API is in groups/_derived.py)
    _compose = staticmethod(np.matmul)  # = ops.so2.compose, without its Python call (~0.1 µs)
    _inverse = staticmethod(transpose)
    _act = staticmethod(so2.apply)
    _renormalize = staticmethod(so2.renormalize)
    _slerp = staticmethod(so2.slerp)
    _angle = staticmethod(_abs_angle)
    # Lie hooks (the methods on them: groups/_lie.py)
    _exp = staticmethod(so2_lie.exp)
    _log = staticmethod(so2_lie.log)
    _hat = staticmethod(so2_lie.hat)
    _vee = staticmethod(so2_lie.vee)
    _adjoint = staticmethod(so2_lie.adjoint)
    _jac_left = staticmethod(so2_lie.jac_left)
    _jac_right = staticmethod(so2_lie.jac_right)
    _jac_left_inv = staticmethod(so2_lie.jac_left_inv)
    _jac_right_inv = staticmethod(so2_lie.jac_right_inv)

    def __init__(self, angle: Any = 0.0, *, degrees: bool = False, frames: Frames | None = None):
        if degrees is not True and degrees is not False:
            degrees = flag(degrees, "degrees")
        if isinstance(angle, SO2):  # SO2(S): the same rotations (and S's labels unless given)
            if degrees:
                raise InputError("degrees=True applies to angles, not to an SO2")
            self._copy_of(angle, frames)
            return
        if isinstance(angle, _NESTED) and _matrix_shaped(angle):  # (..., 2, 2): matrices, as
            if degrees:  # SE2's first argument reads them (angles of that shape: from_angle)
                raise InputError("degrees=True applies to angles, not to (..., 2, 2) matrices")
            other = SO2.from_matrix(angle, frames=frames)
        else:
            other = SO2.from_angle(angle, degrees=degrees, frames=frames)
        self._m = other._m
        self._frames = other._frames
        self._drift = other._drift

    @classmethod
    def from_angle(cls, angle: Any, *, degrees: bool = False, frames: Frames | None = None) -> SO2:
        """From angles ``(...)``."""
        if degrees is not True and degrees is not False:
            degrees = flag(degrees, "degrees")
        a = as_array(angle, (), "angles")
        return cls._unchecked(
            so2.matrix_from_angle(np.deg2rad(a) if degrees else a), check_frames(frames)
        )

    @classmethod
    def from_matrix(
        cls, matrix: Any, *, frames: Frames | None = None, atol: float = so3.DEFAULT_ATOL
    ) -> SO2:
        """From ``(..., 2, 2)`` rotation matrices, checked to ``atol`` and re-orthonormalised."""
        name, tol = "2D rotation matrices", check_atol(atol)
        M = as_array(matrix, (2, 2), name)
        if M.ndim != 2:
            R = validated_copy(M, 2, 2, tol, name, _not_a_rotation)
            return cls._unchecked(R, check_frames(frames))
        frames = check_frames(frames)  # one matrix: its checks in Python floats
        R1 = checked_one(M, tol)
        return cls._unchecked(np.full((2, 2), np.nan) if R1 is None else R1, frames)

    @classmethod
    def nearest(cls, matrix: Any, *, frames: Frames | None = None) -> SO2:
        """The rotation closest to ``matrix (..., 2, 2)`` in the Frobenius norm."""
        return cls._unchecked(
            so2.project(as_array(matrix, (2, 2), "matrices")), check_frames(frames)
        )

    def as_angle(self, *, degrees: bool = False) -> np.ndarray:
        """Angles ``(...)`` in ``(−π, π]``."""
        if degrees is not True and degrees is not False:
            degrees = flag(degrees, "degrees")
        a = so2.angle_from_matrix(self._m)
        return np.rad2deg(a) if degrees else a
