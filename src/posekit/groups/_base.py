"""What every group object shares: one immutable matrix batch ``(..., n, n)`` plus optional
frame labels ``(reference, body)`` (rules in :mod:`posekit.groups._labels`, re-exported here);
batch indexing, labels, repr, comparison, the kernel slots and the drift bound.
"""

from __future__ import annotations

from typing import Any, ClassVar, TypeGuard, TypeVar

import numpy as np

from posekit._array import Batched, check_atol, index_reason, rounded
from posekit._options import flag
from posekit.errors import FrameError, InputError
from posekit.groups._batch import batch_mismatch, batch_shape
from posekit.groups._batch import check_broadcast as _check_broadcast
from posekit.groups._checks import check_bottom_row
from posekit.groups._labels import (
    Frames,
    arrow,
    check_frames,
    compose_frames,
    frames_from_parts,
    map_frame,
    monogram,
    same_frames,
)
from posekit.groups.points import _Located
from posekit.groups.twist import Twist

try:  # numpy >= 1.25
    from numpy.exceptions import AxisError
except ImportError:  # numpy 1.24, pyproject's floor: the same class, at the top level only
    AxisError = np.AxisError  # type: ignore[misc,attr-defined]  # noqa: NPY201

G = TypeVar("G", bound="MatrixGroup")

__all__ = [
    "EQ_ATOL",
    "Frames",
    "MatrixGroup",
    "batch_mismatch",
    "batch_shape",
    "check_bottom_row",
    "check_frames",
    "check_same_group",
    "compose_frames",
    "frames_from_parts",
    "is_point_operand",
    "map_frame",
    "monogram",
    "path_drift",
    "same_frames",
    "same_group",
]


def is_point_operand(x: Any) -> bool:
    """What ``group @ x`` may apply to: located points/vectors or arrays with at least one axis
    (a ragged list or a Twist too: ``apply`` then says what is wrong with it and what to use)."""
    if isinstance(x, _Located | Twist):
        return True
    try:
        return not isinstance(x, MatrixGroup) and np.ndim(x) >= 1
    except ValueError:  # numpy's "inhomogeneous shape"
        return True


def same_group(a: MatrixGroup, b: Any) -> TypeGuard[MatrixGroup]:
    """Whether ``b`` is an element of ``a``'s group: the same class, or a user's subclass of
    the same posekit group (``class MyPose(SE3)`` is an SE3: it composes and compares with
    one; ``type(b) is type(a)`` refused ``MyPose @ SE3`` and made ``==`` silently False)."""
    return type(b) is type(a) or (isinstance(b, MatrixGroup) and b._group is a._group)


def check_same_group(a: MatrixGroup, b: Any, what: str) -> None:
    """TypeError unless ``b`` is the same group as ``a``."""
    if not same_group(a, b):
        raise TypeError(f"{what} needs another {type(a).__name__}, got {type(b).__name__}")


#: Per-entry tolerance of ``==`` between group elements.
EQ_ATOL = 1e-12


#: Drift bookkeeping (issue #10 §2). Every element carries ``_drift``, an upper estimate of
#: ``max |RᵀR − I|`` of its rotation block in units of EPS. Fresh elements (from a kernel, or
#: accepted by ``from_matrix`` below ``PROJECT_ABOVE`` = 8 EPS) start at FRESH_DRIFT; a product
#: adds both operands' drift plus PRODUCT_DRIFT (first order: ``(AB)ᵀAB − I = Bᵀ(AᵀA − I)B +
#: (BᵀB − I)``, plus the rounding of one matmul); above DRIFT_LIMIT (256 EPS ≈ 5.7e-14) the
#: product's rotation block is re-orthonormalised (one Newton step, error ``e → ~e²``) and its
#: drift reset. So a stored rotation stays within ~6e-14 of orthonormal after any sequence of
#: products, at the price of one correction every ~20 sequential products or every 5th squaring
#: (docs/performance.md).
FRESH_DRIFT = 8
PRODUCT_DRIFT = 4
DRIFT_LIMIT = 256


