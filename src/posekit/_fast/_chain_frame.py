"""The frame arithmetic of the compiled serial-chain kernels (:mod:`posekit._fast._chain`):
one joint's motion and constant transforms on a frame of twelve floats, the forward pass with
libm's sines (:func:`forward`: one configuration, the LM solver) or with a block's
precomputed ones (:func:`forward_cs`, :func:`block_sincos`: the polynomial of
:func:`posekit.ops._scalar_trig.sincos_poly`, SIMD), and the three Jacobian frames.

The chain's three arrays are described in :mod:`posekit._fast._chain`. Constant transforms are
applied densely in the order of the sparse numpy kernel (``x c0 + y c1 + z c2`` with exact
zeros and +-1); coordinate-axis rotations turn two columns exactly as ``joints.apply_motion``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from numba.extending import register_jitable

from posekit._fast._cache import cached_jit, formula_aware_cache
from posekit.ops import _scalar_trig
from posekit.ops._scalar_trig import SINCOS_POLY_MAX, sincos_poly

__all__ = ["block_sincos", "forward", "forward_cs", "jacobian", "sincos_rows"]

register_jitable(sincos_poly)  # the one formula, compiled
formula_aware_cache(__file__, _scalar_trig.__file__)  # an edit recompiles
_jit = cached_jit(nogil=True, error_model="numpy")


#: The frame ``F`` of the loops below as twelve floats, rows of ``(3, 4)``: ``x y z p`` of row 0,
#: then rows 1 and 2. Held in registers: numba inlines these helpers into the loops
#: (``inline="always"``), so no frame goes through memory between two joints (1.8x faster FK
#: than the frame in a ``(3, 4)`` scratch array, whose stores LLVM could not keep in registers
#: because the scratch may alias the chain's arrays; the same operations, the same bits).


def _inline(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``fn`` compiled into its callers (numba IR inlining). A fresh decorator each time:
    ``register_jitable(inline=...)`` pops the option on its first use."""
    return register_jitable(inline="always")(fn)


@_inline
def _row_times(a: float, b: float, c: float, p: float, M: Any, k: int) -> tuple[float, ...]:
    """Row ``(a b c | p)`` of a frame times the general constant transform ``M[k]``."""
    x = a * M[k, 0, 0] + b * M[k, 1, 0] + c * M[k, 2, 0]
    y = a * M[k, 0, 1] + b * M[k, 1, 1] + c * M[k, 2, 1]
    z = a * M[k, 0, 2] + b * M[k, 1, 2] + c * M[k, 2, 2]
    d = a * M[k, 0, 3] + b * M[k, 1, 3] + c * M[k, 2, 3]
    return x, y, z, p + d


@_inline
def _constant(F: Any, M: Any, k: int) -> Any:
    """``F @ M[k]`` for a frame of twelve floats; ``M[k, 3, 0]`` marks an identity (1: ``F``
    itself) or a pure translation (2: ``p`` only)."""
    kind = M[k, 3, 0]
    if kind == 1.0:
        return F
    a0, b0, c0, p0, a1, b1, c1, p1, a2, b2, c2, p2 = F
    if kind == 2.0:
        t0, t1, t2 = M[k, 0, 3], M[k, 1, 3], M[k, 2, 3]
        return (
            a0, b0, c0, p0 + (a0 * t0 + b0 * t1 + c0 * t2),
            a1, b1, c1, p1 + (a1 * t0 + b1 * t1 + c1 * t2),
            a2, b2, c2, p2 + (a2 * t0 + b2 * t1 + c2 * t2),
        )  # fmt: skip
    x0, y0, z0, q0 = _row_times(a0, b0, c0, p0, M, k)
    x1, y1, z1, q1 = _row_times(a1, b1, c1, p1, M, k)
    x2, y2, z2, q2 = _row_times(a2, b2, c2, p2, M, k)
    return (x0, y0, z0, q0, x1, y1, z1, q1, x2, y2, z2, q2)


@_inline
def _turn(vb: float, ve: float, c: float, s: float) -> tuple[float, float]:
    """Two entries of a row turned by a coordinate-axis rotation (``joints.apply_motion``)."""
    return c * vb + s * ve, c * ve - s * vb


@_inline
def _motion(F: Any, jp: Any, i: int, q: float, Wa: Any) -> Any:
    """``F @ motion_i(q)`` for a frame of twelve floats (libm's ``cos``, ``sin``); ``Wa[i]``:
    the joint axis in the base frame."""
    t = q + jp[i, 3] if jp[i, 3] != 0.0 else q
    c, s = (1.0, 0.0) if jp[i, 4] > 0 else (math.cos(t), math.sin(t))  # prismatic: unused
    return _motion_cs(F, jp, i, t, c, s, Wa)


