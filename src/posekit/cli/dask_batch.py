"""``--dask ADDRESS`` / ``--dask local[:N]``: a batch conversion partitioned over Dask workers.

The input (a ``.npy`` file, memory-mapped by every worker, or a Zarr array) is cut into row
ranges of ``TASK_CHUNKS * chunk_rows`` rows, one task each; a task converts its range in blocks
of ``chunk_rows`` rows (the in-process job's blocks) through the same kernel and checks as
:func:`posekit.cli.batch.convert` and writes the rows into its slice of the output: a ``.npy``
file, or a Zarr array chunked by ``chunk_rows`` rows (so a task writes whole chunks of its own),
in a temporary file or store next to the destination renamed when every task has succeeded (a
failed job leaves no partial output, an existing one untouched). A task is idempotent, so Dask
may rerun it on another worker when one dies. A bad row fails the job with the same message as
in one process (the first bad row of the input: tasks before the failing one are waited for).

CSV is refused with ``--dask`` (its rows are found by reading every line before them, which does
not partition; the advice is to convert to ``.npy`` first). Workers must see the input and
output paths (one machine, or a shared file system).
"""

from __future__ import annotations

import contextlib
import importlib
import logging
import os
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from posekit.cli import zarr_files
from posekit.cli.batch import (
    _apply,
    _check_finite,
    _progress_bar,
    check_output_is_not_the_input,
    npy_rows,
)
from posekit.cli.csv_read import RowBlock
from posekit.cli.errors import DataError, Kernel, UsageError
from posekit.cli.writers import npy_header, output_file
from posekit.dask import heap_kept
from posekit.errors import InputError

__all__ = [
    "CONNECT_TIMEOUT_S",
    "LOCAL_WORKER_CONFIG",
    "TASK_CHUNKS",
    "client_for",
    "convert",
    "local_cluster",
]

#: seconds to reach a scheduler before the job fails (exit status 1), not a hang
CONNECT_TIMEOUT_S = 3.0
#: seconds a failed job waits for its cancelled tasks that still run, before removing its output
DRAIN_S = 60.0
#: blocks of ``chunk_rows`` per task (a task's range: big enough that scheduling is cheap)
TASK_CHUNKS = 16
_HEADER = len(npy_header(0, 1))
_ADVICE = (
    "convert it to .npy first (numpy: np.save('rows.npy', np.loadtxt('rows.csv', "
    "delimiter=',', skiprows=1))) or drop --dask"
)


@dataclass(frozen=True)
class _Job:
    """What every task needs (pickled to the workers)."""

    source: str
    source_kind: str  # "npy" or "zarr"
    dest: str  # the temporary output file or store
    dest_kind: str  # "npy" or "zarr"
    kernel: Kernel
    names: tuple[str, ...]
    aliases: tuple[tuple[str, ...], ...]  # other names of ``names`` in a Zarr store's columns
    n_out: int
    rows: int
    chunk_rows: int


@dataclass(frozen=True)
class _Failure:
    """A task's bad row, sent back as data so the client raises the in-process DataError."""

    where: str
    refused: InputError | None


def _run_task(job: _Job, start: int, stop: int) -> int | _Failure:
    """Convert rows ``start:stop`` of the input into the output; rows done or the failure.

    A ``.npy`` output is written with ``os.pwrite`` at the rows' offset (no mapping of it), and
    the input's mapping ends with the task, so a worker's memory is a task's, not the file's.
    A Zarr input is read a task's range at once (each of its chunks decoded once), a Zarr
    output written a block (one chunk) at a time. The client syncs the output to disk once
    every task has succeeded. The blocks' temporaries reuse the worker's heap
    (:func:`posekit.dask.heap_kept`: not a fresh mmap per array under Dask's malloc settings)."""
    if job.source_kind == "zarr":
        array: Any = zarr_files.zarr_rows(Path(job.source), job.names, job.aliases)[start:stop]
        first = start
    else:
        array, first = npy_rows(Path(job.source), job.names), 0
    k = len(job.names)
    with heap_kept(), _sink(job) as write:
        try:
            for lo in range(start, stop, job.chunk_rows):
                hi = min(lo + job.chunk_rows, stop)
                data = np.array(array[lo - first : hi - first], dtype=np.float64, order="C")
                block = RowBlock(data, _rows_from(lo), tuple(range(1, k + 1)))
                _check_finite(block, job.names, job.source)
                write(lo, _apply(job.kernel, block, job.n_out, job.source))
        except DataError as exc:
            return _Failure(exc.where, exc.refused)
    return stop - start


