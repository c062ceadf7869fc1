"""SO(3) kernels on rotation matrices ``(..., 3, 3)``: elementary rotations, checks, projection,
composition, and the exponential / logarithm (rotation vector, axis-angle).

Conventions: vectors are columns, ``R_AB`` maps coordinates in B to coordinates in A
(``p_A = R_AB p_B``), rotations are positive about their axis (right-hand rule). Lecture:
"Elementare Rotationsmatrizen", "Eigenschaften von Rotationsmatrizen", "Drehung um eine Drehachse".
"""

from __future__ import annotations

import math

import numpy as np

from posekit._array import BLOCK, EPS, blocked, floats
from posekit._cores import all_idle
from posekit._fast import kernel
from posekit._options import flag
from posekit.errors import InputError
from posekit.ops._orthonormal import (
    DEFAULT_ATOL,
    POLAR_STEP_BELOW,
    is_rotation,
    orthonormality_error,
    orthonormality_error_and_det_one,
    polar_step,
    project,
)
from posekit.ops._quat_matrix import raw_rows_from_matrix, write_off_diagonal
from posekit.ops._scalar import (
    exp_matrix9,
    quat_from_rotvec_scaled,
    rotvec_from_matrix9,
)
from posekit.ops._so3_log import write_rotvec_compensated
from posekit.ops.vec import norm, unit

__all__ = [
    "DEFAULT_ATOL",
    "POLAR_STEP_BELOW",
    "ROUNDOFF_ZERO",
    "apply",
    "axis_angle_from_matrix",
    "axis_angle_from_matrix_eig",
    "compose",
    "elementary",
    "exp",
    "inverse",
    "is_rotation",
    "log",
    "matrix_from_axis_angle",
    "matrix_from_rotvec",
    "orthonormality_error",
    "orthonormality_error_and_det_one",
    "polar_step",
    "project",
    "rotate_rows",
    "rotvec_from_entries",
    "rotvec_from_matrix",
    "rotvec_from_matrix_one",
    "rx",
    "ry",
    "rz",
]


_F64 = np.dtype(np.float64)
_array = np.array  # the one-element paths' constructor (no module lookup: ~0.02 µs a call)

# (row, col) of the cos/sin entries of the elementary rotation about each axis:
# R(axis, θ)[j, j] = R[k, k] = cos θ, R[k, j] = sin θ, R[j, k] = -sin θ with (axis, j, k) cyclic.
_CYCLIC = ((0, 1, 2), (1, 2, 0), (2, 0, 1))


def elementary(axis: int, angle: np.ndarray | float) -> np.ndarray:
    """``R(axis, θ)`` as in the lecture, ``(...)`` angles -> ``(..., 3, 3)``; axis 0, 1, 2 = x, y, z."""
    if type(angle) in (float, np.float64) or (
        type(angle) is np.ndarray and angle.ndim == 0 and angle.dtype is _F64
    ):  # (a 0-d bool or text array: floats' refusal below)
        return _elementary_one(axis, float(angle))
    angle = floats(angle, "angle")  # True was 1 rad, None numpy's "no callable cos method"
    if angle.ndim == 0:
        return _elementary_one(axis, float(angle))
    i, j, k = _CYCLIC[axis]
    with np.errstate(invalid="ignore"):  # inf angle: NaN, no warning
        c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(np.shape(angle) + (3, 3))
    out[..., i, i] = 1.0
    out[..., j, j] = c
    out[..., k, k] = c
    out[..., k, j] = s
    out[..., j, k] = -s
    bad = ~np.isfinite(angle)  # an inf or NaN angle: the whole matrix NaN (not just the j, k block)
    if bad.any():
        out[bad] = np.nan
    return out


