"""Compiles the closed-form IK loops of :mod:`posekit.kinematics._closed_form` (numba).

Reached through ``posekit._fast.kernel("closed_form")`` (the name registered in
:mod:`posekit._fast._kernels`): :func:`compiled` takes the plain-float loop and the leaf
functions it calls and returns the loop compiled (``cache=True``: numba stamps the cache with
the source file of the loop, which holds the leaves too, so editing the formulas recompiles).
The formulas are passed in, never imported here: this module stays below kinematics.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

__all__ = ["compiled"]

_DONE: dict[Callable[..., Any], Callable[..., Any]] = {}


def compiled(
    loop: Callable[..., None], leaves: Sequence[Callable[..., Any]]
) -> Callable[..., None]:
    """``loop`` compiled by numba (nopython, ``error_model="numpy"``, no fastmath: IEEE
    rounding, NaN and inf as in numpy), with ``leaves`` compiled where it calls them."""
    fn = _DONE.get(loop)
    if fn is None:
        from numba.extending import register_jitable

        from posekit._fast._cache import cached_jit

        for leaf in leaves:
            if leaf not in _DONE:
                register_jitable(error_model="numpy")(leaf)
                _DONE[leaf] = leaf
        fn = cached_jit(nogil=True, error_model="numpy")(loop)
        _DONE[loop] = fn
    return fn
