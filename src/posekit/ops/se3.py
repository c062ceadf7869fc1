"""SE(3) kernels on homogeneous transforms ``(..., 4, 4)``: build, compose, closed-form inverse,
apply to points (rotated and translated) and to free vectors (rotated only), homogeneous
coordinates. Lecture: "Homogene 3D-Translationsmatrix", "Homogene Transformationsmatrizen".

``X_AB = [[R_AB, p_AB], [0, 1]]`` maps points in B to points in A: ``p_A = R_AB p_B + p_AB``.
"""

from __future__ import annotations

import math

import numpy as np

from posekit._array import blocked, floats
from posekit._fast import kernel
from posekit._options import flag
from posekit.errors import InputError
from posekit.ops.checks import nan_where_rotation_not_finite
from posekit.ops.so3 import apply as rotate
from posekit.ops.so3 import rotate_rows

__all__ = [
    "Tl",
    "apply",
    "apply_vectors",
    "compose",
    "exact_blocks",
    "from_homogeneous",
    "from_rt",
    "homogeneous_rotation",
    "inverse",
    "to_homogeneous",
    "translation",
]

_BOTTOM = np.array([0.0, 0.0, 0.0, 1.0])
_F64 = np.dtype(np.float64)
# the one-element paths' constructors (no module lookup: ~0.02 µs a call)
_array, _fromiter, _concatenate, _ones = np.array, np.fromiter, np.concatenate, np.ones


def from_rt(R: np.ndarray, t: np.ndarray, *, checked: bool = False) -> np.ndarray:
    """``[[R, t], [0, 1]]`` from ``R (..., 3, 3)`` and ``t (..., 3)``, broadcasting the batch.

    A rotation with a NaN or inf entry makes its whole element NaN (translation and bottom row
    too: the NaN policy of ``SE3.from_matrix``); a non-finite ``t`` stays in the translation.
    ``checked``: ``R`` are the object layer's rotations (finite, or NaN throughout), so one
    entry of each tells (0.3 µs less for one element). Lists and other real dtypes as
    float64; text, bools, complex numbers and None refused by name
    (:func:`posekit._array.floats`), as by every kernel here.
    """
    if checked is not True and checked is not False:  # (two identity tests: the hot path)
        checked = flag(checked, "checked")
    try:  # float64 arrays go on as they are: one test (~0.01 µs), no call
        if not (R.dtype is _F64 is t.dtype):
            R, t = floats(R, "R"), floats(t, "t")
    except AttributeError:  # a list, None: was numpy's "no attribute 'shape'"
        R, t = floats(R, "R"), floats(t, "t")
    if R.shape == (3, 3) and t.shape == (3,):  # one: Python floats, 2.5x faster
        (a, b, c), (d, e, f), (g, h, i) = R.tolist()
        x, y, z = t.tolist()
        total = a if checked else a + b + c + d + e + f + g + h + i  # (overflow: each one)
        if total - total != 0.0 and (checked or not all(map(math.isfinite, R.flat))):
            return np.full((4, 4), np.nan)  # a NaN or inf in R: the whole element NaN
        return _fromiter(
            (a, b, c, x, d, e, f, y, g, h, i, z, 0.0, 0.0, 0.0, 1.0), _F64, 16
        ).reshape(4, 4)  # (the module's aliases: 0.03 µs less than np.fromiter, np.float64)
    shape = np.broadcast_shapes(R.shape[:-2], t.shape[:-1])
    X = np.empty(shape + (4, 4))
    X[..., :3, :3] = R
    X[..., :3, 3] = t
    X[..., 3, :] = _BOTTOM
    return nan_where_rotation_not_finite(R, X, checked=checked)


def translation(t: np.ndarray) -> np.ndarray:
    """The lecture's ``Tl(t) = [[I, t], [0, 1]]`` for ``t (..., 3)``."""
    try:
        if t.dtype is not _F64:
            t = floats(t, "t")
    except AttributeError:  # a list, None
        t = floats(t, "t")
    if t.shape == (3,):  # one: Python floats, 5x faster
        x, y, z = t.tolist()
        return _fromiter(
            (1.0, 0.0, 0.0, x, 0.0, 1.0, 0.0, y, 0.0, 0.0, 1.0, z, 0.0, 0.0, 0.0, 1.0),
            _F64,
            16,
        ).reshape(4, 4)
    X = np.zeros(t.shape[:-1] + (4, 4))
    X[..., (0, 1, 2, 3), (0, 1, 2, 3)] = 1.0
    X[..., :3, 3] = t
    return X