@_inline
def _motion_cs(F: Any, jp: Any, i: int, t: float, c: float, s: float, Wa: Any) -> Any:
    """:func:`_motion` of the joint variable plus offset ``t``, ``c, s = cos t, sin t``."""
    a0, b0, c0, p0, a1, b1, c1, p1, a2, b2, c2, p2 = F
    u0, u1, u2 = jp[i, 0], jp[i, 1], jp[i, 2]
    a = int(jp[i, 5])
    if a >= 0 and jp[i, 6] > 0:  # the axis is a column of F
        if a == 0:
            w0, w1, w2 = a0, a1, a2
        elif a == 1:
            w0, w1, w2 = b0, b1, b2
        else:
            w0, w1, w2 = c0, c1, c2
    else:
        w0 = a0 * u0 + b0 * u1 + c0 * u2
        w1 = a1 * u0 + b1 * u1 + c1 * u2
        w2 = a2 * u0 + b2 * u1 + c2 * u2
    Wa[i, 0], Wa[i, 1], Wa[i, 2] = w0, w1, w2
    if jp[i, 4] > 0:  # prismatic
        return (a0, b0, c0, p0 + t * w0, a1, b1, c1, p1 + t * w1, a2, b2, c2, p2 + t * w2)
    if a >= 0:  # columns (a + 1) % 3 and (a + 2) % 3 turn
        s = s if jp[i, 6] > 0 else -s
        if a == 0:
            b0, c0 = _turn(b0, c0, c, s)
            b1, c1 = _turn(b1, c1, c, s)
            b2, c2 = _turn(b2, c2, c, s)
        elif a == 1:
            c0, a0 = _turn(c0, a0, c, s)
            c1, a1 = _turn(c1, a1, c, s)
            c2, a2 = _turn(c2, a2, c, s)
        else:
            a0, b0 = _turn(a0, b0, c, s)
            a1, b1 = _turn(a1, b1, c, s)
            a2, b2 = _turn(a2, b2, c, s)
        return (a0, b0, c0, p0, a1, b1, c1, p1, a2, b2, c2, p2)
    v = 1.0 - c
    R00, R01, R02 = c + v * u0 * u0, v * u0 * u1 - s * u2, v * u0 * u2 + s * u1
    R10, R11, R12 = v * u1 * u0 + s * u2, c + v * u1 * u1, v * u1 * u2 - s * u0
    R20, R21, R22 = v * u2 * u0 - s * u1, v * u2 * u1 + s * u0, c + v * u2 * u2
    return (
        R00 * a0 + R10 * b0 + R20 * c0, R01 * a0 + R11 * b0 + R21 * c0,
        R02 * a0 + R12 * b0 + R22 * c0, p0,
        R00 * a1 + R10 * b1 + R20 * c1, R01 * a1 + R11 * b1 + R21 * c1,
        R02 * a1 + R12 * b1 + R22 * c1, p1,
        R00 * a2 + R10 * b2 + R20 * c2, R01 * a2 + R11 * b2 + R21 * c2,
        R02 * a2 + R12 * b2 + R22 * c2, p2,
    )  # fmt: skip


@_inline
def _base(M: Any) -> Any:
    """The base transform ``M[0]`` as a frame of twelve floats."""
    return (
        M[0, 0, 0], M[0, 0, 1], M[0, 0, 2], M[0, 0, 3],
        M[0, 1, 0], M[0, 1, 1], M[0, 1, 2], M[0, 1, 3],
        M[0, 2, 0], M[0, 2, 1], M[0, 2, 2], M[0, 2, 3],
    )  # fmt: skip


@_inline
def _store(G: Any, F: Any) -> None:
    """The frame ``G`` (twelve floats) into ``F (3, 4)``."""
    F[0, 0], F[0, 1], F[0, 2], F[0, 3] = G[0], G[1], G[2], G[3]
    F[1, 0], F[1, 1], F[1, 2], F[1, 3] = G[4], G[5], G[6], G[7]
    F[2, 0], F[2, 1], F[2, 2], F[2, 3] = G[8], G[9], G[10], G[11]


