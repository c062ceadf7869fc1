"""The derived API, written once for SO2, SO3, SE2 and SE3 on top of each group's kernels
(:class:`~posekit.groups._base.MatrixGroup` names them): ``@``, ``inv``, ``apply``, frame labels,
``angle_to``, ``interpolate`` / ``slerp`` with their checks of ``t``, and drift control; the Lie
calculus (``exp``, ``log``, ``plus``, ``minus``, ``adjoint``, Jacobians) comes from
:class:`~posekit.groups._lie.Lie`, on the same per-group hooks.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar, TypeVar

import numpy as np

from posekit._array import EPS, as_array
from posekit._options import flag
from posekit.errors import InputError
from posekit.groups._base import (
    DRIFT_LIMIT,
    FRESH_DRIFT,
    PRODUCT_DRIFT,
    batch_mismatch,
    check_same_group,
    compose_frames,
    is_point_operand,
    map_frame,
    same_frames,
    same_group,
)
from posekit.groups._lie import Lie
from posekit.groups.points import Points, Vectors, _Located

__all__ = ["Group", "RigidGroup", "RotationGroup", "interpolation_t"]

G = TypeVar("G", bound="Group")


def _broadcast(what: str, a: tuple[int, ...], b: tuple[int, ...]) -> tuple[int, ...]:
    try:
        return np.broadcast_shapes(a, b)
    except ValueError:
        raise batch_mismatch(what, a, b) from None


#: ``t`` this far outside ``[0, 1]`` is rounding (e.g. ``(s - s0) / (s1 - s0)``), not a request
#: to extrapolate: accepted.
T_SLACK = 8 * EPS


def interpolation_t(t: Any, batch: tuple[int, ...], extrapolate: bool, what: str) -> np.ndarray:
    """``t`` as a float64 array that broadcasts against ``batch``; in ``[0, 1]`` (give or take
    :data:`T_SLACK`) unless ``extrapolate`` (NaN passes: NaN in, NaN out). InputError naming the
    shapes or the value otherwise."""
    if extrapolate is not True and extrapolate is not False:
        extrapolate = flag(extrapolate, "extrapolate")
    tt = as_array(t, (), "t")
    if tt.ndim == 0:  # one t (broadcasts against any batch): checked in Python floats
        x = float(tt)
        if extrapolate or x != x or -T_SLACK <= x <= 1.0 + T_SLACK:
            return tt
    try:
        np.broadcast_shapes(batch, tt.shape)
    except ValueError:
        every = "t[..." + ", None" * len(batch) + "]"
        raise InputError(
            f"cannot {what}: t of shape {tt.shape} does not broadcast against the batch shape "
            f"{batch}; pass one t (shape ()), one t per element (shape {batch}), or "
            f"{every} for every t on every element (result shape {tt.shape + batch})"
        ) from None
    if not extrapolate:
        with np.errstate(invalid="ignore"):  # a t of 1 + 1 ulp from (s - s0)/(s1 - s0) is fine
            outside = (tt < -T_SLACK) | (tt > 1.0 + T_SLACK)
        if outside.any():
            i = np.unravel_index(np.argmax(outside), outside.shape) if outside.ndim else ()
            at = f" at index {tuple(int(k) for k in i)}" if i else ""
            raise InputError(
                f"expected t in [0, 1], got t = {float(tt[i])!r}{at}; pass extrapolate=True to "
                "continue the geodesic beyond the end points (t < 0 before self, t > 1 after "
                "other)"
            )
    return tt


class Group(Lie):
    """The derived API on top of a group's kernels (see :class:`MatrixGroup`)."""

    __slots__ = ()
    #: ``interpolate(method=...)`` values this group accepts.
    _interpolation_methods: ClassVar[tuple[str, ...]] = ("decoupled", "screw")

    def inv(self: G) -> G:
        """The inverse element (closed form: transpose, or ``[[Rᵀ, −Rᵀp], [0, 1]]``); labels swap."""
        f = self._frames
        cls = type(self)
        return cls._unchecked(
            cls._inverse(self._m), None if f is None else (f[1], f[0]), self._drift
        )

    def __matmul__(self, other: Any) -> Any:
        cls = type(self)
        if type(other) is not cls:  # (the points' path pays no more than this test for groups)
            if is_point_operand(other):
                return self.apply(other)
            if not same_group(self, other):  # a user's subclass of this group composes
                return NotImplemented  # a scalar, another group, ...: `@` composes or applies
        f_AB, f_BC = self._frames, other._frames
        if f_AB is None or f_BC is None:
            frames = None  # an unlabelled operand: labels dropped, never invented
        elif f_AB[1] == f_BC[0]:
            frames = (f_AB[0], f_BC[1])
        else:
            frames = compose_frames(f_AB, f_BC)  # raises FrameError with the fix
        try:
            X_AC = cls._compose(self._m, other._m)
        except ValueError:
            raise batch_mismatch("compose", self.shape, other.shape) from None
        drift = self._drift + other._drift + PRODUCT_DRIFT
        if drift > DRIFT_LIMIT:  # the error can have grown: one cheap correction
            X_AC = cls._renormalize(X_AC)
            drift = FRESH_DRIFT
        obj = object.__new__(cls)
        obj._m, obj._frames, obj._drift = X_AC, frames, drift
        return obj

    def apply(self, points: Any) -> Any:
        """Map points ``(..., k)`` from B to A (k = 2 or 3, broadcasting the batch).

        :class:`Points` / :class:`Vectors` are checked to be expressed in B and come back in A;
        rigid transforms rotate :class:`Vectors` only (free vectors are not translated).
        """
        cls = type(self)
        if isinstance(points, _Located):
            frame = map_frame(self._frames, points)
            act: Callable[[np.ndarray, np.ndarray], np.ndarray] = cls._act
            if type(points) is Vectors and cls._n != cls._rot_n:  # free vectors: rotated only
                act = cls._act_vectors
            p = points.coords(cls._rot_n)
            try:
                return type(points)._wrap(act(self._m, p), frame)
            except ValueError:
                raise batch_mismatch("apply", self.shape, p.shape[:-1]) from None
        p_B = as_array(points, (cls._rot_n,), cls._point_name)
        try:
            return cls._act(self._m, p_B)
        except ValueError:
            raise batch_mismatch("apply", self.shape, p_B.shape[:-1]) from None

    def _rot(self) -> np.ndarray:
        k = self._rot_n
        return self._m if self._n == k else self._m[..., :k, :k]

    def angle_to(self: G, other: G) -> np.ndarray:
        """Angle ``(...)`` of the relative rotation (``self⁻¹ other``'s rotation), in ``[0, π]``."""
        check_same_group(self, other, "angle_to()")
        same_frames(self._frames, other._frames, "measure the angle between")
        _broadcast("measure angles between", self.shape, other.shape)
        return type(self)._angle(np.matmul(np.swapaxes(self._rot(), -1, -2), other._rot()))

    def interpolate(
        self: G, other: G, t: Any, *, method: str = "decoupled", extrapolate: bool = False
    ) -> G:
        """The path ``self → other`` at ``t (...)`` (0 → self, 1 → other), broadcasting.

        ``method="decoupled"``: the rotation by slerp (shortest arc), a translation linearly.
        ``method="screw"``: the group's geodesic ``X0 exp(t log(X0⁻¹ X1))`` (ScLERP for SE3: one
        constant twist, the origin moves on a helix); for SO2/SO3 the two are the same slerp.
        ``t`` outside ``[0, 1]`` is refused unless ``extrapolate=True`` (as scipy's ``Slerp``
        refuses it); NaN ``t`` gives NaN elements. Labels: same reference frame required.
        """
        check_same_group(self, other, "interpolate()")
        if type(method) is not str or method not in self._interpolation_methods:
            raise InputError(
                f"unknown interpolation method {method!r}; valid: "
                + ", ".join(map(repr, self._interpolation_methods))
            )
        screw = method == "screw" and self._n != self._rot_n
        return self._interpolate(other, t, extrapolate, "interpolate", screw)

    def _interpolate(
        self: G, other: G, t: Any, extrapolate: bool, what: str, screw: bool = False
    ) -> G:
        frames = same_frames(self._frames, other._frames, what)
        batch = _broadcast(what, self.shape, other.shape)
        tt = interpolation_t(t, batch, extrapolate, what)
        cls = type(self)
        k, n = self._rot_n, self._n
        if screw:  # X0 exp(t log(X0⁻¹ X1)): |ω| ≤ π, the shortest screw (as slerp's arc)
            d = cls._log(cls._compose(cls._inverse(self._m), other._m))
            return self._product(cls._compose(self._m, cls._exp(tt[..., None] * d)), frames)
        R = cls._slerp(self._rot(), other._rot(), tt)
        if n == k:
            return cls._unchecked(R, frames)
        p0, p1 = self._m[..., :k, k], other._m[..., :k, k]
        with np.errstate(invalid="ignore", over="ignore"):  # inf t or an inf p: NaN, quietly
            p = p0 + tt[..., None] * (p1 - p0)
        # R is finite or NaN throughout (t = ±inf): a NaN rotation makes the whole element NaN
        return cls._unchecked(cls._from_rt(R, p, checked=True), frames)


