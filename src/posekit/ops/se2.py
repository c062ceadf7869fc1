"""SE(2) kernels on ``(..., 3, 3)`` homogeneous transforms ``[[R(θ), t], [0, 1]]``
(lecture "Rotation und Translation in einer Transformationsmatrix (2D)")."""

from __future__ import annotations

import math

import numpy as np

from posekit._array import floats
from posekit.errors import InputError
from posekit.ops.checks import nan_where_rotation_not_finite
from posekit.ops.se3 import exact_blocks
from posekit.ops.so2 import matrix_from_angle

__all__ = ["apply", "apply_vectors", "compose", "from_rt", "from_xytheta", "inverse"]

_BOTTOM = np.array([0.0, 0.0, 1.0])
_F64 = np.dtype(np.float64)
# (no module lookup on the one-element paths: ~0.02 µs a name)
_errstate, _matmul, _fromiter = np.errstate, np.matmul, np.fromiter


def from_rt(R: np.ndarray, t: np.ndarray, *, checked: bool = False) -> np.ndarray:
    """``[[R, t], [0, 1]]`` from ``R (..., 2, 2)`` and ``t (..., 2)``; a rotation with a NaN
    or inf entry makes its whole element NaN (a non-finite ``t`` stays in the translation).
    Lists and other real dtypes as float64; text, bools, complex numbers and None refused by
    name (:func:`posekit._array.floats`), as by every kernel here."""
    try:  # float64 arrays go on as they are: one test, no call
        if not (R.dtype is _F64 is t.dtype):
            R, t = floats(R, "R"), floats(t, "t")
    except AttributeError:  # a list, None
        R, t = floats(R, "R"), floats(t, "t")
    if R.shape == (2, 2) and t.shape == (2,):  # one: Python floats, 2.5x faster
        (a, b), (c, d) = R.tolist()
        x, y = t.tolist()
        total = a if checked else a + b + c + d  # (an overflowing sum: each entry checked)
        if total - total != 0.0 and (checked or not all(map(math.isfinite, (a, b, c, d)))):
            return np.full((3, 3), np.nan)
        return _fromiter((a, b, x, c, d, y, 0.0, 0.0, 1.0), _F64, 9).reshape(3, 3)
    shape = np.broadcast_shapes(R.shape[:-2], t.shape[:-1])
    X = np.empty(shape + (3, 3))
    X[..., :2, :2] = R
    X[..., :2, 2] = t
    X[..., 2, :] = _BOTTOM
    return nan_where_rotation_not_finite(R, X, checked=checked)


def from_xytheta(x: np.ndarray, y: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``Tl(x, y) R̃(θ)``, broadcasting the three arguments (real numbers: a bool, text or
    None refused by name, as ``theta`` is by :func:`~posekit.ops.so2.matrix_from_angle`)."""
    x, y, theta = np.broadcast_arrays(floats(x, "x"), floats(y, "y"), theta)
    return from_rt(matrix_from_angle(theta), np.stack([x, y], axis=-1))


def compose(X_AB: np.ndarray, X_BC: np.ndarray) -> np.ndarray:
    """``X_AC = X_AB X_BC``; in a batch a non-finite translation stays in the translation (as
    :func:`posekit.ops.se3.compose`: :func:`~posekit.ops.se3.exact_blocks`)."""
    try:  # float64 arrays go on as they are: one test, no call
        if not (X_AB.dtype is _F64 is X_BC.dtype):
            X_AB, X_BC = floats(X_AB, "X_AB"), floats(X_BC, "X_BC")
    except AttributeError:  # a list, None
        X_AB, X_BC = floats(X_AB, "X_AB"), floats(X_BC, "X_BC")
    na, nb = X_AB.ndim, X_BC.ndim
    if na > 2 or nb > 2:
        with np.errstate(invalid="ignore", over="ignore"):
            X_AC = np.matmul(X_AB, X_BC)
            finite = np.isfinite(X_AC.sum())
        return X_AC if finite else exact_blocks(X_AB, X_BC, X_AC)
    # one pair: the plain product, np.dot (as ops.se3.compose; a 0-d operand: matmul refuses)
    return np.dot(X_AB, X_BC) if na and nb else np.matmul(X_AB, X_BC)


def inverse(X_AB: np.ndarray) -> np.ndarray:
    """Closed form ``[[Rᵀ, −Rᵀ t], [0, 1]]``."""
    if not (type(X_AB) is np.ndarray and X_AB.dtype is _F64 and X_AB.shape[-2:] == (3, 3)):
        X_AB = floats(X_AB, "X_AB")  # (a (3, 4) came back as a (3, 3), silently; a list
        if X_AB.shape[-2:] != (3, 3):  # was "list indices must be integers", bools computed)
            raise InputError(f"expected 2D transforms X_AB of shape (..., 3, 3), got {X_AB.shape}")
    R_BA = np.swapaxes(X_AB[..., :2, :2], -1, -2)
    return from_rt(R_BA, -np.matmul(R_BA, X_AB[..., :2, 2:])[..., 0])


def apply(X_AB: np.ndarray, p_B: np.ndarray) -> np.ndarray:
    """Points ``(..., 2)``: rotated and translated."""
    try:  # float64 arrays go on as they are: one test, no call
        if not (X_AB.dtype is _F64 is p_B.dtype):
            X_AB, p_B = floats(X_AB, "X_AB"), floats(p_B, "p_B")
    except AttributeError:  # a list, None
        X_AB, p_B = floats(X_AB, "X_AB"), floats(p_B, "p_B")
    with _errstate(invalid="ignore", over="ignore"):  # (aliases: 0.03 µs less for one)
        return _matmul(X_AB[..., :2, :2], p_B[..., None])[..., 0] + X_AB[..., :2, 2]


def apply_vectors(X_AB: np.ndarray, v_B: np.ndarray) -> np.ndarray:
    """Free vectors ``(..., 2)``: rotated only."""
    try:  # float64 arrays go on as they are: one test, no call
        if not (X_AB.dtype is _F64 is v_B.dtype):
            X_AB, v_B = floats(X_AB, "X_AB"), floats(v_B, "v_B")
    except AttributeError:  # a list, None
        X_AB, v_B = floats(X_AB, "X_AB"), floats(v_B, "v_B")
    with _errstate(invalid="ignore", over="ignore"):  # (aliases: 0.03 µs less for one)
        return _matmul(X_AB[..., :2, :2], v_B[..., None])[..., 0]
