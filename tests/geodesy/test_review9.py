"""aer_from_enu: a point with a non-finite component, and points beyond ~1e±150 m (review 9).

Decided: NaN in any component makes the whole AER point NaN, as enu_from_aer (and every
posekit point conversion: a rotation spreads a NaN to all three components) already does.
pymap3d's enu2aer keeps a finite azimuth for (1, 2, NaN) and 45° for (inf, inf, 3): finite
numbers for a point that is unknown, which a batch filter on ``isfinite(az)`` would keep.
Found on the way: squares that overflowed or underflowed gave el = 0 for (1e200, 0, 1e200)
and el = 90° for (1e-200, 1e-200, 1e-200); now hypot serves those points.
"""

from __future__ import annotations

import numpy as np
import pymap3d
import pytest

from posekit.geodesy import aer_from_ecef, aer_from_enu, aer_from_ned, ecef_from_geodetic

LLH0 = np.array([48.137, 11.575, 519.0])


@pytest.mark.parametrize(
    "bad", [[1, 2, np.nan], [np.nan, 2, 3], [1, np.inf, 3], [np.inf, np.inf, 3], [1, 2, -np.inf]]
)
def test_a_point_with_a_non_finite_component_is_nan_in_all_three(bad):
    # before: (1, 2, NaN) kept its azimuth 26.57° (pymap3d's too), (inf, inf, 3) gave 45°
    assert np.isnan(aer_from_enu(bad)).all()
    batch = np.array([[3.0, 4.0, 5.0], bad, [0.0, 0.0, 1.0]])
    keep = batch.copy()
    out = aer_from_enu(batch, degrees=True)
    assert np.isnan(out[1]).all() and np.isfinite(out[[0, 2]]).all()
    np.testing.assert_allclose(out[0], pymap3d.enu2aer(3.0, 4.0, 5.0), rtol=1e-14)
    np.testing.assert_array_equal(batch, keep)  # the caller's array is kept
    assert np.isnan(aer_from_ned(np.asarray(bad, float)[[1, 0, 2]])).all()
    # the pymap3d behaviour this departs from, pinned so the difference stays documented
    if np.isnan(bad).any() and np.isfinite(bad[:2]).all():
        assert np.isfinite(pymap3d.enu2aer(*bad)[0])


def test_nan_through_ecef_is_nan_as_before():
    p = ecef_from_geodetic(LLH0 + [0.01, 0.01, 100.0], degrees=True) + [np.nan, 0.0, 0.0]
    assert np.isnan(aer_from_ecef(p, LLH0, degrees=True)).all()


@pytest.mark.parametrize("k", [-1000, -700, -530, 530, 700, 1000])
def test_huge_and_tiny_points_are_the_scaled_moderate_point(k):
    # before: e*e overflowed (el = 0, range inf, RuntimeWarnings) or underflowed (el = 90°)
    rng = np.random.default_rng(k + 2000)
    p = rng.normal(size=(20, 3))
    ref = aer_from_enu(p, degrees=True)
    big = p * 2.0**k  # exact: the same directions, the range times 2^k
    out = aer_from_enu(big, degrees=True)
    np.testing.assert_allclose(out[:, :2], ref[:, :2], rtol=1e-14, atol=1e-12)
    np.testing.assert_allclose(out[:, 2], ref[:, 2] * 2.0**k, rtol=1e-14)
    for one, row in zip(big[:3], out[:3], strict=True):  # the one-point path agrees
        np.testing.assert_allclose(aer_from_enu(one, degrees=True), row, rtol=1e-15)
    # the reference written out: pymap3d (hypot-free) on the moderate point
    np.testing.assert_allclose(out[0, :2], pymap3d.enu2aer(*p[0])[:2], rtol=1e-13)


def test_one_point_and_batch_paths_agree_on_random_and_edge_points():
    rng = np.random.default_rng(7)
    q = rng.normal(size=(400, 3)) * 10.0 ** rng.uniform(-100, 100, (400, 1))
    q[:20, :2] = 0.0  # the zenith and nadir
    q[20:40, 0] = -0.0
    for degrees in (False, True):
        batch = aer_from_enu(q, degrees=degrees)
        one = np.array([aer_from_enu(x, degrees=degrees) for x in q])
        np.testing.assert_allclose(one, batch, rtol=4e-16, atol=0)
        assert (batch[:20, 0] == 0).all() and not np.signbit(batch[:, 0]).any()
    assert aer_from_enu(np.zeros((2, 0, 3))).shape == (2, 0, 3)
    np.testing.assert_array_equal(aer_from_enu([0.0, 0.0, 0.0]), [0.0, 0.0, 0.0])
