"""Input conversion shared by every layer: one place that says what was expected."""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from typing import Any

import numpy as np

from posekit.errors import InputError
from posekit.errors import index_text as index_text  # re-exported: geodesy names indices so

__all__ = [
    "BLOCK",
    "EPS",
    "Batched",
    "as_array",
    "blocked",
    "broadcast_batch",
    "first_index",
    "floats",
    "generator",
    "index_reason",
    "index_rows",
    "real_array",
    "rounded",
    "shape_str",
]

#: Batch elements per block in :func:`blocked`: ~4k elements keep a kernel's temporaries in
#: the L2 cache; measured 3x faster than whole-array passes at N = 1e6 (benchmarks/).
BLOCK = 4096

#: Machine epsilon of float64, the unit of every tolerance in posekit.
EPS: float = float(np.finfo(np.float64).eps)


class Batched:
    """Truth value of posekit's batch objects (the groups, ``Points``, ``Vectors``, ``Twist``): a
    single element is true (Python's rule for an object: ``x or default`` keeps ``x``; it raised
    "len() of a single SE3"), a batch is true when it is not empty, as a sequence is.

    ``np.asarray`` is left as numpy makes it: an object array of the single elements (each
    keeps its labels), so poses can be stored in object arrays and tables."""

    __slots__ = ()

    @property
    def shape(self) -> tuple[int, ...]:
        raise NotImplementedError

    def __bool__(self) -> bool:
        shape = self.shape
        return not shape or shape[0] > 0


def rounded(a: np.ndarray) -> np.ndarray:
    """``a`` rounded to 6 decimals for a repr, without the ``-0.`` of rounding noise; entries
    from 2**52 on shown as they are (integers already: ``np.round`` scales by 1e6, which
    overflowed past ~1.8e302 to inf, with a RuntimeWarning)."""
    with np.errstate(over="ignore", invalid="ignore"):
        return np.where(np.abs(a) < 2.0**52, np.round(a, 6), a) + 0.0


def check_atol(atol: Any, name: str = "atol") -> float:
    """A tolerance as a float, refusing NaN, inf, negative and non-numbers (a NaN tolerance
    would silently switch every ``err > atol`` check off); ``name``: the argument's name."""
    if type(atol) is float and 0.0 <= atol < math.inf:  # the usual case, fast
        return atol
    if isinstance(atol, bool) or not isinstance(atol, int | float | np.integer | np.floating):
        raise TypeError(f"expected the tolerance {name} as a number, got {atol!r}")
    value = float(atol)
    if not 0.0 <= value < math.inf:
        raise InputError(f"expected a finite tolerance {name} >= 0, got {atol!r}")
    return value


def index_reason(exc: IndexError, axes: int, core: str) -> str:
    """Why numpy refused an index: too many indices (its message counts the ``core`` axes:
    say how many batch axes there are), or numpy's own reason (a float index, a bound)."""
    if "were indexed" in str(exc):
        return f"{axes} batch axes; the {core} not indexable"
    return str(exc)


def index_rows(a: np.ndarray, index: Any, label: str, batch: tuple[int, ...]) -> np.ndarray:
    """``a[index]`` over the batch axes of coordinates ``a (..., k)`` (the last axis kept);
    an IndexError saying ``cannot index {label} with {index!r}`` and why."""
    idx = index if isinstance(index, tuple) else (index,)
    try:
        return a[idx + (slice(None),)]
    except IndexError as exc:  # numpy counts the coordinate axis in "too many indices"
        raise IndexError(
            f"cannot index {label} with {index!r} "
            f"({index_reason(exc, len(batch), 'coordinate axis is')})"
        ) from exc


def generator(rng: Any) -> np.random.Generator:
    """``np.random.default_rng(rng)``, its refusals (a seed -1, "x", 1.5) and a bool (numpy's
    seed 1 for ``True``: a mistaken flag) as :class:`InputError` naming ``rng``."""
    try:
        if isinstance(rng, bool | np.bool_):
            raise TypeError
        return np.random.default_rng(rng)
    except (TypeError, ValueError):
        raise InputError(
            f"expected rng as None, a seed >= 0 or a numpy Generator, got {rng!r}"
        ) from None


