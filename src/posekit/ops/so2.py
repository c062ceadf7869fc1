"""SO(2) kernels: ``R(θ) = [[cos θ, −sin θ], [sin θ, cos θ]]`` (lecture "2D-Rotationsmatrix").

Counter-clockwise positive; the columns are B's axes expressed in A.
"""

from __future__ import annotations

import numpy as np

__all__ = ["angle_from_matrix", "matrix_from_angle"]


def matrix_from_angle(theta: np.ndarray) -> np.ndarray:
    """``(...)`` angles (rad) -> ``(..., 2, 2)``."""
    c, s = np.cos(theta), np.sin(theta)
    out = np.empty(np.shape(theta) + (2, 2))
    out[..., 0, 0] = c
    out[..., 0, 1] = -s
    out[..., 1, 0] = s
    out[..., 1, 1] = c
    return out


def angle_from_matrix(R: np.ndarray) -> np.ndarray:
    """``(..., 2, 2)`` -> angle in ``(−π, π]`` via ``atan2(r10 − r01, r00 + r11)`` (uses all four)."""
    return np.arctan2(R[..., 1, 0] - R[..., 0, 1], R[..., 0, 0] + R[..., 1, 1])
