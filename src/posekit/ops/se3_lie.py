"""SE(3) Lie kernels: hat/vee, exp/log, adjoint and ad, left/right Jacobians and inverses.

Tangent convention: a twist ``ξ (..., 6)`` is ordered **(ω, v)** -- rotation vector first, as
scipy's exponential coordinates, Modern Robotics, GTSAM and pytransform3d (manif, Sophus, jaxlie
and spatialmath order (v, ω): convert with ``xi[..., [3, 4, 5, 0, 1, 2]]``). Group elements are
homogeneous ``X (..., 4, 4)``. ``hat(ξ) = [[hat(ω), v], [0, 0]]``;
``exp(ξ) = [[exp(ω), J_l(ω) v], [0, 1]]`` with the SO(3) left Jacobian ``J_l`` (Barfoot's ``V``);
``log`` inverts it with ``ω = log R`` (``|ω| ∈ [0, π]``) and ``v = J_l(ω)⁻¹ t``, finite at
``|ω| = π`` (``J_l⁻¹`` is singular only at ``2π``), so ``exp(log X) = X`` for every ``X``.

``Ad(X) = [[R, 0], [hat(t) R, R]]`` ``(..., 6, 6)``: ``Ad(X) ξ = vee(X hat(ξ) X⁻¹)``.
Jacobians (Barfoot 2017, ch. 7, the SE(3) Jacobian and its Q block, reordered to (ω, v)):
``J_l(ξ) = [[J_l(ω), 0], [Q(ω, v), J_l(ω)]]``, ``J_r(ξ) = J_l(−ξ)``, with
``exp(ξ + δ) ≈ exp(J_l(ξ) δ) exp(ξ) ≈ exp(ξ) exp(J_r(ξ) δ)``;
``J_l(ξ)⁻¹ = [[J_l⁻¹, 0], [−J_l⁻¹ Q J_l⁻¹, J_l⁻¹]]``, undefined at ``|ω| = 2πk`` (k ≥ 1).
One element (``(6,)`` / ``(4, 4)``) of exp, log and adjoint runs in Python floats; batches of
exp and log run compiled where ``posekit[fast]`` is installed (:mod:`posekit.ops._scalar_lie`,
the same formulas; the numpy blocks here are the reference).
"""

from __future__ import annotations

import math

import numpy as np

from posekit._array import blocked, floats
from posekit._fast import kernel
from posekit.errors import InputError
from posekit.ops import _lie_coeffs as cf
from posekit.ops import so3, so3_lie
from posekit.ops._scalar_lie import se3_exp12, se3_log6
from posekit.ops.so3 import _matrix_from_rotvec_block

__all__ = [
    "DOF",
    "N",
    "ad",
    "adjoint",
    "exp",
    "hat",
    "jac_left",
    "jac_left_inv",
    "jac_right",
    "jac_right_inv",
    "log",
    "vee",
]


#: Tangent dimension k: vectors ``(..., 6)``, adjoints and Jacobians ``(..., 6, 6)``.
DOF = 6
#: Matrix size n of the group elements ``(..., 4, 4)``.
N = 4


def hat(xi: np.ndarray) -> np.ndarray:
    """``ξ = (ω, v) (..., 6)`` -> ``[[hat(ω), v], [0, 0]] (..., 4, 4)``."""
    xi = floats(xi, "xi")
    if xi.shape[-1:] != (6,):
        raise cf.shape_error(xi, (6,), "twists")
    X = np.zeros(xi.shape[:-1] + (4, 4))
    X[..., :3, :3] = so3_lie.hat(xi[..., :3])
    X[..., :3, 3] = xi[..., 3:]
    return X


def vee(X: np.ndarray) -> np.ndarray:
    """``(..., 4, 4)`` -> ``(ω, v) (..., 6)`` (ω from the skew part of the 3×3 block)."""
    X = floats(X, "X")
    if X.shape[-2:] != (4, 4):
        raise cf.shape_error(X, (4, 4), "se(3) matrices")
    if X.ndim == 2:  # one: so(3)'s Python floats
        return np.concatenate([so3_lie.vee(X[:3, :3]), X[:3, 3]])
    # ω from X's own entries (no (..., 3, 3) slice passed on; inf − inf quiet, as for one):
    # 17 µs at 10³ against 20 for vee of the slice (a halving in a strided (..., 6) view: 24)
    return np.concatenate([so3_lie.vee_rows(X), X[..., :3, 3]], axis=-1)