def homogeneous_rotation(R: np.ndarray) -> np.ndarray:
    """The lecture's ``R̃ = [[R, 0], [0, 1]]`` for ``R (..., 3, 3)``."""
    return from_rt(R, np.zeros(3))


def compose(X_AB: np.ndarray, X_BC: np.ndarray) -> np.ndarray:
    """``X_AC = X_AB X_BC`` (lecture: ``T_C^A = T_B^A T_C^B``), broadcasting.

    In a batch a non-finite translation stays in the translation: ``[[R₁R₂, R₁p₂ + p₁], [0,
    1]]`` (the 4×4 product's ``NaN · 0`` puts it into the rotation rows or the bottom row), see
    :func:`exact_blocks`; the compiled loop's own sum tells where, so the usual batch pays
    nothing (the numpy path one pass). One pair is the plain product.
    """
    try:  # float64 arrays go on as they are: one test (~0.01 µs), no call
        if not (X_AB.dtype is _F64 is X_BC.dtype):
            X_AB, X_BC = floats(X_AB, "X_AB"), floats(X_BC, "X_BC")
    except AttributeError:  # a list, None: was numpy's "no attribute 'shape'"
        X_AB, X_BC = floats(X_AB, "X_AB"), floats(X_BC, "X_BC")
    na, nb = X_AB.ndim, X_BC.ndim
    if na > 2 or nb > 2:
        fast = kernel("compose_checked", X_AB.size + X_BC.size)
        if fast is not None and (done := fast(X_AB, X_BC)) is not None:
            out, check = done  # the loop's sum of the diagonals and last columns: no extra pass
            return out if check - check == 0.0 else exact_blocks(X_AB, X_BC, out)
        with np.errstate(invalid="ignore", over="ignore"):  # inf/NaN: NaN out, no warning
            out = np.matmul(X_AB, X_BC)
            finite = np.isfinite(out.sum())  # the usual case: one pass, nothing to repair
        return out if finite else exact_blocks(X_AB, X_BC, out)
    # one pair: the plain product (any check of it costs 0.3-0.5 µs, +30-50 % on the most
    # frequent call), so a non-finite translation of ONE element spreads NaN into its product
    # (np.dot: the same BLAS product as matmul's for 2-D, 0.2 µs less; see ops.so3.compose)
    return np.dot(X_AB, X_BC) if na and nb else np.matmul(X_AB, X_BC)  # (0-d: matmul refuses)


