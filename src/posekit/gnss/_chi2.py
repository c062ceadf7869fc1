"""The χ² quantile of spp's residual tests (RTKLIB's ``valsol`` at 0.1 %), without scipy."""

from __future__ import annotations

import numpy as np

__all__ = ["chi2_999"]

# χ²(0.999, k), k = 1..30 (checked against scipy in the tests); Wilson-Hilferty beyond
_CHI2 = np.array([10.8276, 13.8155, 16.2662, 18.4668, 20.5150, 22.4577, 24.3219, 26.1245,
                  27.8772, 29.5883, 31.2641, 32.9095, 34.5282, 36.1233, 37.6973, 39.2524,
                  40.7902, 42.3124, 43.8202, 45.3147, 46.7970, 48.2679, 49.7282, 51.1786,
                  52.6197, 54.0520, 55.4760, 56.8923, 58.3012, 59.7031])  # fmt: skip


def chi2_999(dof: np.ndarray) -> np.ndarray:
    """The 99.9 % quantile of χ² with ``dof`` degrees of freedom (NaN for dof < 1)."""
    k = np.asarray(dof, dtype=float)
    z = 3.090232306167813  # the normal 99.9 % quantile
    kk = np.maximum(k, 1.0)
    wh = kk * (1.0 - 2.0 / (9.0 * kk) + z * np.sqrt(2.0 / (9.0 * kk))) ** 3
    table = _CHI2[np.clip(k, 1, 30).astype(np.int64) - 1]
    return np.where(k < 1, np.nan, np.where(k <= 30, table, wh))
