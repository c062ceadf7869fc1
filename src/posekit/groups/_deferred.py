"""Large batches whose matrices are built on first use (``SO3.from_quat``, ``SO3.from_rotvec``).

Such an element is born an instance of a private subclass of its group (same name, no slots of
its own) whose ``_m`` slot holds ``(build, source)``: the kernel and the element's own copy of
its input (quaternions, rotation vectors). Its first attribute access of any kind builds the
matrices, stores them and turns the object into a plain instance of the group (``__class__``
assignment), so every later access is the group's own, at its usual speed; the group class
itself has no ``__getattr__`` hook (one would slow every attribute read of every element:
CPython then skips its fast slot lookups, +100 ns on a single ``as_matrix()`` here). Only
``as_matrix()`` before that builds a fresh array for the caller and keeps none: ``SO3
.from_quat(q).as_matrix()`` then allocates one batch of matrices, not two (the stored ones and
their copy; the two freed together pushed glibc past its trim threshold, so that every call
faulted in fresh pages: 4x the time at 10⁴ in a fresh process; docs/performance.md, session 18).
The matrices are the eager constructor's, bit for bit (the same kernel on an exact copy).

Until its first use ``type(x)`` is the subclass (``_DeferredSO3``; ``isinstance(x, SO3)`` holds, and
``x.__class__`` is already ``SO3``); the special methods Python calls past
``__getattribute__`` (``@``, ``==``, ``len``, ``repr``, ...) turn it into the group first too.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

from posekit.groups._base import MatrixGroup

__all__ = ["DEFER_AT", "deferred_class", "make", "owned"]

#: Batch elements from which ``from_quat`` / ``from_rotvec`` defer the matrices (smaller
#: batches are built at once, as before: their copy is cheap and stays on the heap).
DEFER_AT = 1024

G = TypeVar("G", bound=MatrixGroup)
Build = Callable[[np.ndarray], np.ndarray]

_get = object.__getattribute__
_set = object.__setattr__


def owned(a: np.ndarray, given: Any) -> np.ndarray:
    """``a`` (the validated input), or a C-ordered copy of it where it may share the caller's
    memory (``given`` itself, or a view): a deferred element never sees a caller's later writes."""
    return a if a is not given and a.base is None and a.flags.c_contiguous else a.copy()


def deferred_class(group: type[G], global_name: str) -> type[G]:
    """The private subclass of ``group`` whose instances :func:`make` builds, to be stored as
    ``global_name`` in ``group``'s module."""

    class Deferred(group):  # type: ignore[valid-type,misc]
        __slots__ = ()

        def __getattribute__(self, name: str) -> Any:
            if name != "as_matrix":
                _become(self, group)
            return _get(self, name)

        def as_matrix(self, *, copy: bool = True) -> np.ndarray:
            m = _get(self, "_m")
            if copy is True and type(m) is tuple:  # not built yet: fresh matrices, none kept
                build, source = m
                out: np.ndarray = build(source)
                return out
            _become(self, group)
            return group.as_matrix(self, copy=copy)

    for special in {n for klass in group.__mro__[:-1] for n, v in vars(klass).items()
                    if _is_dunder(n) and inspect.isfunction(v)} - _KEEP:  # fmt: skip
        setattr(Deferred, special, _healing(group, special))
    # an honest, importable name (the module global that holds it): pickle and cloudpickle
    # save the class by reference (named SO3, cloudpickle saved it by value, and a Dask
    # worker's copy could not become the worker's SO3: "object layout differs")
    Deferred.__name__ = Deferred.__qualname__ = global_name
    Deferred.__module__ = group.__module__
    return Deferred


#: Special methods left alone (the subclass's own, construction). Every other special method of
#: the group (Python looks those up on the type, past ``__getattribute__``: ``@``, ``==``,
#: ``len``, ``repr``, ...) is wrapped to become the group first, so ``type(self)`` inside is it.
_KEEP = {"__getattribute__", "__init_subclass__", "__new__", "__init__", "__class_getitem__"}


def _is_dunder(name: str) -> bool:
    return name.startswith("__") and name.endswith("__")


def _healing(group: type, name: str) -> Callable[..., Any]:
    def method(self: Any, *args: Any, **kwargs: Any) -> Any:
        _become(self, group)
        return getattr(group, name)(self, *args, **kwargs)

    method.__name__ = name
    return method


def make(deferred: type[G], build: Build, source: np.ndarray, frames: Any, drift: int) -> G:
    """A deferred element: ``build(source)`` its matrices, ``source`` owned by it."""
    obj = object.__new__(deferred)
    _set(obj, "_m", (build, source))
    _set(obj, "_frames", frames)
    _set(obj, "_drift", drift)
    return obj


def _become(obj: Any, group: type) -> None:
    """Build the matrices if they are not (two threads may both: the same bits; ``_m`` is set
    before the class changes), then make ``obj`` a plain ``group`` element."""
    m = _get(obj, "_m")
    if type(m) is tuple:
        build, source = m
        _set(obj, "_m", build(source))
    _set(obj, "__class__", group)
