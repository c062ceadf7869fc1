"""Review 12 (revgeo): defects found by an adversarial review of the GNSS part, each pinned by a
test that failed before its fix."""

from __future__ import annotations

import numpy as np
import pytest

from fast_helpers import compiled_kernels, on_path
from posekit import InputError
from posekit.gnss import read_nav, solve_position
from posekit.gnss.simulate import simulate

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


@pytest.fixture(scope="module")
def nav():
    from gnss_helpers import NAV  # the 0759 navigation file

    return read_nav(NAV)


RECEIVER = np.array([-3976219.5082, 3382372.5671, 3652512.9849])  # GEONET 0759


@pytest.mark.parametrize(
    ("args", "kw", "match"),
    [
        ((RECEIVER, [1316.5], [518400.0]), {}, "week as whole numbers"),  # was week 1316
        ((RECEIVER[:2], [1316], [518400.0]), {}, "expected receiver of shape"),  # numpy's reshape
        ((RECEIVER, [1316], [518400.0]), {"clock_bias": [1.0, 2.0]}, "clock_bias"),
        ((RECEIVER, [1316], [518400.0]), {"elevation_mask": np.nan}, "elevation_mask"),
        ((RECEIVER, [1316], [518400.0]), {"noise": -1.0}, "noise"),
        ((RECEIVER, [1316], [518400.0]), {"prn": [3.5]}, "prn as whole numbers"),
    ],
)
def test_simulate_refuses_what_it_would_have_cast_or_crashed_on(nav, args, kw, match):
    # before: a fractional week was truncated, a 2-vector receiver was numpy's bare
    # 'cannot reshape', a clock bias per epoch of the wrong length numpy's broadcast
    # ValueError, a NaN mask hid every satellite, a negative noise was taken
    with pytest.raises(InputError, match=match):
        simulate(nav, *args, **kw)


def test_simulate_time_tags_stay_within_the_week(nav):
    # the time tags are the receive times plus the clock bias: near the end of a week a tag
    # of 604800.0 or more belongs to the next week (tow in [0, 604800))
    bias = 0.1 * 299792458.0  # 0.1 s of receiver clock, in metres
    tow = np.array([518400.0, 604799.95])
    obs = simulate(nav, RECEIVER, [1316, 1316], tow, clock_bias=bias)
    assert np.all((obs.tow >= 0.0) & (obs.tow < 604800.0))
    np.testing.assert_array_equal(obs.week, [1316, 1317])
    ahead = (obs.week - 1316) * 604800.0 + (obs.tow - tow)
    np.testing.assert_allclose(ahead, 0.1, rtol=0, atol=1e-9)


ION = np.array([0.1118e-07, -0.7451e-08, -0.5961e-07, 0.1192e-06,
                0.1167e06, -0.2294e06, -0.1311e06, 0.1049e07])  # fmt: skip


@pytest.mark.parametrize(
    ("tow", "llh", "azel"),
    [
        (np.nan, [0.6, 2.4, 0.0], [1.0, 0.5]),  # was the night-time 5 ns x slant: finite
        (np.inf, [0.6, 2.4, 0.0], [1.0, 0.5]),  # was numpy's 'invalid value' warning too
        (3600.0, [np.nan, 2.4, 0.0], [1.0, 0.5]),
        (3600.0, [-np.inf, 2.4, 0.0], [1.0, 0.5]),
        (3600.0, [0.6, np.nan, 0.0], [1.0, 0.5]),
        (3600.0, [0.6, 2.4, 0.0], [np.nan, 0.5]),
        (3600.0, [0.6, 2.4, 0.0], [np.inf, 0.5]),
        (3600.0, [0.6, 2.4, 0.0], [1.0, np.inf]),  # was -inf
        (3600.0, [0.6, 2.4, 0.0], [1.0, 1e300]),  # was an overflow warning and -inf
        (3600.0, [0.6, 2.4, 0.0], [1.0, 2.0]),  # an elevation beyond 90°: a finite number
        (3600.0, [2.0, 2.4, 0.0], [1.0, 0.5]),  # a latitude beyond 90°: a finite number
    ],
)
def test_klobuchar_is_nan_outside_its_domain_and_for_nan_input(tow, llh, azel):
    import warnings

    from posekit.gnss import klobuchar_delay

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isnan(klobuchar_delay(ION, tow, llh, azel))
        batch = klobuchar_delay(ION, [tow, 3600.0], [llh, [0.6, 2.4, 0.0]], [azel, [1.0, 0.5]])
    assert np.isnan(batch[0]) and np.isfinite(batch[1])
    assert klobuchar_delay(ION, 3600.0, [90.0, 0.0, 0.0], [0.0, 90.0], degrees=True) > 0


@pytest.mark.parametrize(
    ("llh", "el"),
    [
        ([0.6, 2.4, 100.0], np.inf),  # was numpy's 'invalid value in sin' warning
        ([0.6, 2.4, 100.0], 1e300),  # was -2.93 m: a negative delay
        ([0.6, 2.4, 100.0], 2.0),  # an elevation beyond 90°: 2.6 m as if it were 65°
        ([2.0, 2.4, 100.0], 0.5),  # a latitude beyond 90°
        ([np.inf, 2.4, 100.0], 0.5),
    ],
)
def test_saastamoinen_is_nan_outside_its_domain(llh, el):
    import warnings

    from posekit.gnss import saastamoinen_delay

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isnan(saastamoinen_delay(llh, el))
    zenith = saastamoinen_delay([np.pi / 2, 0.0, 0.0], np.pi / 2)  # the pole's zenith: defined
    assert 2.0 < zenith < 2.6


def test_sagnac_of_an_infinite_travel_time_is_nan_without_a_warning():
    import warnings

    from posekit.gnss import sagnac_rotate

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # was numpy's 'invalid value encountered in cos'
        out = sagnac_rotate([[2e7, 1e7, 3e6], [2e7, 1e7, 3e6]], [np.inf, 0.07])
    assert np.isnan(out[0, :2]).all() and out[0, 2] == 3e6
    assert np.isfinite(out[1]).all()
