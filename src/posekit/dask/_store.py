"""Zarr output that appears whole or not at all: :func:`to_zarr`. Public through
:mod:`posekit.dask`.

Dask's own ``result.to_zarr(path)`` creates the store first and writes each chunk as its task
ends: a job that fails in one block (a :class:`~posekit.dask.RowError`) leaves a store of the
full shape whose unwritten chunks read back as the fill value, zeros that look like data.
:func:`to_zarr` writes into a hidden sibling folder and renames it onto ``path`` only when every
block has been written.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: no lock, a late task may write its chunk
    fcntl = None  # type: ignore[assignment]

from posekit._files import remove_path, swap_folder_in
from posekit._options import flag
from posekit.dask._partition import import_dask, known_rows
from posekit.errors import InputError

__all__ = ["to_zarr"]

_META = ("zarr.json", ".zarray", ".zgroup")  # v3, v2 array, v2 group


def _arrays(result: Any) -> dict[str | None, Any]:
    """The lazy arrays of ``result`` by name in the store (None: the store is the array)."""
    if isinstance(result, dict):  # nested dicts (the DOP of a fix): nested groups
        named: dict[str | None, Any] = {}
        for k, v in result.items():
            inner = _arrays(v) if isinstance(v, dict) else {None: v}
            named.update({str(k) if i is None else f"{k}/{i}": a for i, a in inner.items()})
    elif isinstance(result, tuple | list):
        named = {str(i): v for i, v in enumerate(result)}
    else:
        named = {None: result}
    for name, a in named.items():
        if not hasattr(a, "dask") or not hasattr(a, "chunks"):
            what = "the result" if name is None else f"output {name!r}"
            raise InputError(
                f"expected a dask array, or a tuple or dict of them, got {type(a).__name__} "
                f"for {what}"
            )
        known_rows(a)  # Zarr needs every block's size
    return named


def _destination(path: Any, overwrite: bool) -> Path:
    """The local folder ``path``, refused where it cannot be replaced in one rename."""
    if isinstance(path, str) and "://" in path:
        raise InputError(
            f"expected a local folder for the Zarr store, got {path!r}: object storage has no "
            "rename, so a failed job would leave its written chunks; use dask's to_zarr there"
        )
    dest = Path(os.fspath(path))
    if not dest.parent.is_dir():
        raise InputError(f"expected an existing folder to hold {str(dest)!r}, got none there")
    if dest.exists() or dest.is_symlink():
        if not overwrite:
            raise FileExistsError(f"{str(dest)!r} exists: pass overwrite=True to replace it")
        if not dest.is_dir() or not any((dest / m).is_file() for m in _META):
            raise InputError(f"{str(dest)!r} is not a Zarr store: it is never replaced")
    return dest


def to_zarr(result: Any, path: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
    """Compute ``result`` into the Zarr store ``path``, whole or not at all.

    Parameters
    ----------
    result : dask array, or a tuple / dict of them
        A lazy result of :func:`map`, :func:`fk`, :func:`ik` or any dask array. A dict (an IK
        result) or tuple becomes a group of arrays named by its keys (``"0"``, ``"1"``, ...);
        text (``object`` arrays of str) is stored as Zarr strings. Zarr chunks are the row
        blocks (irregular blocks are first rechunked to the largest, so that no two tasks
        write one Zarr chunk), trailing axes whole.
    path : str or path-like
        A local folder (or one on a shared file system that the workers see).
    overwrite : bool
        Replace an existing Zarr store at ``path`` (a folder that is not one is never replaced).

    Returns
    -------
    Path of the store. The job runs on the active Dask scheduler into a hidden sibling
    ``.NAME.XXXXXXXX.part``, renamed onto ``path`` when every block is written; an existing
    store is swapped out and removed after. A failed job (a RowError, a lost worker) raises as
    it came and leaves ``path`` as it was; its temporary store is removed, and a block task
    that ends after that finds no store to open and writes nothing.
    """
    da = import_dask()
    dask: Any = importlib.import_module("dask")
    zarr: Any = importlib.import_module("zarr")
    named = {name: _regular(a) for name, a in _arrays(result).items()}
    dest = _destination(path, flag(overwrite, "overwrite"))
    tmp = dest.parent / f".{dest.name}.{uuid.uuid4().hex[:8]}.part"
    lock = tmp.with_name(tmp.name + ".lock")
    lock.touch(exist_ok=False)
    try:
        root = None if None in named else zarr.open_group(str(tmp), mode="w-")
        for name, a in named.items():
            kw = {"shape": a.shape, "chunks": tuple(max(c[0], 1) for c in a.chunks)}
            kw["dtype"] = str if a.dtype.kind == "O" else a.dtype  # Zarr strings, any width
            if root is None:
                zarr.create_array(str(tmp), **kw)
            else:
                *groups, leaf = str(name).split("/")
                group = root
                for part in groups:
                    group = group.require_group(part)
                group.create_array(leaf, **kw)
        targets = [_Target(str(tmp), name, str(lock)) for name in named]
        dask.compute(da.store(list(named.values()), targets, lock=False, compute=False))
        swap_folder_in(tmp, dest)
    except BaseException:
        with _locked(str(lock), fcntl_op="LOCK_EX"):  # no task is writing now
            remove_path(tmp)
        raise
    finally:
        lock.unlink(missing_ok=True)
    return dest


def _regular(a: Any) -> Any:
    """``a`` with blocks of equal rows (but the last): one Zarr chunk each, written by one task."""
    rows = a.chunks[0]
    if len(rows) > 1 and (len(set(rows[:-1])) > 1 or rows[-1] > rows[0]):
        a = a.rechunk({0: max(rows)})
    return a.rechunk({i: -1 for i in range(1, a.ndim)})


class _Target:
    """A block task's writer into array ``name`` of the temporary store ``path``. Each block
    is written under a shared lock of the job's lock file, opening the array (``r+``: it must
    exist); a failed job removes the store under the exclusive lock, then the lock file. So a
    task that ends after the failure finds no lock file or no store, and writes nothing (zarr
    would otherwise make the store's folders again for its chunk)."""

    def __init__(self, path: str, name: str | None, lock: str) -> None:
        self.path, self.name, self.lock = path, name, lock

    def __setitem__(self, region: Any, block: Any) -> None:
        zarr: Any = importlib.import_module("zarr")
        kw = {} if self.name is None else {"path": self.name}
        with _locked(self.lock, fcntl_op="LOCK_SH") as held:
            if held:
                zarr.open_array(self.path, mode="r+", **kw)[region] = block


@contextlib.contextmanager
def _locked(path: str, *, fcntl_op: str) -> Iterator[bool]:
    """Within: ``flock`` of the file ``path`` held (True), or False where it is gone (it is
    opened, never created: a late task must not make it again)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except FileNotFoundError:
        yield False
        return
    try:
        if fcntl is not None:
            fcntl.flock(fd, getattr(fcntl, fcntl_op))
        yield True
    finally:
        os.close(fd)  # closing releases the lock
