"""Partitioning by rows: :func:`map` cuts the inputs into row blocks and builds one lazy task
per block (:func:`~posekit.dask._refusals.run_block`) in one ``blockwise`` layer, its outputs'
shapes and dtypes taken from a call on an empty block (else on the first row). Public through :mod:`posekit.dask`.
"""

from __future__ import annotations

import functools
import importlib
import uuid
import warnings
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from posekit.dask._refusals import run_block
from posekit.dask._results import Path, all_arrays, flatten, pick
from posekit.errors import InputError

__all__ = ["DEFAULT_CHUNK_ROWS", "import_dask", "known_rows", "map"]

#: rows per block when a numpy array is handed in (dask arrays keep their own chunks)
DEFAULT_CHUNK_ROWS = 1 << 20


def import_dask() -> Any:
    """``dask.array`` (typed Any: dask's own annotations are partial)."""
    try:
        da: Any = importlib.import_module("dask.array")
    except ImportError as exc:  # pragma: no cover - the test environment has dask
        raise ImportError(
            "posekit.dask needs dask: pip install 'posekit[dask]' (or 'dask[array,distributed]')"
        ) from exc
    return da


def known_rows(a: Any) -> int:
    """The number of rows of ``a`` (axis 0), or an InputError where dask does not know it."""
    if not np.isfinite(a.shape[0]):
        raise InputError(
            "expected arrays with a known number of rows, got a dask array of unknown number "
            "of rows (e.g. after boolean indexing): call its .compute_chunk_sizes() first"
        )
    return int(a.shape[0])


def _leading(arrays: Sequence[Any], chunk_rows: int | None) -> tuple[int, tuple[int, ...]]:
    """The common leading length and its row chunks (the first dask array's, else uniform)."""
    for a in arrays:
        known_rows(a)
    n = {int(a.shape[0]) for a in arrays}
    if len(n) != 1:
        shapes = ", ".join(str(tuple(a.shape)) for a in arrays)
        raise InputError(f"expected arrays with the same number of rows (axis 0), got {shapes}")
    rows = n.pop()
    if chunk_rows is None:
        first = next((a for a in arrays if hasattr(a, "chunks")), None)
        if first is not None:
            return rows, tuple(first.chunks[0])
        chunk_rows = DEFAULT_CHUNK_ROWS
    if isinstance(chunk_rows, bool) or not isinstance(chunk_rows, int | np.integer):
        raise InputError(f"expected chunk_rows as an integer >= 1, got {chunk_rows!r}")
    chunk_rows = int(chunk_rows)
    if chunk_rows < 1:
        raise InputError(f"expected chunk_rows as an integer >= 1, got {chunk_rows}")
    full, rest = divmod(rows, chunk_rows)
    return rows, (chunk_rows,) * full + ((rest,) if rest or not rows else ())


def _as_partitioned(da: Any, arrays: Sequence[Any], chunks: tuple[int, ...]) -> list[Any]:
    """Every input as a dask array with row chunks ``chunks`` and whole trailing axes."""
    out = []
    for a in arrays:
        if not hasattr(a, "dask"):
            a = da.from_array(a, chunks=(chunks, *a.shape[1:]))
        out.append(a.rechunk((chunks, *(-1,) * (a.ndim - 1))))
    return out


