"""Opt-in pytest plugin: numpy's AVX-512 float64 transcendentals, emulated on any CPU.

On x86 CPUs with AVX512_SKX numpy (2.x wheels) computes float64 exp, log, exp2, log2, log10,
expm1, log1p, cbrt, tan, arcsin, arccos, arctan, arctan2, sinh, cosh, arcsinh, arccosh, arctanh
and power with SVML kernels (numpy/_core/src/umath/loops_umath_fp.dispatch.c.src,
loops_exponent_log.dispatch.c.src), within 1 ulp of the correctly rounded value (2 for cbrt:
numpy's umath-validation-set-*.csv); Python's ``math`` and numba call libm, and so does numpy
elsewhere (AVX2, ARM) and always for float64 sin and cos. A test that holds a numpy-path result
equal to a libm-path one (compiled, one element) to ≤ 1–2 ulp passes on AVX2 and fails there.

This plugin replaces those ``numpy`` attributes by wrappers that move each finite float64 result
by ``k`` ulp, ``k`` in ``[-K, K]`` a hash of the inputs' magnitudes (the same input gives the same
output, odd functions stay odd, as with SVML). Exact cases are left alone: a zero, infinite or
integer result, an input 0, ±1 or non-finite. Inside numba the wrappers compile to the real
ufunc (libm): the compiled paths keep libm's bits. Not reached: the ``**`` operator of arrays
(numpy calls its power loop directly), numpy's own internal calls, subprocesses and dask's
worker processes (a test comparing those with the process itself fails here for nothing).

Use (a fresh numba cache keeps the project's own cache clean)::

    PYTHONPATH=tests SIMD_SIM_K=1 SIMD_SIM_SEED=0 NUMBA_CACHE_DIR=/tmp/simd-numba \\
        .venv/bin/python -m pytest -p simd_sim tests/geodesy

``SIMD_SIM_K=1`` models SVML against glibc (both within 1 ulp: the 1-ulp moves are more
frequent here than there); ``2`` is a stress test.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import os
from collections.abc import Callable
from typing import Any

import numpy as np

K = int(os.environ.get("SIMD_SIM_K", "1"))
SEED = int(os.environ.get("SIMD_SIM_SEED", "0"))
UNARY = (
    "exp", "log", "exp2", "log2", "log10", "expm1", "log1p", "cbrt", "tan", "arcsin", "arccos",
    "arctan", "sinh", "cosh", "arcsinh", "arccosh", "arctanh",
)  # fmt: skip
BINARY = ("arctan2", "power")
#: libraries that keep numpy's ufunc objects from their import on: imported before the swap
EARLY = (
    "dask.array", "scipy.special", "scipy.spatial.transform", "matplotlib.pyplot", "quaternion",
    "pinocchio", "roboticstoolbox", "spatialmath", "pyproj", "pymap3d",
)  # fmt: skip
_MUL = np.uint64(0x9E3779B97F4A7C15)


def _offset(*xs: np.ndarray) -> np.ndarray:
    """``k`` in ``[-K, K]`` per element: a hash of the inputs' magnitudes' bits and SEED."""
    h = np.uint64((SEED * 0x2545F4914F6CDD1D + 0x632BE59BD9B4E019) % 2**64)
    with np.errstate(over="ignore"):
        for x in xs:
            b = np.abs(x).view(np.uint64)
            h = (h ^ b) * _MUL  # uint64 arithmetic wraps: the hash
            h = (h ^ (h >> np.uint64(29))) * _MUL
    return np.asarray((h >> np.uint64(40)).astype(np.int64) % (2 * K + 1) - K)


def _perturb(res: Any, xs: list[np.ndarray]) -> Any:
    """``res`` with each non-exact finite float64 element moved by its ``k`` ulp."""
    r = np.asarray(res)
    if K == 0 or r.dtype != np.float64:
        return res
    xs = [np.broadcast_to(np.asarray(x, dtype=np.float64), r.shape) for x in xs]
    keep = ~np.isfinite(r) | (r == np.round(r))
    for x in xs:
        keep |= (x == 0) | (np.abs(x) == 1) | ~np.isfinite(x)
    k = np.where(keep, 0, _offset(*xs))
    if not k.any():
        return res
    moved = (r.view(np.int64) + k).view(np.float64)  # |r| moves: the sign stays
    moved = np.where(np.isfinite(moved), moved, r)
    return moved if isinstance(res, np.ndarray) else np.float64(moved[()])


def _wrap(real: np.ufunc) -> Callable[..., Any]:
    @functools.wraps(real)
    def wrapper(*args: Any, **kw: Any) -> Any:
        res = real(*args, **kw)
        xs = [np.asarray(a) for a in args[: real.nin]]
        if any(x.dtype.kind == "c" for x in xs):
            return res
        out = kw.get("out", args[real.nin] if len(args) > real.nin else None)
        target = out[0] if isinstance(out, tuple) else out
        if isinstance(target, np.ndarray):  # the caller's out array, written in place
            if target.dtype == np.float64 and "where" not in kw:
                target[...] = _perturb(np.array(target), xs)
            return res
        return _perturb(res, xs)

    for name in ("nin", "nout", "nargs", "ntypes", "types", "identity", "signature"):
        setattr(wrapper, name, getattr(real, name))
    for name in ("reduce", "accumulate", "outer", "at", "reduceat"):
        setattr(wrapper, name, getattr(real, name))
    return wrapper


def _overload(real: np.ufunc) -> Callable[..., Any]:
    """numba's implementation of the wrapper: the real ufunc (libm)."""
    if real.nin == 1:

        def one(x):  # no annotations: numba compares the signatures
            return lambda x: real(x)

        return one

    def two(x, y):
        return lambda x, y: real(x, y)

    return two


def _install() -> None:
    import numba
    from numba.extending import overload
    from numba.np import ufunc_db

    for mod in EARLY:
        with contextlib.suppress(ImportError):
            importlib.import_module(mod)
    ufunc_db.get_ufuncs()  # numba's ufunc tables, keyed by the real ufuncs, before the swap
    numba.njit(lambda x: np.arctan2(x, x) + np.exp(x) + np.power(x, x))(np.ones(2))
    for name in UNARY + BINARY:
        real = getattr(np, name)
        wrapper = _wrap(real)
        overload(wrapper)(_overload(real))
        setattr(np, name, wrapper)


_install()
