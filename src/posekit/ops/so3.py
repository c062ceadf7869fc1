"""SO(3) kernels on rotation matrices ``(..., 3, 3)``: elementary rotations, checks, projection,
composition, and the exponential / logarithm (rotation vector, axis-angle).

Conventions: vectors are columns, ``R_AB`` maps coordinates in B to coordinates in A
(``p_A = R_AB p_B``), rotations are positive about their axis (right-hand rule). Lecture:
"Elementare Rotationsmatrizen", "Eigenschaften von Rotationsmatrizen", "Drehung um eine Drehachse".
"""

from __future__ import annotations

import numpy as np

from posekit._array import EPS

__all__ = [
    "DEFAULT_ATOL",
    "apply",
    "axis_angle_from_matrix",
    "axis_angle_from_matrix_eig",
    "compose",
    "elementary",
    "inverse",
    "is_rotation",
    "matrix_from_axis_angle",
    "matrix_from_rotvec",
    "orthonormality_error",
    "project",
    "rotvec_from_matrix",
    "rx",
    "ry",
    "rz",
]

#: Default tolerance of :func:`is_rotation`: max |RᵀR − I| entry. Loose enough for
#: float32 data and matrices printed to 7 digits, tight enough to catch a wrong matrix.
DEFAULT_ATOL = 1e-6

# (row, col) of the cos/sin entries of the elementary rotation about each axis:
# R(axis, θ)[j, j] = R[k, k] = cos θ, R[k, j] = sin θ, R[j, k] = -sin θ with (axis, j, k) cyclic.
_CYCLIC = ((0, 1, 2), (1, 2, 0), (2, 0, 1))


def elementary(axis: int, angle: np.ndarray) -> np.ndarray:
    """``R(axis, θ)`` as in the lecture, ``(...)`` angles -> ``(..., 3, 3)``; axis 0, 1, 2 = x, y, z."""
    i, j, k = _CYCLIC[axis]
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(np.shape(angle) + (3, 3))
    out[..., i, i] = 1.0
    out[..., j, j] = c
    out[..., k, k] = c
    out[..., k, j] = s
    out[..., j, k] = -s
    return out


def rx(angle: np.ndarray) -> np.ndarray:
    """``R(x, θ)`` ``(..., 3, 3)``."""
    return elementary(0, angle)


def ry(angle: np.ndarray) -> np.ndarray:
    """``R(y, θ)`` ``(..., 3, 3)``."""
    return elementary(1, angle)


def rz(angle: np.ndarray) -> np.ndarray:
    """``R(z, θ)`` ``(..., 3, 3)``."""
    return elementary(2, angle)


def compose(R_AB: np.ndarray, R_BC: np.ndarray) -> np.ndarray:
    """``R_AC = R_AB R_BC`` (broadcasting)."""
    return np.matmul(R_AB, R_BC)


def inverse(R_AB: np.ndarray) -> np.ndarray:
    """``R_BA = R_ABᵀ`` (a view)."""
    return np.swapaxes(R_AB, -1, -2)


def apply(R_AB: np.ndarray, p_B: np.ndarray) -> np.ndarray:
    """``p_A = R_AB p_B`` for ``(..., 3, 3)`` and ``(..., 3)`` (broadcasting)."""
    return np.matmul(R_AB, p_B[..., None])[..., 0]


def orthonormality_error(R: np.ndarray) -> np.ndarray:
    """Largest entry of ``|RᵀR − I|``, shape ``(...)``; NaN where R has NaN."""
    E = np.matmul(np.swapaxes(R, -1, -2), R)
    E[..., (0, 1, 2), (0, 1, 2)] -= 1.0
    return np.max(np.abs(E), axis=(-2, -1))


def is_rotation(R: np.ndarray, atol: float = DEFAULT_ATOL) -> np.ndarray:
    """``(...)`` bool: ``|RᵀR − I| ≤ atol`` entrywise and ``det R > 0`` (lecture: RᵀR = I, det R = 1)."""
    with np.errstate(invalid="ignore"):
        return (orthonormality_error(R) <= atol) & (np.linalg.det(R) > 0)


def project(M: np.ndarray) -> np.ndarray:
    """Nearest rotation to ``M`` in the Frobenius norm (polar factor via SVD), ``(..., 3, 3)``.

    ``U diag(1, 1, det(U Vᵀ)) Vᵀ`` for ``M = U S Vᵀ`` (Higham, *Functions of Matrices*, 8.1):
    also right for a reflection-contaminated ``M`` whose det is negative.
    """
    U, _, Vt = np.linalg.svd(M)
    d = np.sign(np.linalg.det(np.matmul(U, Vt)))
    U = U.copy()
    U[..., :, 2] *= d[..., None]
    return np.matmul(U, Vt)


