"""The numpy batch twin of the compensated SO(3) logarithm (:func:`posekit.ops._scalar.rotvec_from_row4`).

The row of ``K`` (``4 q_k q``, Shepperd 1978) of the largest diagonal entry, not normalised
(``2 atan2(|v|, |w|) v/|v|`` is invariant to the row's scale), then the rotation vector with
``|v|²``, ``|v|``, the ``atan2`` correction and the factor ``atan2/|v|`` in double-double
(Dekker's products, Knuth's sums): the same operations, in the same order, as the scalar
formula, so the numpy, compiled and one-element paths agree to the last bit wherever their
``atan2`` does. Rows outside the exact range (``|v|² ∉ (1e-270, 1e270)``, huge ``w``, NaN)
take the plain formula (:func:`posekit.ops.quat.write_rotvec_from_rows`).

The half angle ``φ = θ/2 = a + a_lo`` takes ``a = atan2(|v|, |w|)`` as correctly rounded and
``a_lo`` to first order for ``|v|``'s low part: glibc's ``atan2`` is (and ``math``'s and
numba's are glibc's). On x86 CPUs with AVX512_SKX numpy 2.x computes float64 ``np.arctan2``
with SVML (within ~1 ulp, not correctly rounded), and ``a``'s extra error stays: with each
``atan2`` up to 1 ulp off the log is within 2.66 ulp of ``|ω|`` (mean 0.40) where glibc's
gives 1.71 (0.19). There (:func:`arctan2_is_libm`, a probe on the first batch) the numpy path
takes :func:`_newton` instead, one Newton step on ``φ`` that does not trust ``a``'s last bits:
1.66-1.74 (mean 0.18) with ``atan2`` exact or up to 2 ulp off (3·10⁵ uniform rotations
against 64-bit extended arithmetic; tests/ops/test_log_refined.py). Why only there: the step
costs two libm sines and ~40 array operations per row, measured (CPU time, alternating, same
process) 1.31-1.39x the numpy SO(3) log at 10³-10⁶ rows (still 0.27-0.47x scipy) and 1.23-1.34x
the SE(3) one, and 1.49x in the compiled loop, for nothing where ``atan2`` is libm's: there
the bits and speed stay, and the compiled and one-element paths always call libm's ``atan2``.
The step's ~0.6 ulp takes float64 ``np.sin`` as libm's, which it is on every CPU since numpy
1.25 (numpy#23925 disabled its SIMD kernel); a ~1-ulp ``np.sin`` would make it ~1 ulp of ``φ``.
"""

from __future__ import annotations

import math

import numpy as np

from posekit.ops._scalar import LOG_SS_HIGH, LOG_SS_LOW, SPLIT
from posekit.ops.quat import write_rotvec_from_rows

__all__ = ["arctan2_is_libm", "write_rotvec_compensated"]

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
    (their product over 2 is ``(θ/2) cot(θ/2)``, which the SE(3) logarithm reuses). Where
    ``np.arctan2`` is not libm's, with the Newton step of :func:`_newton` (module docstring)."""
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


def _norm(x: Arr, y: Arr, z: Arr) -> tuple[Arr, Arr, Arr]:
    """``|v|²`` (rounded) and ``|v| = n + n_lo`` in double-double of ``v = (x, y, z)``."""
    px, py, pz = x * x, y * y, z * z
    s, e1 = _two_sum(px, py)
    s, e2 = _two_sum(s, pz)
    s_lo = _two_prod_err(x, x, px)
    s_lo += _two_prod_err(y, y, py)
    s_lo += _two_prod_err(z, z, pz)
    s_lo += e1 + e2
    n = np.sqrt(s)
    nn = n * n
    n_lo = (s - nn) - _two_prod_err(n, n, nn)
    n_lo += s_lo
    n_lo /= 2.0 * n
    return s, n, n_lo


def _write(x: Arr, y: Arr, z: Arr, aw: Arr, sign: Arr, o: Arr) -> tuple[Arr, Arr]:
    """The compensated rotation vectors into rows ``o (m, 3)``; returns ``2|f|`` and ``|v|²``."""
    s, n, n_lo = _norm(x, y, z)
    a = np.arctan2(n, aw)  # θ/2 = a + a_lo
    refine = _refine()
    if refine:
        a_lo = _newton(a, n, n_lo, aw, s)
    else:  # atan2(n + n_lo, |w|) to first order, a correctly rounded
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
    if refine:  # the factor free of atan2's error too (SE(3)'s (θ/2) cot(θ/2) reuses it)
        f += f_lo
    return 2.0 * np.abs(f), s


