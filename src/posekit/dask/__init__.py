"""posekit's batch kernels on Dask arrays: the same job on a laptop's cores, a ``LocalCluster``
or a remote scheduler (``pip install posekit[dask]``; dask is imported only here).

posekit's array functions are batched over any leading shape and elementwise along it, so a
dask array partitioned by rows (leading axis) converts block by block:
:func:`map` applies any of them, lazily, with the output shape and dtype inferred by calling the
function on an empty block (nothing computes until you ask). Every block runs the very numpy
code of a single-process call, so results are bit-for-bit equal to it on workers of the same
CPU kind (numpy picks its SIMD code by CPU: on AVX-512, its arctan2, exp, cbrt, ... may differ
from AVX2's by an ulp). A
refusal (:class:`posekit.InputError`) in a block becomes a :class:`RowError` naming the row of
the whole array (not of the block).

    >>> import dask.array as da, posekit as pk
    >>> p = da.from_array(points, chunks=(1_000_000, 3))          # (n, 3) ECEF, metres
    >>> enu = pk.dask.enu_from_ecef(p, [48.0, 11.0, 500.0], degrees=True)
    >>> pk.dask.to_zarr(enu, "enu.zarr")   # or enu.compute(); runs on the active scheduler

Which engine runs it is Dask's choice (threads, ``dask.distributed.Client(...)``), see
``docs/scale.md``.

The parts: :mod:`~posekit.dask._partition` (:func:`map`, cutting by rows, the lazy graph),
:mod:`~posekit.dask._refusals` (the block task, :class:`RowError`, the callers' row shapes),
:mod:`~posekit.dask._heap` (:func:`heap_kept`), :mod:`~posekit.dask._conversions` (geodesy and
rotations), :mod:`~posekit.dask._robots` (:func:`fk`, :func:`ik`), :mod:`~posekit.dask._gnss`
(:func:`solve_position`) and
:mod:`~posekit.dask._store` (:func:`to_zarr`: a store whole or not at all).
"""

from __future__ import annotations

from posekit.dask._conversions import (
    ecef_from_enu,
    ecef_from_geodetic,
    ecef_from_ned,
    enu_from_ecef,
    euler_from_matrix,
    geodetic_from_ecef,
    matrix_from_euler,
    matrix_from_quat,
    matrix_from_rotvec,
    ned_from_ecef,
    quat_from_matrix,
    rotvec_from_matrix,
)
from posekit.dask._gnss import solve_position
from posekit.dask._heap import TASK_MMAP_THRESHOLD as TASK_MMAP_THRESHOLD
from posekit.dask._heap import TASK_TRIM_THRESHOLD as TASK_TRIM_THRESHOLD
from posekit.dask._heap import _Heap as _Heap  # the process's heap state (tests read it)
from posekit.dask._heap import heap_kept
from posekit.dask._partition import DEFAULT_CHUNK_ROWS, map
from posekit.dask._refusals import RowError
from posekit.dask._refusals import run_block as run_block
from posekit.dask._robots import IK_CHUNK_ROWS, fk, ik
from posekit.dask._store import to_zarr

__all__ = [
    "DEFAULT_CHUNK_ROWS",
    "IK_CHUNK_ROWS",
    "RowError",
    "ecef_from_enu",
    "ecef_from_geodetic",
    "ecef_from_ned",
    "enu_from_ecef",
    "euler_from_matrix",
    "fk",
    "geodetic_from_ecef",
    "heap_kept",
    "ik",
    "map",
    "matrix_from_euler",
    "matrix_from_quat",
    "matrix_from_rotvec",
    "ned_from_ecef",
    "quat_from_matrix",
    "rotvec_from_matrix",
    "solve_position",
    "to_zarr",
]
