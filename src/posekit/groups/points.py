"""Points and free vectors that know the frame they are expressed in (3D ``(..., 3)`` or
planar ``(..., 2)``).

``Points`` are positions (translated by a transform); ``Vectors`` are free vectors —
directions, velocities, differences of points — (only rotated). The types make the lecture's
distinction hard to get wrong: ``X_AB.apply(Points(p, "B"))`` gives ``Points(..., "A")``,
``X_AB.apply(Vectors(v, "B"))`` rotates only, and expressing either in the wrong frame raises
:class:`~posekit.errors.FrameError`. Affine rules: point − point = vector, point ± vector = point.
"""

from __future__ import annotations

from typing import Any, TypeVar

import numpy as np

from posekit._array import Batched, as_array, index_rows, real_array
from posekit.errors import FrameError, InputError
from posekit.ops import vec

__all__ = ["Points", "Vectors"]

P = TypeVar("P", bound="_Located")

#: ``a - b`` subtracts b *from* a, ``a + b`` adds b *to* a: messages name b first.
_PREPOSITION = {"subtract": "from", "add": "to"}


class _Located(Batched):
    __slots__ = ("_frame", "_xyz")
    _what = "points"
    __array_ufunc__ = None

    def __init__(self, xyz: Any, frame: str | None = None):
        if frame is not None and (not isinstance(frame, str) or not frame):
            raise TypeError(f"expected frame as a non-empty string or None, got {frame!r}")
        a = real_array(xyz, self._what, (3,))  # ragged, text, bools, Points: says what came
        if a.ndim == 0 or a.shape[-1] not in (2, 3):
            column = a.ndim >= 2 and a.shape[-2] in (2, 3)
            hint = " (vectors are rows; for columns swap the last two axes)" if column else ""
            raise InputError(
                f"expected {self._what} of shape (..., 3) or (..., 2), got {a.shape}{hint}"
            )
        self._xyz = np.array(a, dtype=np.float64, copy=True)
        self._frame = None if frame is None else str.__str__(frame)  # np.str_, Enum: plain

    @classmethod
    def _wrap(cls: type[P], xyz: np.ndarray, frame: str | None) -> P:
        obj = object.__new__(cls)
        obj._xyz = xyz
        obj._frame = frame
        return obj

    def coords(self, dim: int) -> np.ndarray:
        """The coordinates, checked to be ``dim``-dimensional (for transforms of that dimension):
        a read-only view (``xyz`` gives a copy to write into)."""
        if self._xyz.shape[-1] != dim:
            raise InputError(
                f"expected {dim}D {self._what} of shape (..., {dim}), got shape {self._xyz.shape}"
            )
        view = self._xyz.view()
        view.flags.writeable = False  # the stored coordinates: never written through
        return view

    @property
    def xyz(self) -> np.ndarray:
        """A copy of the coordinates ``(..., 3)`` (or ``(..., 2)``, planar)."""
        return self._xyz.copy()

    @property
    def frame(self) -> str | None:
        """The frame these coordinates are expressed in (None: unlabelled)."""
        return self._frame

    @property
    def shape(self) -> tuple[int, ...]:
        """Batch shape."""
        return self._xyz.shape[:-1]

    def __len__(self) -> int:
        if self._xyz.ndim == 1:
            raise TypeError(f"len() of a single {type(self).__name__[:-1].lower()}")
        return self._xyz.shape[0]

    def __getitem__(self: P, index: Any) -> P:
        if self._xyz.ndim == 1:
            raise TypeError(
                f"a single {type(self).__name__[:-1].lower()} cannot be indexed (batch shape ())"
            )
        label = f"{type(self).__name__} of batch shape {self.shape}"
        return type(self)._wrap(index_rows(self._xyz, index, label, self.shape), self._frame)

    def _same_frame(self, other: _Located, op: str) -> str | None:
        if self._frame is not None and other._frame is not None and self._frame != other._frame:
            from posekit.groups._labels import written_out  # (it imports this module)

            raise FrameError(
                f"cannot {op} {other._what} in {other._frame!r} {_PREPOSITION[op]} {self._what} "
                f"in {self._frame!r}{written_out(other._frame, self._frame)}: express both in "
                "one frame first"
            )
        return self._frame if other._frame is not None else None

    def _op(self, other: _Located, what: str, sub: bool) -> tuple[np.ndarray, str | None]:
        """``self ∓ other`` coordinates (dimensions and batch shapes checked) and the frame."""
        frame = self._same_frame(other, what)
        a, b = self._xyz, other._xyz
        try:
            if a.shape[-1] != b.shape[-1]:
                raise ValueError
            return (a - b if sub else a + b), frame
        except ValueError:
            raise InputError(
                f"cannot {what} {other._what} of shape {b.shape} {_PREPOSITION[what]} "
                f"{self._what} of shape {a.shape}: the batch shapes must broadcast and the "
                "dimensions (2 or 3) agree"
            ) from None

    def __eq__(self, other: object) -> Any:
        """Elementwise ``(...)``: same kind, frames that agree, coordinates equal (exactly)."""
        if type(other) is not type(self) or not isinstance(other, _Located):
            return NotImplemented
        try:
            shape = np.broadcast_shapes(self.shape, other.shape)
        except ValueError:
            raise InputError(
                f"cannot compare batches of shapes {self.shape} and {other.shape}"
            ) from None
        differ = (
            self._frame is not None and other._frame is not None and self._frame != other._frame
        )
        if differ or self._xyz.shape[-1] != other._xyz.shape[-1]:  # other frame, other dimension
            return False if shape == () else np.zeros(shape, dtype=bool)
        eq = np.all(self._xyz == other._xyz, axis=-1)
        return bool(eq) if eq.ndim == 0 else eq

    def __ne__(self, other: object) -> Any:
        eq = self.__eq__(other)
        return (
            eq
            if eq is NotImplemented
            else np.logical_not(eq)
            if isinstance(eq, np.ndarray)
            else not eq
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        where = f", frame={self._frame!r}" if self._frame is not None else ""
        xyz = np.array2string(self._xyz, precision=6, suppress_small=True, separator=", ")
        return f"{type(self).__name__}({xyz}{where})"


class Points(_Located):
    """Positions ``(..., 3)`` or ``(..., 2)`` expressed in ``frame``; transforms rotate *and*
    translate them."""

    __slots__ = ()
    _what = "points"

    def __sub__(self, other: Any) -> Any:
        if isinstance(other, Points):
            return Vectors._wrap(*self._op(other, "subtract", True))
        if isinstance(other, Vectors):
            return Points._wrap(*self._op(other, "subtract", True))
        return NotImplemented

    def __add__(self, other: Any) -> Any:
        if isinstance(other, Vectors):
            return Points._wrap(*self._op(other, "add", False))
        return NotImplemented


class Vectors(_Located):
    """Free vectors ``(..., 3)`` or ``(..., 2)`` (directions, velocities) in ``frame``; transforms
    only rotate them."""

    __slots__ = ()
    _what = "vectors"

    def __add__(self, other: Any) -> Any:
        if isinstance(other, Vectors):
            return Vectors._wrap(*self._op(other, "add", False))
        if isinstance(other, Points):
            return Points._wrap(*self._op(other, "add", False))
        return NotImplemented

    def __sub__(self, other: Any) -> Any:
        if isinstance(other, Vectors):
            return Vectors._wrap(*self._op(other, "subtract", True))
        return NotImplemented

    def __neg__(self) -> Vectors:
        return Vectors._wrap(-self._xyz, self._frame)

    def __mul__(self, k: Any) -> Any:
        """Scaled by ``k (...)``: one factor per vector, broadcasting against the batch."""
        if isinstance(k, _Located):
            return NotImplemented
        s = as_array(k, (), "scale factors")
        try:
            return Vectors._wrap(self._xyz * s[..., None], self._frame)
        except ValueError:
            raise InputError(
                f"cannot scale vectors of batch shape {self.shape} by factors of shape "
                f"{s.shape}: the shapes must broadcast (one factor per vector)"
            ) from None

    __rmul__ = __mul__

    def __truediv__(self, k: Any) -> Any:
        """Divided by ``k (...)`` (a displacement over a time step is a velocity), as ``*``
        broadcasts; a zero factor gives inf or NaN, as numpy's division, without a warning."""
        if isinstance(k, _Located):
            return NotImplemented
        s = as_array(k, (), "divisors")
        try:
            with np.errstate(divide="ignore", invalid="ignore"):
                return Vectors._wrap(self._xyz / s[..., None], self._frame)
        except ValueError:
            raise InputError(
                f"cannot divide vectors of batch shape {self.shape} by divisors of shape "
                f"{s.shape}: the shapes must broadcast (one divisor per vector)"
            ) from None

    def norm(self) -> np.ndarray:
        """Euclidean length ``(...)``, without overflow or underflow (``ops.vec.norm``)."""
        return vec.norm(self._xyz)