@_inline
def forward_cs(
    mats: Any, jp: Any, q: Any, m: int, S: Any, C: Any, o: int, F: Any, O: Any, Wa: Any
) -> None:
    """:func:`forward` with joint ``i``'s sine and cosine read from ``S[i B + o]``, ``C[...]``
    (``B = len(S) // n``: the block of :func:`block_sincos`)."""
    M, B = mats, S.shape[0] // jp.shape[0]
    G = _base(M)
    for i in range(jp.shape[0]):
        G = _constant(G, M, 1 + 2 * i)
        O[i, 0], O[i, 1], O[i, 2] = G[3], G[7], G[11]
        x = q[m, i]
        t = x + jp[i, 3] if jp[i, 3] != 0.0 else x
        G = _motion_cs(G, jp, i, t, C[i * B + o], S[i * B + o], Wa)
        G = _constant(G, M, 2 + 2 * i)
    _store(_constant(G, M, 2 * jp.shape[0] + 1), F)


@_jit
def sincos_rows(t: Any, s: Any, c: Any) -> int:
    """``s, c = sin t, cos t`` by :func:`~posekit.ops._scalar_trig.sincos_poly` (SIMD, no libm
    call) for 1-D arrays; returns how many angles it could not take (``|t|`` > 1e4, NaN)."""
    far = 0
    for j in range(t.shape[0]):
        sn, cs, ok = sincos_poly(t[j])
        s[j], c[j] = sn, cs
        far += not ok
    return far


@_jit
def block_sincos(jp: Any, q: Any, b: int, e: int, T: Any, S: Any, C: Any) -> None:
    """Sine and cosine of every revolute joint's ``q[m, i] +`` offset for the rows ``m`` in
    ``[b, e)`` into ``S[i B + m − b]``, ``C[...]`` (``B = len(T)``): the polynomial over the
    block, then libm for the angles it cannot take."""
    B = T.shape[0]
    for i in range(jp.shape[0]):
        if jp[i, 4] > 0:  # prismatic: no angle
            continue
        off = jp[i, 3]
        for j in range(e - b):
            x = q[b + j, i]
            T[j] = x + off if off != 0.0 else x
        o = i * B
        if sincos_rows(T[: e - b], S[o : o + e - b], C[o : o + e - b]):
            for j in range(e - b):
                if not abs(T[j]) <= SINCOS_POLY_MAX:
                    S[o + j], C[o + j] = math.sin(T[j]), math.cos(T[j])


@_inline
def forward(mats: Any, jp: Any, q: Any, m: int, F: Any, O: Any, Wa: Any) -> None:
    """Tool frame ``F (3, 4)`` of ``q[m]``; joint points ``O (n, 3)`` and axes ``Wa (n, 3)``
    (base frame); libm's sines and cosines (the LM solver, one configuration's FK)."""
    M = mats
    G = _base(M)
    for i in range(jp.shape[0]):
        G = _constant(G, M, 1 + 2 * i)
        O[i, 0], O[i, 1], O[i, 2] = G[3], G[7], G[11]
        G = _motion(G, jp, i, q[m, i], Wa)
        G = _constant(G, M, 2 + 2 * i)
    _store(_constant(G, M, 2 * jp.shape[0] + 1), F)


@_jit
def jacobian(jp: Any, F: Any, O: Any, Wa: Any, frame: int, J: Any, m: int) -> None:
    """``J[m] (6, n)``, rows (omega, v); ``frame`` 0 base, 1 base_aligned, 2 tool."""
    for i in range(jp.shape[0]):
        w0, w1, w2 = Wa[i, 0], Wa[i, 1], Wa[i, 2]
        if jp[i, 4] > 0:
            v0, v1, v2, w0, w1, w2 = w0, w1, w2, 0.0, 0.0, 0.0
        else:
            if frame == 0:  # o x w
                a0, a1, a2, b0, b1, b2 = O[i, 0], O[i, 1], O[i, 2], w0, w1, w2
            else:  # w x (p_T - o)
                a0, a1, a2 = w0, w1, w2
                b0, b1, b2 = F[0, 3] - O[i, 0], F[1, 3] - O[i, 1], F[2, 3] - O[i, 2]
            v0, v1, v2 = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
        if frame == 2:  # R_T^T on both halves
            w0, w1, w2 = (
                F[0, 0] * w0 + F[1, 0] * w1 + F[2, 0] * w2,
                F[0, 1] * w0 + F[1, 1] * w1 + F[2, 1] * w2,
                F[0, 2] * w0 + F[1, 2] * w1 + F[2, 2] * w2,
            )
            v0, v1, v2 = (
                F[0, 0] * v0 + F[1, 0] * v1 + F[2, 0] * v2,
                F[0, 1] * v0 + F[1, 1] * v1 + F[2, 1] * v2,
                F[0, 2] * v0 + F[1, 2] * v1 + F[2, 2] * v2,
            )
        J[m, 0, i], J[m, 1, i], J[m, 2, i] = w0, w1, w2
        J[m, 3, i], J[m, 4, i], J[m, 5, i] = v0, v1, v2
