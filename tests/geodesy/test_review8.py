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


@pytest.mark.parametrize("n", [3, 40_000])  # one block, and a refusal in the second block
def test_a_refused_latitude_names_its_point(n):
    # before: ecef_from_geodetic's LatitudeError had index None (the local frames' had it), so
    # `posekit geo llh 0 0 0 91 0 0` could not say which point
    import numpy as np

    from posekit.errors import LatitudeError
    from posekit.geodesy import ecef_from_geodetic

    llh = np.zeros((n, 3))
    bad = n - 2
    llh[bad, 0], llh[-1, 0] = 95.0, 96.0
    with pytest.raises(LatitudeError) as info:
        ecef_from_geodetic(llh, degrees=True)
    assert info.value.index == (bad,) and info.value.value == 95.0
    assert f"got 95.0 (degrees) at index {bad};" in str(info.value)  # as the local frames say
    with pytest.raises(LatitudeError) as info:
        ecef_from_geodetic(llh.reshape(-1, 1, 3)[-3:].reshape(1, 3, 3), degrees=True)
    assert info.value.index == (0, 1)
    assert "at index (0, 1);" in str(info.value)
    with pytest.raises(LatitudeError) as info:
        ecef_from_geodetic([95.0, 0.0, 0.0], degrees=True)
    assert info.value.index is None  # one point: nothing to name
    assert "at index" not in str(info.value)


def test_cli_names_the_refused_item(capsys):
    from posekit.cli.main import main

    assert main(["geo", "llh", "0", "0", "0", "91", "0", "0", "--to", "ecef"]) == 1
    assert "(item 2)" in capsys.readouterr().err
