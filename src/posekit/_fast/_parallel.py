"""Multi-core versions (numba ``parallel=True``, ``cache=True``; all of numba's threads, two on
the project VM) of four batch kernels: one matrix applied to all points, the rotation-vector
exp, the quaternion product and the composition of stacks.

Each kernel splits the rows into blocks (:func:`blocks`: up to about :data:`BLOCK` rows, as many
per thread) and runs the serial kernel (of :mod:`posekit._fast._apply`, ``_rotvec`` or
``_quat``) on every block (``prange`` over blocks, not rows): each row goes through exactly the
serial code, so the results are the serial kernel's bits. Imported by
:func:`posekit._fast._shared.parallel` only, on the first call of at least
:data:`~posekit._fast._shared.PARALLEL_AT` rows from the main thread of the process that
loaded the kernels: numba's ``workqueue`` threading layer aborts the process when two threads
launch parallel kernels at once, and its ``omp`` layer (GNU OpenMP) terminates a forked child
that launches one, so other threads and forked children keep the serial kernels.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba
import numpy as np
from numba import prange
from numba.extending import register_jitable

from posekit._fast import _apply, _lanes, _quat, _rotvec
from posekit._fast._apply import _compose, _rotate_one
from posekit._fast._cache import cached_jit, formula_aware_cache
from posekit._fast._quat import _quat_multiply
from posekit._fast._rotvec import _matrix_from_rotvec
from posekit._fast._shared import THREADS, idle_cores
from posekit.ops import _scalar

__all__ = ["BLOCK", "blocks", "compose", "matrix_from_rotvec", "quat_multiply", "rotate_one"]

#: Rows per block: 2^14 rows is 0.4-0.6 MB of input and output (an L2's worth), a multiple of
#: the rotation-vector kernel's own 256-row blocks, so its blocks fall where the serial ones do.
BLOCK = 1 << 14
#: Block sizes are multiples of this many rows (the rotation-vector kernel's blocks).
UNIT = 256


# the loops below inline the serial loops and _scalar.py's formulas: stamped with all their files
formula_aware_cache(
    __file__, _apply.__file__, _lanes.__file__, _quat.__file__, _rotvec.__file__, _scalar.__file__
)
_pjit = cached_jit(nogil=True, error_model="numpy", parallel=True)


@register_jitable
def blocks(n: int, threads: int) -> tuple[int, int]:
    """``(count, size)`` of the blocks of ``n`` rows for ``threads`` threads: at least
    ``ceil(n / BLOCK)`` blocks, rounded up to a multiple of ``threads`` (numba's static
    schedule then gives every thread as many), of one size in multiples of :data:`UNIT` rows
    (the last block shorter). 10⁵ rows on two threads: 8 blocks of 12544 rows, ~50000 rows a
    thread (fixed 2^14-row blocks gave one thread 65536 and the other 34464)."""
    k = (n + BLOCK - 1) // BLOCK
    k = (k + threads - 1) // threads * threads
    size = ((n + k - 1) // k + UNIT - 1) // UNIT * UNIT
    return (n + size - 1) // size, size


@_pjit
def _rotate_one_par(m: Any, p: Any, add: bool, out: Any, threads: int) -> None:
    """:func:`~posekit._fast._apply._rotate_one` over blocks of flat rows ``p``, ``out``."""
    n = out.shape[0] // 3
    count, size = blocks(n, threads)
    for t in prange(count):
        b, e = t * size, min(t * size + size, n)
        _rotate_one(m, p[3 * b : 3 * e], add, out[3 * b : 3 * e])


@_pjit
def _matrix_from_rotvec_par(v: Any, out: Any, threads: int) -> None:
    """:func:`~posekit._fast._rotvec._matrix_from_rotvec` over blocks of flat rows."""
    n = v.shape[0] // 3
    count, size = blocks(n, threads)
    for t in prange(count):
        b, e = t * size, min(t * size + size, n)
        rows, mats = v[3 * b : 3 * e].reshape((e - b, 3)), out[9 * b : 9 * e].reshape((e - b, 9))
        _matrix_from_rotvec(rows, mats)


@_pjit
def _quat_multiply_par(a: Any, b: Any, out: Any, threads: int) -> None:
    """:func:`~posekit._fast._quat._quat_multiply` over blocks of rows; a row of one in
    ``a`` or ``b`` broadcasts (it is passed whole to every block)."""
    n = out.shape[0]
    count, size = blocks(n, threads)
    for t in prange(count):
        lo, hi = t * size, min(t * size + size, n)
        _quat_multiply(
            a[lo:hi] if a.shape[0] > 1 else a, b[lo:hi] if b.shape[0] > 1 else b, out[lo:hi]
        )


@_pjit
def _compose_par(A: Any, B: Any, out: Any, threads: int) -> float:
    """:func:`~posekit._fast._apply._compose` over blocks of ``(n, k, k)`` stacks; a stack
    of one in ``A`` or ``B`` broadcasts; returns the sum of the blocks' checks."""
    n, k = out.shape[0], out.shape[1]
    kk = k * k
    af, bf, of = A.reshape(A.size), B.reshape(B.size), out.reshape(out.size)
    count, size = blocks(n, threads)
    check = 0.0
    for t in prange(count):
        lo, hi = t * size, min(t * size + size, n)
        m = hi - lo
        ab = af[kk * lo : kk * hi].reshape((m, k, k)) if A.shape[0] > 1 else A
        bb = bf[kk * lo : kk * hi].reshape((m, k, k)) if B.shape[0] > 1 else B
        check += _compose(ab, bb, of[kk * lo : kk * hi].reshape((m, k, k)))
    return check


def _on_idle_cores(kernel: Callable[..., Any], *args: Any) -> Any:
    """``kernel(*args)`` on as many of numba's threads as there are idle cores
    (:func:`~posekit._fast._shared.idle_cores`; numba's own count is restored afterwards, it is
    per thread). On 2 cores the load gate already decided: both."""
    have = numba.get_num_threads()
    want = have if THREADS["force"] else min(have, idle_cores())
    if want >= have:  # the count passed in: numba.get_num_threads() inside a kernel would
        return kernel(*args, have)  # make it uncachable (a dynamic global)
    numba.set_num_threads(max(1, want))
    try:
        return kernel(*args, max(1, want))
    finally:
        numba.set_num_threads(have)


def rotate_one(m: np.ndarray, p: np.ndarray, add: bool, out: np.ndarray) -> None:
    """``out = m p (+ t)``: one C-contiguous matrix, flat float64 rows ``p`` and ``out``."""
    _on_idle_cores(_rotate_one_par, m, p, add, out)


def matrix_from_rotvec(v: np.ndarray, out: np.ndarray) -> None:
    """Rotation vectors, flat ``(3 n,)``, to matrices, flat ``(9 n,)``."""
    _on_idle_cores(_matrix_from_rotvec_par, v, out)


def quat_multiply(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """Rows ``a (n|1, 4)`` times rows ``b (n|1, 4)`` into ``out (n, 4)`` (C-contiguous)."""
    _on_idle_cores(_quat_multiply_par, a, b, out)


def compose(A: np.ndarray, B: np.ndarray, out: np.ndarray) -> float:
    """``out = A B`` for C-contiguous stacks ``A, B (n|1, k, k)``, ``out (n, k, k)``; the
    check of :func:`~posekit._fast._apply._compose`."""
    return float(_on_idle_cores(_compose_par, A, B, out))
