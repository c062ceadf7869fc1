"""``SE2``: a batch of planar rigid transforms, stored as ``(..., 3, 3)`` homogeneous matrices."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from posekit._array import as_array, check_atol, real_array
from posekit._options import flag
from posekit.errors import InputError
from posekit.groups._base import (
    FRESH_DRIFT,
    Frames,
    batch_mismatch,
    check_bottom_row,
    check_frames,
    frames_from_parts,
)
from posekit.groups._checks import validated_copy
from posekit.groups._derived import RigidGroup
from posekit.groups.so2 import SO2, _not_a_rotation, checked_one
from posekit.ops import se2, se2_lie, so2, so3

__all__ = ["SE2"]


def _renormalize(X: np.ndarray) -> np.ndarray:
    """Re-orthonormalise the rotation blocks of a fresh ``(..., 3, 3)`` product in place."""
    X[..., :2, :2] = so2.renormalize(X[..., :2, :2])
    return X


class SE2(RigidGroup):
    """``X_AB = Tl(t) R̃(θ) = [[R(θ), t], [0, 1]]`` (lecture, 2D), batched."""

    __slots__ = ()
    _n = 3
    _rot_n = 2
    _dof = 3
    _point_name = "2D points"
    _rotation_cls = SO2
    # the group's minimum (kernels; the derived API is in groups/_derived.py)
    _compose = staticmethod(se2.compose)  # NaN/inf translations kept out of the rotation
    _inverse = staticmethod(se2.inverse)
    _act = staticmethod(se2.apply)
    _act_vectors = staticmethod(se2.apply_vectors)
    _from_rt = staticmethod(se2.from_rt)  # [[R, t], [0, 1]] (interpolate builds with it)
    _renormalize = staticmethod(_renormalize)
    _slerp = staticmethod(so2.slerp)
    _angle = staticmethod(SO2._angle)
    # Lie hooks (the methods on them: groups/_lie.py)
    _exp = staticmethod(se2_lie.exp)
    _log = staticmethod(se2_lie.log)
    _hat = staticmethod(se2_lie.hat)
    _vee = staticmethod(se2_lie.vee)
    _adjoint = staticmethod(se2_lie.adjoint)
    _jac_left = staticmethod(se2_lie.jac_left)
    _jac_right = staticmethod(se2_lie.jac_right)
    _jac_left_inv = staticmethod(se2_lie.jac_left_inv)
    _jac_right_inv = staticmethod(se2_lie.jac_right_inv)

    def __init__(
        self, rotation: Any = None, translation: Any = None, *, frames: Frames | None = None
    ):
        if isinstance(rotation, SE2) and translation is None:  # SE2(X): the same transforms
            self._copy_of(rotation, frames)
            return
        if rotation is None:
            R = np.eye(2)
        elif isinstance(rotation, SO2):
            R = rotation._m
        elif type(rotation) is float:  # an angle in radians (the common call; 1.5 µs less)
            R = so2.matrix_from_angle(rotation)
        else:  # ragged lists, text and bools are refused here, naming what came
            a = real_array(rotation, "angles", ())
            if a.ndim >= 2 and a.shape[-2:] == (3, 3):
                raise InputError(
                    "SE2(rotation, translation) takes an angle, an SO2 or (..., 2, 2) rotations; "
                    "for a (..., 3, 3) homogeneous matrix use SE2.from_matrix(M) (angles of that "
                    "batch shape: SE2(SO2.from_angle(a), t))"
                )
            matrices = a.ndim >= 2 and a.shape[-2:] == (2, 2)  # else angles, in radians
            R = (SO2.from_matrix(a) if matrices else SO2.from_angle(a))._m
        t = np.zeros(2) if translation is None else as_array(translation, (2,), "2D translations")
        try:
            self._m = se2.from_rt(R, t, checked=True)
        except ValueError:
            raise batch_mismatch(
                "build SE2(rotation, translation)", R.shape[:-2], t.shape[:-1]
            ) from None
        part = rotation._frames if isinstance(rotation, SO2) else None
        self._frames = frames_from_parts(part, frames, "rotation")
        self._drift = rotation._drift if isinstance(rotation, SO2) else FRESH_DRIFT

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
        if degrees is not True and degrees is not False:
            degrees = flag(degrees, "degrees")
        if y is None and theta is None:
            xyt = as_array(x, (3,), "(x, y, theta)")
            x, y, theta = xyt[..., 0], xyt[..., 1], xyt[..., 2]
        elif y is None or theta is None:
            raise TypeError("from_xytheta takes x, y and theta, or one (..., 3) array of all three")
        th = as_array(theta, (), "theta")
        xs, ys = as_array(x, (), "x"), as_array(y, (), "y")
        if xs.ndim == ys.ndim == th.ndim == 0:  # one: Python floats (3x faster), the same rule
            a = float(np.deg2rad(th) if degrees else th)
            p, q = float(xs), float(ys)
            if not (math.isfinite(p) and math.isfinite(q) and math.isfinite(a)):
                return cls._unchecked(np.full((3, 3), np.nan), check_frames(frames))
            R = so2.matrix_from_angle(a)
            return cls._unchecked(
                se2.from_rt(R, np.array((p, q)), checked=True), check_frames(frames)
            )
        try:
            np.broadcast_shapes(xs.shape, ys.shape, th.shape)
        except ValueError:
            raise InputError(
                f"cannot build SE2 from x, y and theta: shapes {xs.shape}, {ys.shape} and "
                f"{th.shape} do not broadcast"
            ) from None
        X = se2.from_xytheta(xs, ys, np.deg2rad(th) if degrees else th)
        bad = ~np.isfinite(X[..., :2, :]).all(axis=(-2, -1))
        if bad.any():  # an inf/NaN x, y or θ: the whole transform NaN (as from_matrix does)
            X[bad] = np.nan
        return cls._unchecked(X, check_frames(frames))

    @classmethod
    def from_matrix(
        cls, matrix: Any, *, frames: Frames | None = None, atol: float = so3.DEFAULT_ATOL
    ) -> SE2:
        """From homogeneous ``(..., 3, 3)``; bottom row ``(0, 0, 1)`` within ``atol`` per entry
        (stored exactly) and rotation block checked."""
        name, tol = "2D homogeneous transforms", check_atol(atol)
        M = as_array(matrix, (3, 3), name)
        if M.ndim != 2:
            return cls._unchecked(
                validated_copy(M, 3, 2, tol, name, _not_a_rotation), check_frames(frames)
            )
        frames = check_frames(frames)  # one matrix in Python floats, as SE3.from_matrix
        R = checked_one(M, tol) if check_bottom_row(M, tol) else None
        if R is None:  # NaN/inf anywhere (the bottom row too): a NaN transform, as in a batch
            return cls._unchecked(np.full((3, 3), np.nan), frames)
        return cls._unchecked(se2.from_rt(R, M[:2, 2]), frames)  # bottom row stored exactly

    @classmethod
    def from_translation(cls, translation: Any, *, frames: Frames | None = None) -> SE2:
        """A pure translation ``(..., 2)``."""
        t = as_array(translation, (2,), "2D translations")
        return cls._unchecked(se2.from_rt(np.eye(2), t), check_frames(frames))

    @classmethod
    def from_rotation(cls, rotation: Any, *, frames: Frames | None = None) -> SE2:
        """A pure rotation (an ``SO2`` or ``(..., 2, 2)``); an ``SO2``'s labels are kept unless given."""
        S = rotation if isinstance(rotation, SO2) else SO2.from_matrix(rotation)
        frames = frames_from_parts(S._frames if S is rotation else None, frames, "rotation")
        return cls._unchecked(se2.from_rt(S._m, np.zeros(2)), frames, S._drift)  # its bound kept

    @property
    def rotation(self) -> SO2:
        """``R_AB`` as an ``SO2`` with the same labels."""
        return SO2._unchecked(self._m[..., :2, :2].copy(), self._frames, self._drift)

    def as_xytheta(self, *, degrees: bool = False) -> np.ndarray:
        """``(..., 3)``: x, y and heading θ in ``(−π, π]``."""
        th = self.rotation.as_angle(degrees=degrees)
        return np.concatenate([self._m[..., :2, 2], th[..., None]], axis=-1)
