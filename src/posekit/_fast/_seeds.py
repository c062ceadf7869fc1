"""The counter-based uniforms of numeric IK's restarts, written once for numpy and numba.

``unit(stream(key, t, r), j + 1)`` is a uniform in [0, 1) that depends on the 64-bit ``key``,
the target ``t``, the restart ``r`` and the joint ``j`` only (all ``uint64``: arrays for numpy,
where they broadcast, or scalars inside the compiled solver :mod:`posekit._fast._chain`, which
compiles these very functions). No numba here: the numpy path imports this module.

The mixing function is the splitmix64 finaliser (Steele, Lea & Flood 2014, "Fast splittable
pseudorandom number generators", OOPSLA; the constants of Vigna's splitmix64): a bijection of
64-bit words whose outputs on a counter pass BigCrush; ``unit`` keeps the top 53 bits.
"""

from __future__ import annotations

from typing import Any

import numpy as np

_U64 = np.uint64
GOLDEN = _U64(0x9E3779B97F4A7C15)  # 2^64 / golden ratio: the splitmix64 increment
_M1, _M2 = _U64(0xBF58476D1CE4E5B9), _U64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = _U64(30), _U64(27), _U64(31), _U64(11)
_2M53 = 2.0**-53


def mix(z: Any) -> Any:
    """splitmix64's finaliser on ``uint64`` (wrapping arithmetic; numpy arrays never warn)."""
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


def stream(key: Any, t: Any, r: Any) -> Any:
    """The 64-bit state of restart ``r`` of target ``t`` under ``key`` (all ``uint64``)."""
    return mix(mix(t ^ key) + r * GOLDEN)


def unit(s: Any, j1: Any) -> Any:
    """Uniform in [0, 1) number ``j1 = 1, 2, ...`` (``uint64``) of the stream ``s``."""
    return (mix(s + j1 * GOLDEN) >> _S11) * _2M53
