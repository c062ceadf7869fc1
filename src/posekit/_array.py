"""Input conversion shared by every layer: one place that says what was expected."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["EPS", "as_array", "shape_str"]

#: Machine epsilon of float64, the unit of every tolerance in posekit.
EPS: float = float(np.finfo(np.float64).eps)


def shape_str(trailing: tuple[int, ...]) -> str:
    """``(3, 3)`` -> ``"(..., 3, 3)"``."""
    return "(" + ", ".join(["..."] + [str(n) for n in trailing]) + ")"


def as_array(x: Any, trailing: tuple[int, ...], name: str) -> np.ndarray:
    """Return ``x`` as a float64 array of shape ``(..., *trailing)`` or raise.

    The result may share memory with ``x``; callers never write into it.

    Raises
    ------
    TypeError
        ``x`` is not numeric (strings, objects, complex numbers).
    ValueError
        The trailing shape differs: ``expected points of shape (..., 3), got (4, 2)``.
    """
    if type(x) is np.ndarray and x.dtype == np.float64:
        a = x
    else:
        try:
            a = np.asarray(x)
        except (TypeError, ValueError) as exc:  # ragged lists
            raise ValueError(
                f"expected {name} as an array of shape {shape_str(trailing)}: {exc}"
            ) from None
        if a.dtype.kind not in "fiub":
            raise TypeError(
                f"expected {name} as real numbers of shape {shape_str(trailing)}, "
                f"got dtype {a.dtype}"
            )
        a = a.astype(np.float64, copy=False)
    k = len(trailing)
    if a.ndim < k or (k and a.shape[-k:] != trailing):
        raise ValueError(f"expected {name} of shape {shape_str(trailing)}, got {a.shape}")
    return a
