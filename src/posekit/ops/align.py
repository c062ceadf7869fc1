"""Alignment and averaging kernels: Wahba / Kabsch, Umeyama, and the chordal L2 mean of rotations.

Convention: ``a ≈ R b`` (``a ≈ s R b + t`` for points), so ``R = R_AB`` when the rows of ``a``
are coordinates in frame A and the rows of ``b`` the same vectors in frame B.

Sources: Wahba's problem solved by the SVD (Kabsch 1976; Markley 1988), the similarity
alignment of Umeyama (1991, IEEE PAMI 13(4)), and the chordal L2 mean ``project(Σ wᵢ Rᵢ)``
(Hartley et al., "Rotation Averaging", IJCV 103, 2013, §5.3), which equals the quaternion
eigenvector mean scipy's ``Rotation.mean`` computes, since ``tr(RᵀRᵢ) = 4 (q·qᵢ)² − 1``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from posekit._array import EPS, as_array
from posekit._options import flag
from posekit.errors import InputError
from posekit.ops import quat, vec
from posekit.ops.so3 import project

__all__ = ["align_points", "align_vectors", "chordal_mean", "shortest_rotation"]

#: Sets whose second singular value is below this fraction of the first are treated as
#: collinear: the rotation about their common line is not determined by the data.
COLLINEAR_BELOW = 64 * EPS

_NAN3 = np.full((3, 3), np.nan)
_TINY = 2.0**-960  # moments below this (53 bits above the subnormals) may have lost digits


def _pairs(a: object, b: object, what: str) -> tuple[np.ndarray, np.ndarray]:
    """``a``, ``b`` as ``(N, 3)`` arrays of the same shape (a single ``(3,)`` is N = 1)."""
    A = as_array(a, (3,), f"{what} a")
    B = as_array(b, (3,), f"{what} b")
    if A.ndim > 2 or B.ndim > 2 or A.shape != B.shape:
        raise InputError(
            f"expected {what} a and b of one shape (N, 3) or (3,), got {A.shape} and {B.shape}"
        )
    A, B = A.reshape(-1, 3), B.reshape(-1, 3)
    if len(A) == 0:
        raise InputError(f"expected at least one pair of {what}, got none")
    return A, B


def _weights(weights: object, n: int, allow_inf: bool) -> np.ndarray:
    """Weights ``(N,)`` checked: non-negative, not all zero, at most one inf (where allowed)."""
    if weights is None:
        return np.ones(n)
    w = as_array(weights, (), "weights")
    if w.shape != (n,):
        raise InputError(f"expected weights of shape ({n},), one per pair, got {w.shape}")
    bad = w < 0
    if bad.any():
        i = int(np.argmax(bad))
        raise InputError(f"expected non-negative weights, got {float(w[i])!r} at index {i}")
    inf = np.isinf(w)
    if inf.sum() > (1 if allow_inf else 0):
        raise InputError(
            "expected at most one infinite weight (the primary pair), "
            f"got {int(inf.sum())} at indices {np.flatnonzero(inf).tolist()}"
            if allow_inf
            else "expected finite weights, got inf at index " + str(int(np.argmax(inf)))
        )
    if not (w > 0).any() and not np.isnan(w).any():
        raise InputError("expected at least one positive weight, got all zero")
    return w


def shortest_rotation(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The rotation ``(3, 3)`` by the smallest angle taking the direction of ``u`` to that of ``v``.

    Quaternion ``(1 + û·v̂, û × v̂)`` normalised, written with the half vector ``h = û + v̂`` as
    ``(h·h / 2, û × h)`` (``1 + û·v̂ = |h|²/2`` for unit vectors; ``û·h`` would cancel to
    ``~1e-16`` absolute near a half turn, a rotation ``1e-16/|h|`` rad off). Opposite
    directions: the half turn about ``û × eₖ`` (``eₖ`` the basis vector of ``û``'s smallest
    component, the first one on a tie). Zero vectors are refused.
    """
    u, v = as_array(u, (3,), "u"), as_array(v, (3,), "v")
    if u.ndim != 1 or v.ndim != 1:  # was numpy's "truth value of an array is ambiguous"
        raise InputError(
            f"expected one vector u and one v of shape (3,), got {u.shape} and {v.shape}"
        )
    uh, nu = vec.unit(u)
    vh, nv = vec.unit(v)
    if nu == 0 or nv == 0:
        raise InputError("expected non-zero vectors to align a single pair, got a zero vector")
    h = uh + vh
    q = np.concatenate([[0.5 * (h @ h)], np.cross(uh, h)])
    if not q.any():  # exactly opposite (or underflow of h): a half turn about a perpendicular
        e = np.zeros(3)
        e[int(np.argmin(np.abs(uh)))] = 1.0
        q = np.concatenate([[0.0], np.cross(uh, e)])
    return quat.matrix_from_quat(q / vec.norm(q))


