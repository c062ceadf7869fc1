"""``Twist``: tangent vectors (spatial velocities, small pose changes) that know their frame.

A twist of SE(3) is ``ξ (..., 6) = (ω, v)`` -- angular part first (docs/conventions.md,
"Tangent vectors"); of SE(2) ``(ω, vx, vy) (..., 3)``. ``frame`` names the frame whose
coordinates it is written in: ``X_AB.adjoint(Twist(xi_B, "B"))`` gives ``Twist(xi_A, "A")``
with ``xi_A = Ad(X_AB) xi_B``, and a twist in another frame raises
:class:`~posekit.errors.FrameError`. Plain arrays work everywhere too (unchecked frames).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit._array import Batched, as_array, index_rows, real_array, rounded
from posekit.errors import FrameError, InputError
from posekit.groups._labels import monogram, plain_name, written_out

__all__ = ["Twist"]

_WHAT = "twists of shape (..., k) (k = 1, 3 or 6)"


class Twist(Batched):
    """Tangent vectors ``(..., k)`` (k = 6 for SE3, 3 for SE2 / SO3, 1 for SO2) in ``frame``."""

    __slots__ = ("_frame", "_xi")
    __array_ufunc__ = None

    def __init__(self, xi: Any, frame: str | None = None):
        if frame is not None and (not isinstance(frame, str) or not frame):
            raise TypeError(f"expected frame as a non-empty string or None, got {frame!r}")
        a = real_array(xi, _WHAT)  # a Twist, a group element...: says what came
        k = a.shape[-1] if a.ndim else 0
        if k not in (1, 3, 6):  # SO2, SE2 / SO3, SE3
            raise InputError(f"expected {_WHAT}, got shape {a.shape}")
        self._xi = np.array(a, dtype=np.float64, copy=True)
        self._frame = None if frame is None else plain_name(frame)

    @classmethod
    def _wrap(cls, xi: np.ndarray, frame: str | None) -> Twist:
        obj = object.__new__(cls)
        obj._xi, obj._frame = xi, frame
        return obj

    @property
    def xi(self) -> np.ndarray:
        """A copy of the coordinates ``(..., k)``."""
        return self._xi.copy()

    @property
    def frame(self) -> str | None:
        """The frame the coordinates are expressed in (None: unlabelled)."""
        return self._frame

    @property
    def shape(self) -> tuple[int, ...]:
        """Batch shape (``()`` for one twist)."""
        return self._xi.shape[:-1]

    def __len__(self) -> int:
        if self._xi.ndim == 1:
            raise TypeError("len() of a single Twist (batch shape ())")
        return self._xi.shape[0]

    def __getitem__(self, index: Any) -> Twist:
        """The twists at ``index`` over the batch axes (as for the group objects), same frame."""
        if self._xi.ndim == 1:
            raise TypeError("a single Twist cannot be indexed (batch shape ())")
        xi = index_rows(self._xi, index, f"a Twist batch of shape {self.shape}", self.shape)
        return Twist._wrap(xi, self._frame)  # a view: no method writes into a Twist's array

    def __iter__(self) -> Any:
        for i in range(len(self)):
            yield self[i]

    def expressed_in(self, frames: tuple[str, str] | None) -> str | None:
        """The frame ``X_AB.adjoint`` maps this twist to: A (checked to be in B when both
        are labelled; FrameError otherwise)."""
        if frames is None or self._frame is None:
            return None
        if self._frame != frames[1]:
            raise FrameError(
                f"cannot move a twist expressed in {self._frame!r} with Ad({monogram(frames)}): "
                f"it takes twists in {frames[1]!r} to {frames[0]!r}"
            )
        return frames[0]

    # --- a vector space: twists in one frame add, and scale (``X.plus(twist * dt)``) ---
    def _scaled(self, k: Any, divide: bool) -> Twist:
        s = as_array(k, (), "divisors" if divide else "scale factors")
        try:
            with np.errstate(divide="ignore", invalid="ignore"):
                xi = self._xi / s[..., None] if divide else self._xi * s[..., None]
        except ValueError:
            raise InputError(
                f"cannot scale twists of batch shape {self.shape} by factors of shape "
                f"{s.shape}: the shapes must broadcast (one factor per twist)"
            ) from None
        return Twist._wrap(xi, self._frame)

    def __mul__(self, k: Any) -> Any:
        """Scaled by ``k (...)``: one factor, or one per twist (broadcasting)."""
        return NotImplemented if isinstance(k, Twist) else self._scaled(k, False)

    __rmul__ = __mul__

    def __truediv__(self, k: Any) -> Any:
        return NotImplemented if isinstance(k, Twist) else self._scaled(k, True)

    def __neg__(self) -> Twist:
        return Twist._wrap(-self._xi, self._frame)

    def __add__(self, other: Any) -> Any:
        return self._sum(other, "add", False)

    def __sub__(self, other: Any) -> Any:
        return self._sum(other, "subtract", True)

    def _sum(self, other: Any, what: str, sub: bool) -> Any:
        """``self ± other``: frames that agree (an unlabelled operand drops the label, as a
        composition does), one tangent size, batch shapes that broadcast."""
        if not isinstance(other, Twist):
            return NotImplemented
        f, g = self._frame, other._frame
        if f is not None and g is not None and f != g:
            raise FrameError(
                f"cannot {what} a twist in {g!r} and one in {f!r}{written_out(g, f)}: move "
                "one with X.adjoint(...) into the other's frame first"
            )
        a, b = self._xi, other._xi
        try:
            if a.shape[-1] != b.shape[-1]:
                raise ValueError
            xi = a - b if sub else a + b
        except ValueError:
            raise InputError(
                f"cannot {what} twists of shapes {a.shape} and {b.shape}: one tangent size "
                "(6 for SE3, 3 for SE2 / SO3, 1 for SO2) and batch shapes that broadcast"
            ) from None
        return Twist._wrap(xi, f if g is not None else None)

    def __eq__(self, other: object) -> Any:
        if not isinstance(other, Twist):
            return NotImplemented
        if self._frame != other._frame or self._xi.shape[-1] != other._xi.shape[-1]:
            return False
        try:
            return bool(np.allclose(self._xi, other._xi, rtol=0.0, atol=1e-12))
        except ValueError:
            raise InputError(
                f"cannot compare twists of batch shapes {self.shape} and {other.shape}"
            ) from None

    __hash__ = None  # type: ignore[assignment]

    def __reduce__(self) -> Any:
        # slots without __getstate__: pickle protocols 0 and 1 refused the default reduction
        return (Twist._wrap, (self._xi, self._frame))

    def __repr__(self) -> str:
        where = "" if self._frame is None else f", frame={self._frame!r}"
        body = np.array2string(rounded(self._xi), precision=6, separator=", ")
        return f"Twist({body}{where})"