def exact_blocks(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """``C = A B`` of homogeneous ``(..., n, n)`` (n = 3, 4) with the elements whose last column
    is not finite recomputed by blocks, ``[[R_A R_B, R_A p_B + p_A], [0, 1]]``: in the plain
    product a NaN or inf translation meets the zeros of the other bottom row (``NaN · 0``) and
    spoils rotation rows (``p_A``) or the bottom row (``p_B``). An operand with a non-finite
    rotation keeps its product whole NaN. Modifies and returns ``C``."""
    k = C.shape[-1] - 1
    with np.errstate(invalid="ignore", over="ignore"):
        bad = ~np.isfinite(C[..., :, k]).all(-1)
        if not bad.any():
            return C
        a = np.broadcast_to(A, C.shape)[bad]
        b = np.broadcast_to(B, C.shape)[bad]
        R = np.matmul(a[..., :k, :k], b[..., :k, :k])
        fix = np.empty(a.shape)
        fix[..., :k, :k] = R
        fix[..., :k, k] = np.matmul(a[..., :k, :k], b[..., :k, k:])[..., 0] + a[..., :k, k]
        fix[..., k, :k] = 0.0
        fix[..., k, k] = 1.0
        C[bad] = nan_where_rotation_not_finite(R, fix)
    return C


def _inverse_one(X_AB: np.ndarray) -> np.ndarray:
    # One 4×4 in Python floats, built from a flat tuple: ~3× faster than numpy's small-array calls.
    (r00, r01, r02, x), (r10, r11, r12, y), (r20, r21, r22, z), _ = X_AB.tolist()
    u = -(r00 * x + r10 * y + r20 * z)
    v = -(r01 * x + r11 * y + r21 * z)
    w = -(r02 * x + r12 * y + r22 * z)
    s = u + v + w  # a NaN or inf in R reaches −Rᵀt (NaN·t, inf·0 = NaN, inf·t = ±inf)
    # rare: each entry of R checked (a non-finite t alone, or finite entries whose products
    # overflow, |r| ~ 1e308, are no NaN R); a NaN R: the whole inverse NaN, no (0, 0, 0, 1) row
    if s - s != 0.0 and not all(map(math.isfinite, (r00, r01, r02, r10, r11, r12, r20, r21, r22))):
        return np.full((4, 4), np.nan)
    return np.fromiter(  # (fromiter: 0.08 µs less than np.array for 16 floats)
        (*(r00, r10, r20, u), *(r01, r11, r21, v), *(r02, r12, r22, w), *(0.0, 0.0, 0.0, 1.0)),
        np.float64,
        16,
    ).reshape(4, 4)


def inverse(X_AB: np.ndarray) -> np.ndarray:
    """Closed form ``X_BA = [[Rᵀ, −Rᵀ t], [0, 1]]`` (lecture: ``T⁻¹``), never a general inverse;
    a NaN or inf in ``R`` makes the whole inverse NaN (a non-finite ``t`` stays in ``−Rᵀ t``)."""
    X_AB = floats(X_AB, "X_AB")
    if X_AB.shape == (4, 4):
        return _inverse_one(X_AB)
    _check_transforms(X_AB)
    fast = kernel("se3_inverse", X_AB.size)
    if fast is not None and (out := fast(X_AB)) is not None:
        return out  # (the loop makes an element with a non-finite rotation whole NaN itself)
    finite = [True]

    def block(X: np.ndarray, out: np.ndarray) -> None:
        if not _inverse_block(X, out):
            finite[0] = False

    out = blocked(block, X_AB, 2, (4, 4))
    if finite[0]:  # the usual case: no second pass over the batch
        return out
    return nan_where_rotation_not_finite(X_AB[..., :3, :3], out)  # NaN elements stay whole


def _inverse_block(X: np.ndarray, out: np.ndarray) -> bool:
    """One block ``(m, 4, 4)`` of :func:`inverse`, written into ``out``: the transpose, then
    ``(−Rᵀt)ᵢ = Σⱼ Rⱼᵢ (−tⱼ)`` by whole-column products and sums (``−t`` first copied into
    contiguous rows; 1.1-1.6x faster than one ``einsum`` per block from 1000 rows, whose inner
    loops run over 3 entries; below 512 rows the einsum; the same sums in the same order,
    negation exact). Returns whether the new
    translations are all finite: a NaN or inf in R reaches ``−Rᵀt`` (NaN·t, inf·0 = NaN,
    inf·t = ±inf), so True clears the block's rotations (summed while the block is in cache:
    a separate pass over 10⁵ transforms cost ~10 % of the inverse)."""
    R, m = X[:, :3, :3], X.shape[0]
    out[:, :3, :3] = np.swapaxes(R, 1, 2)
    if (
        m < 512
    ):  # a small block: one einsum's call costs less than the columns' 16 (100: 8 vs 14 us)
        np.einsum("nji,nj->ni", R, np.negative(X[:, :3, 3]), out=out[:, :3, 3])
        out[:, 3] = _BOTTOM
        return bool(np.isfinite(out[:, :3, 3].sum()))
    nt = np.negative(X[:, :3, 3].T, out=np.empty((3, m)))
    a, b = np.empty(m), np.empty(m)
    for i in range(3):
        np.multiply(R[:, 0, i], nt[0], out=a)
        a += np.multiply(R[:, 1, i], nt[1], out=b)
        np.multiply(R[:, 2, i], nt[2], out=b)
        np.add(a, b, out=out[:, i, 3])
    out[:, 3] = _BOTTOM
    t = out[:, :3, 3]
    return bool(np.isfinite(t[:, 0].sum() + t[:, 1].sum() + t[:, 2].sum()))


def _check_transforms(X: np.ndarray) -> None:
    """``InputError`` unless ``X`` is ``(..., 4, 4)`` (or its top rows, ``(..., 3, 4)``)."""
    if X.shape[-2:] not in ((4, 4), (3, 4)):
        raise InputError(f"expected transforms of shape (..., 4, 4), got shape {X.shape}")


def apply(X_AB: np.ndarray, p_B: np.ndarray) -> np.ndarray:
    """Points: ``p_A = R_AB p_B + p_AB``, ``(..., 4, 4)`` and ``(..., 3)`` -> ``(..., 3)``."""
    try:  # float64 arrays go on as they are: one test (~0.01 µs), no call
        if not (X_AB.dtype is _F64 is p_B.dtype):
            X_AB, p_B = floats(X_AB, "X_AB"), floats(p_B, "p_B")
    except AttributeError:  # a list, None: was numpy's "no attribute 'shape'"
        X_AB, p_B = floats(X_AB, "X_AB"), floats(p_B, "p_B")
    if X_AB.ndim == 2 and p_B.ndim == 1:  # one point in Python floats: 2x faster
        try:  # (the unpacking tests the shapes: 0.03 µs less than two .shape == tests)
            ((a, b, c, u), (d, e, f, v), (g, h, i, w), _), (x, y, z) = X_AB.tolist(), p_B.tolist()
        except ValueError:  # not (4, 4) and (3,): the batch path says what is wrong
            pass
        else:
            return _array(
                [a * x + b * y + c * z + u, d * x + e * y + f * z + v, g * x + h * y + i * z + w]
            )
    if p_B.shape[-1:] != (3,):
        raise InputError(f"expected points of shape (..., 3), got shape {p_B.shape}")
    _check_transforms(X_AB)
    fast = kernel("rotate", X_AB.size + p_B.size)
    if fast is not None and (out := fast(X_AB, p_B, True)) is not None:
        return out
    if X_AB.ndim == 2 or X_AB.shape[:-2] == p_B.shape[:-1]:  # one, or one per point
        return rotate_rows(X_AB, p_B, True)
    with np.errstate(invalid="ignore", over="ignore"):  # inf/NaN points: NaN out, no warning
        return np.matmul(X_AB[..., :3, :3], p_B[..., None])[..., 0] + X_AB[..., :3, 3]


def apply_vectors(X_AB: np.ndarray, v_B: np.ndarray) -> np.ndarray:
    """Free vectors (directions, velocities): rotated only, ``v_A = R_AB v_B``."""
    try:  # float64 arrays go on as they are: one test (~0.01 µs), no call
        if not (X_AB.dtype is _F64 is v_B.dtype):
            X_AB, v_B = floats(X_AB, "X_AB"), floats(v_B, "v_B")
    except AttributeError:  # a list, None: was numpy's "no attribute 'shape'"
        X_AB, v_B = floats(X_AB, "X_AB"), floats(v_B, "v_B")
    if X_AB.ndim == 2 and v_B.ndim == 1:  # one vector in Python floats (as apply)
        try:
            ((a, b, c, _), (d, e, f, _), (g, h, i, _), _), (x, y, z) = X_AB.tolist(), v_B.tolist()
        except ValueError:  # not (4, 4) and (3,): the paths below
            pass
        else:
            return _array([a * x + b * y + c * z, d * x + e * y + f * z, g * x + h * y + i * z])
    if v_B.shape[-1:] != (3,):  # (one element too: so3.apply would say "points")
        raise InputError(f"expected vectors of shape (..., 3), got shape {v_B.shape}")
    if X_AB.ndim > 2 or v_B.ndim > 1:
        fast = kernel("rotate", X_AB.size + v_B.size)
        if fast is not None and (out := fast(X_AB, v_B)) is not None:
            return out
        if X_AB.ndim == 2 or X_AB.shape[:-2] == v_B.shape[:-1]:  # one, or one per vector
            return rotate_rows(X_AB, v_B)
    return rotate(X_AB[..., :3, :3], v_B)


def to_homogeneous(p: np.ndarray) -> np.ndarray:
    """``(x, y, z) -> (x, y, z, 1)`` (lecture: homogene Koordinaten), any trailing size k -> k+1."""
    try:
        if p.dtype is not _F64:
            p = floats(p, "p")
    except AttributeError:  # a list, None
        p = floats(p, "p")
    return _concatenate([p, _ones(p.shape[:-1] + (1,))], axis=-1)


def from_homogeneous(ph: np.ndarray) -> np.ndarray:
    """``(x, y, z, w) -> (x/w, y/w, z/w)``; ``w = 0`` (a direction) gives inf/NaN, never a warning."""
    try:
        if ph.dtype is not _F64:
            ph = floats(ph, "ph")
    except AttributeError:  # a list, None
        ph = floats(ph, "ph")
    with np.errstate(invalid="ignore", divide="ignore"):
        return ph[..., :-1] / ph[..., -1:]


#: The lecture's name for :func:`translation`: ``Tl(t) = [[I, t], [0, 1]]``.
Tl = translation
