"""Memory of a block's task under Dask's worker settings: :func:`heap_kept`.

Dask's nanny starts workers with ``MALLOC_TRIM_THRESHOLD_=65536``, which also fixes glibc's
mmap threshold at 128 kB, so every block-sized numpy temporary is a fresh ``mmap`` whose pages
fault in; within :func:`heap_kept` they reuse the heap (glibc ``mallopt``, ``malloc_trim``;
see ``docs/scale.md``). Public through :mod:`posekit.dask`.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import threading
from collections.abc import Iterator
from typing import Any

__all__ = ["TASK_MMAP_THRESHOLD", "TASK_TRIM_THRESHOLD", "heap_kept"]

#: glibc's mallopt parameters (malloc.h)
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
#: while a task runs, allocations up to this size come from the heap (glibc's maximum) ...
TASK_MMAP_THRESHOLD = 32 << 20
#: ... and freed memory at the top of the heap is kept up to this size (returned at the end)
TASK_TRIM_THRESHOLD = 256 << 20
_HEAP_LOCK = threading.Lock()


class _Heap:
    """The process's state of :func:`heap_kept`."""

    users = 0  # contexts open now
    libc: Any = None  # glibc, once looked up
    looked = False


#: the environment variables that fix glibc's malloc thresholds (and end its own adjustment)
_MALLOC_ENV = ("MALLOC_TRIM_THRESHOLD_", "MALLOC_MMAP_THRESHOLD_", "MALLOC_TOP_PAD_")


def _glibc() -> Any:
    """The C library when it is glibc (``mallopt``, ``malloc_trim``), else None."""
    if not _Heap.looked:
        with _HEAP_LOCK:  # one look, and no thread sees "looked" before its answer
            if not _Heap.looked and sys.platform.startswith("linux"):
                with contextlib.suppress(OSError, AttributeError):
                    libc = ctypes.CDLL(None)
                    if hasattr(libc, "mallopt") and hasattr(libc, "malloc_trim"):
                        _Heap.libc = libc
            _Heap.looked = True
    return _Heap.libc


@contextlib.contextmanager
def heap_kept() -> Iterator[None]:
    """Within: a block's temporaries reuse the process's heap, not fresh pages each.

    Dask's nanny starts workers with ``MALLOC_TRIM_THRESHOLD_=65536`` (to hand freed memory
    back to the OS), which also fixes glibc's mmap threshold at 128 kB: every array of a block
    (1.5 MB at 65,536 points) is then a fresh ``mmap`` whose pages fault in zeroed, unmapped
    at its free, several times per block. Measured on ECEF -> ENU blocks of 65,536 points: 5x
    the CPU of the same loop in a plain process (most of it system time in page faults).
    Where such a variable is set, within this context (nestable, across threads) allocations
    up to :data:`TASK_MMAP_THRESHOLD` come from the heap and stay there from block to block;
    at its end the thresholds are the environment's again and ``malloc_trim(0)`` returns the
    freed memory, as Dask wants it. Without them (glibc adjusts its thresholds itself, as in a
    plain process) or elsewhere than glibc: nothing to do."""
    libc = _glibc() if any(name in os.environ for name in _MALLOC_ENV) else None
    if libc is None:
        yield
        return
    with _HEAP_LOCK:
        _Heap.users += 1
        if _Heap.users == 1:
            libc.mallopt(_M_MMAP_THRESHOLD, TASK_MMAP_THRESHOLD)
            libc.mallopt(_M_TRIM_THRESHOLD, TASK_TRIM_THRESHOLD)
    try:
        yield
    finally:
        with _HEAP_LOCK:
            _Heap.users -= 1
            if _Heap.users == 0:
                libc.mallopt(_M_MMAP_THRESHOLD, _env_bytes("MALLOC_MMAP_THRESHOLD_"))
                libc.mallopt(_M_TRIM_THRESHOLD, _env_bytes("MALLOC_TRIM_THRESHOLD_"))
                libc.malloc_trim(0)


def _env_bytes(name: str) -> int:
    """A glibc malloc threshold from the environment, else glibc's default (128 kB)."""
    text = os.environ.get(name, "").strip()
    return int(text) if text.isdigit() else 128 * 1024
