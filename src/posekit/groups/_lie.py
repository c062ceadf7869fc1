"""The Lie calculus, written once for SO2, SO3, SE2 and SE3 on each group's kernel hooks
(``_exp``, ``_log``, ``_hat``, ``_vee``, ``_adjoint``, ``_jac_*``: the ``posekit.ops.*_lie``
functions): ``exp``, ``log``, ``hat``, ``vee``, ``adjoint``, the Jacobians, ``plus`` (⊕) and
``minus`` (⊖) with their Jacobians.

Tangent vectors are ``(..., k)`` arrays (k = ``_dof``: SO2 1, SE2 3, SO3 3, SE3 6), rotation
first: SE3 ``(ω, v)``, SE2 ``(ω, vx, vy)`` (docs/conventions.md, "Tangent vectors"), or
:class:`~posekit.groups.twist.Twist` objects that carry the frame they are written in.

Jacobians of ⊕ and ⊖ follow manif (Solà, Deray, Atchuthan 2018, *A micro Lie theory*, §4):
every group-valued argument and result is perturbed on the **right** (locally), ``X ⊕ δ =
X exp(δ)``, whichever side the operation itself uses; so ``J = d(f(X ⊕ δ) ⊖ f(X)) / dδ``.
"""

from __future__ import annotations

import numbers
from typing import Any, TypeVar

import numpy as np

from posekit._array import as_array
from posekit._options import choice, flag
from posekit.errors import FrameError
from posekit.groups._base import (
    DRIFT_LIMIT,
    FRESH_DRIFT,
    PRODUCT_DRIFT,
    Frames,
    MatrixGroup,
    batch_mismatch,
    check_frames,
    check_same_group,
    same_frames,
)
from posekit.groups._labels import monogram
from posekit.groups.twist import Twist

__all__ = ["Lie", "matvec"]

L = TypeVar("L", bound="Lie")


def matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``A x`` for ``A (..., k, k)`` and ``x (..., k)``, broadcasting the batch."""
    return np.matmul(A, x[..., None])[..., 0]


def _side(side: str) -> bool:
    """True for ``"right"``, False for ``"left"``; InputError otherwise."""
    return choice(side, "side", ("right", "left")) == "right"


def _same_body(left: Frames | None, right: Frames | None) -> None:
    """FrameError unless the body frames agree (``log(X Y⁻¹)`` composes ``X @ Y.inv()``)."""
    if left is not None and right is not None and left[1] != right[1]:
        raise FrameError(
            f"cannot subtract {monogram(left)} and {monogram(right)} on the left: log(X Y⁻¹) "
            f"is {monogram(left)} @ {monogram((right[1], right[0]))}, and the inner frames "
            f"{left[1]!r} and {right[1]!r} differ; poses of one body (or side='right' for "
            f"poses in one reference frame)"
        )


class Lie(MatrixGroup):
    """exp/log, hat/vee, the adjoint, the Jacobians and ⊕/⊖ on the group's hooks."""

    __slots__ = ()

    # --- tangent vectors ---------------------------------------------------------------
    @classmethod
    def _tangent(cls, xi: Any) -> np.ndarray:
        """``xi`` as float64 ``(..., k)``; SO2 also takes one angle as a number."""
        k = cls._dof
        if type(xi) is np.ndarray and xi.dtype == np.float64 and xi.shape[-1:] == (k,):
            return xi  # the common case, without building the error message's name
        if k == 1 and type(xi) in (float, int):  # not a bool: as_array refuses it below
            try:
                return np.array([float(xi)])
            except OverflowError:  # an int beyond float64: as_array below says so
                pass
        if k == 1 and (
            (isinstance(xi, numbers.Real) and not isinstance(xi, bool))
            or (type(xi) is np.ndarray and xi.ndim == 0)
        ):
            xi = np.reshape(np.asarray(xi), (1,))  # numpy scalars, 0-d arrays: one angle
        return as_array(xi, (k,), f"{cls.__name__} tangent vectors")

    def _twist(self, delta: Any, frame: str | None) -> np.ndarray:
        """The coordinates of ``delta``; a :class:`Twist` is checked to be in ``frame``."""
        if isinstance(delta, Twist):
            if frame is not None and delta.frame is not None and delta.frame != frame:
                raise FrameError(
                    f"expected a twist expressed in {frame!r} (this side of "
                    f"{self._label()}), got one in {delta.frame!r}"
                )
            delta = delta._xi
        return type(self)._tangent(delta)

    @classmethod
    def exp(cls: type[L], xi: Any, *, frames: Frames | None = None) -> L:
        """``exp(ξ)``: tangent vectors ``(..., k)`` -> elements (exact near 0 and π)."""
        m = cls._exp(cls._tangent(xi))
        return cls._unchecked(m, None if frames is None else check_frames(frames))

    def log(self) -> np.ndarray:
        """``log(X)`` ``(..., k)``: rotation angle in ``[0, π]`` (SO2/SE2: ``(−π, π]``);
        ``exp(X.log()) == X`` for every ``X`` (at π: one valid representative)."""
        return type(self)._log(self._m)

    @classmethod
    def hat(cls, xi: Any) -> np.ndarray:
        """Tangent vectors ``(..., k)`` -> Lie algebra matrices ``(..., n, n)``."""
        return cls._hat(cls._tangent(xi))

    @classmethod
    def vee(cls, m: Any) -> np.ndarray:
        """Lie algebra matrices ``(..., n, n)`` -> tangent vectors ``(..., k)``."""
        return cls._vee(as_array(m, (cls._n, cls._n), f"{cls.__name__} algebra matrices"))

    # --- the adjoint -------------------------------------------------------------------
    def adjoint(self, twist: Any = None) -> Any:
        """``Ad(X) (..., k, k)`` with ``Ad(X) ξ = vee(X hat(ξ) X⁻¹)``; with a ``twist``, the
        moved twist ``Ad(X_AB) ξ_B = ξ_A`` (a :class:`Twist` in B comes back in A)."""
        cls = type(self)
        A = cls._adjoint(self._m)
        if twist is None:
            return A
        frame = twist.expressed_in(self._frames) if isinstance(twist, Twist) else None
        xi = cls._tangent(twist._xi if isinstance(twist, Twist) else twist)
        try:
            out = matvec(A, xi)
        except ValueError:
            raise batch_mismatch("move twists", self.shape, xi.shape[:-1]) from None
        return Twist._wrap(out, frame) if isinstance(twist, Twist) else out

    # --- Jacobians of exp ----------------------------------------------------------------
    @classmethod
    def jac_right(cls, xi: Any) -> np.ndarray:
        """``J_r(ξ) (..., k, k)``: ``exp(ξ + δ) ≈ exp(ξ) exp(J_r(ξ) δ)``."""
        return cls._jac_right(cls._tangent(xi))

    @classmethod
    def jac_left(cls, xi: Any) -> np.ndarray:
        """``J_l(ξ) = J_r(−ξ) (..., k, k)``: ``exp(ξ + δ) ≈ exp(J_l(ξ) δ) exp(ξ)``."""
        return cls._jac_left(cls._tangent(xi))

    @classmethod
    def jac_right_inv(cls, xi: Any) -> np.ndarray:
        """``J_r(ξ)⁻¹ (..., k, k)``: ``log(exp(ξ) exp(δ)) ≈ ξ + J_r⁻¹(ξ) δ``; undefined at
        rotation angles ``2πk`` (k ≥ 1), exact for every ``log`` output."""
        return cls._jac_right_inv(cls._tangent(xi))

    @classmethod
    def jac_left_inv(cls, xi: Any) -> np.ndarray:
        """``J_l(ξ)⁻¹ (..., k, k)``: ``log(exp(δ) exp(ξ)) ≈ ξ + J_l⁻¹(ξ) δ``; undefined at 2πk."""
        return cls._jac_left_inv(cls._tangent(xi))

    # --- ⊕ and ⊖ ------------------------------------------------------------------------
    def _product(self: L, m: np.ndarray, frames: Frames | None) -> L:
        drift = self._drift + FRESH_DRIFT + PRODUCT_DRIFT
        if drift > DRIFT_LIMIT:
            m, drift = type(self)._renormalize(m), FRESH_DRIFT
        return type(self)._unchecked(m, frames, drift)

    def plus(self: L, delta: Any, side: str = "right", *, jacobians: bool = False) -> Any:
        """``X ⊕ δ``: ``X exp(δ)`` (``side="right"``, δ in the body frame B of ``X_AB``) or
        ``exp(δ) X`` (``"left"``, δ in the reference frame A); labels kept.

        ``jacobians=True`` returns ``(Y, J_Y_X, J_Y_δ)`` ``(..., k, k)`` (right perturbations,
        manif): right ``Ad(exp δ)⁻¹, J_r(δ)``; left ``I, Ad(X)⁻¹ J_r(δ)``.
        """
        cls, right, jacobians = type(self), _side(side), flag(jacobians, "jacobians")
        f = self._frames
        d = self._twist(delta, None if f is None else f[1] if right else f[0])
        E = cls._exp(d)
        try:
            m = cls._compose(self._m, E) if right else cls._compose(E, self._m)
        except ValueError:
            raise batch_mismatch("add tangent vectors to", self.shape, d.shape[:-1]) from None
        Y = self._product(m, f)
        if not jacobians:
            return Y
        batch, k = m.shape[:-2], cls._dof
        if right:
            J_X = cls._adjoint(cls._inverse(E))  # Ad(exp δ)⁻¹ = Ad(exp(δ)⁻¹)
            J_d = cls._jac_right(d)
        else:
            J_X = np.eye(k)
            J_d = np.matmul(cls._adjoint(cls._inverse(self._m)), cls._jac_right(d))
        shape = batch + (k, k)
        return Y, np.broadcast_to(J_X, shape).copy(), np.broadcast_to(J_d, shape).copy()

    def minus(self: L, other: L, side: str = "right", *, jacobians: bool = False) -> Any:
        """``X ⊖ Y`` ``(..., k)``: ``log(Y⁻¹ X)`` (``side="right"``, in the body frame) or
        ``log(X Y⁻¹)`` (``"left"``, in the reference frame); ``Y ⊕ (X ⊖ Y) = X``.

        ``jacobians=True`` returns ``(τ, J_τ_X, J_τ_Y)`` (right perturbations, manif): right
        ``J_r⁻¹(τ), −J_l⁻¹(τ)``; left ``J_r⁻¹(τ) Ad(Y), −J_r⁻¹(τ) Ad(Y)``. Labelled poses must
        share the reference frame (right: ``Y_AC⁻¹ X_AB``) or the body frame (left:
        ``X_AB Y_CB⁻¹``), as the composition inside does; FrameError otherwise.
        """
        cls, right, jacobians = type(self), _side(side), flag(jacobians, "jacobians")
        check_same_group(self, other, "minus()")
        if right:  # Y_AC⁻¹ X_AB = X_CA X_AB: one reference frame (A), the bodies may differ
            same_frames(self._frames, other._frames, "subtract")
        else:  # X_AB Y_CB⁻¹ = X_AB X_BC: one body frame (B), as `@` checks it
            _same_body(self._frames, other._frames)
        X, Y = self._m, other._m
        try:
            D = cls._compose(cls._inverse(Y), X) if right else cls._compose(X, cls._inverse(Y))
        except ValueError:
            raise batch_mismatch("subtract", self.shape, other.shape) from None
        tau = cls._log(D)
        if not jacobians:
            return tau
        Jinv = cls._jac_right_inv(tau)
        if right:  # J_l⁻¹(τ) = J_r⁻¹(τ) Ad(exp τ)⁻¹ and exp τ = D: one Jacobian, not two
            J_X, J_Y = Jinv, -np.matmul(Jinv, cls._adjoint(cls._inverse(D)))
        else:
            J_X = np.matmul(Jinv, cls._adjoint(Y))
            J_Y = -J_X
        return tau, J_X, np.broadcast_to(J_Y, J_X.shape).copy()