class RotationGroup(Group):
    """SO2 and SO3: ``slerp`` is their interpolation."""

    __slots__ = ()

    def slerp(self: G, other: G, t: Any, *, extrapolate: bool = False) -> G:
        """Geodesic interpolation ``self → other`` on the shortest arc at ``t (...)``
        (broadcasting); ``t`` outside ``[0, 1]`` refused unless ``extrapolate=True``."""
        check_same_group(self, other, "slerp()")
        return self._interpolate(other, t, extrapolate, "slerp")


class RigidGroup(Group):
    """SE2 and SE3: rotation and translation parts, free vectors."""

    __slots__ = ()
    _rotation_cls: ClassVar[type[RotationGroup]]

    @property
    def rotation(self) -> Any:
        """``R_AB`` as the rotation group's element, with the same labels."""
        return self._rotation_cls._unchecked(self._rot().copy(), self._frames, self._drift)

    @property
    def translation(self) -> np.ndarray:
        """``p_AB (..., k)``: B's origin expressed in A."""
        k = self._rot_n
        return self._m[..., :k, k].copy()

    def apply_vectors(self, vectors: Any) -> Any:
        """Free vectors ``(..., k)`` (directions, velocities): rotated only, ``v_A = R_AB v_B``."""
        if isinstance(vectors, Points):
            raise TypeError(
                "apply_vectors() rotates free vectors, got Points: use apply() for positions"
            )
        if isinstance(vectors, Vectors):
            return self.apply(vectors)
        cls = type(self)
        v_B = as_array(vectors, (cls._rot_n,), cls._point_name.replace("points", "vectors"))
        try:
            return cls._act_vectors(self._m, v_B)
        except ValueError:
            raise batch_mismatch("apply_vectors", self.shape, v_B.shape[:-1]) from None
