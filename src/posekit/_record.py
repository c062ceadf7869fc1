"""Result records of arrays that compare by value: ``==`` gives one bool, never numpy's
"the truth value of an array with more than one element is ambiguous"."""

from __future__ import annotations

from dataclasses import fields
from typing import Any, ClassVar

import numpy as np

__all__ = ["ArrayRecord", "same_value"]


def same_value(a: Any, b: Any) -> bool:
    """True when ``a`` and ``b`` hold the same values: arrays of one shape and equal entries
    (NaN equal to NaN in the same place; ``-0.0 == 0.0``), dicts with the same keys and
    values, tuples and lists element by element, other values by ``==``."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        x, y = np.asarray(a), np.asarray(b)
        if x.shape != y.shape:
            return False
        nan = x.dtype.kind in "fc" and y.dtype.kind in "fc"
        return bool(np.array_equal(x, y, equal_nan=nan))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same_value(a[k], b[k]) for k in a)
    if isinstance(a, tuple | list) and isinstance(b, tuple | list):
        return type(a) is type(b) and len(a) == len(b) and all(map(same_value, a, b))
    if isinstance(a, float) and isinstance(b, float) and a != a and b != b:
        return True  # NaN in the same field
    return bool(a == b)


class ArrayRecord:
    """Base of a frozen dataclass holding arrays (declare it ``eq=False``, so that this
    ``__eq__`` serves): two records are equal when they are of one type and every field has
    the same value (:func:`same_value`). Unhashable, as its arrays are."""

    __slots__ = ()
    __hash__: ClassVar[None] = None  # type: ignore[assignment]

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return all(
            same_value(getattr(self, f.name), getattr(other, f.name))
            for f in fields(self)  # type: ignore[arg-type]
        )
