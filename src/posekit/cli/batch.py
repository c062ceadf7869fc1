"""Stream rows from a CSV or ``.npy`` file through a kernel into CSV or ``.npy``, in bounded memory.

``convert(source, dest, kernel, in_columns, out_columns)`` reads ``chunk_rows`` rows at a time,
hands each block ``(n, len(in_columns))`` float64 to ``kernel`` and writes its
``(n, len(out_columns))`` result. The output file is written to a temporary file next to it and
renamed only when every row has converted, so a failed job leaves no half file behind (and an
existing file untouched). Bad data (also ``inf`` and ``nan``) stops the job with a
``DataError`` naming the file, the line (CSV, 1-based, header and comments counted) or row
(``.npy``, 0-based index) and the column.

CSV input is read by :mod:`posekit.cli.csv_read` (comma separated, an optional header naming the
columns, also commented as ``np.savetxt`` writes it; ``#`` comments and blank lines skipped).
Numbers are written in the shortest form that reads back to the same float64.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np

from posekit.cli.csv_read import RowBlock as _Block
from posekit.cli.csv_read import csv_blocks, fmt_names, open_text, stdin_text
from posekit.cli.errors import DataError, Kernel, UsageError
from posekit.cli.writers import CsvWriter, NpyWriter, output_file
from posekit.cli.zarr_files import ZarrWriter, check_not_inside, is_zarr, zarr_output, zarr_rows
from posekit.errors import InputError

__all__ = ["CHUNK_ROWS", "DataError", "UsageError", "convert"]

CHUNK_ROWS = 65_536


def _kind(path: str | Path | None, role: str) -> str:
    if path is None or str(path) == "-":
        return "csv"
    suffix = Path(path).suffix.lower()
    if suffix in (".csv", ".txt"):
        return "csv"
    if suffix == ".npy":
        return "npy"
    if is_zarr(path):
        return "zarr"
    got = f"got {suffix!r}" if suffix else "got a name without a suffix"
    raise UsageError(
        f"{role} file {str(path)!r}: expected .csv or .txt (comma-separated text) or .npy; "
        f"{got} (or a Zarr store, named .zarr)"
    )


def check_output_is_not_the_input(source: str | Path, dest: str | Path | None) -> None:
    """UsageError where ``dest`` names the ``source`` file (or store): the output would
    replace the input (the ``gnss`` command's rule for its files)."""
    if dest is None or "-" in (str(source), str(dest)):
        return
    src, out = Path(source), Path(dest)
    same = src.resolve() == out.resolve()
    if not same and src.exists() and out.exists():
        same = os.path.samefile(src, out)  # a hard link, or another name of the same file
    if same:
        raise UsageError(f"--output {dest} is the input file; it would be replaced")


def _array_blocks(
    array: Any, k: int, chunk_rows: int, advance: Callable[[int], Any], src: str
) -> Iterator[_Block]:
    """Blocks of at most ``chunk_rows`` rows of an (n, k) numeric array (a memory-mapped .npy
    file, a Zarr array); a failing read names the input (not the output being written).
    Blocks are C-ordered float64 whatever the file's layout: a Fortran-ordered .npy
    (``np.save(f, a.T)``) handed its layout on, and the compiled FK compiled a kernel for it
    on the first such file (~50 s, then cached), as CSV blocks never did."""
    for start in range(0, array.shape[0], chunk_rows):
        try:
            data = np.array(array[start : start + chunk_rows], dtype=np.float64, order="C")
        except OSError as exc:
            raise DataError(f"cannot read input {src!r}: {exc.strerror or exc}") from exc
        advance(len(data))

        def where(i: int, start: int = start) -> str:
            return f"row {start + i}"

        yield _Block(data, where, tuple(range(1, k + 1)))


def npy_rows(path: Path, names: Sequence[str]) -> np.ndarray:
    """The (n, k) numeric array of a .npy file, memory-mapped (one row saved as (k,) is read
    as (1, k)), or a DataError saying what shape or dtype was expected and what came."""
    array = _open_npy(path)
    k = len(names)
    if array.dtype.names is not None:  # a record array (e.g. pandas' to_records)
        raise DataError(
            f"{path}: a structured array with fields {','.join(array.dtype.names)}; expected "
            f"a plain numeric array of shape (n, {k}) with columns {fmt_names(names)}"
        )
    if array.ndim == 1 and array.shape[0] == k:  # one row, as np.save(f, row) writes it
        array = array.reshape(1, k)
    if array.ndim == 1:
        raise DataError(
            f"{path}: a 1-D array is one row of {k} ({fmt_names(names)}), got shape "
            f"{array.shape}; for several rows save shape (n, {k}), e.g. a.reshape(-1, {k})"
        )
    if array.ndim != 2 or array.shape[1] != k:
        raise DataError(
            f"{path}: expected an array of shape (n, {k}) with columns {fmt_names(names)} "
            f"(or ({k},) for one row), got shape {array.shape}"
        )
    if array.dtype.kind not in "fiu":
        raise DataError(f"{path}: expected a numeric array, got dtype {array.dtype}")
    return array


# ------------------------------------------------------------------------------------- convert


def _check_finite(block: _Block, names: Sequence[str], src: str) -> None:
    """A DataError naming the first inf or NaN of ``block`` (file, line or row, column)."""
    bad = ~np.isfinite(block.data)
    if bad.any():
        i, j = (int(k) for k in np.argwhere(bad)[0])
        found = repr(float(block.data[i, j]))
        if block.text is not None:  # the text as written: 1e400 overflows to inf
            written = block.text(i, j)
            overflow = written.lstrip("+-").lower() not in ("inf", "infinity", "nan")
            found = repr(written) + (" (beyond the float64 range)" if overflow else "")
        raise DataError(
            f"{src}, {block.where(i)}, column {block.fields[j]} ({names[j]}): "
            f"expected a finite number, found {found}"
        )


def _apply(kernel: Kernel, block: _Block, n_out: int, src: str) -> np.ndarray:
    """``kernel(block.data)``; a refusal (posekit.InputError) becomes a DataError naming the
    first bad row; any other error is the kernel's bug and propagates as it is."""
    try:
        out = np.asarray(kernel(block.data))
    except InputError:
        lo, hi = 0, len(block.data)  # bisect to the first row that fails on its own
        while hi - lo > 1:
            mid = (lo + hi) // 2
            try:
                kernel(block.data[lo:mid])
            except InputError:
                hi = mid
            else:
                lo = mid
        try:
            kernel(block.data[lo:hi])
        except InputError as exc:
            raise DataError(f"{src}, {block.where(lo)}", refused=exc) from exc
        raise  # fails only as a whole block: not a data error  # pragma: no cover
    if out.shape != (len(block.data), n_out) or out.dtype.kind not in "fiu":
        raise RuntimeError(
            f"kernel returned {out.dtype} of shape {out.shape} for {len(block.data)} rows, "
            f"expected real numbers of shape ({len(block.data)}, {n_out})"
        )
    return out


def _progress_bar(enabled: bool | None, total: int | None, unit: str) -> Any:
    """A tqdm bar on stderr, or None. ``enabled=None``: only when stderr is a terminal."""
    if enabled is False or (enabled is None and not sys.stderr.isatty()):
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        if enabled:
            print("posekit: no progress bar: pip install tqdm (or posekit[cli])", file=sys.stderr)
        return None
    return tqdm(total=total, unit=unit, unit_scale=True, file=sys.stderr, leave=False)


def convert(
    source: str | Path,
    dest: str | Path | None,
    kernel: Kernel,
    in_columns: Sequence[str],
    out_columns: Sequence[str],
    *,
    aliases: Sequence[Sequence[str]] = (),
    chunk_rows: int = CHUNK_ROWS,
    progress: bool | None = None,
    decimals: int | None = None,
) -> int:
    """Stream rows from ``source`` through ``kernel`` into ``dest``; the number of rows converted.

    source: a .csv file, ``"-"`` for CSV on stdin, or a .npy file of shape (n, len(in_columns)).
    in_columns: the kernel's column names (canonical: a header line names them, in any order).
    aliases: other complete sets of names a header may give those columns, in order of
    preference after ``in_columns``, e.g. ``[("qw", "qx", "qy", "qz")]`` reads the quaternion
    of ``x,y,z,qw,qx,qy,qz`` for ``("w", "x", "y", "z")``; a header holding two complete sets
    that name different columns is refused (DataError).
    dest: a .csv or .npy file (written atomically), or None / ``"-"`` for CSV on stdout.
    kernel: (n, len(in_columns)) float64 -> (n, len(out_columns)); a posekit.InputError it raises
    becomes a DataError naming the first row that fails.
    progress: a tqdm bar on stderr; None = when stderr is a terminal.
    decimals: CSV output with this many decimals (default: every digit, exact round trip);
    refused for .npy output, which holds float64.
    Raises DataError (bad data, unreadable file) or UsageError (unknown file suffix).
    """
    if chunk_rows < 1:
        raise ValueError(f"chunk_rows must be >= 1, got {chunk_rows}")
    names = list(in_columns)
    families = [tuple(names), *(tuple(f) for f in aliases)]
    if any(len(f) != len(names) for f in families):
        raise ValueError(f"every alias set needs {len(names)} names, got {list(aliases)}")
    in_kind, out_kind = _kind(source, "input"), _kind(dest, "output")
    check_output_is_not_the_input(source, dest)
    check_not_inside(source, dest)  # an output store around the input would delete it
    if decimals is not None and out_kind != "csv":
        raise UsageError("a rounded output (decimals) needs CSV; .npy and Zarr hold float64")
    src = "<stdin>" if str(source) == "-" else str(source)
    with contextlib.ExitStack() as stack:
        blocks = _input_blocks(stack, source, in_kind, families, chunk_rows, progress)
        writer = _writer(stack, dest, out_kind, out_columns, chunk_rows, decimals)
        count = 0
        for block in blocks:
            _check_finite(block, names, src)
            writer.write(_apply(kernel, block, len(out_columns), src))
            count += len(block.data)
        writer.close()
    return count


def _writer(
    stack: contextlib.ExitStack,
    dest: str | Path | None,
    kind: str,
    out_columns: Sequence[str],
    chunk_rows: int,
    decimals: int | None,
) -> CsvWriter | NpyWriter | ZarrWriter:
    """The writer of ``dest`` (its temporary file or store renamed into place by ``stack``)."""
    if kind == "zarr":
        _, array = stack.enter_context(
            zarr_output(Path(str(dest)), 0, len(out_columns), chunk_rows, out_columns)
        )
        return ZarrWriter(array)
    if dest is None or str(dest) == "-":
        out: IO[Any] = sys.stdout
    else:
        out = stack.enter_context(output_file(Path(dest), binary=kind == "npy"))
    return NpyWriter(out, out_columns) if kind == "npy" else CsvWriter(out, out_columns, decimals)


def _input_blocks(
    stack: contextlib.ExitStack,
    source: str | Path,
    kind: str,
    families: Sequence[Sequence[str]],
    chunk_rows: int,
    progress: bool | None,
) -> Iterator[_Block]:
    """The blocks of ``source`` (a .npy or CSV file, or ``-``), its file and progress bar
    closed by ``stack``."""
    src = "<stdin>" if str(source) == "-" else str(source)
    if kind in ("npy", "zarr"):
        if kind == "npy":
            array = npy_rows(Path(source), families[0])
        else:  # a store that names its columns is read by name, as a CSV header
            array = zarr_rows(Path(source), families[0], families[1:])
        bar = _progress_bar(progress, array.shape[0], "row")
        blocks = _array_blocks(array, len(families[0]), chunk_rows, _advance(bar), src)
    else:
        if str(source) == "-":
            stream: IO[str] = stdin_text()
            size = None
        else:
            try:  # closed by the caller's stack
                stream = stack.enter_context(open_text(source))
            except OSError as exc:
                raise DataError(f"cannot read input file {src!r}: {exc.strerror}") from exc
            size = os.fstat(stream.fileno()).st_size
        bar = _progress_bar(progress, size, "B")
        blocks = csv_blocks(stream, src, families, chunk_rows, _advance(bar))
    if bar is not None:
        stack.callback(bar.close)
    return blocks


def _open_npy(path: Path) -> np.ndarray:
    """The array of a .npy file, memory-mapped, or a DataError saying why not."""
    try:
        array = np.load(path, mmap_mode="r", allow_pickle=False)
    except FileNotFoundError as exc:
        raise DataError(f"cannot read input file {str(path)!r}: {exc.strerror}") from exc
    except (ValueError, OSError, EOFError) as exc:
        if "Python objects" in str(exc):  # an object array, which cannot be memory-mapped
            raise DataError(
                f"{path}: an array of Python objects (pickled), which posekit does not load; "
                "expected a numeric array of shape (n, k)"
            ) from exc
        # numpy's advice (allow_pickle=) is for Python callers
        why = "no .npy header" if "allow_pickle" in str(exc) else str(exc)
        raise DataError(f"{path}: not a readable .npy file ({why})") from exc
    if not isinstance(array, np.ndarray):  # an .npz archive under a .npy name
        raise DataError(f"{path}: not a .npy file (a {type(array).__name__})")
    return array


def _advance(bar: Any) -> Callable[[int], Any]:
    return bar.update if bar is not None else _ignore


def _ignore(_: int) -> None:
    return None