#: ``"refine"``: whether :func:`_write` takes the Newton step (None: not probed yet).
_STATE: dict[str, bool | None] = {"refine": None}


def _refine() -> bool:
    on = _STATE["refine"]
    if on is None:
        on = _STATE["refine"] = not arctan2_is_libm()
    return on


def arctan2_is_libm() -> bool:
    """Whether ``np.arctan2`` (looked up now) equals ``math.atan2`` (libm) bit for bit on 2048
    fixed pairs over all octants and 2⁻¹⁶..2¹⁶ (~0.5 ms). SVML's differs on many of them."""
    t = np.arange(1.0, 2049.0)
    y = np.ldexp(np.sin(t), (t % 33 - 16).astype(np.int64))
    x = np.ldexp(np.cos(0.7 * t), (t % 29 - 14).astype(np.int64))
    want = [math.atan2(b, c) for b, c in zip(y.tolist(), x.tolist(), strict=True)]
    return bool(np.array_equal(np.arctan2(y, x), want))


_PIO4 = 0.7853981633974483  # π/4
_PIO2_HI = 1.5707963267948966  # π/2 = hi + lo to ~1e-33 (Cody & Waite)
_PIO2_LO = 6.123233995736766e-17


def _newton(a: Arr, n: Arr, n_lo: Arr, aw: Arr, s: Arr) -> Arr:
    """``a_lo`` with ``φ = a + a_lo`` to ~0.6 ulp of ``φ = atan2(n + n_lo, |w|)`` for any ``a``
    within a few ulp of ``φ``: one Newton step on the smaller of ``φ`` and ``π/2 − φ``.

    With ``b = a`` (``a ≤ π/4``; ``(p, q) = (|v|, |w|)``) or ``b = π/2_hi − a`` (exact,
    Sterbenz; ``(p, q) = (|w|, |v|)``), ``r = p cos b − q sin b = R sin(ψ − b)``, ``R =
    √(|v|² + w²)``, ``ψ`` the angle sought (``φ`` or ``π/2 − φ``): ``ψ = b + r/R`` up to
    ``(r/R)³/6``. ``cos b = 1 − 2 sin²(b/2)``, the ``2 sin²`` exact in two parts, so that ``r``
    is ``p − (p·2h² + q sin b)`` with every product's error (:func:`_two_prod_err`) and the
    sum's (:func:`_two_sum`) kept and ``p − t`` exact (Sterbenz: ``t ≈ p``). What is left is
    libm's rounding of ``sin b`` and of ``h = sin(b/2)`` (each ≤ ~0.5 ulp): ``ψ`` is off by
    ``cos ψ Δsin b + 2 sin ψ (1 − cos b) Δh/h`` ≤ ~0.6 ulp of ``φ`` (measured max 0.60, mean
    0.15 on 3·10⁴ rows against mpmath; a correctly rounded ``atan2``: 0.52, 0.18). Plain
    ``cos b`` and ``sin b`` would leave ``φ Δcos`` near 0: up to 1 ulp (measured 0.99)."""
    near = a <= _PIO4
    b = np.where(near, a, _PIO2_HI - a)
    p = np.where(near, n, aw)
    q = np.where(near, aw, n)
    sb = np.sin(b)
    h = np.sin(0.5 * b)
    hh = h * h
    v_lo = _two_prod_err(h, h, hh)
    hh *= 2.0  # 1 − cos b = hh + v_lo
    v_lo *= 2.0
    p1 = p * hh
    p2 = q * sb
    t, t_err = _two_sum(p1, p2)
    r = p - t
    r -= t_err
    r -= _two_prod_err(p, hh, p1)
    r -= _two_prod_err(q, sb, p2)
    r -= p * v_lo
    r += np.where(near, n_lo * (1.0 - hh), -n_lo * sb)  # |v|'s low part
    r /= np.sqrt(s + aw * aw)
    return np.where(near, r, _PIO2_LO - r)  # φ = π/2 − ψ = a + π/2_lo − r/R there
