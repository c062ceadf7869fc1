"""The input checks the quaternion kernels share (:mod:`posekit.ops.quat`, ``_quat_matrix``,
``_quat_rotvec``): rows of a given width as float64, and the errors that name what came."""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit._array import floats
from posekit.errors import InputError

__all__ = ["_check_quats", "_mismatch", "_points", "_quats", "_rows"]


def _check_quats(q: np.ndarray) -> None:
    """``InputError`` unless ``q`` is ``(..., 4)`` (the batch kernels would read other rows)."""
    if q.shape[-1:] != (4,):
        raise InputError(f"expected quaternions of shape (..., 4), got shape {q.shape}")


def _mismatch(what: str, second: str, a: tuple[int, ...], b: tuple[int, ...]) -> InputError:
    return InputError(
        f"cannot {what} quaternions of shape {a} and {second} of shape {b}: their batch shapes "
        f"{a[:-1]} and {b[:-1]} do not broadcast"
    )


def _rows(x: Any, k: int, name: str) -> np.ndarray:
    """``x`` as float64 ``(..., k)``; ``InputError`` saying what came otherwise."""
    try:
        a = floats(x, name)
    except (TypeError, ValueError) as exc:  # text, bools, complex, None, ragged: and why
        raise InputError(f"expected {name} (..., {k}), got {type(x).__name__}: {exc}") from None
    if a.shape[-1:] != (k,):
        raise InputError(f"expected {name} of shape (..., {k}), got shape {a.shape}")
    return a


def _quats(q: Any) -> np.ndarray:
    return _rows(q, 4, "quaternions")


def _points(p: Any) -> np.ndarray:
    return _rows(p, 3, "points")
