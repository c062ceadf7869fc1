"""Euler angles <-> rotation matrices in all 24 conventions (array kernels).

Conventions (lecture *Position und Orientierung*, "12 Euler-Drehsysteme" and "Drehung um
raumfeste Achsen"): 6 Tait–Bryan sequences (``xyz xzy yxz yzx zxy zyx``) and 6 proper Euler
sequences (``xyx xzx yxy yzy zxz zyz``), each **intrinsic** (rotated axes) or **extrinsic**
(fixed axes). Angles ``(α, β, γ)`` belong to the letters in the order written:

- intrinsic ``abc``: ``R = R_a(α) R_b(β) R_c(γ)``; the lecture's primes mean rotated axes, so
  ``"zy'x''"`` (yaw ψ, pitch θ, roll φ) and ``"zx'z''"`` are intrinsic;
- extrinsic ``abc``: ``R = R_c(γ) R_b(β) R_a(α)`` — fixed axes equal rotated axes in reverse
  order, so extrinsic ``xyz`` with ``(φ, θ, ψ)`` is intrinsic ``zy'x''`` with ``(ψ, θ, φ)``.

Unprimed sequences need ``convention="intrinsic"`` or ``"extrinsic"``; letter case carries no
meaning (scipy reads upper case as intrinsic, MuJoCo as fixed axes), so upper case is refused.

Ranges returned without ``previous``: α, γ in (-π, π]; β in [-π/2, π/2] (Tait–Bryan) or
[0, π] (proper). **Gimbal lock** (β = ±π/2 Tait–Bryan, 0 or π proper) is data, never a
warning: when ``|cos β|`` (Tait–Bryan) or ``|sin β|`` (proper), read from the matrix, is at
most :data:`GIMBAL_LOCK_TOL`, the third angle γ is set to 0 and α carries the whole rotation
about the locked axis (the rule scipy uses): e.g. ``zy'x''`` at θ = +π/2 returns
``(ψ - φ, π/2, 0)``, ``zx'z''`` at β = 0 returns ``(α + γ, 0, 0)``. :func:`gimbal_lock_mask`
reports where. Along a trajectory, pass ``previous=`` to :func:`euler_from_matrix` to stay
on the closest branch, keep γ from the previous sample at lock, and unwrap.

Accuracy: β comes from a well-conditioned ``atan2``, γ straight from the matrix entries, and
α from the residual ``R_a(α) = R R_c(γ)ᵀ R_b(β)ᵀ``, so the ill-conditioned pair absorbs
rounding consistently: the angles reproduce ``R`` to a few ulp everywhere, including at and
near gimbal lock. Axis permutations follow Shoemake, "Euler angle conversion", Graphics
Gems IV (1994): a sequence is the ``xyz`` (or ``xyx``) template conjugated by a permutation,
with the angles negated for odd permutations.

This module holds the checked entry points; the maths is in :mod:`posekit.ops._euler_sequence`
(the names), :mod:`posekit.ops._euler_matrix` (angles -> matrix) and
:mod:`posekit.ops._euler_angles` (matrix -> angles, gimbal lock, ``previous``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from posekit._array import as_array, blocked, check_atol
from posekit._options import flag
from posekit.ops._euler_angles import GIMBAL_LOCK_TOL, euler_batch, euler_one
from posekit.ops._euler_matrix import fill_block, matrix_one
from posekit.ops._euler_sequence import (
    SEQUENCES,
    EulerSequence,
    parse_second,
    parse_sequence,
    short_sequence,
)

__all__ = [
    "GIMBAL_LOCK_TOL",
    "SEQUENCES",
    "EulerSequence",
    "euler_from_matrix",
    "gimbal_lock_mask",
    "matrix_from_euler",
    "matrix_from_three",
    "parse_sequence",
]


def matrix_from_euler(
    angles: Any,
    seq: str | EulerSequence,
    *,
    convention: str | None = None,
    degrees: bool = False,
) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` from Euler angles ``(..., 3)``.

    Intrinsic ``abc``: ``R = R_a(α) R_b(β) R_c(γ)``; extrinsic: ``R = R_c(γ) R_b(β) R_a(α)``
    (lecture, "12 Euler-Drehsysteme", "Drehung um raumfeste Achsen"). See :func:`parse_sequence`
    for ``seq`` and ``convention``. NaN or inf angles give NaN matrices.

    One- and two-axis sequences (as scipy accepts them) build rotations too: ``"z"`` with
    angles ``(...)`` (one angle per element; any or no ``convention``), ``"zx"`` with
    ``convention=`` or primed ``"zx'"``, angles ``(..., 2)``; consecutive axes must differ.
    :func:`euler_from_matrix` stays three-axis.
    """
    if degrees is not True and degrees is not False:
        degrees = flag(degrees, "degrees")
    short = short_sequence(seq, convention)
    if short is not None:  # "z", "zx", "zy'": padded to a three-axis sequence, zero angles
        sq, k = short
        a = as_array(angles, (k,) if k == 2 else (), "Euler angles")
        a = a[..., None] if k == 1 else a
        a = np.concatenate([a, np.zeros(a.shape[:-1] + (3 - k,))], axis=-1)
    else:
        sq = parse_second(
            angles,
            seq,
            convention,
            "from_euler(angles, seq) (scipy's Rotation.from_euler takes (seq, angles))",
        )
        a = as_array(angles, (3,), "Euler angles")
    if a.ndim == 1:
        x, y, z = a.tolist()
        one = matrix_from_three(x, y, z, sq, degrees)
        if one is not None:
            return one
    # Blocks of BLOCK elements keep the work arrays in cache (see posekit._array.blocked).
    return blocked(lambda ab, out: fill_block(ab, sq, degrees, out), a, 1, (3, 3))


