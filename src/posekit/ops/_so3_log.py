"""The numpy batch twin of the compensated SO(3) logarithm (:func:`posekit.ops._scalar.rotvec_from_row4`).

The row of ``K`` (``4 q_k q``, Shepperd 1978) of the largest diagonal entry, not normalised
(``2 atan2(|v|, |w|) v/|v|`` is invariant to the row's scale), then the rotation vector with
``|v|²``, ``|v|``, the ``atan2`` correction and the factor ``atan2/|v|`` in double-double
(Dekker's products, Knuth's sums): the same operations, in the same order, as the scalar
formula, so the numpy, compiled and one-element paths agree to the last bit wherever their
``atan2`` does. Rows outside the exact range (``|v|² ∉ (1e-270, 1e270)``, huge ``w``, NaN)
take the plain formula (:func:`posekit.ops.quat.write_rotvec_from_rows`).
"""

from __future__ import annotations

import numpy as np

from posekit.ops._scalar import LOG_SS_HIGH, LOG_SS_LOW, SPLIT
from posekit.ops.quat import write_rotvec_from_rows

__all__ = ["raw_rows_from_matrix", "write_rotvec_compensated"]

Arr = np.ndarray


def raw_rows_from_matrix(R: Arr) -> tuple[Arr, Arr, Arr, Arr]:
    """``R (..., 3, 3)`` -> the row ``(w, x, y, z)`` of ``K`` of the largest diagonal entry,
    flattened, not normalised (:func:`posekit.ops._scalar.quat_rows9` on arrays; ties to the
    first, as :func:`posekit.ops.quat.quat_rows_from_matrix` selects)."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = np.ascontiguousarray(R.reshape(-1, 9).T)
    t, u = r11 + r22, r11 - r22
    p, m = 1.0 + r00, 1.0 - r00
    d0, d1, d2, d3 = p + t, p - t, m + u, m - u  # 4w², 4x², 4y², 4z²
    s01, s02, s03 = r21 - r12, r02 - r20, r10 - r01  # 4wx, 4wy, 4wz
    s12, s13, s23 = r01 + r10, r02 + r20, r12 + r21  # 4xy, 4xz, 4yz
    c1 = d1 > d0
    c3 = d3 > d2
    hi = np.where(c3, d3, d2) > np.where(c1, d1, d0)
    k1, k2, k3 = c1 & ~hi, hi & ~c3, hi & c3
    w = np.where(k3, s03, np.where(k2, s02, np.where(k1, s01, d0)))
    x = np.where(k3, s13, np.where(k2, s12, np.where(k1, d1, s01)))
    y = np.where(k3, s23, np.where(k2, d2, np.where(k1, s12, s02)))
    z = np.where(k3, d3, np.where(k2, s23, np.where(k1, s13, s03)))
    return w, x, y, z


def _split(a: Arr) -> tuple[Arr, Arr]:
    c = SPLIT * a
    hi = c - (c - a)
    return hi, a - hi


def _two_prod_err(a: Arr, b: Arr, p: Arr) -> Arr:
    """The error ``a b − p`` of ``p = fl(a b)`` (:func:`posekit.ops._scalar.two_prod`)."""
    ah, al = _split(a)
    bh, bl = _split(b)
    return ((ah * bh - p) + ah * bl + al * bh) + al * bl


def _two_sum(a: Arr, b: Arr) -> tuple[Arr, Arr]:
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def write_rotvec_compensated(w: Arr, x: Arr, y: Arr, z: Arr, out: Arr) -> tuple[Arr, Arr]:
    """Rotation vectors of rows ``(w, x, y, z)`` (any sign and norm) into ``out (..., 3)``, as
    :func:`posekit.ops._scalar.rotvec_from_row4`. Returns ``2 atan2(|v|, |w|)/|v|`` and ``|w|``
    (their product over 2 is ``(θ/2) cot(θ/2)``, which the SE(3) logarithm reuses)."""
    flip = w < 0
    at_pi = w == 0
    if at_pi.any():  # canonical sign at π: the first non-zero of x, y, z positive
        first = np.where(x != 0, x, np.where(y != 0, y, z))
        flip |= at_pi & (first < 0)
    aw = np.abs(w)
    o = out.reshape(-1, 3)
    with np.errstate(all="ignore"):  # the odd rows (0, NaN, inf) are replaced below
        factor, s = _write(x, y, z, aw, np.where(flip, -1.0, 1.0), o)
    odd = ~((s > LOG_SS_LOW) & (s < LOG_SS_HIGH) & (aw < 1e135))  # NaN too
    if odd.any():  # tiny, huge or non-finite rows: the plain formula, as the scalar path
        po = np.empty((int(odd.sum()), 3))
        fo, wo = write_rotvec_from_rows(w[odd], x[odd], y[odd], z[odd], po)
        o[odd] = po
        factor[odd] = fo
        aw[odd] = wo
    return factor, aw


def _write(x: Arr, y: Arr, z: Arr, aw: Arr, sign: Arr, o: Arr) -> tuple[Arr, Arr]:
    """The compensated rotation vectors into rows ``o (m, 3)``; returns ``2|f|`` and ``|v|²``."""
    px, py, pz = x * x, y * y, z * z
    s, e1 = _two_sum(px, py)
    s, e2 = _two_sum(s, pz)
    s_lo = _two_prod_err(x, x, px)
    s_lo += _two_prod_err(y, y, py)
    s_lo += _two_prod_err(z, z, pz)
    s_lo += e1 + e2
    n = np.sqrt(s)  # |v| = n + n_lo
    nn = n * n
    n_lo = (s - nn) - _two_prod_err(n, n, nn)
    n_lo += s_lo
    n_lo /= 2.0 * n
    a = np.arctan2(n, aw)  # θ/2 = a + a_lo
    a_lo = aw * n_lo
    a_lo /= s + aw * aw
    f = a / n  # a/|v| = f + f_lo
    fn = f * n
    f_lo = (a - fn) - _two_prod_err(f, n, fn)
    f_lo += a_lo
    f_lo -= f * n_lo
    f_lo /= n
    f *= sign
    f_lo *= sign
    for k, c in enumerate((x, y, z)):
        p = c * f
        e = _two_prod_err(c, f, p)
        e += c * f_lo
        p += e
        p *= 2.0
        o[:, k] = p
    return 2.0 * np.abs(f), s
