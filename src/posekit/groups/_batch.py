"""Batch shapes of group elements: parsing a requested shape, and the errors that name two
batches that do not broadcast (numpy's own messages name neither)."""

from __future__ import annotations

import operator
from typing import Any

import numpy as np

from posekit.errors import InputError

__all__ = ["batch_mismatch", "batch_shape", "check_broadcast"]


def _size(n: Any) -> int:
    """One size: an int (numpy's too), not a bool (``True`` would silently be 1)."""
    if isinstance(n, bool | np.bool_):
        raise TypeError(f"expected a size as an int, got the bool {n!r}")
    return operator.index(n)


def batch_shape(shape: Any, *, unknown: bool = False) -> tuple[int, ...]:
    """``3``, ``np.int64(3)`` or ``(2, 3)`` -> a tuple of ints >= 0 (a TypeError for what is no
    int, a bool included, as numpy refuses ``np.zeros(True)``; an InputError for a negative
    size; ``unknown``: -1 is allowed, as in ``reshape``)."""
    try:
        out: tuple[int, ...] = (_size(shape),)
    except TypeError:
        try:
            out = tuple(_size(n) for n in shape)
        except TypeError:
            raise TypeError(
                f"expected a batch shape (an int or a tuple of ints), got {shape!r}"
            ) from None
    if any(k < 0 for k in out) and not (unknown and all(k >= -1 for k in out)):
        raise InputError(
            f"expected a batch shape of sizes >= 0{' (or one -1)' if unknown else ''}, "
            f"got {shape!r}"
        )
    return out


def batch_mismatch(what: str, a: tuple[int, ...], b: tuple[int, ...]) -> InputError:
    """The error for batch shapes that do not broadcast (numpy's own message names none)."""
    return InputError(f"cannot {what}: batch shapes {a} and {b} do not broadcast")


def check_broadcast(what: str, a: tuple[int, ...], b: tuple[int, ...]) -> None:
    """InputError naming both batch shapes when they do not broadcast."""
    if a == b or a == () or b == ():
        return
    try:
        np.broadcast_shapes(a, b)
    except ValueError:
        raise InputError(
            f"cannot {what}: batch shapes {a} and {b} do not broadcast; compare batches of "
            "one shape (or one of shape ()), or index/reshape one first (e.g. x[:n], x.reshape(...))"
        ) from None