def matrix_from_three(
    x: float, y: float, z: float, sq: EulerSequence, degrees: bool
) -> np.ndarray | None:
    """One matrix of three finite angles in Python floats (:func:`matrix_one`); None where an
    angle is not finite (the batch path's NaN rule serves)."""
    if not math.isfinite(x + y + z):
        return None
    if degrees:
        x, y, z = math.radians(x), math.radians(y), math.radians(z)
    return matrix_one(x, y, z, sq)


def euler_from_matrix(
    R: Any,
    seq: str | EulerSequence,
    *,
    convention: str | None = None,
    degrees: bool = False,
    previous: Any = None,
) -> np.ndarray:
    """Euler angles ``(..., 3)`` from rotation matrices ``R (..., 3, 3)``.

    ``R`` must be a rotation (the object layer checks); NaN or inf entries give NaN angles,
    NaN or inf in ``previous`` gives NaN in the angles chosen from it.
    Ranges and the gimbal-lock rule: see the module docstring. With ``previous`` (angles
    ``(..., 3)`` broadcasting with ``R``'s batch shape, in the same unit), the branch
    ``(α, β, γ)`` or ``(α+π, π-β, γ+π)`` (proper: ``(α+π, -β, γ+π)``) closest to ``previous``
    is chosen, at lock γ is taken from ``previous``, and each angle is unwrapped to within π
    of ``previous`` — results may then leave [-π, π].
    """
    if degrees is not True and degrees is not False:
        degrees = flag(degrees, "degrees")
    sq = parse_second(R, seq, convention, "euler_from_matrix(R, seq)")
    M = as_array(R, (3, 3), "rotation matrices")
    if previous is None and M.ndim == 2:
        return euler_one(M, sq, degrees)
    out = euler_batch(M, sq, previous, degrees)
    if degrees:
        out = np.degrees(out)
    out += 0.0  # -0.0 -> 0.0: atan2(-0, +) angles print as 0, not -0
    return out


def gimbal_lock_mask(
    R: Any,
    seq: str | EulerSequence,
    *,
    convention: str | None = None,
    tol: float = GIMBAL_LOCK_TOL,
) -> np.ndarray:
    """Boolean ``(...)``: where ``R (..., 3, 3)`` is at gimbal lock for ``seq``.

    True where ``|cos β|`` (Tait–Bryan) or ``|sin β|`` (proper), read from the same matrix
    entries :func:`euler_from_matrix` uses, is ``<= tol``. With the default ``tol`` the mask
    marks exactly where the free-angle rule (γ = 0) was applied; pass a larger ``tol`` to
    flag near-singular samples. NaN entries give False. ``tol`` must be a finite number
    ``>= 0`` (a NaN one would silently mark nothing): else ``InputError`` (``TypeError`` for
    a non-number).
    """
    sq = parse_second(R, seq, convention, "gimbal_lock_mask(R, seq)")
    tol = check_atol(tol, "tol")
    M = as_array(R, (3, 3), "rotation matrices")
    i, j = (sq.slots[1], sq.slots[2]) if sq.proper else (sq.slots[0], sq.slots[1])
    with np.errstate(invalid="ignore"):
        h = np.hypot(M[..., i // 3, i % 3], M[..., j // 3, j % 3])
        return np.asarray(h <= tol)