def _skew_parts(R: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]


def matrix_from_rotvec(v: np.ndarray) -> np.ndarray:
    """Rodrigues: rotation vector ``(..., 3)`` (axis × angle, rad) -> ``(..., 3, 3)``.

    ``R = cos θ I + (sin θ/θ) [v]× + ((1 − cos θ)/θ²) v vᵀ``, the coefficients from
    ``sin θ/θ`` and ``2 sin²(θ/2)/θ²`` (no cancellation), Taylor series where ``θ² < 1e-6``.
    """
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    theta2 = x * x + y * y + z * z
    theta = np.sqrt(theta2)
    half = 0.5 * theta
    with np.errstate(invalid="ignore", divide="ignore"):
        sh = np.sin(half)
        A = np.sin(theta) / theta
        B = 2.0 * sh * sh / theta2
    c = np.cos(theta)
    small = theta2 < 1e-6
    if np.any(small):  # 4 terms: truncation < θ⁸/9! < 1e-29; both series alternate
        t2 = np.where(small, theta2, 0.0)
        A = np.where(small, 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0)), A)
        B = np.where(small, 0.5 * (1.0 - t2 / 12.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0))), B)
    out = np.empty(v.shape[:-1] + (3, 3))
    Bx, By, Bz = B * x, B * y, B * z
    Ax, Ay, Az = A * x, A * y, A * z
    out[..., 0, 0] = c + Bx * x
    out[..., 1, 1] = c + By * y
    out[..., 2, 2] = c + Bz * z
    Bxy, Bxz, Byz = Bx * y, Bx * z, By * z
    out[..., 0, 1] = Bxy - Az
    out[..., 1, 0] = Bxy + Az
    out[..., 0, 2] = Bxz + Ay
    out[..., 2, 0] = Bxz - Ay
    out[..., 1, 2] = Byz - Ax
    out[..., 2, 1] = Byz + Ax
    return out


def matrix_from_axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Unit ``axis (..., 3)`` and ``angle (...)`` (rad) -> ``(..., 3, 3)``; the axis is normalised."""
    n = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    return matrix_from_rotvec(n * np.asarray(angle)[..., None])


def rotvec_from_matrix(R: np.ndarray) -> np.ndarray:
    """Logarithm: ``(..., 3, 3)`` -> rotation vector ``(..., 3)``, angle in ``[0, π]``.

    Through the quaternion (robust for every rotation), then ``2 atan2(|v|, w) v/|v|``: accurate
    to ~1e-16 rad near 0 and at π, where the trace formula loses half the digits. At exactly π
    the sign follows :func:`posekit.ops.quat.quat_from_matrix` (w = 0, largest component > 0).
    """
    from posekit.ops.quat import quat_from_matrix, rotvec_from_quat

    return rotvec_from_quat(quat_from_matrix(R))


def axis_angle_from_matrix(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(..., 3, 3)`` -> unit axis ``(..., 3)`` and angle ``(...)`` in ``[0, π]``.

    At angle 0 the axis is undefined; posekit returns ``(1, 0, 0)`` there (documented rule).
    """
    v = rotvec_from_matrix(R)
    angle = np.linalg.norm(v, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        axis = v / angle[..., None]
    axis = np.where((angle == 0)[..., None], np.array([1.0, 0.0, 0.0]), axis)
    return axis, angle


def axis_angle_from_matrix_eig(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The lecture's eigenvector method: axis from eigenvalue 1, angle from ``cos θ ± i sin θ``.

    ``R v₁ = v₁`` gives the axis; the complex pair's argument gives ``θ ∈ [0, π]``; the axis
    sign is chosen so the rotation is positive about it (``vee(R − Rᵀ) · v₁ ≥ 0``). Slower and
    less accurate near 0 than :func:`axis_angle_from_matrix`; kept as the lecture's method.
    """
    w, V = np.linalg.eig(R)
    k = np.argmin(np.abs(w - 1.0), axis=-1)
    axis = np.take_along_axis(V, k[..., None, None], axis=-1)[..., 0].real
    axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    angle = np.max(np.abs(np.angle(w)), axis=-1)
    sx, sy, sz = _skew_parts(R)
    s = sx * axis[..., 0] + sy * axis[..., 1] + sz * axis[..., 2]
    axis = np.where((s < -EPS)[..., None], -axis, axis)
    return axis, angle
