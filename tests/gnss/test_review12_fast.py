"""Review 12 (revfast): solve_position on both paths (numpy and the compiled extra) with one
epoch whose numbers are finite but absurd, in a batch of good epochs."""

from __future__ import annotations

import numpy as np
import pytest

from fast_helpers import compiled_kernels, on_path
from posekit.gnss import solve_position

compiled = compiled_kernels("gnss_wls_step", "gnss_bancroft_roots")


def _epochs(n: int, m: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """``n`` epochs of ``m`` satellites ~20,000 km above a receiver near Earth's surface."""
    rng = np.random.default_rng(12)
    x = np.array([4.0e6, 3.0e5, 4.9e6])
    up = x / np.linalg.norm(x)
    d = rng.normal(size=(n, m, 3)) + 1.5 * up
    S = x + 2.0e7 * d / np.linalg.norm(d, axis=-1, keepdims=True)
    rho = np.linalg.norm(S - x, axis=-1) + 30.0 + rng.normal(0.0, 3.0, (n, m))
    return S, rho


# fixed in review 12 (revgeo): the epoch fails alone (also tests/gnss/test_review12_geo.py)
@pytest.mark.parametrize("path", ["numpy", "compiled"])
@pytest.mark.parametrize("where", ["satellite", "pseudorange"])
def test_one_absurd_epoch_fails_alone(path, where):
    S, rho = _epochs(40)
    good = on_path(path, solve_position, S, rho)
    if where == "satellite":
        S[3, 0] = 1e200
    else:
        rho[3] = 1e308
    fix = on_path(path, solve_position, S, rho)
    assert not fix.success[3] and fix.reason[3]
    keep = np.arange(40) != 3
    np.testing.assert_array_equal(fix.position[keep], good.position[keep])