# Series of sin θ/θ, (1 − cos θ)/θ², (θ − sin θ)/θ³ for θ² < 1e-6 (truncation < 1e-21). Above,
# the closed forms' cancellation in θ − sin θ is ~eps/θ² in the coefficient but only ~eps|v| in
# t = J_l(ω) v, where it multiplies |ω|² (the Jacobian kernels use the long series instead).
_A3, _B3, _C3 = (1.0, -1 / 6, 1 / 120), (0.5, -1 / 24, 1 / 720), (1 / 6, -1 / 120, 1 / 5040)
_E3, _D3 = (1.0, -1 / 12, -1 / 720), (1 / 12, 1 / 720, 1 / 30240)


def _exp_block(xi: np.ndarray, out: np.ndarray) -> None:
    # R and its half-angle quaternion (cos(θ/2), k ω), k = sin(θ/2)/θ, normalised by 2/|q|²
    s, ch, kh, scale = _matrix_from_rotvec_block(xi[:, :3], out[:, :3, :3])
    w, v = np.ascontiguousarray(xi.T).reshape(2, 3, -1)
    b = kh * scale
    a = b * ch  # sin θ/θ = 2 k cos(θ/2)
    b *= kh  # (1 − cos θ)/θ² = 2 k²
    c = np.subtract(1.0, a)
    c /= s  # (θ − sin θ)/θ³ = (1 − sin θ/θ)/θ²
    over = s == np.inf
    if over.any():  # |ω| > 1e154: θ² overflowed, t does not exist (NaN, as the scalar path)
        c[over] = np.nan
    small = s < 1e-6
    if small.any():
        a, b, c = (np.where(small, cf.horner(s, k), x) for k, x in ((_A3, a), (_B3, b), (_C3, c)))
    c *= w[0] * v[0] + w[1] * v[1] + w[2] * v[2]  # (θ − sin θ)/θ³ (ω·v)
    for k, (i, j) in enumerate(((1, 2), (2, 0), (0, 1))):  # t = a v + b ω × v + c (ω·v) ω
        tk = w[i] * v[j]
        tk -= w[j] * v[i]
        tk *= b
        tk += a * v[k]
        tk += c * w[k]
        out[:, k, 3] = tk
    out[:, 3, :3] = 0.0
    out[:, 3, 3] = 1.0


def _exp_one(xi: list[float]) -> np.ndarray:
    """One twist in Python floats (:func:`posekit.ops._scalar_lie.se3_exp12`, what the compiled
    batch kernel runs)."""
    m = se3_exp12(*xi)
    if m[0] != m[0]:  # non-finite ξ or |ω| > 1e154: the whole element NaN, as the batch
        return np.full((4, 4), np.nan)
    return np.fromiter((*m, 0.0, 0.0, 0.0, 1.0), np.float64, 16).reshape(
        4, 4
    )  # (np.array: +0.08 µs)


def exp(xi: np.ndarray) -> np.ndarray:
    """``exp(ξ)``: twists ``(ω, v) (..., 6)`` -> transforms ``(..., 4, 4)``; NaN in, NaN out."""
    xi = floats(xi, "xi")
    if xi.shape == (6,):
        return _exp_one(xi.tolist())
    if xi.shape[-1:] != (6,):
        raise InputError(f"expected twists of shape (..., 6), got shape {xi.shape}")
    fast = kernel("se3_exp", xi.size)
    if fast is not None and (out := fast(xi)) is not None:
        return out
    out = blocked(_exp_block, xi, 1, (4, 4))
    # non-finite input, or |ω| > 1e154 where θ² overflows (R is right there, t is not): all NaN
    bad = ~np.isfinite(xi).all(axis=-1) | np.isnan(out[..., :3, 3]).any(axis=-1)
    if bad.any():
        out[bad] = np.nan
    return out


