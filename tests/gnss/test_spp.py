"""Single point positioning on station 0759 vs RTKLIB's numbers, and honest failures."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gnss_helpers import NAV, OBS, REFERENCE
from posekit import InputError
from posekit.geodesy import enu_frame, geodetic_from_ecef
from posekit.gnss import Ephemerides, error_summary, spp
from posekit.gnss._chi2 import _CHI2, chi2_999

# RTKLIB 2.4.2 rnx2rtkp on the same files (tests/data/gnss/README.md), quoted to 1 cm: a
# median within that rounding counts as equal (posekit's unrounded values are in docs/gnss.md)
RTKLIB_L1 = (0.70, 2.72, 3.22)
RTKLIB_IF = (2.57, 4.92)
ROUNDING = 0.005


@pytest.fixture(scope="module")
def l1(obs, nav):
    return spp(obs, nav)


def test_accuracy_targets_l1_klobuchar_saastamoinen(l1):
    s = error_summary(l1, REFERENCE)
    assert s.epochs == s.total == 120 and l1.success.all()
    assert s.median_3d <= 0.70 and s.p95_3d <= 2.8 and s.max_3d <= 3.3
    assert s.median_3d <= RTKLIB_L1[0] + ROUNDING and s.p95_3d <= RTKLIB_L1[1] + ROUNDING
    assert s.max_3d <= RTKLIB_L1[2] + ROUNDING
    assert s.median_h < 0.5  # RTKLIB: 0.48


def test_accuracy_iono_free(obs, nav):
    s = error_summary(spp(obs, nav, iono="iono-free"), REFERENCE)
    assert s.epochs == 120
    assert s.median_3d <= RTKLIB_IF[0] + ROUNDING and s.p95_3d <= RTKLIB_IF[1] + ROUNDING


def test_each_correction_matters(obs, nav, l1):
    full = error_summary(l1, REFERENCE).median_3d
    for kw, at_least in ({"sagnac": False}, 20.0), ({"iono": None}, 3.0), ({"tropo": None}, 5.0):
        worse = error_summary(spp(obs, nav, **kw), REFERENCE).median_3d
        assert worse > full + at_least, kw


def test_paths_work_like_objects(l1):
    r = spp(OBS, NAV)
    np.testing.assert_array_equal(r.position, l1.position)


def test_result_views_and_fields(l1, obs):
    enu = l1.enu(REFERENCE)
    X = enu_frame(geodetic_from_ecef(REFERENCE))
    np.testing.assert_allclose(enu, X.inv().apply(l1.position), atol=1e-9)
    np.testing.assert_allclose(
        np.linalg.norm(enu, axis=-1), np.linalg.norm(l1.position - REFERENCE, axis=-1), atol=1e-8
    )
    llh = l1.geodetic(degrees=True)
    assert np.all(np.abs(llh[:, 0] - 35.0) < 1.0) and np.all(np.abs(llh[:, 1] - 139.6) < 1.0)
    assert l1.position.shape == (120, 3) and l1.used.shape == (120, len(obs.satellites))
    np.testing.assert_array_equal(l1.time, 1316 * 604800.0 + obs.tow)
    assert np.all(np.sum(l1.used, -1) >= 6) and np.all(l1.dop.pdop < 3.0)
    assert np.all(np.rad2deg(l1.elevation[l1.used]) >= 10.0)
    assert np.all(np.abs(l1.residuals[l1.used]) < 10.0) and np.isnan(l1.residuals[~l1.used]).all()
    assert np.all((l1.iono_delay[l1.used] > 1.0) & (l1.iono_delay[l1.used] < 20.0))
    assert np.all((l1.tropo_delay[l1.used] > 2.0) & (l1.tropo_delay[l1.used] < 15.0))
    assert set(l1.reason) == {""} and not l1.excluded.any()


def test_batch_equals_epoch_by_epoch(obs, nav, l1):
    """No state leaks between epochs: epochs solved alone give the same fixes."""
    for t in (0, 57, 119):
        one = _epochs(obs, [t])
        np.testing.assert_allclose(spp(one, nav).position[0], l1.position[t], rtol=0, atol=1e-6)


def _epochs(obs, rows, **data):
    rows = np.asarray(rows)
    new = {k: v[rows].copy() for k, v in obs.data.items()}
    new.update(data)
    return replace(obs, week=obs.week[rows], tow=obs.tow[rows], flags=obs.flags[rows], data=new)


def test_inputs_are_not_modified(obs, nav):
    before = {k: v.copy() for k, v in obs.data.items()}
    nav_before = {k: v.copy() for k, v in nav.data.items()}
    spp(obs, nav, raim=True)
    for k in before:
        np.testing.assert_array_equal(obs.data[k], before[k])
    for k in nav_before:
        np.testing.assert_array_equal(nav.data[k], nav_before[k])


def test_navigation_of_another_day_fails_every_epoch(obs, nav):
    later = dict(nav.data)
    later["week"] = nav["week"] + 1
    other = Ephemerides(nav.prn, nav.toc_week + 1, nav.toc, later, nav.ion)
    r = spp(obs, other)
    assert not r.success.any() and set(r.reason) == {"no_ephemeris"}
    assert np.isnan(r.position).all()


def test_three_satellites_and_nan_observations(obs, nav, l1):
    c1 = obs.data["C1"].copy()
    first = np.flatnonzero(np.isfinite(c1[0]))
    c1[0, first[3:]] = np.nan  # epoch 0: three satellites left
    c1[1, first[0]] = np.nan  # epoch 1: one satellite lost, still a fix
    c1[2, :] = np.nan  # epoch 2: nothing
    r = spp(_epochs(obs, [0, 1, 2, 3], C1=c1[:4]), nav)
    assert list(r.reason) == ["too_few_satellites", "", "too_few_satellites", ""]
    assert np.isnan(r.position[[0, 2]]).all()
    assert np.linalg.norm(r.position[1] - REFERENCE) < 5.0
    np.testing.assert_allclose(r.position[3], l1.position[3], atol=1e-6)
    assert not r.used[1, first[0]]


def test_a_blunder_fails_the_residual_test_and_raim_removes_it(obs, nav, l1):
    c1 = obs.data["C1"].copy()
    j = int(np.flatnonzero(np.isfinite(c1[10]))[2])
    c1[10, j] += 150.0
    bad = _epochs(obs, [9, 10, 11], C1=c1[[9, 10, 11]])
    plain = spp(bad, nav)
    assert list(plain.reason) == ["", "residual_test", ""] and np.isnan(plain.position[1]).all()
    fde = spp(bad, nav, raim=True)
    assert fde.success.all() and fde.excluded[1, j] and fde.excluded.sum() == 1
    assert not fde.used[1, j]
    assert np.linalg.norm(fde.position[1] - REFERENCE) < 5.0
    np.testing.assert_allclose(fde.position[[0, 2]], l1.position[[9, 11]], atol=1e-6)


def test_bad_options_and_missing_codes(obs, nav):
    with pytest.raises(InputError, match="expected iono in"):
        spp(obs, nav, iono="sbas")
    with pytest.raises(InputError, match="elevation_mask as a number"):
        spp(obs, nav, elevation_mask="10")
    with pytest.raises(InputError, match=r"elevation_mask in \[-90°, 90°\)"):
        spp(obs, nav, elevation_mask=95, degrees=True)
    with pytest.raises(InputError, match="no L2 pseudorange"):
        spp(replace(obs, data={"C1": obs.data["C1"]}), nav, iono="iono-free")
    with pytest.raises(InputError, match="ION ALPHA"):
        spp(obs, replace(nav, ion=None))
    assert spp(obs, replace(nav, ion=None), iono=None).success.all()


def test_mask_in_degrees_equals_radians(obs, nav):
    a = spp(_epochs(obs, [5]), nav, elevation_mask=15.0, degrees=True)
    b = spp(_epochs(obs, [5]), nav, elevation_mask=np.deg2rad(15.0))
    np.testing.assert_array_equal(a.position, b.position)
    assert np.all(np.rad2deg(a.elevation[a.used]) >= 15.0)


def test_chi_square_table_matches_scipy():
    from scipy.stats import chi2

    k = np.arange(1, 31)
    np.testing.assert_allclose(_CHI2, chi2.ppf(0.999, k), atol=5e-5)
    big = np.array([31, 40, 80, 200])
    np.testing.assert_allclose(chi2_999(big), chi2.ppf(0.999, big), rtol=2e-3)
    assert np.isnan(chi2_999(0))


def test_satellite_order_does_not_matter(obs, nav, l1):
    perm = np.random.default_rng(7).permutation(len(obs.satellites))
    shuffled = replace(
        obs,
        satellites=tuple(obs.satellites[k] for k in perm),
        prn=obs.prn[perm],
        data={k: v[:, perm] for k, v in obs.data.items()},
    )
    r = spp(shuffled, nav)
    np.testing.assert_allclose(r.position, l1.position, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(r.used, l1.used[:, perm])
