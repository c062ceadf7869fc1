"""Review 12 (revgeo): defects found by an adversarial review of the GNSS part, each pinned by a
test that failed before its fix."""

from __future__ import annotations

import numpy as np
import pytest

from fast_helpers import compiled_kernels, on_path
from posekit.gnss import solve_position

compiled = compiled_kernels("gnss_wls_step", "gnss_bancroft_roots")


def _epochs(n: int, m: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """``n`` epochs of ``m`` satellites ~20,000 km from a receiver near the Earth's surface."""
    rng = np.random.default_rng(1212)
    x = np.array([4.0e6, 3.0e5, 4.9e6])
    up = x / np.linalg.norm(x)
    d = rng.normal(size=(n, m, 3)) + 1.5 * up
    S = x + 2.0e7 * d / np.linalg.norm(d, axis=-1, keepdims=True)
    rho = np.linalg.norm(S - x, axis=-1) + 30.0 + rng.normal(0.0, 3.0, (n, m))
    return S, rho


@pytest.mark.parametrize("path", ["numpy", "compiled"])
@pytest.mark.parametrize("where", ["satellite", "pseudorange", "satellite_4", "pseudorange_4"])
def test_one_absurd_finite_epoch_fails_alone(path: str, where: str) -> None:
    # a finite satellite coordinate of 1e200 m (or a pseudorange of 1e308 m) overflowed
    # Bancroft's BᵀB to inf; np.linalg.eigh of it raised LinAlgError for the whole batch
    S, rho = _epochs(20, 4 if where.endswith("_4") else 8)
    good = on_path(path, solve_position, S, rho)
    if where.startswith("satellite"):
        S[3, 0, 1] = 1e200
    else:
        rho[3, 2] = 1e308
    S_in, rho_in = S.copy(), rho.copy()
    fix = on_path(path, solve_position, S, rho)
    assert not fix.success[3] and fix.reason[3]
    assert np.isnan(fix.position[3]).all()
    keep = np.arange(20) != 3
    np.testing.assert_array_equal(fix.position[keep], good.position[keep])
    np.testing.assert_array_equal(fix.reason[keep], good.reason[keep])
    np.testing.assert_array_equal(S, S_in)
    np.testing.assert_array_equal(rho, rho_in)
