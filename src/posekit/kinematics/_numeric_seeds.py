"""Numeric IK: the random restart configurations, a function of (target, restart) only.

Restart ``r >= 1`` of target ``t`` (its index in the flattened batch plus ``first_index``, or
its own entry of an array ``first_index``) starts from
``lo + width * u`` (the box of :meth:`Robot.random_q`), ``u = uniforms(key, t, r, n)`` a
counter-based draw: the same numbers whichever path asks, in whichever order and grouping
(the numpy batch tries restarts in parallel rounds, the compiled solver one after another,
one target in turn), so every path returns the same solution. ``key`` comes once per call
from ``rng`` (:func:`restart_key`).

The formula (splitmix64 on a counter) is written once in :mod:`posekit._fast._seeds`, which
the compiled solver compiles: it draws the same restarts inside its loop.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from posekit._fast import _seeds

if TYPE_CHECKING:
    from posekit.kinematics.chain import Robot

_U64 = np.uint64


def restart_key(rng: Any) -> np.uint64:
    """The 64-bit key of one call: from a ``Generator`` (one draw), an integer seed >= 0 (its
    ``SeedSequence``), or ``None`` (fresh entropy)."""
    if isinstance(rng, np.random.Generator):
        return _U64(rng.integers(0, 2**63, dtype=np.int64))
    if rng is None:
        return np.random.SeedSequence().generate_state(1, np.uint64)[0]
    key = _KEYS.get(int(rng))
    if key is None:  # ~10 us: a seed's key is remembered (a few seeds in a program)
        key = np.random.SeedSequence(int(rng)).generate_state(1, np.uint64)[0]
        _KEYS.update({int(rng): key} if len(_KEYS) < 64 else {})
    return key


_KEYS: dict[int, np.uint64] = {}


def uniforms(key: np.uint64, t: np.ndarray, r: np.ndarray, n: int) -> np.ndarray:
    """``(M, n)`` uniforms in [0, 1) for targets ``t (M,)`` and restarts ``r (M,)`` (ints >= 0)."""
    t64 = np.asarray(t, dtype=np.int64).astype(_U64).reshape(-1)
    r64 = np.asarray(r, dtype=np.int64).astype(_U64).reshape(-1)
    s = _seeds.stream(key, t64, r64)  # one stream per (t, r)
    return np.asarray(_seeds.unit(s[:, None], np.arange(1, n + 1, dtype=_U64)))


def restart_q(robot: Robot, key: np.uint64, t: np.ndarray, r: np.ndarray) -> np.ndarray:
    """``(M, n)`` restart configurations of targets ``t (M,)``, restart numbers ``r (M,)``,
    uniform in the box of :meth:`Robot.random_q`."""
    lo, width = robot._sample_box()
    return lo + width * uniforms(key, t, r, robot.n)