def _log_block(X: np.ndarray, out: np.ndarray) -> None:
    wr = np.empty((len(X), 3))
    e, cos_half = so3._rotvec_from_matrix_block(X[:, :3, :3], wr)
    out[:, :3] = wr
    w, t = wr.T, np.ascontiguousarray(X[:, :3, 3].T)
    s = w[0] * w[0]
    s += w[1] * w[1]
    s += w[2] * w[2]
    e *= cos_half
    e *= 0.5  # (θ/2) cot(θ/2) = atan2(|q_v|, |w|) |w| / |q_v|: no extra trigonometry
    d = 1.0 - e
    d /= s
    small = s < 1e-6
    if small.any():
        e, d = np.where(small, cf.horner(s, _E3), e), np.where(small, cf.horner(s, _D3), d)
    dot = w[0] * t[0]
    dot += w[1] * t[1]
    dot += w[2] * t[2]
    d *= dot
    for k, (i, j) in enumerate(((1, 2), (2, 0), (0, 1))):  # v = e t − ω × t / 2 + d (ω·t) ω
        vk = w[j] * t[i]
        vk -= w[i] * t[j]
        vk *= 0.5
        vk += e * t[k]
        vk += d * w[k]
        out[:, 3 + k] = vk


def _log_one(X: list[list[float]]) -> np.ndarray:
    """One transform in Python floats (:func:`posekit.ops._scalar_lie.se3_log6`, what the
    compiled batch kernel runs)."""
    (a, b, c, _), (d, e, f, _), (g, h, i, _) = X[:3]
    total = a + b + c + d + e + f + g + h + i  # NaN or inf in R: not finite (log would be 0)
    if total - total != 0.0:
        return np.full(6, np.nan)
    xi = se3_log6(*X[0], *X[1], *X[2])
    v = xi[3] + xi[4] + xi[5]  # a NaN or inf translation: v all NaN (not ±inf beside NaN)
    return np.array(xi if v - v == 0.0 else (*xi[:3], math.nan, math.nan, math.nan))


def log(X: np.ndarray) -> np.ndarray:
    """``log(X)``: transforms ``(..., 4, 4)`` -> twists ``(ω, v) (..., 6)``, ``|ω| ∈ [0, π]``; a
    NaN or inf in ``R`` makes the whole twist NaN, in the translation only ``v`` (all three)."""
    X = floats(X, "X")
    if X.shape == (4, 4) or X.shape == (3, 4):  # one element (or its top rows)
        return _log_one(X.tolist())
    _top_rows(X)  # (3, 4): the top rows
    fast = kernel("se3_log", X.size)
    if fast is None or (out := fast(X)) is None:
        out = blocked(_log_block, X, 2, (6,))
    return cf.v_nan(so3.nan_where_not_finite(X[..., :3, :3], out))  # a NaN or inf in R: all NaN


def _top_rows(X: np.ndarray) -> None:
    """InputError unless ``X`` is ``(..., 4, 4)`` or ``(..., 3, 4)`` (the top rows)."""
    if X.shape[-1:] != (4,) or X.shape[-2:-1] not in ((3,), (4,)):
        raise InputError(f"expected transforms of shape (..., 4, 4), got shape {X.shape}")


def _adjoint_one(X: list[list[float]]) -> np.ndarray:
    """One 6×6 built from a flat tuple of Python floats (~3 µs; numpy's blocks cost ~15 µs)."""
    (a, b, c, x), (d, e, f, y), (g, h, i, z) = X[:3]
    # rows of hat(t) R: (y R[2] − z R[1], z R[0] − x R[2], x R[1] − y R[0])
    return np.array(
        (
            *(a, b, c, 0.0, 0.0, 0.0),
            *(d, e, f, 0.0, 0.0, 0.0),
            *(g, h, i, 0.0, 0.0, 0.0),
            *(y * g - z * d, y * h - z * e, y * i - z * f, a, b, c),
            *(z * a - x * g, z * b - x * h, z * c - x * i, d, e, f),
            *(x * d - y * a, x * e - y * b, x * f - y * c, g, h, i),
        )
    ).reshape(6, 6)


