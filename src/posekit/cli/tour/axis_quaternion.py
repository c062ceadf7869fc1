"""Chapters 12-13: the rotation axis via the eigenvector; quaternions and their operations."""

from __future__ import annotations

import numpy as np

import posekit as pk
from posekit.cli.tour._show import DEG, check, close, err, fmt, section, show
from posekit.ops import quat


@section("Rotation axis and angle: the eigenvector of the eigenvalue λ₁ = 1")
def _axis() -> None:
    n, theta = np.array([1.0, 1.0, 0.0]) / np.sqrt(2), 120 * DEG
    R = pk.SO3.from_axis_angle(n, theta)
    M = R.as_matrix()
    lam, V = np.linalg.eig(M)
    show("a rotation by 120° about n = (1, 1, 0)/√2: eigenvalues of R", np.round(lam, 4))
    k = int(np.argmin(np.abs(lam - 1)))
    v1 = np.real(V[:, k])
    close("  λ₁ = 1 is one of them, and R v₁ = v₁", M @ v1, v1)
    close(
        "  λ₂,₃ = cos θ ± i sin θ",
        np.sort_complex(np.delete(lam, k)),
        np.sort_complex(np.array([np.exp(-1j * theta), np.exp(1j * theta)])),
    )
    check("  v₁ is the axis n (up to sign)", min(err(v1, n), err(v1, -n)) < 1e-14)
    axis, angle = R.as_axis_angle(degrees=True, method="eig")
    show("posekit, as_axis_angle(method='eig'): axis, angle [deg]", f"{fmt(axis, 4)}, {angle:.4f}")
    show("the rotation vector n θ (as_rotvec)", R.as_rotvec())


@section("Quaternions q = s + v: i² = j² = k² = ijk = −1, and the lecture's operations")
def _quaternions() -> None:
    one, i, j, k = np.eye(4)
    ijk = quat.multiply(quat.multiply(i, j), k)
    close(
        "i² = j² = k² = ijk = −1  (wxyz, Hamilton)",
        [quat.multiply(i, i), quat.multiply(j, j), quat.multiply(k, k), ijk],
        [-one] * 4,
    )
    n, theta = np.array([0.0, 0.6, 0.8]), 70 * DEG
    R = pk.SO3.from_axis_angle(n, theta)
    q = R.as_quat()
    show("q for θ = 70° about n = (0, 0.6, 0.8): (s, v₁, v₂, v₃)", q)
    close("  s = cos θ/2, v = n sin θ/2", q, np.r_[np.cos(theta / 2), n * np.sin(theta / 2)])
    close("  a unit quaternion: s² + v₁² + v₂² + v₃² = 1", q @ q, 1.0)
    R2 = pk.SO3.from_ypr(0.2, -0.5, 0.9)
    q2 = R2.as_quat()
    x = np.array([0.3, -1.0, 2.0])
    print("  operation      rotation matrix     unit quaternion")
    close(
        "  inverse        R⁻¹ = Rᵀ       ↔   q⁻¹ = s − v",
        pk.SO3.from_quat(quat.conjugate(q)),
        R.as_matrix().T,
    )
    close(
        "  frame change   x' = R x       ↔   0 + x' = q (0 + x) q⁻¹",
        quat.rotate_sandwich(q, x),
        R.apply(x),
    )
    close(
        "  composition    R₁R₂           ↔   q₁q₂", pk.SO3.from_quat(quat.multiply(q, q2)), R @ R2
    )
    check("q and −q are the same rotation", pk.SO3.from_quat(q) == pk.SO3.from_quat(-q))