def path_drift(keyframes: int) -> int:
    """The drift bound of a point on a path (slerp, spline, screw) through keyframes whose bound
    is ``keyframes``: a keyframe times a fresh exponential, ``R_k exp(u φ)``, and at its own
    time the keyframe's matrix itself. (Marked fresh, a keyframe rebuilt from the path's value
    after every few squarings hid its drift from the products: ``|RᵀR − I|`` grew to 1.)"""
    return keyframes + FRESH_DRIFT + PRODUCT_DRIFT


def transpose(R: np.ndarray) -> np.ndarray:
    """``Rᵀ (..., n, n)`` as a fresh contiguous array (the inverse of a rotation)."""
    return np.swapaxes(R, -1, -2).copy()


def _equal_one(a: list[list[float]], b: list[list[float]], homogeneous: bool) -> bool:
    """``==`` of one pair of matrices (rows), the rule of :meth:`MatrixGroup.__eq__`: every
    entry within ``EQ_ATOL``, a homogeneous translation within ``EQ_ATOL · max(1, |p|, |q|)``
    (the bottom-right 1 not compared); NaN is never equal."""
    k = len(a) - 1 if homogeneous else len(a)  # the columns compared within EQ_ATOL
    for i, (r, q) in enumerate(zip(a, b, strict=True)):
        for x, y in zip(r[:k], q[:k], strict=True):
            if not abs(x - y) <= EQ_ATOL:
                return False
        if homogeneous and i < k:
            x, y = r[k], q[k]
            if not abs(x - y) <= EQ_ATOL * max(1.0, abs(x), abs(y)):
                return False
    return True


