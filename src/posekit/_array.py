"""Input conversion shared by every layer: one place that says what was expected."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["BLOCK", "EPS", "as_array", "blocked", "shape_str"]

#: Batch elements per block in :func:`blocked`: ~4k elements keep a kernel's temporaries in
#: the L2 cache; measured 3x faster than whole-array passes at N = 1e6 (benchmarks/).
BLOCK = 4096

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


def blocked(
    kernel: Callable[[np.ndarray, np.ndarray], object],
    x: np.ndarray,
    in_trailing: int,
    out_trailing: tuple[int, ...],
) -> np.ndarray:
    """Run ``kernel(x_block, out_block)`` over blocks of the flattened batch of ``x``.

    ``x`` has ``in_trailing`` core dimensions; the result has shape ``batch + out_trailing``.
    The loop runs over blocks of :data:`BLOCK` elements (about 120 iterations for 1e6), never
    over single elements: each kernel call is vectorised over its block.
    """
    x = np.asarray(x, dtype=np.float64)
    batch = x.shape[: x.ndim - in_trailing]
    out = np.empty(batch + out_trailing)
    n = math.prod(batch)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # NaN/inf: no warnings
        if n <= BLOCK:
            kernel(x, out)
            return out
        xf = x.reshape((n,) + x.shape[x.ndim - in_trailing :])
        of = out.reshape((n,) + out_trailing)
        for i in range(0, n, BLOCK):
            kernel(xf[i : i + BLOCK], of[i : i + BLOCK])
    return out
