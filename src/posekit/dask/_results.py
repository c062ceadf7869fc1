"""The structure of a block's result, for :func:`~posekit.dask._partition.map`: one array, a
tuple or dict of arrays, or a record (a dataclass such as ``posekit.gnss.PositionFix``, its
nested records as nested dicts). Each array of it is reached by a path of steps, the same in
every block (by key, index or field name, never by position in a listing).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from posekit._array import Batched

__all__ = ["Path", "all_arrays", "flatten", "paths", "pick", "pick_raw"]

#: the steps to an array of a result: ``(True, name)`` a field, ``(False, key)`` an item
Path = tuple[tuple[bool, Any], ...]


def paths(result: Any) -> list[Path]:
    """The path of every array of ``result`` (``[()]``: the result is one array)."""
    if isinstance(result, dict):
        return [((False, k),) for k in result]
    if isinstance(result, tuple):
        return [((False, i),) for i in range(len(result))]
    if dataclasses.is_dataclass(result) and not isinstance(result, type):
        return [((True, f.name), *p) for f in dataclasses.fields(result) for p in
                _record_paths(getattr(result, f.name))]  # fmt: skip
    return [()]


def _record_paths(value: Any) -> list[Path]:
    """Inside a record: a nested record's fields, else the value itself (one array)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return paths(value)
    return [()]


def pick(result: Any, path: Path) -> np.ndarray:
    """The array of ``result`` at ``path`` (KeyError, IndexError, AttributeError or
    TypeError where the result has none there); a posekit object (an SO3, Points, ...)
    as an object array of its single elements."""
    value = pick_raw(result, path)
    return elements(value) if isinstance(value, Batched) else np.asarray(value)


def elements(x: Any) -> np.ndarray:
    """``x``'s single elements in an object array of its batch shape: posekit objects refuse
    ``np.asarray`` (which made this array silently, from ``len`` and indexing)."""
    out = np.empty(x.shape, dtype=object)
    if x.shape == ():
        out[()] = x
        return out
    for i in np.ndindex(*x.shape):
        out[i] = x[i]
    return out


def pick_raw(result: Any, path: Path) -> Any:
    """The value of ``result`` at ``path``, as the function gave it."""
    for is_field, step in path:
        result = getattr(result, step) if is_field else result[step]
    return result


def all_arrays(result: Any) -> bool:
    """Whether every output of ``result`` is an ndarray (not a list or an object that numpy
    turns into one: of no rows, those say nothing of the shape and dtype of some)."""
    return all(isinstance(pick_raw(result, p), np.ndarray) for p in paths(result))


def flatten(result: Any) -> tuple[list[Path], list[np.ndarray], Callable[[list[Any]], Any]]:
    """The paths and arrays of ``result``, and how to put lazy arrays back in its shape: an
    array, a tuple, a dict, or for a record a dict of its fields (nested records nested)."""
    where = paths(result)
    leaves = [pick(result, p) for p in where]
    if where == [()]:
        return where, leaves, lambda xs: xs[0]
    if isinstance(result, tuple):
        return where, leaves, tuple
    return where, leaves, lambda xs: _nest(where, xs)


def _nest(where: Sequence[Path], xs: Sequence[Any]) -> dict[Any, Any]:
    out: dict[Any, Any] = {}
    for path, x in zip(where, xs, strict=True):
        node = out
        for _, step in path[:-1]:
            node = node.setdefault(step, {})
        node[path[-1][1]] = x
    return out
