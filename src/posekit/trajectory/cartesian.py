"""Cartesian trajectories between two poses: ``ctraj`` along the screw or decoupled.

``method="screw"``: ``X(s) = X0 exp(s ξ)`` with ``ξ = log(X0⁻¹ X1)`` (the SE(3) geodesic, a
constant body twist: the tool moves on a helix). ``method="decoupled"``: ``R(s) = R0 exp(s φ)``
with ``φ = log(R0ᵀ R1)`` and ``p(s) = p0 + s (p1 − p0)`` (a straight line for the origin, as
roboticstoolbox's ``ctraj``). The path parameter ``s(t) ∈ [0, 1]`` is a time scaling:
``"quintic"`` (rest to rest, zero boundary accelerations) or ``"trapezoidal"`` (LSPB).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit.errors import FrameError, InputError
from posekit.groups import SE3
from posekit.groups._base import path_drift
from posekit.ops import se3, se3_lie, so3
from posekit.trajectory._time import quintic, times
from posekit.trajectory.joint import lspb

__all__ = ["ctraj", "time_scaling"]


def time_scaling(t: Any, scaling: str = "quintic") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Path parameter ``s``, ``ds/dt``, ``d²s/dt²`` ``(T,)`` from 0 to 1 over times ``t``."""
    return _scaling(t, scaling, 3, "time_scaling")


def _scaling(
    t: Any, scaling: str, numbers: int, call: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`time_scaling` for a caller that builds ``numbers`` float64 per sample."""
    if scaling == "quintic":
        tv = times(t, numbers=numbers, call=call)
        T = tv[-1] - tv[0]
        s, ds, dds = quintic((tv - tv[0]) / T)
        return s, ds / T, dds / (T * T)
    if scaling == "trapezoidal":
        tr = lspb(0.0, 1.0, t, None, None, numbers, call)
        return tr.q[:, 0], tr.qd[:, 0], tr.qdd[:, 0]
    raise InputError(f"expected scaling='quintic' or 'trapezoidal', got {scaling!r}")


def _one(X: Any, name: str) -> SE3:
    if not isinstance(X, SE3):
        X = SE3.from_matrix(X)
    if X.shape != ():
        raise InputError(f"expected {name} as one pose (batch shape ()), got shape {X.shape}")
    return X


def ctraj(X0: Any, X1: Any, t: Any, *, method: str = "screw", scaling: str = "quintic") -> SE3:
    """Poses ``(T,)`` from ``X0`` to ``X1`` at times ``t`` (an int: samples over [0, 1]).

    Labels: the result keeps ``X0``'s frames; ``X1`` must carry the same (or none). More
    than :data:`posekit.trajectory.MAX_BYTES` of poses (16 float64 each): ``InputError``.
    """
    X0, X1 = _one(X0, "X0"), _one(X1, "X1")
    if X0.frames is not None and X1.frames is not None and X0.frames != X1.frames:
        raise FrameError(f"X0 is labelled {X0.frames} but X1 {X1.frames}: a path needs one pair")
    frames = X0.frames if X0.frames is not None else X1.frames
    s, _, _ = _scaling(t, scaling, 16, "ctraj")  # (T, 4, 4) poses
    A, B = X0._m, X1._m
    if method == "screw":
        xi = se3_lie.log(se3.inverse(A) @ B)
        X = A @ se3_lie.exp(s[:, None] * xi)
    elif method == "decoupled":
        phi = so3.log(A[:3, :3].T @ B[:3, :3])
        X = np.zeros((len(s), 4, 4))
        X[:, :3, :3] = A[:3, :3] @ so3.exp(s[:, None] * phi)
        X[:, :3, 3] = A[:3, 3] + s[:, None] * (B[:3, 3] - A[:3, 3])
        X[:, 3, 3] = 1.0
    else:
        raise InputError(f"expected method='screw' or 'decoupled', got {method!r}")
    return SE3._unchecked(X, frames, path_drift(X0._drift))