@contextlib.contextmanager
def _sink(job: _Job) -> Iterator[Callable[[int, np.ndarray], None]]:
    """``write(first_row, rows)`` into the job's temporary output."""
    if job.dest_kind == "zarr":
        target = zarr_files.open_for_writing(job.dest)

        def put(lo: int, out: np.ndarray) -> None:
            target[lo : lo + len(out)] = np.ascontiguousarray(out, dtype="<f8")

        yield put
        return
    fd, row_bytes = os.open(job.dest, os.O_WRONLY), 8 * job.n_out
    try:
        yield lambda lo, out: _write_all(
            fd, np.ascontiguousarray(out, dtype="<f8"), _HEADER + lo * row_bytes
        )
    finally:
        os.close(fd)


def _write_all(fd: int, data: np.ndarray, offset: int) -> None:
    """All bytes of the C-contiguous ``data`` at ``offset`` (no copy of them)."""
    view = data.data.cast("B")
    while view:
        done = os.pwrite(fd, view, offset)
        view, offset = view[done:], offset + done


def _rows_from(start: int) -> Callable[[int], str]:
    """Where row ``i`` of a block starting at row ``start`` is: ``row 17``, as in one process."""
    return lambda i: f"row {start + i}"


def _kind(path: str | Path | None, role: str) -> str:
    """``"npy"`` or ``"zarr"`` for a ``--dask`` input or output, or a UsageError with advice."""
    if role == "input" and str(path) == "-":
        raise UsageError(f"--dask reads .npy files or Zarr, not CSV on stdin: {_ADVICE}")
    if path is None or str(path) == "-":
        raise UsageError(
            "--dask writes .npy files or Zarr: give --output FILE.npy or STORE.zarr, not CSV "
            "on stdout"
        )
    suffix = Path(path).suffix.lower()
    if suffix in (".csv", ".txt"):
        advice = _ADVICE if role == "input" else "give --output FILE.npy or STORE.zarr"
        raise UsageError(
            f"--dask reads and writes .npy files and Zarr, got the CSV {role} {str(path)!r}: "
            f"{advice}"
        )
    if suffix == ".npy":
        return "npy"
    if zarr_files.is_zarr(path):
        return "zarr"
    raise UsageError(
        f"--dask {role} {str(path)!r}: expected a .npy file or a .zarr store, got "
        + (repr(suffix) if suffix else "a name without a suffix")
    )


#: the workers of ``--dask local`` leave out Dask's statistical profiler, which samples the
#: task's thread every 10 ms on the worker's event loop (its profile is seen only on the
#: dashboard, which such a cluster does not show): 3-4 % of a worker's CPU, docs/scale.md
#: (dotted keys: each worker process sets them with ``dask.config.set``)
LOCAL_WORKER_CONFIG: dict[str, Any] = {"distributed.worker.profile.enabled": False}


@contextlib.contextmanager
def local_cluster(workers: int) -> Iterator[Any]:
    """A ``dask.distributed.Client`` of a new LocalCluster of ``workers`` processes, one
    thread each (:data:`LOCAL_WORKER_CONFIG`), closed at the end."""
    distributed = _distributed()
    with (
        distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
            silence_logs=logging.CRITICAL, config=LOCAL_WORKER_CONFIG,
        ) as cluster,
        distributed.Client(cluster) as client,
    ):  # fmt: skip
        yield client


@contextlib.contextmanager
def client_for(address: str) -> Iterator[Any]:
    """A ``dask.distributed.Client``: of a new LocalCluster (``local[:N]``: N worker processes,
    one thread each; default one per core) or of the scheduler at ``address``."""
    if address == "local" or address.startswith("local:"):
        with local_cluster(int(address.partition(":")[2] or (os.cpu_count() or 1))) as client:
            yield client
        return
    Client = _distributed().Client
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError, ValueError) as exc:
        raise DataError(
            f"cannot reach the Dask scheduler at {address!r} within {CONNECT_TIMEOUT_S:g} s "
            f"({type(exc).__name__}); start one (dask scheduler; dask worker ADDRESS) or use "
            "--dask local"
        ) from None
    with client:
        yield client


def convert(
    address: str,
    source: str | Path,
    dest: str | Path | None,
    kernel: Kernel,
    in_columns: Sequence[str],
    out_columns: Sequence[str],
    *,
    chunk_rows: int,
    progress: bool | None = None,
    aliases: Sequence[Sequence[str]] = (),
) -> int:
    """:func:`posekit.cli.batch.convert` for ``.npy`` files and Zarr arrays in and out,
    partitioned over the Dask workers of ``address``; the number of rows converted.
    ``aliases``: other names of ``in_columns`` in a Zarr store that names its columns."""
    src_kind, out_kind = _kind(source, "input"), _kind(dest, "output")
    check_output_is_not_the_input(source, dest)
    zarr_files.check_not_inside(source, dest)
    names, n_out = tuple(in_columns), len(out_columns)
    others = tuple(tuple(a) for a in aliases)
    if src_kind == "npy":
        rows = npy_rows(Path(str(source)), names)
    else:
        rows = zarr_files.zarr_rows(Path(str(source)), names, others)
    n = int(rows.shape[0])
    with _output(Path(str(dest)), out_kind, n, out_columns, chunk_rows) as target:
        job = _Job(
            str(source), src_kind, target, out_kind, kernel, names, others, n_out, n, chunk_rows
        )
        with client_for(address) as client:
            _run(client, job, progress)
    return n


