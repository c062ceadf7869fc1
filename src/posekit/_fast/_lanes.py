"""The quaternion product of one row in one vector register: LLVM IR through numba's
``intrinsic`` (no C, no new dependency; numba's own code generator writes it).

LLVM vectorises the plain-float loop of :func:`posekit.ops._scalar.quat_multiply` over four
rows at a time, and to do so transposes four ``(w, x, y, z)`` rows of each operand into
columns and the results back: 24 shuffles per four rows, and shuffles run on one port of the
CPU, so the loop was bound by them (~6 cycles a row, no faster than numpy-quaternion's scalar
C loop). The formula has a form that needs none of that: with ``b`` one row,

    a b = w₁ b + x₁ (−x₂, w₂, −z₂, y₂) + y₁ (−y₂, z₂, w₂, −x₂) + z₁ (−z₂, −y₂, x₂, w₂)

three permutations of ``b``, four broadcasts of ``a``'s entries (loads, not shuffles), four
products and three sums a row (1.3-1.5x faster than the transposing loop here, measured in
docs/performance.md). Each lane computes ``((w-term ± x-term) ± y-term) ± z-term`` in the
order of ``_scalar.quat_multiply``, and ``s - t`` is ``s + (-t)`` exactly in IEEE arithmetic
(the sign is flipped on the bits), so the result is that formula's, bit for bit, NaN, inf,
signed zeros and overflow included; a NaN may come out with the other sign bit, which carries no
meaning (tested in ``tests/ops/test_quat_multiply.py``).
"""

from __future__ import annotations

from typing import Any

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

__all__ = ["quat_multiply_row"]

_F64X4 = ir.VectorType(ir.DoubleType(), 4)
_I64X4 = ir.VectorType(ir.IntType(64), 4)
_I32 = ir.IntType(32)
_I64 = ir.IntType(64)
_SIGN = 1 << 63

# the x-, y- and z-terms: which entries of b each lane takes, and the lanes whose sign flips
_TERMS = (
    ((1, 0, 3, 2), (1, 0, 1, 0)),
    ((2, 3, 0, 1), (1, 0, 0, 1)),
    ((3, 2, 1, 0), (1, 1, 0, 0)),
)


def _lanes(values: tuple[int, ...]) -> ir.Constant:
    return ir.Constant(ir.VectorType(_I32, 4), [ir.Constant(_I32, v) for v in values])


def _quat_multiply_row(typingctx: Any, a: Any, ia: Any, b: Any, ib: Any, out: Any, io: Any) -> Any:
    """``out[io] = a[ia] b[ib]`` on rows of C-contiguous float64 ``(m, 4)`` arrays (row indices
    unchecked, as numba's own indexing; ``out`` may be ``a`` or ``b``: both are read before it
    is written). Rows, not flat views: reshaping three arrays to 1-D in the calling loop cost
    ~0.12 µs a call (numba's no-copy reshape and reference counts), of ~2.2 at 10³ rows."""
    rows = (a, b, out)
    if not all(isinstance(x, types.Array) and x.ndim == 2 and x.layout == "C" for x in rows):
        return None  # (a typing error: the pointer arithmetic below needs C-ordered rows)
    if not all(x.dtype == types.float64 for x in rows):
        return None
    sig = types.void(a, types.intp, b, types.intp, out, types.intp)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        def row(k: int) -> Any:  # a pointer to row args[k + 1] of array args[k]
            ary = context.make_array(signature.args[k])(context, builder, args[k])
            return builder.gep(ary.data, [builder.mul(args[k + 1], ir.Constant(_I64, 4))])

        pa, pb, po = row(0), row(2), row(4)
        vb = builder.load(builder.bitcast(pb, _F64X4.as_pointer()), align=8)

        def splat(k: int) -> Any:  # a's entry k in all four lanes (a broadcast load)
            s = builder.load(builder.gep(pa, [ir.Constant(_I64, k)]), align=8)
            v = builder.insert_element(ir.Constant(_F64X4, ir.Undefined), s, ir.Constant(_I32, 0))
            return builder.shuffle_vector(v, v, _lanes((0, 0, 0, 0)))

        acc = builder.fmul(splat(0), vb)
        for k, (take, flip) in enumerate(_TERMS, start=1):
            t = builder.fmul(splat(k), builder.shuffle_vector(vb, vb, _lanes(take)))
            signs = ir.Constant(_I64X4, [ir.Constant(_I64, _SIGN * f) for f in flip])
            t = builder.bitcast(builder.xor(builder.bitcast(t, _I64X4), signs), _F64X4)
            acc = builder.fadd(acc, t)
        builder.store(acc, builder.bitcast(po, _F64X4.as_pointer()), align=8)
        return context.get_dummy_value()

    return sig, codegen


#: the intrinsic, called from numba-compiled code only
quat_multiply_row: Any = intrinsic(_quat_multiply_row)
