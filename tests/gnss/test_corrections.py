"""Atmosphere models vs RTKLIB's published unit-test values, iono-free, Sagnac rotation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from posekit import InputError
from posekit.gnss import F_L1, F_L2, iono_free, klobuchar_delay, saastamoinen_delay, sagnac_rotate
from posekit.gnss.ephemeris import OMEGA_E

# RTKLIB test/utest/t_atmos.c (T. Takasu): ionmodel() and tropmodel() reference values.
ION = [0.2e-7, -0.8e-8, -0.5e-7, 0.1e-6, 0.2e6, 0.2e6, -0.1e6, -0.1e7]
T1, T2, T3 = 2 * 86400 + 3600, 2 * 86400 + 13 * 3600, 2 * 86400 + 22 * 3600  # 2007-01-16 (Tue)
P1, P2, P3 = [35, 140, 100.0], [-80, -170, 1000.0], [10, 30, 0.0]
A1, A2, A3, A4 = [60, 75], [190, 3], [350, 60], [0, 90]
KLOBUCHAR = [
    (T1, P1, A1, 6.73590532099438),
    (T1, P2, A1, 3.56895382197387),
    (T1, P3, A1, 3.80716435655161),
    (T2, P1, A1, 5.21796954585452),
    (T3, P1, A1, 5.90190539264777),
    (T1, P1, A2, 21.6345415123632),
    (T1, P1, A3, 7.33844278822561),
    (T1, P1, A4, 6.58339711400694),
]
SAASTAMOINEN = [(P1, 75, 2.44799870144088), (P1, 3, 45.1808916506163), (P2, 75, 2.17295817298152)]


@pytest.mark.parametrize(("tow", "llh", "azel", "ref"), KLOBUCHAR)
def test_klobuchar_reproduces_rtklib(tow, llh, azel, ref):
    assert abs(klobuchar_delay(ION, tow, llh, azel, degrees=True) - ref) < 1e-8


def test_klobuchar_batched_equals_one_by_one():
    tow = np.array([c[0] for c in KLOBUCHAR], float)
    llh = np.array([c[1] for c in KLOBUCHAR], float)
    azel = np.array([c[2] for c in KLOBUCHAR], float)
    ref = np.array([c[3] for c in KLOBUCHAR])
    np.testing.assert_allclose(klobuchar_delay(ION, tow, llh, azel, degrees=True), ref, atol=1e-8)
    rad = klobuchar_delay(ION, tow, np.deg2rad(llh) * [1, 1, 0] + llh * [0, 0, 1], np.deg2rad(azel))
    np.testing.assert_allclose(rad, ref, atol=1e-8)


def test_klobuchar_night_floor_and_domain():
    # with zero amplitude the model is its night-time 5 ns times the slant factor
    zero = [0.0] * 4 + [72000.0, 0.0, 0.0, 0.0]
    el = np.deg2rad(30.0)
    slant = 1 + 16 * (0.53 - el / np.pi) ** 3
    assert klobuchar_delay(zero, 0.0, [0.5, 2.0, 0.0], [1.0, el]) == pytest.approx(
        299792458.0 * 5e-9 * slant, rel=1e-15
    )
    assert np.isnan(klobuchar_delay(ION, T1, P1, [60, -1], degrees=True))
    with pytest.raises(InputError, match=r"ion of shape \(\.\.\., 8\), got \(7,\)"):
        klobuchar_delay(ION[:7], T1, P1, A1, degrees=True)


@pytest.mark.parametrize(("llh", "el", "ref"), SAASTAMOINEN)
def test_saastamoinen_reproduces_rtklib(llh, el, ref):
    assert abs(saastamoinen_delay(llh, el, degrees=True) - ref) < 1e-8


def test_saastamoinen_domain_is_nan_not_a_number_invented():
    assert np.isnan(saastamoinen_delay(P1, -10, degrees=True))  # below the horizon
    assert np.isnan(saastamoinen_delay([-80, -170, 1e5], 75, degrees=True))  # above the model
    assert np.isnan(saastamoinen_delay([-80, -170, -501.0], 75, degrees=True))  # below all land


@pytest.mark.parametrize("h", [-1.0, -100.0, -410.0, -500.0])
def test_saastamoinen_counts_heights_below_zero_as_zero_down_to_the_dead_sea(h):
    """RTKLIB's clamp (h < 0 as 0) over the whole domain, now down to -500 m (RTKLIB: -100 m),
    on both paths: the compiled twin in ops._gnss takes the same heights."""
    from posekit.ops._gnss import saastamoinen_zenith

    at_zero = saastamoinen_delay([31.5, 35.5, 0.0], 40.0, degrees=True)
    assert saastamoinen_delay([31.5, 35.5, h], 40.0, degrees=True) == at_zero
    assert saastamoinen_zenith(np.radians(31.5), h, 0.7) == saastamoinen_zenith(
        np.radians(31.5), 0.0, 0.7
    )
    assert np.isnan(saastamoinen_zenith(0.5, -501.0, 0.7))
    assert np.isnan(saastamoinen_delay([np.nan, 0, 0], 0.5))
    with pytest.raises(InputError, match="humidity"):
        saastamoinen_delay(P1, 0.5, humidity=1.5)


@given(st.floats(0.05, np.pi / 2), st.floats(-1.4, 1.4), st.floats(0, 3000))
def test_saastamoinen_zenith_delay_times_one_over_sin(el, lat, h):
    zenith = saastamoinen_delay([lat, 0.0, h], np.pi / 2)
    assert 1.5 < zenith < 2.6  # ~2.3 m at sea level
    assert saastamoinen_delay([lat, 0.0, h], el) == pytest.approx(zenith / np.sin(el), rel=1e-12)


def test_iono_free_removes_a_first_order_delay():
    rng = np.random.default_rng(5)
    rho = rng.uniform(2e7, 2.5e7, 50)
    i1 = rng.uniform(0, 30, 50)  # L1 delay; L2's is (f1/f2)² larger
    p1, p2 = rho + i1, rho + i1 * (F_L1 / F_L2) ** 2
    np.testing.assert_allclose(iono_free(p1, p2), rho, rtol=0, atol=1e-7)
    g = (F_L1 / F_L2) ** 2
    assert iono_free(1.0, 0.0) == pytest.approx(g / (g - 1))  # 2.546 × P1 − 1.546 × P2
    assert np.isnan(iono_free(np.nan, 1.0))


def test_sagnac_rotation():
    s = np.array([[2.0e7, 1.0e7, 5.0e6], [-1.5e7, 2.1e7, -3e6]])
    tau = np.array([0.07, 0.08])
    r = sagnac_rotate(s, tau)
    th = OMEGA_E * tau
    ref = np.stack(
        [
            np.cos(th) * s[:, 0] + np.sin(th) * s[:, 1],
            -np.sin(th) * s[:, 0] + np.cos(th) * s[:, 1],
            s[:, 2],
        ],
        axis=-1,
    )
    np.testing.assert_allclose(r, ref, rtol=0, atol=1e-8)
    np.testing.assert_allclose(np.linalg.norm(r, axis=-1), np.linalg.norm(s, axis=-1), rtol=1e-15)
    # to first order the familiar x + Ω̇e τ y, y − Ω̇e τ x (~100 m here)
    np.testing.assert_allclose(r[:, 0] - s[:, 0], th * s[:, 1], atol=1e-3)
    before = s.copy()
    sagnac_rotate(s, tau)
    np.testing.assert_array_equal(s, before)