@contextlib.contextmanager
def _output(
    dest: Path, kind: str, rows: int, columns: Sequence[str], chunk_rows: int
) -> Iterator[str]:
    """The temporary output (``rows`` by ``len(columns)``; a Zarr store names its columns)
    the tasks write into; renamed onto ``dest`` when the block succeeds, removed when it
    fails."""
    n_out = len(columns)
    if kind == "zarr":
        with zarr_files.zarr_output(dest, rows, n_out, chunk_rows, columns) as (tmp, _):
            yield str(tmp)
        return
    with output_file(dest, binary=True) as f:
        f.write(npy_header(rows, n_out))
        f.truncate(_HEADER + 8 * rows * n_out)
        f.flush()
        yield f.name


def _distributed() -> Any:
    """``dask.distributed`` (typed Any: its annotations are partial), or a UsageError."""
    try:
        return importlib.import_module("dask.distributed")
    except ImportError as exc:
        raise UsageError("--dask needs dask: pip install 'posekit[dask]'") from exc


def _run(client: Any, job: _Job, progress: bool | None) -> None:
    """Every task of ``job`` on ``client``; the first bad row (in file order) as a DataError."""
    as_completed = _distributed().as_completed

    step = job.chunk_rows * TASK_CHUNKS
    ranges = [(lo, min(lo + step, job.rows)) for lo in range(0, job.rows, step)]
    if not ranges:  # no rows: the header is the whole output
        return
    tag = uuid.uuid4().hex
    futures = client.map(  # one graph: the job pickled once, one message to the scheduler
        _run_task, [job] * len(ranges), [lo for lo, _ in ranges], [hi for _, hi in ranges],
        key=[f"posekit-rows-{lo}-{tag}" for lo, _ in ranges], pure=False,
    )  # fmt: skip
    position = {f.key: i for i, f in enumerate(futures)}
    bar = _progress_bar(progress, job.rows, "row")
    failures: dict[int, _Failure] = {}
    try:
        for future in as_completed(futures):
            index = position[future.key]
            if future.cancelled():
                continue
            result = _result(future, ranges[index])
            if isinstance(result, _Failure):
                failures[index] = result
                for later in futures[index + 1 :]:
                    later.cancel()
            elif bar is not None:
                bar.update(result)
            if failures and all(f.done() for f in futures[: min(failures)]):
                break
        for index, future in enumerate(futures[: min(failures, default=0)]):
            result = _result(future, ranges[index])  # an earlier bad row comes first
            if isinstance(result, _Failure):
                failures[index] = result
                break
    finally:
        if bar is not None:
            bar.close()
        client.cancel(futures)
        if not all(f.status == "finished" for f in futures):
            _drain(client, tag)
    if failures:
        failure = failures[min(failures)]
        raise DataError(failure.where, refused=failure.refused)


def _drain(client: Any, tag: str) -> None:
    """Wait (at most ``DRAIN_S``) until no worker holds a task of the job tagged ``tag``: a
    cancelled task that is running goes on to its end (a thread is not interrupted), and its
    writes must not land after the caller has removed the temporary output."""
    deadline = time.monotonic() + DRAIN_S
    while time.monotonic() < deadline:
        try:
            held = client.run(_held, tag, on_error="ignore")
        except Exception:  # the cluster is going away: nothing more to wait for
            return
        if not any(held.values()):
            return
        time.sleep(0.05)


def _held(tag: str, dask_worker: Any = None) -> int:
    """How many tasks tagged ``tag`` this worker still holds (run on each worker)."""
    return sum(1 for key in dask_worker.state.tasks if tag in str(key))


def _result(future: Any, rows: tuple[int, int]) -> int | _Failure:
    """A task's result; a worker that died too often is a data error (exit status 1)."""
    KilledWorker = _distributed().KilledWorker
    try:
        result: int | _Failure = future.result()
    except KilledWorker as exc:
        raise DataError(
            f"a Dask worker died each time it ran rows {rows[0]}-{rows[1] - 1} ({exc}); "
            "the job stopped, no output written"
        ) from None
    return result
