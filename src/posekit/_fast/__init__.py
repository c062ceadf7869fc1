"""Dispatch to the optional compiled batch kernels (``pip install posekit[fast]``, numba).

``kernel(name)`` returns the compiled batch kernel of that name, or None when the numpy path
must serve: numba is not installed (or cannot load), ``POSEKIT_NO_COMPILE=1`` is set in the
environment, numba's own ``NUMBA_DISABLE_JIT=1`` is, or :func:`disable` was called. Nothing
here imports numba: :mod:`posekit._fast._kernels` (which does) is imported on the first batch
call that asks, and its compiled code is cached on disk (numba ``cache=True``), so a new
process loads it instead of compiling.

The kernels compile the per-element formulas of :mod:`posekit.ops._scalar` (the single-element
path's own source) inside plain loops; single-element calls never come here.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable
from typing import Any

__all__ = ["ACTIVE", "LOAD_AT", "available", "disable", "enable", "kernel", "load"]

#: Batches of at least this many floats load the compiled module (importing numba and the
#: cached kernels costs ~1-3 s once per process, measured in docs/performance.md); once loaded,
#: the kernels serve every batch size. Smaller batches before that keep to numpy, so a short
#: script or a CLI call on a few rows never pays the load.
LOAD_AT = 2048

#: name -> compiled kernel (filled on first use); None while not loaded.
_KERNELS: dict[str, Callable[..., Any]] | None = None
#: The kernels in use now, for the hottest calls (one dict lookup, no call of :func:`kernel`):
#: all of them while they are loaded and on, none before the first load or after
#: :func:`disable`. A call that finds nothing here goes on to :func:`kernel`, which loads.
ACTIVE: dict[str, Callable[..., Any]] = {}
#: ``POSEKIT_NO_COMPILE`` unset, empty or a "no" (``0``, ``false``, ``no``, ``off``, any case)
#: leaves the compiled kernels on; any other value (``1``, ``true``, ``yes``) switches them off.
_OFF = os.environ.get("POSEKIT_NO_COMPILE", "").strip().lower() not in (
    "",
    "0",
    "false",
    "no",
    "off",
)
_STATE = {"enabled": not _OFF, "failed": False}


def kernel(name: str, size: int = LOAD_AT) -> Callable[..., Any] | None:
    """The compiled kernel ``name`` or None (numpy path); ``size``: the input's float count,
    which decides whether the compiled module is worth loading now (:data:`LOAD_AT`)."""
    if _KERNELS is not None:
        return _KERNELS.get(name) if _STATE["enabled"] else None
    if size < LOAD_AT or not _STATE["enabled"] or _STATE["failed"]:
        return None
    return load().get(name)


def load() -> dict[str, Callable[..., Any]]:
    """Import the compiled kernels now (numba's disk cache; a compile only on the first run
    after an install or a change); ``{}`` where numba is missing, or (with a warning) where
    numba finds no writable cache directory for them or cannot load at all (a broken install:
    llvmlite's shared library missing or unloadable raises ``OSError``)."""
    global _KERNELS
    if _KERNELS is not None:
        return _KERNELS
    if _STATE["failed"]:
        return {}
    try:
        from numba.core import config

        if getattr(config, "DISABLE_JIT", False):  # NUMBA_DISABLE_JIT=1: the loops would run
            _STATE["failed"] = True  # as Python (~100x numpy) and the SIMD intrinsic not at all
            return {}
        from posekit._fast import _kernels
    except ImportError:  # numba missing (or too old for this numpy): the numpy path
        _STATE["failed"] = True
        return {}
    except Exception as exc:  # a numba that is installed but cannot run here
        _STATE["failed"] = True
        warnings.warn(_broken(exc), RuntimeWarning, stacklevel=2)
        return {}
    _KERNELS = _kernels.KERNELS
    if _STATE["enabled"]:
        ACTIVE.update(_KERNELS)
    return _KERNELS


def _broken(exc: Exception) -> str:
    """The warning for a numba that failed to load: what failed and what to do."""
    what = f"the compiled kernels are off in this process ({type(exc).__name__}: {exc})"
    if isinstance(exc, RuntimeError):  # numba: "cannot cache function ...: no locator
        # available" (neither __pycache__ nor numba's user cache directory is writable)
        todo = "Set NUMBA_CACHE_DIR to a writable directory to use them."
    else:  # llvmlite's OSError "Could not find/load shared object file" (a broken install)
        todo = "Reinstall numba and llvmlite, or set POSEKIT_NO_COMPILE=1 to say no to them."
    return f"posekit[fast]: {what}; the numpy path serves every call. {todo}"


def available() -> bool:
    """True when the compiled kernels are in use (numba importable and not switched off)."""
    return _STATE["enabled"] and bool(load())


def disable() -> None:
    """Use the numpy path from now on in this process (as ``POSEKIT_NO_COMPILE=1``)."""
    _STATE["enabled"] = False
    ACTIVE.clear()


def enable() -> None:
    """Use the compiled kernels again when they are installed (undoes :func:`disable`)."""
    _STATE["enabled"] = True
    if _KERNELS is not None:
        ACTIVE.update(_KERNELS)
