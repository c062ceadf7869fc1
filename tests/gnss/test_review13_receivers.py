"""Review 13 (GNSS from real receivers): the 0759 data with blunders, exact 4-satellite fixes."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from gnss_helpers import REFERENCE
from posekit.gnss import solve_position, spp


def _with(obs, **codes):
    return dataclasses.replace(obs, data={**obs.data, **codes})


@pytest.fixture(scope="module")
def clean(obs, nav):
    return spp(obs, nav)


@pytest.mark.parametrize("name", ["G03", "G23"])  # below the 10° mask in every epoch
@pytest.mark.parametrize("blunder", [1e5, 1e6, -1e4, -1e5])
def test_blunder_below_the_mask_changes_nothing(obs, nav, clean, name, blunder):
    """The closed-form start uses every satellite, so a blunder on one below the mask dragged
    the iterate until it looked above the mask there: 33 of 120 epochs failed as
    residual_test (G03 +100 km), although the fix without it passes."""
    j = obs.satellites.index(name)
    assert np.all(clean.elevation[:, j] < np.deg2rad(10.0))
    C1 = obs.data["C1"].copy()
    C1[:, j] += blunder
    for raim in (False, True):
        fix = spp(_with(obs, C1=C1), nav, raim=raim)
        assert fix.success.all()
        assert not fix.used[:, j].any() and not fix.excluded.any()  # the mask, not RAIM
        np.testing.assert_allclose(fix.position, clean.position, atol=1e-6)
        np.testing.assert_array_equal(fix.used, clean.used)


def test_blunder_below_the_mask_with_four_above(obs, nav, clean):
    """4 good satellites above the mask and a blundered one below it (5 with ranges, so no
    RAIM, which needs 6): the 4-satellite fix, not a failure."""
    t = 0
    up = np.flatnonzero(clean.used[t])[:4]
    j = obs.satellites.index("G03")
    keep = np.zeros(len(obs.satellites), bool)
    keep[up] = keep[j] = True
    C1 = np.where(keep, obs.data["C1"][t : t + 1], np.nan)
    C1[0, j] += 1e5
    small = dataclasses.replace(
        obs, week=obs.week[:1], tow=obs.tow[:1], data={k: v[:1] for k, v in obs.data.items()}
    )
    fix = spp(_with(small, C1=C1), nav)
    assert fix.reason[0] == "" and fix.used[0].sum() == 4 and not fix.used[0, j]
    assert np.linalg.norm(fix.position[0] - REFERENCE) < 50.0
    C1[0, up[0]] += 1e5  # a blunder above the mask as well: no fix passes
    assert spp(_with(small, C1=C1), nav).reason[0] != ""


def _four():
    rng = np.random.default_rng(7)
    up = REFERENCE / np.linalg.norm(REFERENCE)
    u = rng.normal(size=(4, 3)) + 1.5 * up
    u /= np.linalg.norm(u, axis=1)[:, None]
    sat = REFERENCE + 2.2e7 * u
    return sat, np.linalg.norm(sat - REFERENCE, axis=1) + 100.0


@pytest.mark.parametrize("tiny", [1e-10, 1e-16, 1e-30, 1e-300])
def test_four_satellites_with_one_tiny_weight_solve(tiny):
    """With exactly 4 satellites the fix is exact whatever the weights: a relative weight of
    1e-10 was 'degenerate_geometry' (Bancroft's weighted system looked singular), 1e-16 also
    from a prior x0 (the Gauss-Newton step's screen)."""
    sat, rho = _four()
    w = np.array([1.0, 1.0, 1.0, tiny])
    for x0 in (None, REFERENCE + 1e3):
        fix = solve_position(sat, rho, weights=w, x0=x0)
        assert fix.reason == ""
        np.testing.assert_allclose(fix.position, REFERENCE, atol=1e-5)
        np.testing.assert_allclose(fix.clock_bias, 100.0, atol=1e-5)
        ref = solve_position(sat, rho, x0=x0)
        np.testing.assert_allclose(fix.position, ref.position, atol=1e-6)
        assert fix.dop.gdop == pytest.approx(ref.dop.gdop, rel=1e-12)


def _epoch(obs, keep, blunders):
    """Epoch 0 with only the satellites ``keep`` (names) observed, C1 blunders added (m)."""
    cols = [obs.satellites.index(s) for s in keep]
    mask = np.zeros(len(obs.satellites), bool)
    mask[cols] = True
    data = {k: np.where(mask, v[:1], np.nan) for k, v in obs.data.items()}
    for name, b in blunders.items():
        data["C1"][0, obs.satellites.index(name)] += b
    return dataclasses.replace(
        obs, week=obs.week[:1], tow=obs.tow[:1], flags=obs.flags[:1], data=data
    )


FIVE = ["G07", "G08", "G11", "G19", "G20"]  # above the 10° mask in epoch 0 (G03 below it)


@pytest.mark.parametrize("bad", FIVE)
def test_raim_never_keeps_an_exclusion_that_leaves_four(obs, nav, bad):
    """5 satellites above the mask and G03 below it (6 observed, so RAIM runs), 150 m on one:
    every exclusion leaves 4, which fit exactly and pass, and the first column's was kept
    (G08 'excluded' for a blunder on G19: success, 226 m off). RTKLIB's raim_fde needs 5
    after the exclusion; the epoch fails."""
    fix = spp(_epoch(obs, [*FIVE, "G03"], {bad: 150.0}), nav, raim=True)
    assert fix.reason[0] == "residual_test" and not fix.excluded.any()
    assert np.isnan(fix.position).all()


@pytest.mark.parametrize("bad", FIVE)
def test_raim_with_six_above_the_mask_removes_the_blunder(obs, nav, bad):
    fix = spp(_epoch(obs, [*FIVE, "G24", "G03"], {bad: 150.0}), nav, raim=True)
    assert fix.reason[0] == ""
    assert [obs.satellites[j] for j in np.flatnonzero(fix.excluded[0])] == [bad]
    assert np.linalg.norm(fix.position[0] - REFERENCE) < 10.0


@pytest.mark.parametrize("blunder", [100.0, 150.0, 1e3])
def test_blunder_that_drags_the_iterate_below_the_model_is_a_residual_test(obs, nav, blunder):
    """5 satellites, a blunder on G11 (69°, near the zenith) moves the iterate more than 170 m
    down, below Saastamoinen's −100 m: it was 'outside_atmosphere_model', which says the
    receiver is outside (and points to tropo=None); a fix without the troposphere fails too,
    so it is the blunder's residual test."""
    for raim in (False, True):
        fix = spp(_epoch(obs, FIVE, {"G11": blunder}), nav, raim=raim)
        assert fix.reason[0] == "residual_test"
    assert spp(_epoch(obs, FIVE, {}), nav).reason[0] == ""


def test_a_receiver_on_the_dead_sea_shore_gets_a_fix(nav):
    """h = -410 m on the ellipsoid, the lowest land: Saastamoinen's domain ended at RTKLIB's
    -100 m, so every epoch was 'outside_atmosphere_model'."""
    from posekit.geodesy import ecef_from_geodetic
    from posekit.gnss.simulate import simulate

    x = ecef_from_geodetic([31.5, 35.5, -410.0], degrees=True)
    o = simulate(nav, x, np.full(3, 1316), 518400.0 + 30.0 * np.arange(3), tropo=False)
    assert spp(o, nav, tropo=None).success.all()  # the geometry is fine
    assert spp(o, nav).success.all()


@pytest.mark.parametrize(
    ("field", "value"),
    [("e", 1.5), ("e", -0.1), ("sqrt_a", -5153.6), ("sqrt_a", 0.0), ("m0", np.inf),
     ("af0", np.inf), ("omega", np.nan)],
)  # fmt: skip
def test_a_corrupt_broadcast_record_is_never_chosen(obs, nav, clean, field, value):
    """A record that gives no satellite (a bit error in the receiver's decoding): e = 1.5 made
    every one of the 120 epochs fail as 'not_finite' (with numpy's RuntimeWarning), a negative
    sqrt_a every epoch 'residual_test'; now select skips it (the neighbouring record of that
    satellite serves, as a missing record would)."""
    from posekit.gnss import select
    from posekit.gnss.ephemeris import satellite_state, usable_records

    j = obs.satellites.index("G07")
    idx = select(nav, obs.prn, obs.week, obs.tow)
    rec = np.unique(idx[:, j])
    data = {k: v.copy() for k, v in nav.data.items()}
    data[field][rec] = value
    bad = dataclasses.replace(nav, data=data)
    assert not usable_records(bad)[rec].any() and usable_records(nav).all()
    got = select(bad, obs.prn, obs.week, obs.tow)
    assert not np.isin(got, rec).any()
    np.testing.assert_array_equal(np.delete(got, j, 1), np.delete(idx, j, 1))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fix = spp(obs, bad)
        state = satellite_state(bad, np.full(3, rec[0]), obs.week[:3], obs.tow[:3])
    assert fix.success.all()
    assert np.linalg.norm(fix.position - clean.position, axis=-1).max() < 5.0
    assert state.position.shape == (3, 3)  # whatever it is, without warnings


def test_the_result_does_not_share_the_observations_time_arrays(obs, nav):
    """fix.week and fix.tow were obs.week and obs.tow themselves: shifting the result's times
    in place shifted the observations' (and every later fix from them)."""
    mine = dataclasses.replace(obs, week=obs.week.copy(), tow=obs.tow.copy())  # not the fixture's
    fix = spp(mine, nav)
    assert not np.shares_memory(fix.tow, mine.tow) and not np.shares_memory(fix.week, mine.week)
    fix.tow[:] = 0.0
    np.testing.assert_array_equal(mine.tow, obs.tow)


@pytest.mark.parametrize(
    ("f1", "f2", "message"),
    [(1.0, 1.0, "two different frequencies"), (0.0, 1.0, "f1 as a finite frequency > 0"),
     (-1.0, 2.0, "f1 as a finite frequency > 0"), (1.0, float("nan"), "f2 as a finite"),
     ("a", 1.0, "f1 as a frequency in Hz"), (1.0, True, "f2 as a frequency in Hz")],
)  # fmt: skip
def test_iono_free_refuses_frequencies_that_make_no_combination(f1, f2, message):
    """f1 = f2 divided by zero (numpy's RuntimeWarning, inf), f1 = 0 or < 0 gave a finite
    number, a text frequency numpy's TypeError."""
    from posekit.errors import InputError
    from posekit.gnss import iono_free

    with pytest.raises(InputError, match=message):
        iono_free(2e7, 2e7 + 5.0, f1, f2)


def test_iono_free_of_l1_l2_and_l1_l5():
    from posekit.gnss import F_L1, F_L2, iono_free

    g = (F_L1 / F_L2) ** 2  # a delay I on L1 is g I on L2: the combination removes it
    assert iono_free(2e7 + 5.0, 2e7 + 5.0 * g) == pytest.approx(2e7, abs=1e-7)
    f5 = 1176.45e6
    assert iono_free(2e7 + 3.0, 2e7 + 3.0 * (F_L1 / f5) ** 2, F_L1, f5) == pytest.approx(
        2e7, abs=1e-7
    )
