"""Wrong input to the GNSS time and orbit functions: a posekit error naming the argument,
never a NaN result, a silently truncated number, numpy's broadcast error or a RuntimeWarning
(session 15, lens: every public function against wrong input)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from posekit import gnss
from posekit.errors import InputError
from posekit.gnss.time import whole_numbers

OMEGA_E = 7.2921151467e-5


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: gnss.wrap_half_week(None), "dt"),  # was NaN
        (lambda: gnss.seconds_between(2200, None, 2199, 0.0), "tow"),  # was NaN
        (lambda: gnss.seconds_between(2200, 1.0, 2199, "x"), "tow0"),  # numpy's ValueError
        (lambda: gnss.seconds_between(2200, 1j, 2199, 0.0), "tow"),  # a ComplexWarning
        (lambda: gnss.full_week(37, None), "reference_week"),  # int()'s TypeError
        (lambda: gnss.full_week(37, 2083.9), "reference_week"),  # truncated to 2083
        (lambda: gnss.full_week(37, np.nan), "reference_week"),  # a RuntimeWarning
        (lambda: gnss.full_week(37, True), "reference_week"),  # was week 1
        (lambda: gnss.gps_from_calendar(2020, 5, 17, np.inf), "hour"),  # a RuntimeWarning
        (lambda: gnss.gps_from_calendar(2020, None, 17), "month"),
        (lambda: gnss.kepler(None, 0.01), "M"),  # numpy's ufunc message
        (lambda: gnss.kepler(0.5, {"e": 0.01}), "e"),
        (lambda: gnss.kepler(0.5 + 0.1j, 0.01), "M"),  # a complex E came back
        (lambda: gnss.kepler("0.5", 0.01), "M"),
    ],
)
def test_wrong_input_names_the_argument(call, name):
    with pytest.raises((InputError, TypeError)) as info:
        call()
    assert name in str(info.value)


@pytest.mark.parametrize(
    "call",
    [
        lambda: gnss.seconds_between([2200, 2201], 1.0, 2199, [1.0, 2.0, 3.0]),
        lambda: gnss.full_week([37, 1], [2083, 2083, 2083]),
    ],
)
def test_batches_that_do_not_broadcast_are_named(call):
    with pytest.raises(InputError, match="broadcast"):
        call()


@pytest.mark.parametrize(
    "week10",
    [37, 37.0, np.float16(37), np.array(37.0, ">f8"), np.array(37, dtype=object), np.int8(37)],
)
def test_full_week_takes_a_whole_week_of_any_real_dtype(week10):
    # float 37.0, float16 and big-endian were refused as "not a 10-bit week number"
    assert gnss.full_week(week10, 2083) == 2085  # the docstring's example
    assert gnss.full_week(week10, 2083).dtype == np.int64


def test_full_week_of_an_empty_batch_is_empty():
    out = gnss.full_week(np.zeros(0, np.int64), 2083)
    assert out.shape == (0,) and out.dtype == np.int64


@pytest.mark.parametrize("bad", [np.float16(3.0), np.float16(np.inf), np.array([1.0, np.inf])])
@pytest.mark.filterwarnings("error")
def test_whole_numbers_float16_and_inf_without_warning(bad):
    if np.all(np.isfinite(bad)):
        assert whole_numbers(bad, "w") == 3  # 2^62 overflowed float16 in the range check
    else:
        with pytest.raises(InputError, match="w as whole numbers"):
            whole_numbers(bad, "w")


def test_whole_numbers_object_arrays_of_ints_are_numbers():
    np.testing.assert_array_equal(whole_numbers(np.array([3, 4], dtype=object), "prn"), [3, 4])
    with pytest.raises(TypeError, match="prn"):
        whole_numbers(np.array([3, True], dtype=object), "prn")
    with pytest.raises(InputError, match="prn"):
        whole_numbers([3, [4]], "prn")  # ragged: numpy's inhomogeneous ValueError before


def test_gps_from_calendar_object_columns_and_reference():
    # 2020-05-17 03:04:05.5 GPS: week 2106, Sunday, tow 3·3600 + 4·60 + 5.5 (a week start)
    week, tow = gnss.gps_from_calendar(np.array([2020], dtype=object), 5, 17.0, 3, 4, 5.5)
    assert week.tolist() == [2106] and tow.tolist() == [11045.5]


@settings(max_examples=40, deadline=None)
@given(
    tau=st.floats(-0.2, 0.2, allow_nan=False),
    xyz=st.lists(st.floats(-3e7, 3e7, allow_nan=False), min_size=3, max_size=3),
)
def test_sagnac_one_satellite_equals_the_batch_and_the_formula(tau, xyz):
    s = np.array(xyz)
    one = gnss.sagnac_rotate(s, tau)
    batch = gnss.sagnac_rotate(s[None], [tau])[0]
    th = OMEGA_E * tau
    ref = np.array(
        [np.cos(th) * s[0] + np.sin(th) * s[1], np.cos(th) * s[1] - np.sin(th) * s[0], s[2]]
    )
    assert one.shape == (3,) and one.dtype == np.float64
    np.testing.assert_allclose(one, batch, rtol=1e-15, atol=1e-8)
    np.testing.assert_allclose(one, ref, rtol=1e-14, atol=1e-7)


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("batch", [False, True])
def test_sagnac_infinite_position_is_nan_not_a_warning(batch):
    s = np.array([np.inf, np.inf, 1.0])
    out = gnss.sagnac_rotate(s[None] if batch else s, [0.07] if batch else 0.07)
    out = out[0] if batch else out
    assert np.isnan(out[1]) and out[2] == 1.0  # inf − inf: NaN, RuntimeWarning before


@pytest.mark.filterwarnings("error")
def test_kepler_keeps_float64_and_nan():
    E = gnss.kepler(np.array([0.5, np.nan], dtype=np.float32), np.float16(0.01))
    assert E.dtype == np.float64 and np.isnan(E[1])
    e = float(np.float16(0.01))  # the eccentricity float16 holds
    np.testing.assert_allclose(E[0] - e * np.sin(E[0]), 0.5, rtol=1e-14)