class MatrixGroup(Batched):
    """Base of SO2, SO3, SE2, SE3: a batch of ``(n, n)`` matrices, immutable, optionally labelled.

    Each group supplies its minimum as ``ops`` kernels in class attributes; the base writes the
    derived API once (``@``, :meth:`inv`, :meth:`apply`, frame labels, :meth:`angle_to`,
    :meth:`interpolate`, drift control). Kernels (all on plain ndarrays, broadcasting):

    - ``_compose(a, b) -> ab``, ``_inverse(a) -> a⁻¹`` (fresh array), ``_act(a, p) -> a·p``
      on ``(..., _rot_n)`` points, ``_act_vectors`` (free vectors: rotated only; rigid groups);
    - ``_renormalize(m) -> m`` with the rotation block re-orthonormalised (may write in place);
    - ``_from_rt(R, t, checked=)`` (rigid groups): the element ``[[R, t], [0, 1]]``;
    - ``_slerp(R0, R1, t)`` (geodesic of the rotation blocks), ``_angle(R) -> (...)`` angle;
    - Lie hooks (the ``posekit.ops.*_lie`` kernels; the methods on them are in ``_lie.py``):
      ``_exp``, ``_log``, ``_hat``, ``_vee``, ``_adjoint``, ``_jac_left``, ``_jac_right``,
      ``_jac_left_inv``, ``_jac_right_inv``; ``_dof`` is the tangent size.
    """

    __slots__ = ("_drift", "_frames", "_m")
    _n: ClassVar[int]
    _rot_n: ClassVar[int]  # size of the rotation block (n for SO, n − 1 for SE)
    _dof: ClassVar[int]  # tangent dimension: SO2 1, SE2 3, SO3 3, SE3 6
    _point_name: ClassVar[str]  # what apply() calls its argument in errors
    _group: ClassVar[type[MatrixGroup]]  # the posekit group (SO2 ... SE3); a subclass keeps it
    _m: np.ndarray
    _frames: Frames | None
    _drift: int
    __array_ufunc__ = None  # make ``ndarray @ group`` defer to us (and fail clearly)

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "_n" in cls.__dict__:  # a group (SO2, SE2, SO3, SE3); a user's subclass inherits it
            cls._group = cls

    # --- each group's minimum: ops kernels, assigned as staticmethods by the subclasses ---
    @staticmethod
    def _compose(a: np.ndarray, b: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def _inverse(a: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def _act(a: np.ndarray, p: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def _act_vectors(a: np.ndarray, v: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError  # rigid groups only (rotations act on vectors as on points)

    @staticmethod
    def _renormalize(m: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def _from_rt(R: np.ndarray, t: np.ndarray, /, *, checked: bool = False) -> np.ndarray:
        raise NotImplementedError  # rigid groups only: [[R, t], [0, 1]] (the NaN rule of from_rt)

    @staticmethod
    def _slerp(R0: np.ndarray, R1: np.ndarray, t: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def _angle(R: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    # --- Lie hooks (each group assigns its ops.*_lie kernels; the methods are in _lie.py) ---
    @staticmethod
    def _exp(xi: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def _log(m: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def _hat(xi: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def _vee(m: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def _adjoint(m: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def _jac_left(xi: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def _jac_right(xi: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def _jac_left_inv(xi: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def _jac_right_inv(xi: np.ndarray, /) -> np.ndarray:
        raise NotImplementedError

    def _copy_of(self, other: MatrixGroup, frames: Any) -> None:
        """``Group(other)`` (the copy constructor of an immutable object): ``other``'s elements
        and drift bound, its labels unless ``frames=`` is given (both given and different is a
        FrameError, as for a transform built from a labelled rotation)."""
        self._m, self._drift = other._m, other._drift
        self._frames = frames_from_parts(other._frames, frames, type(other).__name__)

    @classmethod
    def _unchecked(
        cls: type[G], m: np.ndarray, frames: Frames | None = None, drift: int = FRESH_DRIFT
    ) -> G:
        """Wrap a fresh float64 ``(..., n, n)`` array without validation (library internals);
        ``drift``: the bound on its orthonormality error in EPS (see :data:`DRIFT_LIMIT`)."""
        obj = object.__new__(cls)
        obj._m = m
        obj._frames = frames
        obj._drift = drift
        return obj

    @classmethod
    def identity(
        cls: type[G], shape: int | tuple[int, ...] = (), *, frames: Frames | None = None
    ) -> G:
        """Identity elements of batch ``shape`` (``()`` for one)."""
        if type(shape) is tuple and not shape and frames is None:  # one, unlabelled: 4x faster
            return cls._unchecked(np.eye(cls._n), None, 0)
        shape = batch_shape(shape)
        eye = np.broadcast_to(np.eye(cls._n), shape + (cls._n, cls._n)).copy()
        return cls._unchecked(eye, check_frames(frames), 0)

    @classmethod
    def stack(cls: type[G], elements: Any, axis: int = 0) -> G:
        """Stack elements (or batches) of this group along a new batch axis; labels must agree."""
        return cls._join(elements, np.stack, "stack", axis)

    @classmethod
    def concatenate(cls: type[G], batches: Any, axis: int = 0) -> G:
        """Join batches of this group along an existing batch axis; labels must agree.

        Single elements (batch shape ``()``) are stacked, as scipy's ``concatenate`` does:
        ``SO3.concatenate([a, b])`` has shape ``(2,)``; a mix of elements and batches is refused.
        """
        items = list(batches) if not isinstance(batches, MatrixGroup) else [batches]
        if items and all(isinstance(e, MatrixGroup) and e._m.ndim == 2 for e in items):
            return cls._join(items, np.stack, "concatenate", axis)
        return cls._join(items, np.concatenate, "concatenate", axis)

    @classmethod
    def _join(cls: type[G], elements: Any, join: Any, what: str, axis: int) -> G:
        items = list(elements)
        if not items or not all(
            isinstance(e, MatrixGroup) and e._group is cls._group for e in items
        ):
            raise TypeError(f"{cls.__name__}.{what}() needs a non-empty sequence of {cls.__name__}")
        frames = {e._frames for e in items}
        if len(frames) > 1:
            names = sorted("unlabelled" if f is None else monogram(f) for f in frames)
            raise FrameError(
                f"cannot {what} elements with different frames: {', '.join(names)} (a batch "
                "has one pair of labels: relabel with .with_frames(...) first)"
            )
        nd = items[0]._m.ndim - 2  # batch rank (stack adds one axis, concatenate needs one)
        rank = nd + 1 if join is np.stack else nd
        if rank == 0:
            raise InputError(
                f"cannot {what} single elements with batches: use {cls.__name__}.stack() "
                "for elements, or reshape the elements to batch shape (1,) first"
            )
        if not -rank <= axis < rank:
            raise AxisError(
                f"{what}: axis {axis} is out of bounds for {rank} batch axes (the matrix axes do not count)"
            )
        ax = axis if axis >= 0 else axis - 2  # batch axes only: the matrix axes stay last
        try:
            joined = join([e._m for e in items], axis=ax)
        except ValueError:
            shapes = ", ".join(str(e.shape) for e in items)
            raise InputError(
                f"cannot {what} batches of shapes {shapes} along axis {axis}"
            ) from None
        return cls._unchecked(joined, items[0]._frames, max(e._drift for e in items))

    def reshape(self: G, *shape: Any) -> G:
        """The same elements in a new batch shape (like ``ndarray.reshape``)."""
        new = batch_shape(shape[0] if len(shape) == 1 else shape, unknown=True)
        try:
            m = self._m.reshape(new + self._m.shape[-2:])
        except ValueError:
            raise InputError(f"cannot reshape a batch of shape {self.shape} into {new}") from None
        return type(self)._unchecked(m, self._frames, self._drift)

    # --- batch behaviour ---------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, ...]:
        """Batch shape (``()`` for a single element)."""
        return self._m.shape[:-2]

    def __len__(self) -> int:
        if self._m.ndim == 2:
            raise TypeError(f"len() of a single {type(self).__name__} (batch shape ())")
        return self._m.shape[0]

    def __getitem__(self: G, index: Any) -> G:
        if self._m.ndim == 2:
            raise TypeError(f"a single {type(self).__name__} cannot be indexed (batch shape ())")
        idx = index if isinstance(index, tuple) else (index,)
        try:
            m = self._m[idx + (slice(None), slice(None))]
        except IndexError as exc:  # numpy counts the matrix axes in "too many indices"
            raise IndexError(
                f"cannot index a {type(self).__name__} batch of shape {self.shape} with "
                f"{index!r} ({index_reason(exc, len(self.shape), 'matrix axes are')})"
            ) from exc
        return type(self)._unchecked(m, self._frames, self._drift)

    def __iter__(self: G) -> Any:
        for i in range(len(self)):
            yield self[i]

    # --- labels ------------------------------------------------------------------------
    @property
    def frames(self) -> Frames | None:
        """``(reference, body)`` or None: ``("A", "B")`` means this is ``X_AB`` = ``T_B^A``."""
        return self._frames

    def with_frames(self: G, reference: str | None, body: str | None = None) -> G:
        """The same transform labelled ``(reference, body)``; ``with_frames(None)`` drops labels."""
        frames = None if reference is None and body is None else check_frames((reference, body))
        return type(self)._unchecked(self._m, frames, self._drift)

    # --- matrices ----------------------------------------------------------------------
    def as_matrix(self, *, copy: bool = True) -> np.ndarray:
        """The ``(..., n, n)`` matrices: a copy, or with ``copy=False`` a read-only view of the
        stored ones (no allocation: a large batch's copy and its fresh pages cost 4x the
        conversion that made it, ``SO3.from_quat(q).as_matrix()`` of 10⁵, docs/performance.md)."""
        if copy is not True and not flag(copy, "copy"):
            view = self._m.view()
            view.flags.writeable = False
            return view
        return self._m.copy()

    def allclose(self, other: MatrixGroup, atol: float = 1e-9) -> bool:
        """True when every matrix entry agrees within ``atol`` (``q`` and ``−q`` agree) and the
        labels do not contradict (two labelled elements need the same frames)."""
        check_same_group(self, other, "allclose()")
        f, g = self._frames, other._frames
        if f is not None and g is not None and f != g:
            return False
        atol = check_atol(atol)
        if self._m.ndim == 2 == other._m.ndim:  # one pair: Python floats (np.allclose's
            return all(  # rule: equal infinities are close, NaN is not), 8x faster
                x == y or abs(x - y) <= atol
                for r, q in zip(self._m.tolist(), other._m.tolist(), strict=True)
                for x, y in zip(r, q, strict=True)
            )
        _check_broadcast("compare with allclose()", self.shape, other.shape)
        return bool(np.allclose(self._m, other._m, rtol=0.0, atol=atol))

    def __eq__(self, other: object) -> Any:
        """Elementwise ``(...)`` equality, labels agreeing: every rotation entry within ``EQ_ATOL``
        (1e-12) and every translation entry within ``EQ_ATOL · max(1, |p|)`` (so ECEF-sized
        translations compare as equal after a round trip). ``SO3.from_quat(q) ==
        SO3.from_quat(-q)`` is True. A bool for single elements."""
        if not isinstance(other, MatrixGroup) or (
            type(other) is not type(self) and other._group is not self._group
        ):
            return NotImplemented
        f, g = self._frames, other._frames
        if self._m.ndim == 2 == other._m.ndim:  # one pair: Python floats, 5x faster
            return (f is None or g is None or f == g) and _equal_one(
                self._m.tolist(), other._m.tolist(), self._n != self._rot_n
            )
        _check_broadcast("compare with ==", self.shape, other.shape)
        if f is not None and g is not None and f != g:
            shape = np.broadcast_shapes(self.shape, other.shape)
            return False if shape == () else np.zeros(shape, dtype=bool)
        with np.errstate(invalid="ignore", over="ignore"):
            diff = np.abs(self._m - other._m)
            if self._n == self._rot_n:  # a rotation: every entry within EQ_ATOL
                close = np.all(diff <= EQ_ATOL, axis=(-2, -1))
            else:  # homogeneous: the translation column within EQ_ATOL · max(1, |p|)
                p, q = np.abs(self._m[..., :-1, -1]), np.abs(other._m[..., :-1, -1])
                scale = np.maximum(1.0, np.maximum(p, q))
                close = np.all(diff[..., :, :-1] <= EQ_ATOL, axis=(-2, -1)) & np.all(
                    diff[..., :-1, -1] <= EQ_ATOL * scale, axis=-1
                )
        return bool(close) if close.ndim == 0 else close

    def __ne__(self, other: object) -> Any:
        eq = self.__eq__(other)
        return (
            eq
            if eq is NotImplemented
            else np.logical_not(eq)
            if isinstance(eq, np.ndarray)
            else not eq
        )

    __hash__ = None  # type: ignore[assignment]  # value types compared with a tolerance

    def _label(self) -> str:
        if self._frames is None:
            return type(self).__name__
        return f"{type(self).__name__}[{arrow(self._frames)}]"

    def __repr__(self) -> str:
        body = np.array2string(
            rounded(self._m), precision=6, suppress_small=True, separator=", ", threshold=200
        )
        if self._m.ndim == 2:
            return f"{self._label()}(\n{body})"
        return f"{self._label()}(shape={self.shape},\n{body})"

    def __reduce__(self) -> Any:
        # a user's subclass may have a __dict__ (its own attributes): it travels as the state
        state = getattr(self, "__dict__", None) or None
        return (type(self)._unchecked, (self._m, self._frames, self._drift), state)