def _kabsch(H: np.ndarray) -> np.ndarray:
    """``argmax_R tr(Rᵀ H)`` over rotations: ``U diag(1, 1, det(U Vᵀ)) Vᵀ``; collinear data
    (rank ≤ 1): the shortest rotation taking ``v₁`` onto ``u₁`` (the rest is undetermined)."""
    U, S, Vt = np.linalg.svd(H)
    if S[1] <= COLLINEAR_BELOW * S[0]:
        if S[0] == 0:  # no information at all (zero vectors, one point): the identity
            return np.eye(3)
        return shortest_rotation(Vt[0], U[:, 0])
    d = 1.0 if np.linalg.det(U @ Vt) > 0 else -1.0
    U[:, 2] *= d
    return U @ Vt


def _about_axis(n: np.ndarray, theta: float) -> np.ndarray:
    """``R(n, θ)`` for a unit axis ``n``: Rodrigues, ``I + sin θ [n]× + (1 − cos θ) [n]×²``."""
    K = np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])
    return np.eye(3) + math.sin(theta) * K + (1.0 - math.cos(theta)) * (K @ K)


def _constrained(A: np.ndarray, B: np.ndarray, w: np.ndarray, k: int) -> np.ndarray:
    """Primary pair ``k`` aligned exactly (shortest rotation), then the turn about it that best
    aligns the others (the align-constrain solution): ``θ = atan2(Σ w n·(c × a), Σ w (a·c −
    (n·a)(n·c)))`` for ``c = R₁ b`` (Rodrigues' formula in the loss, maximised over θ)."""
    R1 = shortest_rotation(B[k], A[k])
    n = vec.unit(A[k])[0]
    rest = np.arange(len(A)) != k
    a, c, ws = A[rest], B[rest] @ R1.T, w[rest]
    s = ws @ (np.cross(c, a) @ n)
    cc = ws @ (np.einsum("ij,ij->i", a, c) - (a @ n) * (c @ n))
    return _about_axis(n, math.atan2(s, cc)) @ R1