def _elementary_one(axis: int, angle: float) -> np.ndarray:
    """One ``R(axis, θ)`` in Python floats (libm's cos and sin, as numpy's; 4x faster)."""
    if not math.isfinite(angle):
        return np.full((3, 3), np.nan)
    c, s = math.cos(angle), math.sin(angle)
    if axis == 0:
        m = (1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    elif axis == 1:
        m = (c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
    else:
        m = (c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    return np.fromiter(m, np.float64, 9).reshape(3, 3)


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
    """``R_AC = R_AB R_BC`` (broadcasting); lists and other real dtypes as float64, text,
    bools, complex numbers and None refused by name (:func:`posekit._array.floats`)."""
    try:  # float64 arrays go on as they are: one test (~0.01 µs), no call
        if not (R_AB.dtype is _F64 is R_BC.dtype):
            R_AB, R_BC = floats(R_AB, "R_AB"), floats(R_BC, "R_BC")
    except AttributeError:  # a list, None: was numpy's "no attribute 'ndim'"
        R_AB, R_BC = floats(R_AB, "R_AB"), floats(R_BC, "R_BC")
    na, nb = R_AB.ndim, R_BC.ndim
    if na > 2 or nb > 2:
        fast = kernel("compose", R_AB.size + R_BC.size)
        if fast is not None and (out := fast(R_AB, R_BC)) is not None:
            return out
        with np.errstate(invalid="ignore", over="ignore"):  # inf/NaN: NaN out, no warning
            return np.matmul(R_AB, R_BC)
    # one pair: np.dot, the same BLAS product as matmul's for 2-D (the same bits) without the
    # ufunc's dispatch, 0.2 µs less: that pays for the dtype test above (a 0-d operand: matmul's
    # ValueError, where np.dot would scale the other silently)
    return np.dot(R_AB, R_BC) if na and nb else np.matmul(R_AB, R_BC)


def inverse(R_AB: np.ndarray) -> np.ndarray:
    """``R_BA = R_ABᵀ`` (a view of a float64 array; other input converted as by :func:`compose`)."""
    try:
        if R_AB.dtype is not _F64:
            R_AB = floats(R_AB, "R_AB")
    except AttributeError:  # a list, None
        R_AB = floats(R_AB, "R_AB")
    return np.swapaxes(R_AB, -1, -2)


def apply(R_AB: np.ndarray, p_B: np.ndarray) -> np.ndarray:
    """``p_A = R_AB p_B`` for ``(..., 3, 3)`` and ``(..., 3)`` (broadcasting); other input
    converted or refused by name as by :func:`compose`."""
    try:
        if not (R_AB.dtype is _F64 is p_B.dtype):
            R_AB, p_B = floats(R_AB, "R_AB"), floats(p_B, "p_B")
    except AttributeError:  # a list, None
        R_AB, p_B = floats(R_AB, "R_AB"), floats(p_B, "p_B")
    if R_AB.ndim == 2 and p_B.ndim == 1:  # one vector in Python floats: 2x faster
        try:  # (ndim and the unpacking test the shapes: 0.03 µs less than .shape == (3,))
            ((a, b, c), (d, e, f), (g, h, i)), (x, y, z) = R_AB.tolist(), p_B.tolist()
        except ValueError:  # other shapes: the batch path says what is wrong
            pass
        else:  # (the module's alias: 0.02 µs less than np.array)
            return _array([a * x + b * y + c * z, d * x + e * y + f * z, g * x + h * y + i * z])
    if p_B.shape[-1:] != (3,):
        raise InputError(f"expected points of shape (..., 3), got shape {p_B.shape}")
    fast = kernel("rotate", R_AB.size + p_B.size)
    if fast is not None and (out := fast(R_AB, p_B)) is not None:
        return out
    if R_AB.ndim == 2 or R_AB.shape[:-2] == p_B.shape[:-1]:  # one rotation, or one per point
        return rotate_rows(R_AB, p_B)
    with np.errstate(invalid="ignore", over="ignore"):  # inf/NaN: NaN out, no warning
        return np.matmul(R_AB, p_B[..., None])[..., 0]


#: Rows per block of :func:`rotate_rows`: large enough that the BLAS call overhead is spread
#: (16k rows measured 10-20% faster than 4k at 10⁴-10⁶), small enough that OpenBLAS stays on
#: one thread (it threads a product when M·N·K > 4·65536; 16384·3·3 = 147456), whose spinning
#: threads cost 5-20x on a loaded machine (an unblocked 10⁶-row product: 140 ms against 10).
APPLY_BLOCK = 4 * BLOCK  # 16384 rows
#: Rows from which one matrix for all points is one unblocked BLAS product when every core is
#: idle (:func:`posekit._cores.all_idle`): OpenBLAS then runs it on all cores, as scipy's
#: ``Rotation.apply`` does (it threads from M·N·K > 262144, 29128 rows).
BLAS_THREADS_AT = 1 << 15


def rotate_rows(M: np.ndarray, p: np.ndarray, translate: bool = False) -> np.ndarray:
    """``R p`` (``+ t`` with ``translate``) for one ``M (..., k, k)`` per point ``p (..., 3)``,
    or one ``M (k, k)`` for all points.

    ``M`` is a rotation (k = 3) or a homogeneous transform (k = 4; its first three columns
    are used, so no strided copy of ``R`` is made). The numpy path, in blocks of
    :data:`APPLY_BLOCK` rows written into the output (no ``(..., 3, 1)`` temporaries): one BLAS
    product ``p Rᵀ`` per block for one matrix (``Rᵀ`` copied C-ordered), one ``einsum`` per block for a matrix per point
    (2x faster than the stacked matmul). Speed against scipy: benchmarks/bench_sweep.py.
    """
    if translate is not True and translate is not False:  # (two identity tests: the hot path)
        translate = flag(translate, "translate")
    # objects, text, long double: converted to float64 first, as the compiled path does
    # (matmul and einsum refuse to cast them into the float64 output)
    if (M.dtype is not _F64 or p.dtype is not _F64) and not (
        np.can_cast(M.dtype, _F64) and np.can_cast(p.dtype, _F64)
    ):
        M, p = floats(M, "M"), floats(p, "p")
    batch, k = p.shape[:-1], M.shape[-1]
    n = math.prod(batch)
    one = M.ndim == 2  # one matrix for all points: BLAS products p Rᵀ, 7x the einsum
    Mf, pf = M if one else M.reshape(n, k, k), p.reshape(n, 3)
    # Rᵀ as a C-ordered copy: with the transposed view OpenBLAS took its slow path for this
    # shape (2.6x: 40 against 16 us at 10⁴ rows here)
    Rt = np.ascontiguousarray(M[:3, :3].T) if one else M
    t = M[:3, 3:4] if one and translate else None  # the translation as a column (3, 1)
    out = np.empty(batch + (3,))
    of = out.reshape(n, 3)
    if one and not translate and n >= BLAS_THREADS_AT and all_idle():
        with np.errstate(invalid="ignore", over="ignore"):  # one product: OpenBLAS's threads
            np.matmul(pf, Rt, out=of)
        return out
    with np.errstate(invalid="ignore", over="ignore"):  # inf/NaN: NaN out, no warning
        for i in range(0, n, APPLY_BLOCK):  # blocks also keep BLAS on one thread (no spinning)
            j = i + APPLY_BLOCK
            o = of[i:j]
            if one:
                np.matmul(pf[i:j], Rt, out=o)
            else:
                np.einsum("nij,nj->ni", Mf[i:j, :3, :3], pf[i:j], out=o)
            if t is not None:  # o += t on oᵀ in C order: 3 loops over the rows, not rows loops
                np.add(o.T, t, out=o.T, order="C")  # of 3 (2x faster from 10⁴ rows, same sums)
            elif translate:
                o += Mf[i:j, :3, 3]
    return out


def _skew_parts(R: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]


def matrix_from_rotvec(v: np.ndarray) -> np.ndarray:
    """Rodrigues: rotation vector ``(..., 3)`` (axis × angle, rad) -> ``(..., 3, 3)``.

    Through the half-angle quaternion ``(cos θ/2, sin(θ/2)/θ · v)`` written out as a matrix
    (no ``1 − cos θ`` cancellation); ``sin(θ/2)/θ`` by its Taylor series where ``θ² < 1e-6``.
    Blocked over the batch (see :func:`posekit._array.blocked`). The diagonal comes from the
    normalised squares (:func:`posekit.ops._scalar.exp_matrix9`, accurate near π). The compiled
    path (``posekit[fast]``) takes cos(θ/2) and sin(θ/2)/θ from polynomials where θ² ≤ 22
    (:func:`posekit.ops._scalar.half_angle_poly`; the same matrices to 3 ulp).
    """
    v = floats(v, "v")
    if v.shape == (3,):
        return np.array(_matrix_from_rotvec_one(*v.tolist())).reshape(3, 3)
    if v.shape[-1:] != (3,):
        raise InputError(f"expected rotation vectors of shape (..., 3), got shape {v.shape}")
    fast = kernel("matrix_from_rotvec", v.size)
    if fast is not None and (out := fast(v)) is not None:
        return out
    return blocked(_matrix_from_rotvec_block, v, 1, (3, 3))


def _matrix_from_rotvec_one(x: float, y: float, z: float) -> tuple[float, ...]:
    """One matrix (nine entries, row-major) in Python floats, the block kernel's formulas; a
    non-finite vector gives NaN (through :func:`posekit.ops._scalar.quat_from_rotvec_scaled`)."""
    return exp_matrix9(*quat_from_rotvec_scaled(x, y, z))


def _matrix_from_rotvec_block(
    v: np.ndarray, out: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Writes the matrices into ``out``; returns ``θ²``, ``w = cos(θ/2)``, ``k = sin(θ/2)/θ`` and
    ``2/|q|²`` (for SE(3) exp): :func:`posekit.ops._scalar.quat_from_rotvec_scaled` on arrays,
    then :func:`write_exp_matrix`. The quaternion is normalised by its own computed squared norm
    (orthonormal to ~1 ulp); in-place arithmetic where possible (fewer temporaries)."""
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    theta2 = x * x
    theta2 += y * y
    theta2 += z * z
    over = theta2 == np.inf
    theta = np.sqrt(theta2)
    if over.any():  # |v| > 1e154 overflows θ²: take θ without squaring
        theta = np.where(over, np.hypot(np.hypot(x, y), z), theta)
    h = 0.5 * theta
    w = np.cos(h)
    k = np.sin(h, out=h)
    k /= theta
    small = theta2 < 1e-6
    if small.any():  # sin(θ/2)/θ = (1 − θ²/24 + θ⁴/1920 − …)/2; truncation < 1e-20
        k = np.where(small, 0.5 - theta2 / 48.0 * (1.0 - theta2 / 80.0), k)
    kt = k * theta
    kt *= kt
    scale = w * w
    scale += kt
    np.divide(2.0, scale, out=scale)
    write_exp_matrix(w, k * x, k * y, k * z, scale, out)
    return theta2, w, k, scale


def write_exp_matrix(
    w: np.ndarray, x: np.ndarray, y: np.ndarray, z: np.ndarray, scale: np.ndarray, out: np.ndarray
) -> None:
    """:func:`posekit.ops._scalar.exp_matrix9` on arrays, written into ``out (..., 3, 3)``: the
    diagonal from the normalised squares, ``(w² + q_i²) − (q_j² + q_k²)`` (accurate near π)."""
    n = 0.5 * scale
    xx, yy, zz, ww = x * n, y * n, z * n, w * n
    xx *= x
    yy *= y
    zz *= z
    ww *= w
    for i, (a, b, c) in enumerate(((xx, yy, zz), (yy, xx, zz), (zz, xx, yy))):
        np.subtract(ww + a, b + c, out=out[..., i, i])
    write_off_diagonal(w, x, y, x * scale, y * scale, z * scale, out)


def matrix_from_axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Unit ``axis (..., 3)`` and ``angle (...)`` (rad) -> ``(..., 3, 3)``; the axis is normalised."""
    return matrix_from_rotvec(unit(floats(axis, "axis"))[0] * floats(angle, "angle")[..., None])


def rotvec_from_matrix(R: np.ndarray) -> np.ndarray:
    """Logarithm: ``(..., 3, 3)`` -> rotation vector ``(..., 3)``, angle in ``[0, π]``.

    Through the quaternion (robust for every rotation; the row of ``K`` of the largest diagonal
    entry, not normalised), then ``2 atan2(|v|, w) v/|v|`` compensated in double-double
    (:func:`posekit.ops._scalar.rotvec_from_row4`): within ~2 ulp of ``|ω|`` of the exact log
    (near 0 and at π too, where the trace formula loses half the digits), so that
    ``exp(log R) = R`` to 1e-15 (docs/lie.md). At exactly π the sign follows
    :func:`posekit.ops.quat.canonical` (first non-zero of x, y, z positive).
    """
    R = floats(R, "R")
    if R.shape == (3, 3):
        m = R.tolist()
        total = sum(m[0]) + sum(m[1]) + sum(m[2])  # NaN or inf anywhere: not finite
        return np.array(rotvec_from_matrix_one(m)) if total - total == 0.0 else np.full(3, np.nan)
    if R.shape[-2:] != (3, 3):
        raise InputError(f"expected rotation matrices of shape (..., 3, 3), got shape {R.shape}")
    fast = kernel("rotvec_from_matrix", R.size)
    if fast is None or (out := fast(R)) is None:
        out = blocked(_rotvec_from_matrix_block, R, 2, (3,))
    return nan_where_not_finite(R, out)


def nan_where_not_finite(M: np.ndarray, out: np.ndarray) -> np.ndarray:
    """``out (..., k)`` with every element whose matrix ``M (..., n, n)`` has a NaN or inf set
    wholly to NaN (an inf on the diagonal gave the log 0, the identity); modifies ``out``.
    The test is on the sum of the entries (inf − inf is NaN): first of all of them, one fast
    pass (3.6 µs at 10³ matrices, 0.18 ms at 10⁵: ~3 % of a compiled log), then, only where
    that is not finite, per matrix (``einsum``, 3.5x slower than the one sum)."""
    with np.errstate(invalid="ignore", over="ignore"):
        if np.isfinite(M.sum()):  # the usual case: every entry finite (and no overflow)
            return out
        bad = ~np.isfinite(np.einsum("...ij->...", M))
    if bad.any():
        out[bad] = np.nan
    return out


def rotvec_from_matrix_one(m: list[list[float]]) -> list[float]:
    """:func:`rotvec_from_matrix` of one matrix given as nested Python floats (the fast path
    for per-element loops such as numeric IK's residual); the batch kernel's formulas."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = m
    return rotvec_from_entries(r00, r01, r02, r10, r11, r12, r20, r21, r22)


def rotvec_from_entries(
    r00: float, r01: float, r02: float, r10: float, r11: float, r12: float,
    r20: float, r21: float, r22: float,
) -> list[float]:  # fmt: skip
    """The logarithm of one matrix from its nine entries in Python floats (~1 µs): the
    quaternion row of the largest diagonal entry (as :func:`posekit.ops._quat_matrix.quat_rows_from_matrix`),
    then ``2 atan2(|v|, w) v/|v|`` with the series near 0 and the canonical sign at π."""
    return list(rotvec_from_matrix9(r00, r01, r02, r10, r11, r12, r20, r21, r22))


def _rotvec_from_matrix_block(R: np.ndarray, out: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Writes the vectors into ``out``; returns ``2 atan2(|v|, |w|)/|v|`` and ``|w|`` of the
    row of ``K`` (their product over 2 is ``(θ/2) cot(θ/2)``; see
    :func:`posekit.ops._so3_log.write_rotvec_compensated`)."""
    return write_rotvec_compensated(*raw_rows_from_matrix(R), out)


#: The exponential map of SO(3): rotation vector ``ω (..., 3)`` -> ``R (..., 3, 3)`` (the one
#: owner; the other Lie kernels are in :mod:`posekit.ops.so3_lie`).
exp = matrix_from_rotvec

#: The logarithm of SO(3): ``R (..., 3, 3)`` -> ``ω (..., 3)``, ``|ω| ∈ [0, π]``.
log = rotvec_from_matrix


def axis_angle_from_matrix(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(..., 3, 3)`` -> unit axis ``(..., 3)`` and angle ``(...)`` in ``[0, π]``.

    At angle 0 the axis is undefined; posekit returns ``(1, 0, 0)`` there (documented rule).
    """
    v = rotvec_from_matrix(R)
    angle = norm(v)  # scaled: |v| = 1e-300 keeps its angle
    with np.errstate(invalid="ignore", divide="ignore"):
        axis = v / angle[..., None]
    axis = np.where((angle == 0)[..., None], np.array([1.0, 0.0, 0.0]), axis)
    return axis, angle


#: Components of unit-size results below this (4 ulp of 1) that come from LAPACK (the
#: eigenvector method) are round-off and returned as exact zeros (docs/conventions.md).
ROUNDOFF_ZERO = 4 * EPS


def axis_angle_from_matrix_eig(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The lecture's eigenvector method: axis from eigenvalue 1, angle from ``cos θ ± i sin θ``.

    ``R v₁ = v₁`` gives the axis; the complex pair's argument gives ``θ ∈ [0, π]``; the axis
    sign is chosen so the rotation is positive about it (``vee(R − Rᵀ) · v₁ ≥ 0``). Slower and
    less accurate near 0 than :func:`axis_angle_from_matrix`; kept as the lecture's method.

    Round-off zeros (docs/conventions.md): LAPACK's eigenvectors carry an absolute error of a
    few ulp, whose sign differs between machines, so axis components and angles with
    ``|x| ≤ ROUNDOFF_ZERO`` are returned as an exact ``+0.0``.
    """
    R = floats(R, "R")  # (a list was "list indices must be integers or slices")
    if R.shape[-2:] != (3, 3):
        raise InputError(f"expected rotation matrices of shape (..., 3, 3), got shape {R.shape}")
    finite = np.isfinite(R).all(axis=(-2, -1))
    w, V = np.linalg.eig(np.where(finite[..., None, None], R, np.eye(3)))
    w = np.where(finite[..., None], w, np.nan)
    k = np.argmin(np.abs(w - 1.0), axis=-1)
    axis = np.take_along_axis(V, k[..., None, None], axis=-1)[..., 0].real
    axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    angle = np.max(np.abs(np.angle(w)), axis=-1)
    with np.errstate(over="ignore", invalid="ignore"):  # entries of 1e308: r21 − r12 overflowed
        sx, sy, sz = _skew_parts(R)
        s = sx * axis[..., 0] + sy * axis[..., 1] + sz * axis[..., 2]
    axis = np.where((s < -EPS)[..., None], -axis, axis)
    # at 0 and π the sign is free: the same rule as the logarithm (first clear component > 0)
    ax0, ax1, ax2 = axis[..., 0], axis[..., 1], axis[..., 2]
    first = np.where(np.abs(ax0) > 1e-9, ax0, np.where(np.abs(ax1) > 1e-9, ax1, ax2))
    axis = np.where(((np.abs(s) <= EPS) & (first < 0))[..., None], -axis, axis)
    axis = np.where(np.abs(axis) <= ROUNDOFF_ZERO, 0.0, axis)  # exact +0, never -0
    angle = np.where(angle <= ROUNDOFF_ZERO, 0.0, angle)[()]  # one: a float64, as the log's
    return np.where(finite[..., None], axis, np.nan), angle
