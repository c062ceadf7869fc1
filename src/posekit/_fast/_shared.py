"""What the compiled batch-kernel modules share (numba): the per-element formulas of
:mod:`posekit.ops._scalar` registered as callable from compiled loops, the array helpers of
their Python wrappers, and the switch to the two-core kernels (:mod:`posekit._fast._parallel`).

Imported by :mod:`posekit._fast._quat`, ``_rotvec``, ``_apply``, ``_lie`` and ``_chain`` before
they define their loops (the registrations must come first); reached only through
:func:`posekit._fast.load`. ``error_model="numpy"``: division by zero gives inf/NaN as in
numpy, never an exception; no ``fastmath``, so NaN and inf propagate and rounding follows IEEE.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from typing import Any

import numba
import numpy as np
from numba.extending import register_jitable

from posekit._cores import CORES, PARALLEL_AT, THREADS, idle_cores
from posekit.ops import _scalar

__all__ = [
    "CORES",
    "PARALLEL_AT",
    "THREADS",
    "as_flat",
    "as_rows",
    "common_batch",
    "idle_cores",
    "in_parts",
    "out_rows",
    "overload_of",
    "parallel",
]

for _f in (
    _scalar.canonical_sign,
    _scalar.scaled_unit,
    _scalar.quat_rows9,
    _scalar.rotvec_from_quat4,
    _scalar.two_prod,
    _scalar.two_sum,
    _scalar.rotvec_from_row4,
    _scalar.det9,
    _scalar.exp_matrix9,
    _scalar.finite9,
    _scalar.half_angle_poly,
    _scalar.matrix_from_quat9,
    _scalar.orthonormality_error9,
    _scalar.quat_from_half_angle,
    _scalar.quat_from_matrix9,
    _scalar.quat_from_rotvec_scaled,
    _scalar.quat_multiply,
    _scalar.quat_scale,
    _scalar.rotvec_from_matrix9,
    _scalar.half_angle_libm,
    _scalar.rotvec_half_angle,
    _scalar.unit4,
):
    register_jitable(error_model="numpy")(_f)  # callable from the compiled loops


def as_rows(x: np.ndarray, k: int) -> np.ndarray:
    """``x`` as C-contiguous float64 rows ``(m, k)``: the array itself when it is one already
    (each numpy call saved is ~0.3 µs of a 10³-element batch's ~5 µs)."""
    if x.ndim == 2 and x.shape[1] == k and x.dtype == np.float64 and x.flags.c_contiguous:
        return x
    return np.ascontiguousarray(x, dtype=np.float64).reshape(-1, k)


def as_flat(x: np.ndarray) -> np.ndarray:
    """``x`` as one flat C-contiguous float64 array (a view when it is one already)."""
    if x.dtype == np.float64 and x.flags.c_contiguous:
        return x.reshape(-1)
    return np.ascontiguousarray(x, dtype=np.float64).reshape(-1)


def out_rows(out: np.ndarray, k: int) -> np.ndarray:
    """A fresh output as rows ``(m, k)`` (a view)."""
    return out if out.ndim == 2 else out.reshape(-1, k)


def common_batch(a: np.ndarray, b: np.ndarray, ka: int, kb: int) -> tuple[int, ...] | None:
    """The common batch shape when ``a`` and ``b`` (core dims ``ka``, ``kb``) have equal batch
    shapes or one is a single element; None otherwise (numpy broadcasts those)."""
    sa, sb = a.shape[: a.ndim - ka], b.shape[: b.ndim - kb]
    if sa == sb or not sb:
        return sa
    return sb if not sa else None


def overload_of(dispatcher: Any, *examples: np.ndarray) -> Callable[..., Any]:
    """The compiled overload of ``dispatcher`` (already called) for the types of ``examples``,
    to call without the dispatcher's type resolution (~0.6 µs a call, of ~5 µs at 10³ rows);
    the dispatcher itself where numba keeps its overloads elsewhere. Callers pass only arrays
    of exactly those types (here: C-contiguous, aligned, writeable float64 of that ndim)."""
    try:
        sig = tuple(numba.typeof(x) for x in examples)  # type: ignore[no-untyped-call]
        entry: Callable[..., Any] = dispatcher.overloads[sig].entry_point
    except (AttributeError, KeyError, TypeError):  # pragma: no cover - numba internals moved
        fallback: Callable[..., Any] = dispatcher
        return fallback
    return entry


# the threads policy (POSEKIT_THREADS, CORES, idle_cores: the load gate) and PARALLEL_AT live in
# posekit._cores, which the numpy path uses too (one rotation for all points on OpenBLAS's
# threads); re-exported here for the compiled kernels' modules


def parallel(rows: int) -> Any:
    """The module of two-core kernels (:mod:`posekit._fast._parallel`, imported on the first
    call that wants it) for a batch of ``rows`` rows, or None for the serial kernels: fewer than
    :data:`PARALLEL_AT` rows, ``POSEKIT_THREADS=1``, one numba thread, a forked child, a
    thread other than the main thread (numba's ``workqueue`` layer aborts the process when two
    threads launch parallel kernels at once: Dask's and thread pools' threads stay serial), or
    a machine whose cores are busy (:func:`idle_cores` below 2)."""
    if rows < PARALLEL_AT or not THREADS["on"] or os.getpid() != THREADS["pid"]:
        return None
    if threading.current_thread() is not threading.main_thread() or numba.get_num_threads() < 2:
        return None
    if not THREADS["force"] and idle_cores() < 2:
        return None
    from posekit._fast import _parallel

    return _parallel


def in_parts(n: int, run: Callable[[int, int], None], part: int) -> None:
    """``run(0, n)``, or ``run`` on contiguous parts ``[lo, hi)`` of at least ``part`` rows on
    Python threads, one per idle core (:func:`idle_cores`; all cores with
    ``POSEKIT_THREADS=2``), the first part on the calling thread.

    For compiled loops that release the GIL (``nogil``) and take milliseconds a part, where a
    thread's start (~0.1 ms) is noise: the closed-form IK and the chain's FK and Jacobians of
    large batches. Blocked threads wait without spinning, so a busy machine costs no cliff
    (unlike OpenMP's, :func:`parallel`); each row is the serial loop's, so are its bits.
    Serial with ``POSEKIT_THREADS=1`` and off the main thread (Dask's and pools' threads are
    their own parallelism). An exception in any part is raised after all parts have ended.
    """
    parts = 1
    main = n >= 2 * part and threading.current_thread() is threading.main_thread()
    if main and THREADS["on"]:
        parts = min(CORES if THREADS["force"] else idle_cores(), n // max(part, 1))
    if parts < 2:
        run(0, n)
        return
    edges = [n * k // parts for k in range(parts + 1)]
    errors: list[BaseException] = []

    def guarded(lo: int, hi: int) -> None:
        try:
            run(lo, hi)
        except BaseException as exc:  # re-raised on the calling thread below
            errors.append(exc)

    helpers = [
        threading.Thread(target=guarded, args=(edges[k], edges[k + 1]), daemon=True)
        for k in range(1, parts)
    ]
    for t in helpers:
        t.start()
    try:
        run(edges[0], edges[1])
    finally:
        for t in helpers:
            t.join()
    if errors:
        raise errors[0]
