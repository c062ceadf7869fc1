"""Session 8's defect hunt in geodesy/ellipsoid.py and geodesy/ecef.py: regression tests."""

from __future__ import annotations

import math

import pytest

from posekit.errors import InputError
from posekit.geodesy import Ellipsoid


@pytest.mark.parametrize("a", [0.0, -0.0, -1.0, math.inf, math.nan])
def test_from_axes_refuses_a_bad_semi_major_axis_as_input_error(a):
    # before: from_axes(0, 1) raised ZeroDivisionError from (a - b) / a
    with pytest.raises(InputError, match="semi-major axis a"):
        Ellipsoid.from_axes(a, 1.0)


@pytest.mark.parametrize("inv_f", [0.5, 1.0, 0.25])
def test_from_inverse_flattening_names_the_inverse_flattening(inv_f):
    # before: "expected a finite flattening f < 1, got 2.0" for inv_f = 0.5 (a value never typed)
    with pytest.raises(InputError, match=r"1/f .*got " + repr(inv_f)):
        Ellipsoid.from_inverse_flattening(6378137.0, inv_f)


def test_from_axes_and_inverse_flattening_still_agree():
    a, b = 3396190.0, 3376200.0  # Mars (IAU 2015): 1/f = 169.8944472236118
    assert Ellipsoid.from_axes(a, b).f == pytest.approx(1 / 169.8944472236118, rel=1e-13)
    assert Ellipsoid.from_inverse_flattening(a, math.inf).f == 0.0