def adjoint(X: np.ndarray) -> np.ndarray:
    """``Ad(X) = [[R, 0], [hat(t) R, R]]`` ``(..., 6, 6)`` in the (ω, v) order; an element with
    a NaN or inf entry (an infinite translation too) is all NaN."""
    X = floats(X, "X")
    if X.shape == (4, 4) or X.shape == (3, 4):  # one element (or its top rows)
        m = X.tolist()  # a NaN or inf anywhere: the whole element NaN (as the batch)
        finite = all(map(math.isfinite, m[0])) and all(map(math.isfinite, m[1]))
        finite = finite and all(map(math.isfinite, m[2]))
        return _adjoint_one(m) if finite else np.full((6, 6), np.nan)
    _top_rows(X)
    R, t = X[..., :3, :3], X[..., :3, 3]
    A = np.zeros(X.shape[:-2] + (6, 6))
    A[..., :3, :3] = R
    A[..., 3:, 3:] = R
    with np.errstate(invalid="ignore", over="ignore"):  # inf · 0: NaN, made whole below
        A[..., 3:, :3] = np.matmul(so3_lie.hat(t), R)
    return cf.nan_where(X, 2, A)


def ad(xi: np.ndarray) -> np.ndarray:
    """The algebra adjoint ``ad(ξ) = [[hat ω, 0], [hat v, hat ω]]`` ``(..., 6, 6)``:
    ``ad(ξ) η = vee([hat ξ, hat η])``, ``Ad(exp ξ) = exp(ad ξ)``, ``J_l(ξ) = Σ ad(ξ)ᵏ/(k+1)!``."""
    xi = floats(xi, "xi")
    if xi.shape[-1:] != (6,):
        raise cf.shape_error(xi, (6,), "twists")
    A = np.zeros(xi.shape[:-1] + (6, 6))
    W = so3_lie.hat(xi[..., :3])
    A[..., :3, :3] = W
    A[..., 3:, 3:] = W
    A[..., 3:, :3] = so3_lie.hat(xi[..., 3:])
    return A


def _outer(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., :, None] * b[..., None, :]


