"""numba's disk cache, aware of the formula files and never fatal.

* :func:`formula_aware_cache`: a compiled loop's cache entry is stamped with its own source
  file and with the formula files (``ops/_scalar*.py``) it inlines, so editing a formula
  recompiles (numba alone checks only the file of the decorated function).
* :func:`cached_jit`: ``numba.njit(cache=True, ...)`` whose cache treats an entry it cannot
  read (a truncated or corrupt ``.nbi`` index or ``.nbc`` data file: a full disk, a killed
  copy, a power cut after a rename) as a miss, compiles and rewrites it, and turns a failed
  write (no space left, permissions) into one ``RuntimeWarning`` instead of an exception. numba
  itself lets ``pickle``'s ``UnpicklingError``/``EOFError`` and the ``OSError`` of a write
  escape from the first call of a kernel, so one bad file crashed every batch call of that
  kind until someone deleted ``__pycache__``.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable
from typing import Any

__all__ = ["cached_jit", "formula_aware_cache"]


def formula_aware_cache(module_file: str, *formulas_files: str) -> None:
    """numba's disk cache checks only the file of the compiled function; the loops of
    ``module_file`` also compile the formulas of ``formulas_files`` (``ops/_scalar*.py``), so
    their cache stamp includes those files' mtimes and sizes too."""
    try:
        from numba.core import caching
    except ImportError:  # pragma: no cover - numba internals moved: plain caching
        return
    mixin = getattr(caching, "_SourceFileBackedLocatorMixin", None)
    classes = getattr(getattr(caching, "CacheImpl", None), "_locator_classes", None)
    if mixin is None or not isinstance(classes, list):  # pragma: no cover
        return
    here = os.path.abspath(module_file)
    formulas = [os.path.abspath(f) for f in formulas_files]

    def stamped(base: type) -> type:
        class Locator(base):  # type: ignore[misc]
            @classmethod
            def from_function(cls, py_func: Any, py_file: str) -> Any:
                if os.path.abspath(py_file) != here:
                    return None  # every other numba function: the next locators
                return super().from_function(py_func, py_file)

            def get_source_stamp(self) -> Any:
                extra = tuple((os.stat(f).st_mtime, os.stat(f).st_size) for f in formulas)
                return (super().get_source_stamp(), extra)

        return Locator

    ours = [stamped(c) for c in classes if isinstance(c, type) and issubclass(c, mixin)]
    classes[:0] = ours


def cached_jit(**options: Any) -> Callable[[Callable[..., Any]], Any]:
    """The decorator ``numba.njit(cache=True, **options)`` with the disk cache of each
    function it makes guarded (:func:`guard_cache`)."""
    import numba

    njit = numba.njit(cache=True, **options)

    def decorate(fn: Callable[..., Any]) -> Any:
        return guard_cache(njit(fn))

    return decorate


#: Set once a cache write failed in this process (the warning is given once).
_WARNED: dict[str, bool] = {"write": False}
#: numba's cache class -> its guarded subclass (made once per class).
_GUARDED: dict[type, type] = {}


def guard_cache(dispatcher: Any) -> Any:
    """``dispatcher`` (a numba function with ``cache=True``) with a cache that reads a bad entry
    as a miss and warns once where it cannot write; unchanged where numba's internals moved."""
    cache = getattr(dispatcher, "_cache", None)
    index = getattr(cache, "_cache_file", None)
    if cache is None or index is None:  # pragma: no cover - numba internals moved
        return dispatcher
    for obj, guarded in ((cache, _GuardedCache), (index, _GuardedIndex)):
        base = type(obj)
        if base not in _GUARDED:
            _GUARDED[base] = type(f"Guarded{base.__name__}", (guarded, base), {})
        obj.__class__ = _GUARDED[base]
    return dispatcher


class _GuardedCache:
    """Mixed into numba's ``FunctionCache``: loading never raises, saving warns once."""

    def load_overload(self, sig: Any, target_context: Any) -> Any:
        try:
            return super().load_overload(sig, target_context)  # type: ignore[misc]
        except Exception:  # an entry numba cannot rebuild: a miss, compiled and rewritten
            return None

    def save_overload(self, sig: Any, data: Any) -> None:
        try:
            super().save_overload(sig, data)  # type: ignore[misc]
        except Exception as exc:  # no space left, no permission: the kernel still runs
            if not _WARNED["write"]:
                _WARNED["write"] = True
                warnings.warn(
                    f"posekit[fast]: numba could not write its disk cache ({exc}); the compiled "
                    "kernels run, but a new process compiles them again. Free the disk or set "
                    "NUMBA_CACHE_DIR to a writable directory.",
                    RuntimeWarning,
                    stacklevel=2,
                )


class _GuardedIndex:
    """Mixed into numba's ``IndexDataCacheFile``: an unreadable index reads as empty (the next
    save writes a fresh one), an unreadable data file as a miss (the next save overwrites it)."""

    def _load_index(self) -> Any:
        try:
            return super()._load_index()  # type: ignore[misc]
        except Exception:  # truncated, corrupt or unreadable: as an obsolete index
            return {}

    def load(self, key: Any) -> Any:
        try:
            return super().load(key)  # type: ignore[misc]
        except Exception:  # truncated or corrupt data file: a miss
            return None
