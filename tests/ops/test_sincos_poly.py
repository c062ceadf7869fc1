"""``posekit.ops._scalar_trig.sincos_poly``: the libm-free sine and cosine of the compiled chain
FK, against mpmath (within 1 ulp of the exact values), libm (1 ulp), its range and the
compiled loop (the same bits: no libm inside, so on every CPU)."""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fast_helpers import compiled_kernels
from posekit.ops._scalar_trig import SINCOS_POLY_MAX, sincos_poly

mp.mp.prec = 160
compiled = compiled_kernels("chain_fk")  # autouse: the compiled chain kernels loaded


def _ulps(got: float, exact: mp.mpf) -> float:
    e = float(exact)
    return float(abs(mp.mpf(got) - exact)) / math.ulp(e if e != 0.0 else 5e-324)


def _worst(xs) -> tuple[float, float]:
    ws, wc = 0.0, 0.0
    for x in map(float, xs):
        s, c, ok = sincos_poly(x)
        assert ok, x
        ws = max(ws, _ulps(s, mp.sin(mp.mpf(x))))
        wc = max(wc, _ulps(c, mp.cos(mp.mpf(x))))
    return ws, wc


def _samples() -> np.ndarray:
    rng = np.random.default_rng(20261218)
    k = rng.integers(-6000, 6000, 1500)
    near = np.pi / 2 * k  # the doubles nearest k π/2, and a few ulp around them
    steps = rng.integers(-3, 4, 1500)
    near = near + steps * np.spacing(near)
    return np.concatenate(
        [
            rng.uniform(-7.0, 7.0, 3000),  # joint angles
            rng.uniform(-SINCOS_POLY_MAX, SINCOS_POLY_MAX, 1500),
            near,
            np.pi / 4 * rng.integers(-40, 41, 300) + rng.normal(size=300) * 1e-15,  # quadrant edges
            10.0 ** rng.uniform(-320, 0, 600) * rng.choice([-1.0, 1.0], 600),  # tiny, subnormal
            [SINCOS_POLY_MAX, -SINCOS_POLY_MAX, np.pi, -np.pi, np.pi / 2, 5e-324, 1e-8],
        ]
    )


def test_within_one_ulp_of_the_exact_values():
    ws, wc = _worst(_samples())
    assert ws <= 1.0 and wc <= 1.0  # measured 0.71 and 0.74


@settings(max_examples=300, deadline=None)
@given(st.floats(-SINCOS_POLY_MAX, SINCOS_POLY_MAX, allow_nan=False))
def test_within_one_ulp_anywhere_in_range(x):
    ws, wc = _worst([x])
    assert ws <= 1.0 and wc <= 1.0


def test_within_one_ulp_of_libm():
    for x in map(float, _samples()):
        s, c, _ = sincos_poly(x)
        assert abs(s - math.sin(x)) <= math.ulp(math.sin(x) or 5e-324), x
        assert abs(c - math.cos(x)) <= math.ulp(math.cos(x) or 5e-324), x


def test_signed_zero_and_exact_values():
    assert math.copysign(1.0, sincos_poly(-0.0)[0]) == -1.0
    assert sincos_poly(0.0) == (0.0, 1.0, True) and sincos_poly(-0.0)[1] == 1.0
    assert sincos_poly(5e-324)[:2] == (5e-324, 1.0)  # sin x = x below 1e-8 (rounded)


@pytest.mark.parametrize("x", [math.nan, math.inf, -math.inf, 1e4 + 1e-9, -2e4, 1e300])
def test_outside_the_range_asks_libm(x):
    assert sincos_poly(x)[2] is False


def test_odd_and_even():
    for x in map(float, _samples()[:2000]):
        s, c, _ = sincos_poly(x)
        ms, mc, _ = sincos_poly(-x)
        assert ms == -s and mc == c


def test_compiled_loop_has_the_python_bits():
    """The compiled loop (:func:`posekit._fast._chain_frame.sincos_rows`, SIMD) gives the Python
    formula's bits: plain +, −, × with no libm, the same on every CPU (numba contracts no
    multiply-add without fastmath)."""
    from posekit._fast import _chain_frame

    t = np.concatenate([_samples(), [1e5, np.nan, np.inf]])
    s, c = np.empty_like(t), np.empty_like(t)
    assert _chain_frame.sincos_rows(t, s, c) == 3
    for i, x in enumerate(t[:-3].tolist()):
        ps, pc, _ = sincos_poly(x)
        assert s[i].tobytes() == np.float64(ps).tobytes() and c[i] == pc, x
