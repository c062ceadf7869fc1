"""Rows and their refusals: the task every block runs (:func:`run_block`), which turns a
refusal into a :class:`RowError` naming the row of the whole array (found by bisection, the
kernels being elementwise), and the check of a caller's row shape (:func:`rows_of`).
Public through :mod:`posekit.dask`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from posekit.dask._heap import heap_kept
from posekit.errors import InputError

__all__ = ["RowError", "rows_of", "run_block"]


class RowError(InputError):
    """posekit refused row ``row`` (0-based, of the whole leading axis) of a partitioned job.

    ``cause`` is the library's refusal of that row alone (its own type and fields, e.g. a
    :class:`~posekit.errors.NotARotationError`); the message is ``"row N: " + str(cause)``.
    """

    def __init__(self, row: int, cause: BaseException) -> None:
        self.row, self.cause = int(row), cause
        super().__init__(f"row {self.row}: {cause}")

    def __reduce__(self) -> tuple[type, tuple[int, BaseException]]:
        return type(self), (self.row, self.cause)


RowError.__module__ = "posekit.dask"  # its public home: tracebacks and pickles name it there


def _first_bad_row(func: Callable[..., Any], blocks: Sequence[np.ndarray], kw: dict) -> int:
    """The first row of ``blocks`` that ``func`` refuses on its own, by bisection (the
    refusal of a block is that of one of its rows: the kernels are elementwise)."""
    lo, hi = 0, len(blocks[0])
    while hi - lo > 1:
        mid = (lo + hi) // 2
        try:
            func(*(b[lo:mid] for b in blocks), **kw)
        except InputError:
            hi = mid
        else:
            lo = mid
    return lo


def _refuses_no_rows(func: Callable[..., Any], blocks: Sequence[np.ndarray], kw: dict) -> bool:
    """Whether ``func`` refuses even the empty block: then no row is to blame."""
    try:
        func(*(b[:0] for b in blocks), **kw)
    except InputError:
        return True
    except Exception:  # an empty block the function cannot take: leave the blame to a row
        return False
    return False


def run_block(func: Callable[..., Any], start: int, kw: dict, *blocks: np.ndarray) -> Any:
    """``func(*blocks, **kw)`` for the block starting at global row ``start``; a refusal
    becomes a :class:`RowError` naming the global row (the task every block runs)."""
    try:
        with heap_kept():
            return func(*blocks, **kw)
    except RowError:
        raise
    except InputError as exc:
        if _refuses_no_rows(func, blocks, kw):
            raise  # the call itself is refused (a constant, a sequence), not one of its rows
        lo = _first_bad_row(func, blocks, kw)
        for one in ([b[lo] for b in blocks], [b[lo : lo + 1] for b in blocks]):
            try:  # the refusal of that row alone, batch shape () first (no batch index)
                func(*one, **kw)
            except InputError as single:
                raise RowError(start + lo, single) from None
        if hasattr(exc, "add_note"):  # no row alone is refused: the block's, not a row's
            rows = f"{start} to {start + len(blocks[0]) - 1}"
            exc.add_note(f"posekit.dask: the block of rows {rows} (no row of it alone)")
        raise


def rows_of(x: Any, trailing: tuple[int, ...], what: str) -> Any:
    """``x`` unchanged when its shape is ``(n, ..., *trailing)``; else an InputError naming the
    caller's shape (a block's refusal would name the shape of one row or of a sample block)."""
    k = len(trailing)
    want = ", ".join(["n", "...", *(str(d) for d in trailing)])
    try:
        shape = tuple(x.shape) if hasattr(x, "shape") else np.shape(x)
    except ValueError as exc:  # a ragged list: numpy's words, with what was expected
        raise InputError(f"expected {what} as an array of shape ({want}): {exc}") from None
    if len(shape) < k + 1 or tuple(shape[len(shape) - k :]) != trailing:
        raise InputError(f"expected {what} of shape ({want}), got {shape}")
    return x