def first_index(mask: np.ndarray) -> tuple[int, ...]:
    """The index of the first true entry of a boolean ``mask`` (for naming a refused element)."""
    return tuple(int(k) for k in np.unravel_index(int(np.argmax(mask)), mask.shape))


def shape_str(trailing: tuple[int, ...]) -> str:
    """``(3, 3)`` -> ``"(..., 3, 3)"``."""
    return "(" + ", ".join(["..."] + [str(n) for n in trailing]) + ")"


def as_array(x: Any, trailing: tuple[int, ...], name: str) -> np.ndarray:
    """Return ``x`` as a float64 array of shape ``(..., *trailing)`` or raise.

    The result may share memory with ``x``; callers never write into it.

    Raises
    ------
    TypeError
        ``x`` is not numeric (strings, objects, complex numbers) or is boolean (``True``
        would silently be 1, a mask 0s and 1s; batch shapes refuse a bool the same way).
    ValueError
        The trailing shape differs: ``expected points of shape (..., 3), got (4, 2)``.
    """
    a = x if type(x) is np.ndarray and x.dtype == np.float64 else real_array(x, name, trailing)
    k = len(trailing)
    if a.ndim < k or (k and a.shape[-k:] != trailing):
        hint = ""
        if k == 1 and a.ndim >= 2 and a.shape[-2] == trailing[0]:
            hint = " (vectors are rows; for column vectors swap the last two axes: np.swapaxes(x, -1, -2))"
        raise InputError(f"expected {name} of shape {shape_str(trailing)}, got {a.shape}{hint}")
    return a


_F64 = np.dtype(np.float64)


def floats(x: Any, name: str) -> np.ndarray:
    """``x`` as a float64 array of any shape: ``x`` itself when it is one (the kernels' hot
    path, ~3x cheaper than ``np.asarray(x, dtype=np.float64)``), else :func:`real_array`'s
    conversion and refusals naming ``name`` (``np.asarray(x, dtype=float)`` took ``True`` as
    1 and a mask as 0s and 1s, dropped an imaginary part with a ComplexWarning, turned
    ``None`` into NaN, and raised numpy's bare ValueError for text and ragged lists)."""
    if type(x) is np.ndarray and x.dtype is _F64:
        return x
    return real_array(x, name)


def real_array(x: Any, name: str, trailing: tuple[int, ...] | None = None) -> np.ndarray:
    """``x`` as a float64 array of any shape, or the error: ``expected {name} as real numbers
    of shape {trailing}, got ...`` (a ``TypeError`` for text, complex numbers, booleans and
    objects that are no real numbers; an :class:`InputError` for ragged lists). An object
    array of real numbers (Python ints and floats, numpy scalars, ``Fraction``; a pandas frame
    of mixed columns gives one) is converted, as ``np.asarray(x, dtype=float)`` would, but
    strings and bools in it are refused as they are in a typed array. (The messages are made
    only on a refusal: this runs on every scalar an entry point is given.)"""
    try:
        a = np.asarray(x)
    except (TypeError, ValueError) as exc:  # ragged lists
        raise InputError(f"expected {name} as an array{_of_shape(trailing)}: {exc}") from None
    kind = a.dtype.kind
    if kind in "fiu":
        return a.astype(np.float64, copy=False)
    expected = f"expected {name} as real numbers{_of_shape(trailing)}, "
    if kind == "O":
        return _from_objects(x, a, expected)
    raise TypeError(expected + _dtype_came(a))


def _of_shape(trailing: tuple[int, ...] | None) -> str:
    return "" if trailing is None else f" of shape {shape_str(trailing)}"


