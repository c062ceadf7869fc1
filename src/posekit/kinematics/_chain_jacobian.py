"""Jacobians of a chain from the FK kernel's joint axes and tool frame: the columns in the three
frames (see :mod:`posekit.kinematics.chain` for their definitions), singular values and the
manipulability measures."""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit._options import choice
from posekit.kinematics._chain_fk import pack
from posekit.kinematics.joints import Frame

__all__ = ["FRAME_CODE", "JACOBIAN_FRAMES", "MANIPULABILITY", "jacobian", "manipulability"]

JACOBIAN_FRAMES = ("base", "base_aligned", "tool")
FRAME_CODE = {"base": 0, "base_aligned": 1, "tool": 2}  # the compiled kernel's frame codes
MANIPULABILITY = ("yoshikawa", "condition", "min_singular")
_ROWS = {"all": slice(0, 6), "angular": slice(0, 3), "linear": slice(3, 6)}


def columns(
    revolute: tuple[bool, ...], axes: list[tuple[Any, Any]], T: Frame, frame: str
) -> list[tuple[Any, ...]]:
    """The Jacobian's ``n`` columns ``(omega, v)`` as 6-tuples of components."""
    cols: list[tuple[Any, ...]] = []
    pT = T[3]
    for rev, ((w0, w1, w2), o) in zip(revolute, axes, strict=True):
        if not rev:
            cols.append((0.0, 0.0, 0.0, w0, w1, w2))
            continue
        r = o if frame == "base" else (pT[0] - o[0], pT[1] - o[1], pT[2] - o[2])
        a, b = (r, (w0, w1, w2)) if frame == "base" else ((w0, w1, w2), r)
        v = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
        cols.append((w0, w1, w2, *v))
    return cols


def jacobian(
    revolute: tuple[bool, ...], axes: list[tuple[Any, Any]], T: Frame, frame: str,
    shape: tuple[int, ...], one: bool = False,
) -> np.ndarray:  # fmt: skip
    """Jacobian ``(*shape, 6, n)`` in ``frame`` from :func:`posekit.kinematics._chain_fk.forward`'s
    joint axes and tool frame ``T`` (``one``: plain floats, ``shape == ()``)."""
    cols = columns(revolute, axes, T, frame)
    if one:  # plain floats: one array from nested lists
        J = np.array(cols).T
    else:
        J = np.zeros((*shape, 6, len(revolute)))
        for i, col in enumerate(cols):
            for k in range(6):
                J[..., k, i] = col[k]
    if frame == "tool":
        R = pack(T, shape, one)[..., :3, :3]
        Rt = np.swapaxes(R, -1, -2)
        J = np.concatenate([Rt @ J[..., :3, :], Rt @ J[..., 3:, :]], axis=-2)
    return J


def manipulability_rows(method: str, part: str) -> slice:
    """The rows of ``part`` (``"all"``, ``"angular"``, ``"linear"``); refuses an unknown
    ``method`` or ``part``."""
    choice(method, "method", MANIPULABILITY)
    return _ROWS[choice(part, "part", tuple(_ROWS))]


def manipulability(J: np.ndarray, method: str) -> np.ndarray:
    """``(...)`` manipulability ``method`` of Jacobians ``J (..., m, n)`` (see
    :meth:`posekit.kinematics.chain.Robot.manipulability`)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        s = singular_values(J)
        if method == "yoshikawa":  # sqrt(det(J J^T)) = prod(s); 0 with more rows than joints
            full = J.shape[-2] <= J.shape[-1]
            return np.asarray(np.prod(s, axis=-1) if full else 0.0 * s[..., 0])
        if method == "min_singular":
            return np.asarray(s[..., -1])
        low = s[..., -1]  # NaN (a non-finite Jacobian) stays NaN, exactly 0 gives inf
        return np.asarray(np.where(low > 0, s[..., 0] / low, np.where(low == 0, np.inf, np.nan)))


def singular_values(J: np.ndarray) -> np.ndarray:
    """Singular values ``(..., min(6, n))`` descending; NaN rows give NaN (no LAPACK error)."""
    finite = np.all(np.isfinite(J), axis=(-2, -1))
    s = np.linalg.svd(np.where(finite[..., None, None], J, 0.0), compute_uv=False)
    return np.where(finite[..., None], s, np.nan)