def map(
    func: Callable[..., Any], *arrays: Any, chunk_rows: int | None = None, **kwargs: Any
) -> Any:
    """Apply ``func`` block by block along the leading axis of ``arrays``; lazy dask arrays.

    Parameters
    ----------
    func : callable
        Any posekit array function (or a function of them) that is elementwise along the
        leading axis: ``func(*blocks, **kwargs)`` with blocks ``(m, ...)`` returns an array
        ``(m, ...)``, or a tuple or dict of such arrays.
    *arrays : dask or numpy arrays, shape (n, ...)
        The same ``n`` rows each; they are rechunked to the first dask array's row chunks
        (numpy arrays: ``chunk_rows``), trailing axes whole.
    chunk_rows : int, optional
        Rows per block instead (bounds the memory of one task).
    **kwargs
        Passed to every call of ``func`` (constants: an origin, a robot, ``degrees=True``).

    Returns
    -------
    dask array (n, ...), or a tuple / dict of them, mirroring ``func``'s result; shape and dtype
    from ``func`` on an empty block (nothing of the inputs' graph runs until you compute;
    where ``func`` cannot take an empty block, on the first row: one block of the inputs'
    graph runs now). Text outputs (``reason`` of an IK result) come as ``object`` arrays of
    str, since their width may differ from block to block.

    Raises
    ------
    InputError
        Inputs of different lengths or without a leading axis, a ``func`` that is not elementwise,
        a bad ``chunk_rows``; a refusal of the call itself (``func`` refuses even an empty
        block: a bad constant such as an origin or an Euler sequence), raised as it came.
        When computed: a block whose outputs do not have its rows, or the shape and dtype
        that the lazy result declares.
    RowError
        When computed: posekit refused that row of the whole array.
    """
    da = import_dask()
    if not arrays:
        raise InputError("expected at least one array to partition by rows, got none")
    try:
        inputs = [a if hasattr(a, "dask") else np.asarray(a) for a in arrays]
    except ValueError as exc:  # a ragged list
        raise InputError(f"expected arrays of rows (n, ...): {exc}") from None
    for i, a in enumerate(inputs):
        if a.ndim < 1:
            raise InputError(
                f"expected array {i} with a leading (row) axis, got shape {a.shape}; "
                "pass constants as keyword arguments"
            )
    n, chunks = _leading(inputs, chunk_rows)
    parts = _as_partitioned(da, inputs, chunks)
    sampled, sample = _sample(func, kwargs, parts)
    where, leaves, rebuild = flatten(sample)
    for path, leaf in zip(where, leaves, strict=True):
        if leaf.ndim < 1 or leaf.shape[0] != sampled:
            name = f" {'.'.join(str(step) for _, step in path)!r}" if path else ""
            raise InputError(
                f"expected func to keep the leading axis (one row in, one row out), got an "
                f"output{name} of shape {leaf.shape} for {sampled} input rows of shapes "
                f"{[tuple(p.shape[1:]) for p in parts]}"
            )
    if n == 0:
        empty = [_leaf(leaf, (), leaf.dtype.kind in "USO") for leaf in leaves]
        return rebuild([da.from_array(leaf, chunks=-1) for leaf in empty])
    return rebuild(_blocks(da, func, kwargs, parts, chunks, leaves, where))


def _sample(func: Callable[..., Any], kw: dict, parts: Sequence[Any]) -> tuple[int, Any]:
    """The number of rows sampled and ``func`` of them: an empty block (nothing computes, as
    dask's own meta), else, where ``func`` fails on it otherwise than refusing the call (an
    InputError: a bad constant, raised as it came), gives other than ndarrays or an answer
    that says nothing of the shape (:func:`_row_built`), the first row (one block computes)."""
    empty = [np.empty((0, *p.shape[1:]), dtype=p.dtype) for p in parts]
    try:
        with warnings.catch_warnings():  # a warning of no rows (a mean of none): take one row
            warnings.simplefilter("error")
            result = run_block(func, 0, kw, *empty)
        if all_arrays(result) and not _row_built(result):  # a list, an SO3 of no rows: an
            return 0, result  # empty float64 array, not meta
    except InputError:
        raise
    except Exception:  # a function that cannot take no rows: take one
        pass
    dask: Any = importlib.import_module("dask")
    first = list(dask.compute(*(p[:1] for p in parts)))
    return len(first[0]), run_block(func, 0, kw, *first)


def _row_built(result: Any) -> bool:
    """Whether ``func``'s answer to no rows says nothing of its shape: one float64 array of
    shape (0,), what ``np.array([f(row) for row in block])`` gives for any row shape (the first
    row tells; a function of one number a row costs that one block too)."""
    return isinstance(result, np.ndarray) and result.shape == (0,) and result.dtype == np.float64