def _from_objects(x: Any, a: np.ndarray, expected: str) -> np.ndarray:
    """An object array of real numbers as float64, or the TypeError ``expected`` + what came."""
    real = all(isinstance(e, numbers.Real) and not isinstance(e, bool | np.bool_) for e in a.flat)
    if real:
        try:
            return a.astype(np.float64)
        except OverflowError:  # a Python int beyond float range (10**400)
            raise InputError(expected + "got an integer beyond the float64 range") from None
        except (TypeError, ValueError):  # pragma: no cover - a Real that float() refuses
            pass
    raise TypeError(expected + _what_came(x))


def _dtype_came(a: np.ndarray) -> str:
    """Name a non-numeric dtype; booleans get the reason they are refused."""
    if a.dtype.kind == "b":
        what = "a bool" if a.ndim == 0 else f"booleans of shape {a.shape}"
        return f"got {what} (True would silently be 1; pass numbers, e.g. x.astype(float))"
    return f"got dtype {a.dtype}"


def _what_came(x: Any) -> str:
    """Name a posekit object passed where an array was expected, with the way out."""
    kind = type(x).__name__
    if hasattr(x, "_m") and hasattr(x, "as_matrix"):
        return f"got an {kind} object (use its .as_matrix(), or the {kind} itself where one is accepted)"
    if hasattr(x, "_xi") and hasattr(x, "expressed_in"):
        return (
            f"got a {kind} (use its .xi for the coordinates; plus() and adjoint() take the "
            f"{kind} itself and check its frame)"
        )
    if hasattr(x, "_xyz"):
        return f"got {kind} (use .xyz for the coordinates, or a transform's apply() to keep the frame check)"
    if hasattr(x, "as_matrix") and hasattr(x, "as_quat"):  # scipy's Rotation
        return f"got a {kind} (a scipy Rotation: SO3.from_scipy(r), or r.as_matrix())"
    if hasattr(x, "as_matrix"):  # scipy's RigidTransform, spatialmath's SE3, ...
        return f"got a {kind} (pass its .as_matrix() to from_matrix)"
    if isinstance(x, list | tuple) and any(hasattr(e, "_m") or hasattr(e, "_xyz") for e in x):
        return "got a list of posekit objects (stack their .as_matrix() / .xyz, or use the class's stack())"
    return "got objects that are not numbers"


def blocked(
    kernel: Callable[[np.ndarray, np.ndarray], object],
    x: np.ndarray,
    in_trailing: int,
    out_trailing: tuple[int, ...],
    block: int = BLOCK,
) -> np.ndarray:
    """Run ``kernel(x_block, out_block)`` over blocks of the flattened batch of ``x``.

    ``x`` has ``in_trailing`` core dimensions; the result has shape ``batch + out_trailing``.
    The kernel always sees flat blocks ``(m, *core)`` and ``(m, *out_trailing)`` with
    ``m ≤ block``. The loop runs over blocks (about 250 iterations for 1e6), never over single
    elements: each kernel call is vectorised over its block. NaN/inf raise no warnings.
    """
    x = np.asarray(x, dtype=np.float64)
    batch = x.shape[: x.ndim - in_trailing]
    out = np.empty(batch + out_trailing)
    n = math.prod(batch)
    xf = x.reshape((n,) + x.shape[x.ndim - in_trailing :])
    of = out.reshape((n,) + out_trailing)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        for i in range(0, n, block):
            kernel(xf[i : i + block], of[i : i + block])
    return out


def broadcast_batch(
    *named: tuple[str, np.ndarray] | tuple[str, np.ndarray, int],
) -> tuple[int, ...]:
    """The broadcast batch shape of the arrays, or an :class:`InputError` naming each and its
    shape. Each is ``(name, array)`` or ``(name, array, k)``, its last ``k`` axes not batch."""
    batches = [a.shape[: a.ndim - (k[0] if k else 0)] for _, a, *k in named]
    try:
        return np.broadcast_shapes(*batches)
    except ValueError:
        shapes = ", ".join(f"{name} {a.shape}" for name, a, *_ in named)
        raise InputError(f"expected batch shapes that broadcast together, got {shapes}") from None
