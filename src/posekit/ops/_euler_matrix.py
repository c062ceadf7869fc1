"""Rotation matrices ``(..., 3, 3)`` from Euler angles: the kernels of
:func:`posekit.ops.euler.matrix_from_euler`.

The ``xyz`` template ``Rx(a) Ry(b) Rz(c)`` (Tait–Bryan) or ``xyx`` template ``Rx(a) Ry(b) Rx(c)``
(proper) is multiplied out entry by entry and written to the flat slots of the sequence
(:class:`~posekit.ops._euler_sequence.EulerSequence`, Shoemake 1994): for a batch with numpy
into contiguous ``(9, ...)`` work arrays, block by block; for one element with ``math``, the
same formulas in the same order (the same bits where numpy's ``sin``/``cos`` are libm's).
"""

from __future__ import annotations

import math

import numpy as np

from posekit.ops._euler_sequence import EulerSequence

__all__ = ["fill_block", "matrix_one"]


def fill_block(a: np.ndarray, sq: EulerSequence, degrees: bool, out: np.ndarray) -> None:
    """Kernel of :func:`~posekit.ops.euler.matrix_from_euler` for one block; NaN/inf warnings are off (blocked)."""
    if degrees:
        a = np.radians(a)
    # Contiguous (3, ...) and (9, ...) work arrays: elementwise passes over strided
    # (..., 9) columns cost ~8x more; one transposing copy at the end is cheaper.
    aT = np.moveaxis(a, -1, 0)
    sn, cs = np.sin(aT, order="C"), np.cos(aT, order="C")
    if sq.sign < 0:
        np.negative(sn, out=sn)
    buf = np.empty((9, *a.shape[:-1]))
    (_fill_proper if sq.proper else _fill_tait_bryan)([buf[n, ...] for n in sq.slots], sn, cs)
    bad = ~np.isfinite(aT).all(axis=0)  # a NaN or inf angle spoils the whole matrix
    if bad.any():
        buf[:, bad] = np.nan
    out[...] = np.moveaxis(buf, 0, -1).reshape((*a.shape[:-1], 3, 3))


def matrix_one(x: float, y: float, z: float, sq: EulerSequence) -> np.ndarray:
    """One matrix with ``math`` (the batch path's formulas, in the same order)."""
    g = sq.sign
    sa, sb, sc = g * math.sin(x), g * math.sin(y), g * math.sin(z)
    ca, cb, cc = math.cos(x), math.cos(y), math.cos(z)
    if sq.proper:
        cbsc, cbcc = cb * sc, cb * cc
        v = (cb, sb * sc, sb * cc, sa * sb, ca * cc - sa * cbsc, -(ca * sc + sa * cbcc),
             -(ca * sb), sa * cc + ca * cbsc, ca * cbcc - sa * sc)  # fmt: skip
    else:
        sasb, casb = sa * sb, ca * sb
        v = (cb * cc, -(cb * sc), sb, ca * sc + sasb * cc, ca * cc - sasb * sc, -(sa * cb),
             sa * sc - casb * cc, sa * cc + casb * sc, ca * cb)  # fmt: skip
    return np.array([v[k] for k in sq.order]).reshape(3, 3)


def _fill_tait_bryan(o: list[np.ndarray], sn: np.ndarray, cs: np.ndarray) -> None:
    """Write ``Rx(a) Ry(b) Rz(c)`` entry by entry into the views ``o`` (template order)."""
    sa, sb, sc = sn
    ca, cb, cc = cs
    mul, add, sub, neg = np.multiply, np.add, np.subtract, np.negative
    sasb, casb = mul(sa, sb), mul(ca, sb)
    tmp = np.empty_like(sa)
    mul(cb, cc, out=o[0])
    neg(mul(cb, sc, out=o[1]), out=o[1])
    o[2][...] = sb
    add(mul(ca, sc, out=o[3]), mul(sasb, cc, out=tmp), out=o[3])
    sub(mul(ca, cc, out=o[4]), mul(sasb, sc, out=tmp), out=o[4])
    neg(mul(sa, cb, out=o[5]), out=o[5])
    sub(mul(sa, sc, out=o[6]), mul(casb, cc, out=tmp), out=o[6])
    add(mul(sa, cc, out=o[7]), mul(casb, sc, out=tmp), out=o[7])
    mul(ca, cb, out=o[8])


def _fill_proper(o: list[np.ndarray], sn: np.ndarray, cs: np.ndarray) -> None:
    """Write ``Rx(a) Ry(b) Rx(c)`` entry by entry into the views ``o`` (template order)."""
    sa, sb, sc = sn
    ca, cb, cc = cs
    mul, add, sub, neg = np.multiply, np.add, np.subtract, np.negative
    cbsc, cbcc = mul(cb, sc), mul(cb, cc)
    tmp = np.empty_like(sa)
    o[0][...] = cb
    mul(sb, sc, out=o[1])
    mul(sb, cc, out=o[2])
    mul(sa, sb, out=o[3])
    sub(mul(ca, cc, out=o[4]), mul(sa, cbsc, out=tmp), out=o[4])
    neg(add(mul(ca, sc, out=o[5]), mul(sa, cbcc, out=tmp), out=o[5]), out=o[5])
    neg(mul(ca, sb, out=o[6]), out=o[6])
    add(mul(sa, cc, out=o[7]), mul(ca, cbsc, out=tmp), out=o[7])
    sub(mul(ca, cbcc, out=o[8]), mul(sa, sc, out=tmp), out=o[8])