def _blocks(
    da: Any,
    func: Callable[..., Any],
    kw: dict,
    parts: Sequence[Any],
    chunks: tuple[int, ...],
    leaves: Sequence[np.ndarray],
    where: Sequence[Path],
) -> list[Any]:
    """One task per row block (one ``blockwise`` layer, whatever the number of blocks), and
    per output one layer taking its part of each block's result (fused into the task where it
    is the only output). A graph of a constant number of layers: a layer per block (as with
    ``from_delayed`` and ``concatenate``) made every compute cull each layer against all the
    keys, quadratic in the number of blocks (8,000 blocks: 21 s of overhead)."""
    name = f"{getattr(func, '__name__', 'func')}-{uuid.uuid4().hex}"  # as pure=False: unique
    starts = np.concatenate([[0], np.cumsum(chunks)[:-1]]).astype(np.int64)
    args: list[Any] = []
    for k, p in enumerate(parts):  # the row axis "i" shared, each part's trailing axes whole
        args += [p, ("i", *(f"t{k}.{m}" for m in range(1, p.ndim)))]
    args += [da.from_array(starts, chunks=1), ("i",)]  # the block's first row of the whole
    specs = [(path, leaf.shape[1:], leaf.dtype) for path, leaf in zip(where, leaves, strict=True)]
    task = functools.partial(_run_located, func, specs)
    results = da.blockwise(  # kw as blockwise's: a dask array in it is a dependency, computed once
        task, ("i",), *args, name=f"posekit-rows-{name}", dtype=object,
        meta=np.empty((0,), dtype=object), align_arrays=False, concatenate=False, kw=kw,
    )  # fmt: skip
    out = []
    for j, (path, leaf) in enumerate(zip(where, leaves, strict=True)):
        text = leaf.dtype.kind in "USO"  # its width varies by block, one row cannot tell it
        dtype = np.dtype(object) if text else leaf.dtype
        trailing = {f"o.{m}": int(d) for m, d in enumerate(leaf.shape[1:], start=1)}
        piece = functools.partial(_leaf, path=path, text=text)
        meta = np.empty((0,) * leaf.ndim, dtype=dtype)
        index = ("i", *trailing)
        kw_out = {"new_axes": trailing, "dtype": dtype, "meta": meta, "name": f"out{j}-{name}"}
        out.append(da.blockwise(piece, index, results, ("i",), **kw_out))
    return out


def _run_located(
    func: Callable[..., Any],
    specs: Sequence[tuple[Path, tuple[int, ...], np.dtype]],
    *args: Any,
    kw: dict,
) -> Any:
    """The block task: ``run_block`` of the parts' blocks (each part's one block of whole
    trailing axes comes in lists, one level per trailing axis) at the block's start row;
    an InputError where an output has not the block's rows or the declared shape and dtype
    (dask would hand the caller an array of another length than the lazy one said)."""
    *blocks, start = args
    for k, b in enumerate(blocks):
        while isinstance(b, list):
            b = b[0]
        blocks[k] = b
    first, rows = int(start[0]), len(blocks[0])
    try:
        result = run_block(func, first, kw, *blocks)
    except InputError:
        raise  # a RowError names its row; a refusal of the call itself is no block's
    except Exception as exc:  # numpy's, the function's own: say which rows met it
        if hasattr(exc, "add_note"):  # Python >= 3.11
            exc.add_note(f"posekit.dask: in the block of rows {first} to {first + rows - 1}")
        raise
    for path, trailing, dtype in specs:
        try:
            leaf = pick(result, path)
        except (KeyError, IndexError, AttributeError, TypeError):
            name = ".".join(str(step) for _, step in path)
            raise InputError(
                f"expected func to return the outputs it gave before: rows {first} to "
                f"{first + rows - 1} gave no output {name!r}"
            ) from None
        if leaf.shape != (rows, *trailing) or not _same_kind(leaf, dtype):
            raise InputError(
                f"expected func to keep the leading axis (one row in, one row out) and the "
                f"output of shape (n{''.join(f', {d}' for d in trailing)}) {dtype} it gave before: "
                f"rows {first} to {first + rows - 1} gave {leaf.shape} {leaf.dtype} (shape "
                f"and dtype come from func on no rows: one that builds its output row by row "
                f"must return the right empty array for them)"
            )
    return result


def _same_kind(leaf: np.ndarray, dtype: np.dtype) -> bool:
    """Whether a block's output has the declared dtype (text of any width as text)."""
    return leaf.dtype == dtype or (leaf.dtype.kind in "USO" and dtype.kind in "USO")


def _leaf(result: Any, path: Path, text: bool) -> np.ndarray:
    """The output at ``path`` of a block task's result (text as ``object`` arrays)."""
    a = pick(result, path)
    return a.astype(object) if text else a
