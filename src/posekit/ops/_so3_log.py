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

__all__ = ["write_rotvec_compensated"]

Arr = np.ndarray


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
