"""Zarr stores for the batch command line (in process and ``--dask``): an ``(n, k)`` numeric
array read in row blocks, and an output store that appears whole or not at all.

A Zarr store is a folder. The output is written into a temporary sibling folder
(``.NAME.XXXX.part``) and renamed onto the destination only when every row has converted; an
existing store is swapped out in one ``renameat2(RENAME_EXCHANGE)`` where Linux has it (else two
renames), then removed. A failed job leaves no partial output and an existing store untouched. A
folder that is not a Zarr store is never replaced. Output chunks are ``chunk_rows`` rows by all
columns (one block of the job each, so ``--dask`` tasks write whole chunks of their own and
``da.from_zarr`` partitions the result as the job did). Format: Zarr v3, zarr's default codecs
(zarr-python >= 3; https://zarr-specs.readthedocs.io).
"""

from __future__ import annotations

import contextlib
import importlib
import os
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from posekit._files import remove_path, swap_folder_in
from posekit.cli.errors import DataError, UsageError

__all__ = ["ZarrWriter", "check_not_inside", "is_zarr", "zarr_output", "zarr_rows"]

_META = ("zarr.json", ".zarray", ".zgroup")  # v3, v2 array, v2 group
#: every chunk written, also one equal to the fill value (else -0.0 would read back as 0.0)
_CONFIG = {"write_empty_chunks": True}


def _zarr() -> Any:
    """The ``zarr`` package (typed Any), or a UsageError saying how to get it."""
    try:
        return importlib.import_module("zarr")
    except ImportError as exc:
        raise UsageError(
            "Zarr files need the zarr package: pip install 'posekit[dask]' (or pip install zarr)"
        ) from exc


def is_zarr(path: str | Path) -> bool:
    """Whether ``path`` names a Zarr store: a ``.zarr`` suffix, or a folder holding Zarr
    metadata (an array inside a store, ``survey.zarr/points``)."""
    p = Path(path)
    return p.suffix.lower() == ".zarr" or (p.is_dir() and _is_store(p))


def _is_store(p: Path) -> bool:
    return any((p / m).is_file() for m in _META)


def zarr_rows(path: Path, names: Sequence[str], aliases: Sequence[Sequence[str]] = ()) -> Any:
    """The ``(n, k)`` numeric array of a Zarr store (read lazily; one row stored as ``(k,)`` is
    read as ``(1, k)``), or a DataError saying what was expected and what came.

    A 2-D array whose attribute ``columns`` names its columns (posekit writes it) is read by
    name, as a CSV header: ``names``, else the first complete set of ``aliases``, in any order
    (extra columns left out); a store whose names lack them is refused (a ``.npy`` file, which
    has no names, is read by position)."""
    if not path.is_dir():
        why = "not a folder" if path.exists() else "no such store"
        raise DataError(f"cannot read input Zarr store {str(path)!r}: {why}")
    if not _is_store(path):
        raise DataError(f"{path}: not a Zarr store (no zarr.json or .zarray in the folder)")
    zarr = _zarr()
    try:
        node = zarr.open(store=str(path), mode="r")
    except Exception as exc:  # zarr's errors for a damaged store have no common base
        raise DataError(f"{path}: not a readable Zarr store ({exc})") from exc
    if not hasattr(node, "shape"):  # a group
        inside = sorted(str(name) for name in node.array_keys())
        hint = f"; it holds the arrays {', '.join(inside)}" if inside else " with no arrays"
        raise DataError(
            f"{path}: a Zarr group, expected an array: give the array's path ({path}/NAME){hint}"
        )
    k = len(names)
    shape, dtype = tuple(node.shape), np.dtype(node.dtype)
    if shape == (k,):
        return _OneRow(node)
    columns = _named_columns(node)
    if len(shape) == 2 and columns is not None and len(columns) == shape[1]:
        if dtype.kind not in "fiu":
            raise DataError(f"{path}: expected a numeric Zarr array, got dtype {dtype}")
        use = _pick(columns, [tuple(names), *(tuple(a) for a in aliases)], path)
        _check_complete(node, path)
        return node if use == tuple(range(shape[1])) else _Picked(node, use)
    if len(shape) != 2 or shape[1] != k:
        raise DataError(
            f"{path}: expected a Zarr array of shape (n, {k}) with columns {','.join(names)} "
            f"(or ({k},) for one row), got shape {shape}"
        )
    if dtype.kind not in "fiu":
        raise DataError(f"{path}: expected a numeric Zarr array, got dtype {dtype}")
    return node


def _named_columns(node: Any) -> list[str] | None:
    """The store's ``columns`` attribute (a list of names), or None."""
    columns = getattr(node, "attrs", {}).get("columns")
    if isinstance(columns, list) and all(isinstance(c, str) for c in columns):
        return columns
    return None


def _check_complete(node: Any, path: Path) -> None:
    """A DataError where a store posekit wrote (it names its columns and writes every chunk)
    lacks chunks: Zarr reads a missing chunk as the fill value, so a partial copy would give
    rows of zeros, silently."""
    missing = int(node.nchunks) - int(node.nchunks_initialized)
    if missing > 0:
        raise DataError(
            f"{path}: {missing} of {node.nchunks} chunks are missing (a partial copy?); Zarr "
            "would read their rows as the fill value"
        )


