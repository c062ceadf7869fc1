"""How many cores a batch may use: ``POSEKIT_THREADS``, the cores this process may run on, and
the load gate (numpy only; the compiled kernels' threads and the numpy path's BLAS threads
follow the same rule).

Waiting OpenMP and OpenBLAS threads spin, so on a machine whose cores are already busy extra
threads turn a speed-up into a cliff (measured in docs/performance.md: one 10⁵-point rotation
on two OpenMP threads took 30x the serial kernel's time at load 3.6 on 2 cores; OpenBLAS's
two-thread product took 17x its one-thread time at load 1.7). Threads are used only on cores
the 1-minute load average leaves idle.
"""

from __future__ import annotations

import os
import threading
import time
import warnings

__all__ = ["CORES", "PARALLEL_AT", "THREADS", "all_idle", "idle_cores"]


def _count(setting: str) -> int | None:
    """``POSEKIT_THREADS`` as a count: None unset (the load gate), 1, or 2 and more; any other
    value (0, -1, ``abc``) is ignored with a warning (it would otherwise say "force")."""
    if not setting:
        return None
    try:
        count = int(setting)
    except ValueError:
        count = 0
    if count >= 1:
        return count
    warnings.warn(
        f"POSEKIT_THREADS={setting!r} is not a thread count (expected 1 to keep one core, or 2 "
        "and more to use the cores whatever the load); ignored: the load average decides",
        RuntimeWarning,
        stacklevel=2,
    )
    return None


#: ``POSEKIT_THREADS=1`` keeps one core everywhere (as does ``NUMBA_NUM_THREADS=1`` for the
#: compiled kernels); a count of 2 or more (a machine known to be free) uses the cores
#: whatever the load (``force``); ``pid``: the process that imported this module (a forked
#: child keeps the serial kernels: numba's ``omp`` layer, GNU OpenMP, is not fork-safe and
#: would terminate the child).
_COUNT = _count(os.environ.get("POSEKIT_THREADS", "").strip())
THREADS = {"on": _COUNT != 1, "force": _COUNT is not None and _COUNT >= 2, "pid": os.getpid()}
#: The cores this process may run on, and when the load average was last read
#: (``time.monotonic()``) with the number of idle cores it gave.
CORES = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
_IDLE: dict[str, float] = {"at": -1.0, "cores": float(CORES)}
#: Rows from which ``rotate`` (one matrix), ``matrix_from_rotvec``, ``quat_multiply`` and
#: ``compose`` run on all of numba's threads (:mod:`posekit._fast._parallel`, measured in
#: docs/performance.md); below it, the serial loops (the ops may call those directly).
PARALLEL_AT = 1 << 16


def idle_cores() -> int:
    """The cores not busy with other work, from the 1-minute load average (this process
    counts as one; read at most twice a second), between 1 and :data:`CORES`. On 2 cores: 2
    up to a load of 1.5."""
    now = time.monotonic()
    if now - _IDLE["at"] > 0.5:
        try:
            load = os.getloadavg()[0]
        except (AttributeError, OSError):  # no load average (Windows): all cores
            load = 0.0
        _IDLE["cores"] = float(max(1, min(CORES, int(CORES - load + 1.5))))
        _IDLE["at"] = now
    return int(_IDLE["cores"])


def all_idle() -> bool:
    """A library call on every core is welcome: more than one core, not ``POSEKIT_THREADS=1``,
    the main thread (Dask's and pools' threads are their own parallelism) and every core idle
    (or ``POSEKIT_THREADS=2``). OpenBLAS runs a large product on all cores, so that is the
    rule for the numpy path's BLAS threads."""
    if CORES < 2 or not THREADS["on"] or threading.current_thread() is not threading.main_thread():
        return False
    return bool(THREADS["force"]) or idle_cores() >= CORES