def _rssd(A: np.ndarray, B: np.ndarray, w: np.ndarray | None, R: np.ndarray) -> float:
    """``sqrt(Σ wᵢ |aᵢ − R bᵢ|²)`` evaluated directly (no cancellation at a perfect fit); where
    the squares overflow or underflow, again on the data scaled by powers of two (exact).
    Called under ``np.errstate(over="ignore", invalid="ignore")``."""
    r = B @ np.ascontiguousarray(R.T)
    r -= A
    ss = float(np.einsum("ij,ij->", r, r) if w is None else w @ np.einsum("ij,ij->i", r, r))
    if _TINY <= ss < math.inf or len(A) == 0:
        return math.sqrt(ss)
    k = max(_exponent(A), _exponent(B))  # one scale for both: r is their difference
    kw = 0 if w is None else 2 * ((_exponent(w) + 1) // 2)  # even: its square root is exact
    r = np.ldexp(B, -k) @ np.ascontiguousarray(R.T)
    r -= np.ldexp(A, -k)
    d = np.einsum("ij,ij->i", r, r)
    ss = float(d.sum() if w is None else np.ldexp(w, -kw) @ d)
    return float(np.ldexp(math.sqrt(ss), k + kw // 2))  # inf only if the RSSD itself is


def _exponent(X: np.ndarray) -> int:
    """``k`` with ``max |X| < 2**k`` (0 for zeros): ``X * 2**-k`` is at most 1 in magnitude, and
    scaling by a power of two is exact (finite ``X``)."""
    return math.frexp(float(np.max(np.abs(X), initial=0.0)))[1]


def _safe(H: np.ndarray) -> bool:
    """``H`` finite (nothing overflowed) and at least ``2**-960`` in its largest magnitude
    (nothing lost to underflow); else the data are scaled by powers of two first. The sum of
    squares decides the common case in one BLAS call (``np.vdot`` raises no warnings)."""
    hh = float(np.vdot(H, H))
    if 2.0**-1000 <= hh < math.inf:
        return True
    return bool(np.isfinite(H).all()) and float(np.abs(H).max()) >= _TINY


def align_vectors(a: object, b: object, weights: object = None) -> tuple[np.ndarray, float]:
    """Wahba's problem: ``R (3, 3)`` minimising ``½ Σ wᵢ |aᵢ − R bᵢ|²``, and the RSSD.

    ``a``, ``b``: ``(N, 3)`` or ``(3,)``. One pair: the shortest rotation taking ``b`` onto
    ``a``'s direction. One infinite weight: that pair is aligned exactly, the others decide
    the turn about it, and the primary pair adds 0 to the RSSD. Collinear sets: the shortest
    rotation between the two lines. Pairs of weight 0 are ignored. NaN or inf in the data
    (with a non-zero weight) or NaN weights: a NaN rotation and RSSD. Data or weights whose
    products would overflow or underflow (beyond ~1e±150) are scaled by powers of two first.
    """
    A, B = _pairs(a, b, "vectors")
    w = None if weights is None else _weights(weights, len(A), allow_inf=True)
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is detected, then avoided
        if w is None or np.isfinite(w).all():
            H = A.T @ B if w is None else (A * w[:, None]).T @ B  # Σ wᵢ aᵢ bᵢᵀ: one BLAS product
            if _safe(H):
                R = shortest_rotation(B[0], A[0]) if len(A) == 1 else _kabsch(H)
                return R, _rssd(A, B, w, R)
        return _align_special(A, B, np.ones(len(A)) if w is None else w)


def _align_special(A: np.ndarray, B: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, float]:
    """The slow path: NaN weights or data, pairs of weight 0 dropped, an infinite weight, or
    moments that over- or underflow: ``a``, ``b`` and the finite weights scaled by powers of
    two to at most 1 (exact; ``R`` does not change with a positive scale of either)."""
    live = w != 0
    if np.isnan(w).any() or not (np.isfinite(A[live]).all() and np.isfinite(B[live]).all()):
        return _NAN3.copy(), math.nan
    A, B, w = A[live], B[live], w[live]
    inf = np.isinf(w)
    A1, B1 = np.ldexp(A, -_exponent(A)), np.ldexp(B, -_exponent(B))
    w1 = np.ldexp(w, -_exponent(w[~inf]))
    if len(A) == 1:
        R = shortest_rotation(B1[0], A1[0])
    elif inf.any():
        R = _constrained(A1, B1, w1, int(np.argmax(inf)))
    else:
        R = _kabsch((A1 * w1[:, None]).T @ B1)
    rest = ~inf
    return R, _rssd(A[rest], B[rest], w[rest], R)


def align_points(
    a: object, b: object, weights: object = None, with_scale: bool = False
) -> tuple[np.ndarray, np.ndarray, float]:
    """Rigid (Kabsch) or similarity (Umeyama 1991) alignment: ``a ≈ s R b + t``.

    Returns ``R (3, 3)``, ``t (3,)``, ``s`` (1 unless ``with_scale``) minimising
    ``Σ wᵢ |aᵢ − (s R bᵢ + t)|²``. Fewer than two distinct points leave the rotation free
    (the identity is returned); collinear points: the shortest rotation between the lines.
    The scale needs a spread of ``b``; NaN or inf data (non-zero weight): NaN results. Data or
    weights whose moments would overflow or underflow are scaled by powers of two first.
    """
    with_scale = flag(with_scale, "with_scale")
    A, B = _pairs(a, b, "points")
    w = None if weights is None else _weights(weights, len(A), allow_inf=False)
    ka = kb = 0
    moments = _moments(A, B, w)
    if not (_safe(moments[2]) and _TINY <= moments[3] < math.inf):  # overflow, underflow, NaN
        if w is not None:
            live = w != 0  # NaN or inf only in pairs of weight 0: they take no part
            A, B, w = A[live], B[live], np.ldexp(w[live], -_exponent(w))
        if not (np.isfinite(A).all() and np.isfinite(B).all()) or (
            w is not None and np.isnan(w).any()
        ):
            return _NAN3.copy(), np.full(3, np.nan), math.nan
        ka, kb = _exponent(A), _exponent(B)  # a ≈ s R b + t holds as a' ≈ s' R b' + t'
        moments = _moments(np.ldexp(A, -ka), np.ldexp(B, -kb), w)
    mean_a, mean_b, H, var_b = moments
    R = _kabsch(H)
    s = 1.0
    if with_scale:
        if var_b == 0:
            raise InputError("expected points b with a spread to fit a scale, got one point")
        s = float(np.einsum("ij,ij->", R, H)) / var_b  # tr(Rᵀ H) / σ_b² (Umeyama eq. 42)
    if ka == kb == 0:
        return R, mean_a - s * (R @ mean_b), s
    with np.errstate(over="ignore", invalid="ignore"):  # inf only where s or t itself is
        s = float(np.ldexp(s, ka - kb)) if with_scale else 1.0  # a, b units: s' 2^(ka − kb)
        return R, np.ldexp(mean_a, ka) - s * (R @ np.ldexp(mean_b, kb)), s


def _moments(
    A: np.ndarray, B: np.ndarray, w: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Weighted centroids of ``a`` and ``b``, the cross-covariance ``H = Σ wᵢ a₀ᵢ b₀ᵢᵀ / Σ w``
    of the centred points and the variance ``σ_b² = Σ wᵢ |b₀ᵢ|² / Σ w``."""
    with np.errstate(invalid="ignore", over="ignore"):
        if w is None:
            mean_a, mean_b = _sum_rows(A) / len(A), _sum_rows(B) / len(B)
            A0, B0 = A - mean_a, B - mean_b
            return mean_a, mean_b, (A0.T @ B0) / len(A), float(np.vdot(B0, B0)) / len(B)
        w = w / w.sum()
        mean_a, mean_b = w @ A, w @ B
        A0, B0 = A - mean_a, B - mean_b
        H = (A0 * w[:, None]).T @ B0
        return mean_a, mean_b, H, float(w @ np.einsum("ij,ij->i", B0, B0))


def chordal_mean(R: np.ndarray, weights: np.ndarray | None, axis: tuple[int, ...]) -> np.ndarray:
    """Chordal L2 mean over the batch axes ``axis`` of ``R (..., 3, 3)``: ``project(Σ wᵢ Rᵢ)``.

    ``weights`` broadcast to the batch shape (checked by the caller). The projection is the
    SVD polar factor; the mean is not unique where the sum is rank-deficient (e.g. two
    rotations a half turn apart), as for every chordal mean.
    """
    batch = R.shape[:-2]
    if sorted(axis) != list(range(len(batch))):  # some axes: numpy's reductions
        M = R.sum(axis=axis) if weights is None else (R * weights[..., None, None]).sum(axis=axis)
        return project(M)
    R9 = np.ascontiguousarray(R).reshape(-1, 9)
    if weights is not None:
        return project(
            np.einsum("i,ij->j", np.broadcast_to(weights, batch).ravel(), R9).reshape(3, 3)
        )
    return project(_sum_rows(R9).reshape(3, 3))


def _sum_rows(X: np.ndarray) -> np.ndarray:
    """``X.sum(axis=0)`` for a contiguous ``(N, c)``, ~4x faster for small ``c``: rows folded 64
    at a time into long rows, so numpy's reduction runs over ``64 c`` contiguous columns."""
    k, c = len(X) // 64, X.shape[1]
    head = X[: 64 * k].reshape(k, 64 * c).sum(axis=0).reshape(64, c).sum(axis=0)
    return head + X[64 * k :].sum(axis=0)


def _axis_int(k: Any) -> bool:
    """``k`` is an integer axis (a Python or numpy int, not a bool)."""
    return isinstance(k, int | np.integer) and not isinstance(k, bool)


def mean_axes(shape: tuple[int, ...], axis: Any) -> tuple[int, ...]:
    """The batch axes a mean reduces: ``None`` = all; ints may be negative (numpy rules)."""
    if 0 in shape:
        raise InputError(f"expected at least one rotation to average, got batch shape {shape}")
    if axis is None:
        return tuple(range(len(shape)))
    axes: Any = (axis,) if isinstance(axis, int | np.integer) else axis
    n = len(shape)
    try:  # ints only: "01" iterated to axes (0, 1), 1.9 truncated to 1, True read as 1
        if isinstance(axes, str | bytes) or not all(_axis_int(k) for k in axes):
            raise TypeError
        out = tuple(int(k) % n for k in axes if -n <= int(k) < n)
        if len(out) != len(axes):
            raise ValueError
    except (TypeError, ValueError, ZeroDivisionError):
        raise InputError(
            f"expected axis None, an int or a tuple of ints within batch shape {shape}, "
            f"got {axis!r}"
        ) from None
    if len(set(out)) != len(out):
        raise InputError(f"expected distinct axes, got {axis!r}")
    return out


def mean_weights(weights: object, shape: tuple[int, ...], axes: tuple[int, ...]) -> np.ndarray:
    """Weights broadcast to the batch ``shape``: finite, non-negative, a positive sum per mean;
    returned divided by each mean's largest weight (the same means; 1e308s do not overflow)."""
    w = as_array(weights, (), "weights")
    try:
        w = np.broadcast_to(w, shape)
    except ValueError:
        raise InputError(
            f"expected weights that broadcast to the batch shape {shape}, got {w.shape}"
        ) from None
    bad = (w < 0) | np.isinf(w)
    if bad.any():
        i = np.unravel_index(int(np.argmax(bad)), shape)
        raise InputError(
            f"expected finite non-negative weights, got {float(w[i])!r} at index "
            f"{tuple(int(k) for k in i)}"
        )
    top = w.max(axis=axes, keepdims=True)  # scaled by each mean's largest: no overflow in Σ wᵢ Rᵢ
    if np.any(top == 0):
        raise InputError("expected a positive sum of weights for every mean, got all zero")
    return w / top
