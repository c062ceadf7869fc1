"""``--dask ADDRESS`` / ``--dask local[:N]``: a batch conversion partitioned over Dask workers.

The input ``.npy`` file is memory-mapped by every worker and cut into row ranges of
``TASK_CHUNKS * chunk_rows`` rows, one task each; a task converts its range in blocks of
``chunk_rows`` rows (the in-process job's memory bound) through the same kernel and checks as
:func:`posekit.cli.batch.convert` and writes the rows into its slice of the output ``.npy``, a
temporary file next to the destination renamed when every task has succeeded (a failed job
leaves no partial output, an existing file untouched). A task is idempotent, so Dask may rerun
it on another worker when one dies. A bad row fails the job with the same message as in one
process (the first bad row of the file: tasks before the failing one are waited for).

CSV is refused with ``--dask`` (its rows are found by reading every line before them, which does
not partition; the advice is to convert to ``.npy`` first). Workers must see the input and
output paths (one machine, or a shared file system).
"""

from __future__ import annotations

import contextlib
import importlib
import logging
import os
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from posekit.cli.batch import _apply, _Block, _check_finite, _progress_bar, npy_rows
from posekit.cli.errors import DataError, Kernel, UsageError
from posekit.cli.writers import npy_header, output_file
from posekit.errors import InputError

__all__ = ["CONNECT_TIMEOUT_S", "TASK_CHUNKS", "client_for", "convert"]

#: seconds to reach a scheduler before the job fails (exit status 1), not a hang
CONNECT_TIMEOUT_S = 3.0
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
    dest: str  # the temporary output file
    kernel: Kernel
    names: tuple[str, ...]
    n_out: int
    rows: int
    chunk_rows: int


@dataclass(frozen=True)
class _Failure:
    """A task's bad row, sent back as data so the client raises the in-process DataError."""

    where: str
    refused: InputError | None


def _run_task(job: _Job, start: int, stop: int) -> int | _Failure:
    """Convert rows ``start:stop`` of the input into the output file; rows done or the failure.

    The output is written with ``os.pwrite`` at the rows' offset (no mapping of it), and the
    input's mapping ends with the task, so a worker's memory is a task's, not the file's. The
    client syncs the whole file to disk once every task has succeeded (``output_file``)."""
    array = npy_rows(Path(job.source), job.names)
    k, row_bytes = len(job.names), 8 * job.n_out
    fd = os.open(job.dest, os.O_WRONLY)
    try:
        for lo in range(start, stop, job.chunk_rows):
            hi = min(lo + job.chunk_rows, stop)
            data = np.array(array[lo:hi], dtype=np.float64)
            block = _Block(data, _rows_from(lo), tuple(range(1, k + 1)))
            _check_finite(block, job.names, job.source)
            out = _apply(job.kernel, block, job.n_out, job.source)
            _write_all(
                fd, np.ascontiguousarray(out, dtype="<f8").tobytes(), _HEADER + lo * row_bytes
            )
    except DataError as exc:
        return _Failure(exc.where, exc.refused)
    finally:
        os.close(fd)
    return stop - start


def _write_all(fd: int, data: bytes, offset: int) -> None:
    view = memoryview(data)
    while view:
        done = os.pwrite(fd, view, offset)
        view, offset = view[done:], offset + done


def _rows_from(start: int) -> Callable[[int], str]:
    """Where row ``i`` of a block starting at row ``start`` is: ``row 17``, as in one process."""
    return lambda i: f"row {start + i}"


def _npy(path: str | Path | None, role: str) -> Path:
    """``path`` as a .npy file for ``--dask``, or a UsageError with advice."""
    if role == "input" and str(path) == "-":
        raise UsageError(f"--dask reads .npy files, not CSV on stdin: {_ADVICE}")
    if path is None or str(path) == "-":
        raise UsageError("--dask writes .npy files: give --output FILE.npy, not CSV on stdout")
    suffix = Path(path).suffix.lower()
    if suffix in (".csv", ".txt"):
        advice = _ADVICE if role == "input" else "give --output FILE.npy"
        raise UsageError(
            f"--dask reads and writes .npy files, got the CSV {role} {str(path)!r}: {advice}"
        )
    if suffix != ".npy":
        raise UsageError(f"--dask {role} file {str(path)!r}: expected .npy, got {suffix!r}")
    return Path(path)


@contextlib.contextmanager
def client_for(address: str) -> Iterator[Any]:
    """A ``dask.distributed.Client``: of a new LocalCluster (``local[:N]``: N worker processes,
    one thread each; default one per core) or of the scheduler at ``address``."""
    distributed = _distributed()
    Client, LocalCluster = distributed.Client, distributed.LocalCluster
    if address == "local" or address.startswith("local:"):
        n = int(address.partition(":")[2] or (os.cpu_count() or 1))
        with (
            LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                silence_logs=logging.CRITICAL,
            ) as cluster,
            Client(cluster) as client,
        ):  # fmt: skip
            yield client
        return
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
) -> int:
    """:func:`posekit.cli.batch.convert` for ``.npy`` in and out, partitioned over the Dask
    workers of ``address``; the number of rows converted."""
    src, out = _npy(source, "input"), _npy(dest, "output")
    names = tuple(in_columns)
    rows = npy_rows(src, names).shape[0]
    with output_file(out, binary=True) as f:
        f.write(npy_header(rows, len(out_columns)))
        f.truncate(_HEADER + 8 * rows * len(out_columns))
        f.flush()
        job = _Job(str(source), f.name, kernel, names, len(out_columns), rows, chunk_rows)
        with client_for(address) as client:
            _run(client, job, progress)
    return rows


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
    tag = uuid.uuid4().hex
    futures = [
        client.submit(_run_task, job, lo, hi, key=f"posekit-rows-{lo}-{tag}", pure=False)
        for lo, hi in ranges
    ]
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
    if failures:
        failure = failures[min(failures)]
        raise DataError(failure.where, refused=failure.refused)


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