def _pick(columns: list[str], families: Sequence[tuple[str, ...]], path: Path) -> tuple[int, ...]:
    """The column index of each name of the first set of ``families`` the store names."""
    for names in families:
        if all(columns.count(n) == 1 for n in names):
            return tuple(columns.index(n) for n in names)
    raise DataError(
        f"{path}: its columns (attribute 'columns') are {','.join(columns)}; expected "
        f"{','.join(families[0])} (in any order)"
    )


class _Picked:
    """The columns ``use`` of a 2-D Zarr array, in that order, read as ``(n, len(use))``."""

    def __init__(self, node: Any, use: tuple[int, ...]) -> None:
        self._node, self._use = node, list(use)
        self.shape = (int(node.shape[0]), len(use))

    def __getitem__(self, rows: slice) -> np.ndarray:
        return np.asarray(self._node[rows])[:, self._use]


class _OneRow:
    """A ``(k,)`` Zarr array read as ``(1, k)``."""

    def __init__(self, node: Any) -> None:
        self._node = node
        self.shape = (1, int(node.shape[0]))

    def __getitem__(self, rows: slice) -> np.ndarray:
        return np.asarray(self._node[:]).reshape(self.shape)[rows]


def create(path: Path, rows: int, cols: int, chunk_rows: int, columns: Sequence[str] = ()) -> Any:
    """A new float64 Zarr array ``(rows, cols)`` at ``path`` in chunks of ``chunk_rows`` rows;
    ``columns`` (its column names) stored as its attribute ``columns``, which the batch
    commands read it back by (:func:`zarr_rows`)."""
    attributes = {"columns": list(columns)} if columns else None
    return _zarr().create_array(
        store=str(path), shape=(rows, cols), chunks=(max(1, chunk_rows), cols), dtype="<f8",
        fill_value=0.0, zarr_format=3, config=_CONFIG, attributes=attributes,
    )  # fmt: skip


def open_for_writing(path: str) -> Any:
    """The Zarr array at ``path``, open to write rows into (a ``--dask`` task's part)."""
    return _zarr().open_array(store=path, mode="r+", config=_CONFIG)


class ZarrWriter:
    """Rows appended block by block to a Zarr array (the in-process job: the number of rows of
    a CSV input is known only at its end)."""

    def __init__(self, array: Any) -> None:
        self._array = array
        self._rows = 0

    def write(self, block: np.ndarray) -> None:
        n = len(block)
        if n:
            self._array.resize((self._rows + n, self._array.shape[1]))
            self._array[self._rows : self._rows + n] = np.ascontiguousarray(block, "<f8")
            self._rows += n

    def close(self) -> None:
        return None


@contextlib.contextmanager
def zarr_output(
    dest: Path, rows: int, cols: int, chunk_rows: int, columns: Sequence[str] = ()
) -> Iterator[tuple[Path, Any]]:
    """A temporary Zarr array ``(rows, cols)`` beside ``dest`` and its path; swapped onto
    ``dest`` when the block succeeds (synced to disk first), removed when it fails."""
    _zarr()  # refuse before anything is made
    name = str(dest)
    if dest.is_symlink():  # replace the store it points to, not the link
        dest = Path(os.path.realpath(dest))
    if not dest.parent.is_dir():
        raise DataError(f"output store {name!r}: the folder {str(dest.parent)!r} does not exist")
    if dest.is_dir() and not _is_store(dest):
        raise DataError(
            f"output store {name!r} is a folder that is not a Zarr store; posekit replaces "
            "only a Zarr store: remove it or choose another name"
        )
    try:
        tmp = Path(tempfile.mkdtemp(dir=dest.parent, prefix=f".{dest.name}.", suffix=".part"))
    except OSError as exc:
        raise DataError(f"cannot write output store {name!r}: {exc.strerror}") from exc
    try:
        os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes 0700
        array = create(tmp, rows, cols, chunk_rows, columns)
        yield tmp, array
        _sync_tree(tmp)
        swap_folder_in(tmp, dest)
    except OSError as exc:
        raise DataError(f"cannot write output store {name!r}: {exc.strerror or exc}") from exc
    finally:
        remove_path(tmp)  # gone once renamed into place


def check_not_inside(source: str | Path, dest: str | Path | None) -> None:
    """UsageError where the output ``dest`` is a folder holding the input ``source`` (a store
    around the input array, ``--input survey.zarr/points --output survey.zarr``): swapping the
    output into place would delete the input and every other array of that store."""
    if dest is None or "-" in (str(source), str(dest)):
        return
    src, out = Path(os.path.realpath(source)), Path(os.path.realpath(dest))
    if src != out and out in src.parents:
        raise UsageError(
            f"--output {dest} holds the input {source}; replacing it would delete the input "
            "(and the rest of that store): choose another output"
        )


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _sync_tree(root: Path) -> None:
    """fsync every file and folder under ``root`` (as the .npy output is synced)."""
    for folder, _, files in os.walk(root):
        for f in files:
            fd = os.open(os.path.join(folder, f), os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        _sync_dir(Path(folder))


def _sync_dir(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
