"""numba's disk cache, aware of the formula files: a compiled loop's cache entry is stamped
with its own source file and with the formula files (``ops/_scalar*.py``) it inlines, so editing
a formula recompiles (numba alone checks only the file of the decorated function)."""

from __future__ import annotations

import os
from typing import Any

__all__ = ["formula_aware_cache"]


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