def _q(w: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Barfoot's ``Q(ρ = v, φ = ω)`` ``(..., 3, 3)`` (Barfoot 2017, ch. 7), coefficients exact near 0.

    Written without matrix products through the skew identities ``a^b^ = b aᵀ − (a·b) I``,
    ``a^b^a^ = −(a·b) a^`` and ``a^a^ = a aᵀ − |a|² I``: with ``d = ω·v``, ``c = ω × v``,
    ``Q = V/2 + c₁ (v ωᵀ + ω vᵀ − 2d I − d P) + c₂ (ω cᵀ − c ωᵀ − 2θ² V + 3d P)
    − 2 c₃ d (ω ωᵀ − θ² I)`` where ``P = hat(ω)``, ``V = hat(v)``.
    """
    s = np.einsum("...i,...i->...", w, w)
    d = np.einsum("...i,...i->...", w, v)[..., None, None]
    c = np.cross(w, v)
    c1, c2, c3 = (k[..., None, None] for k in (cf.sinc3(s), cf.q2(s), cf.q3(s)))
    P, V = so3_lie.hat(w), so3_lie.hat(v)
    eye, s3 = np.eye(3), s[..., None, None]
    return (
        0.5 * V
        + c1 * (_outer(v, w) + _outer(w, v) - 2.0 * d * eye - d * P)
        + c2 * (_outer(w, c) - _outer(c, w) - 2.0 * s3 * V + 3.0 * d * P)
        - (2.0 * d) * c3 * (_outer(w, w) - s3 * eye)
    )


def _mul3(A: list[list[float]], B: list[list[float]]) -> list[list[float]]:
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def _jac_one(xi: list[float], inverse: bool) -> np.ndarray:
    """:func:`_jac` of one twist in Python floats (the same formulas, ~10x faster)."""
    x, y, z, p, q, r = xi
    s = x * x + y * y + z * z
    k = cf.all_floats(s)
    _, _, c1, c2, c3, _, _ = k
    d = x * p + y * q + z * r
    w, v, c = (x, y, z), (p, q, r), (y * r - z * q, z * p - x * r, x * q - y * p)
    P = ((0.0, -z, y), (z, 0.0, -x), (-y, x, 0.0))
    V = ((0.0, -r, q), (r, 0.0, -p), (-q, p, 0.0))
    Q = [
        [
            0.5 * V[i][j]
            + c1 * (v[i] * w[j] + w[i] * v[j] - d * P[i][j] - (2.0 * d if i == j else 0.0))
            + c2 * (w[i] * c[j] - c[i] * w[j] - 2.0 * s * V[i][j] + 3.0 * d * P[i][j])
            - 2.0 * d * c3 * (w[i] * w[j] - (s if i == j else 0.0))
            for j in range(3)
        ]
        for i in range(3)
    ]
    J = so3_lie.jac_one([x, y, z], inverse, 1.0, k)  # the same s, the same coefficients
    low = [[-e for e in row] for row in _mul3(_mul3(J, Q), J)] if inverse else Q
    z3 = (0.0, 0.0, 0.0)
    return np.array([(*J[i], *z3) for i in range(3)] + [(*low[i], *J[i]) for i in range(3)])


def _jac_block(xi: np.ndarray, J: np.ndarray, inverse: bool) -> None:
    """The left Jacobians of a block ``(m, 6)`` (or their inverses) into ``J (m, 6, 6)``."""
    w, v = xi[:, :3], xi[:, 3:]
    Q = _q(w, v)
    if inverse:
        Jw = so3_lie.jac_left_inv(w)
        J[:, 3:, :3] = -(Jw @ Q @ Jw)
    else:
        J[:, 3:, :3] = Q
        Jw = so3_lie.jac_left(w)
    J[:, :3, :3] = Jw
    J[:, 3:, 3:] = Jw
    J[:, :3, 3:] = 0.0
    with np.errstate(over="ignore"):  # |ω|² overflowing (|ω| > ~1.3e154): a whole-NaN element,
        over = np.isinf(np.einsum("ij,ij->i", w, w))  # as exp gives, not a NaN block beside 0s
    over |= ~np.isfinite(xi).all(axis=-1)  # NaN or inf anywhere (an inf v too): whole NaN
    if over.any():
        J[over] = np.nan


def _jac(xi: np.ndarray, inverse: bool) -> np.ndarray:
    """The left Jacobian of ``ξ`` (or its inverse), ``(..., 6, 6)``; blocked over the batch so
    the ~15 intermediate (m, 3, 3) arrays stay block-sized (72 MB each at N = 1e6 otherwise)."""
    if xi.shape == (6,):
        c = xi.tolist()
        finite = all(map(math.isfinite, c)) and math.isfinite(
            c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
        )
        return _jac_one(c, inverse) if finite else np.full((6, 6), np.nan)
    if xi.shape[-1:] != (6,):
        raise cf.shape_error(xi, (6,), "twists")
    return blocked(lambda b, o: _jac_block(b, o, inverse), xi, 1, (6, 6))


def jac_left(xi: np.ndarray) -> np.ndarray:
    """``J_l(ξ)`` ``(..., 6, 6)``: ``exp(ξ + δ) ≈ exp(J_l(ξ) δ) exp(ξ)``."""
    return _jac(floats(xi, "xi"), inverse=False)


def jac_right(xi: np.ndarray) -> np.ndarray:
    """``J_r(ξ) = J_l(−ξ)`` ``(..., 6, 6)``: ``exp(ξ + δ) ≈ exp(ξ) exp(J_r(ξ) δ)``."""
    return _jac(-floats(xi, "xi"), inverse=False)


def jac_left_inv(xi: np.ndarray) -> np.ndarray:
    """``J_l(ξ)⁻¹`` ``(..., 6, 6)`` in closed form; undefined at ``|ω| = 2πk``, k ≥ 1."""
    return _jac(floats(xi, "xi"), inverse=True)


def jac_right_inv(xi: np.ndarray) -> np.ndarray:
    """``J_r(ξ)⁻¹ = J_l(−ξ)⁻¹`` ``(..., 6, 6)``; undefined at ``|ω| = 2πk``, k ≥ 1."""
    return _jac(-floats(xi, "xi"), inverse=True)
