"""Published test vectors (reference notes §3), each checked at its printed precision.

A value printed with d decimals must agree within one unit of its last digit (some sources
truncate rather than round), plus 1e-15 relative for the float64 rounding of the input.
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit.geodesy import (
    GRS80,
    WGS84,
    Ellipsoid,
    ecef_from_geodetic,
    enu_from_ecef,
    enu_from_geodetic,
    geodetic_from_aer,
    geodetic_from_ecef,
    geodetic_from_enu,
)

A, B = WGS84.a, WGS84.b


def printed(got, *expected: str | float, atol: float = 0.0) -> None:
    """``got`` equals each printed value within one unit of its last printed digit (+ atol)."""
    got = np.atleast_1d(np.asarray(got, float))
    assert got.shape == (len(expected),)
    for g, e in zip(got, expected, strict=True):
        if isinstance(e, str):
            decimals = len(e.split(".")[1]) if "." in e else 0
            tol = 10.0**-decimals + 1e-15 * abs(float(e)) + atol
            assert abs(g - float(e)) <= tol, f"{g!r} != {e} (±{tol:.1e})"
        else:  # an exact value
            assert g == e, f"{g!r} != {e!r}"


def geo(xyz, **kw):
    return geodetic_from_ecef(xyz, degrees=True, **kw)


def fwd(llh, **kw):
    return ecef_from_geodetic(llh, degrees=True, **kw)


def test_1_2_everest():  # geographiclib example-Geocentric.cpp (mp / GL long double)
    printed(fwd([27.99, 86.93, 8820]), "302271.432714", "5635928.367499", "2979666.134903")
    printed(geo([302e3, 5636e3, 2980e3]), "27.992415475195", "86.932790431928", "9027.026651256")


def test_3_4_cartconvert():  # geographiclib man/CartConvert.pod
    printed(fwd([33.3, 44.4, 6000]), "3816209.604493", "3737108.550254", "3485109.572568")
    enu = enu_from_geodetic([33.3, 44.4, 6000], [33, 44, 20], degrees=True)
    printed(enu, "37288.973197", "33374.294947", "5783.646616")


def test_5_central_region():  # CartConvert.pod, inside the evolute
    printed(geo([30000, 30000, 0]), "6.483499053703", "45", "-6335709.725658648")


def test_6_7_other_flattenings():  # geographiclib tests/CMakeLists.txt (oblate 1/100, prolate)
    oblate = Ellipsoid.from_inverse_flattening(6.4e6, 100)
    got = geo([10e3, 0, 1e3], ellipsoid=oblate)
    printed(got[[0, 2]], "85.57", "-6334614.")
    prolate = Ellipsoid.from_inverse_flattening(6.4e6, -100)
    got = geo([1e3, 0, 10e3], ellipsoid=prolate)
    printed(got[[0, 2]], "4.42", "-6398614.")
    assert got[1] == 0.0


def test_8_9_paris_calais():  # geographiclib example-LocalCartesian.cpp
    paris = [48 + 50 / 60, 2 + 20 / 60, 0]
    enu = enu_from_geodetic([50.9, 1.8, 0], paris, degrees=True)
    printed(enu, "-37518.639041", "229949.653451", "-4260.428647")
    llh = geodetic_from_enu([-38e3, 230e3, -4e3], paris, degrees=True)
    # the height went ENU -> ECEF -> geodetic: round-off of a few nm is allowed (notes: 5e-9 m)
    printed(llh[:2], "50.900336422", "1.793175675")
    printed(llh[2:], "264.915191628", atol=5e-9)


@pytest.mark.parametrize(
    ("lon_lat_h", "xyz"),
    [
        ((0, 0, 0), (6378137, 0, 0)),
        ((0, 90, 0), (0, 0, 6356752.314140347)),
        ((0, -90, 0), (0, 0, -6356752.314140347)),
        ((90, 0, 0), (0, 6378137, 0)),
        ((-90, 0, 0), (0, -6378137, 0)),
        ((180, 0, 0), (-6378137, 0, 0)),
        ((-180, 0, 0), (-6378137, 0, 0)),
        ((0, 0, -6378137), (0, 0, 0)),  # "Center of Earth!"
        ((0, 90, -GRS80.b), (0, 0, 0)),  # PROJ writes -6356752.314140347 (its b)
    ],
)
def test_10_11_proj_gie_cardinal_points_are_exact(lon_lat_h, xyz):
    """PROJ more_builtins.gie (GRS80, lon-lat order, tol 0.001 mm), and exact zeros.

    PROJ's b = 6356752.314140347 is GRS80's conventional value; b from the defining 1/f =
    298.257222101 is 6356752.3141403558 (mpmath), which posekit returns (off by 9 nm).
    """
    lon, lat, h = lon_lat_h
    got = fwd([lat, lon, h], ellipsoid=GRS80)
    assert np.max(np.abs(got - np.array(xyz, float))) <= 1e-5  # 0.001 mm as the gie file
    if abs(lat) == 90 and h == 0:
        assert got[2] == np.copysign(GRS80.b, lat)
    zero = np.array(xyz, float) == 0
    assert np.all(got[zero] == 0.0)  # exact zeros, not 7.8e-10 m


def test_12_proj_gie_inverse_centre():
    """PROJ more_builtins.gie; the exact min-|h| answer at the centre is -b (see above)."""
    printed(geo([0, 0, 0], ellipsoid=GRS80), 90.0, 0.0, -GRS80.b)
    printed(geo([0, 0, 1e-6], ellipsoid=GRS80), 90.0, 0.0, "-6356752.314139356", atol=2e-9)
    printed(geo([0, 0, -1e-6], ellipsoid=GRS80), -90.0, 0.0, "-6356752.314139356", atol=2e-9)


def test_13_iogp_ecef_to_enu():  # PROJ builtins.gie, IOGP GN7-2 (EPSG 9836/9837), tol 1 mm
    origin = geo([3652755.3058, 319574.6799, 5201547.3536])
    printed(origin, "55.000000000", "5.000000000", "200.0000")
    enu = enu_from_ecef([3771793.968, 140253.342, 5124304.349], origin, degrees=True)
    printed(enu, "-189013.869", "-128642.040", "-4220.171")


def test_14_iogp_geographic_to_geocentric():  # IOGP GN7-2 (EPSG 9602), and mpmath digits
    got = fwd([53.80939444444444, 2.12955, 73])
    printed(got, "3771793.968", "140253.342", "5124304.349")
    printed(got, "3771793.967642", "140253.341900", "5124304.349351")


def test_15_pymap3d_geodetic():  # pymap3d tests/test_geodetic.py
    printed(fwd([42, -82, 200]), "660675.2518247", "-4700948.68316", "4245737.66222")
    back = geo([660675.2518247, -4700948.68316, 4245737.66222])
    printed(back, "41.999999999998", "-81.999999999997", "199.999996732")


@pytest.mark.parametrize(
    ("xyz", "llh"),
    [
        ((A, 0, 0), (0, 0, 0)),
        ((A - 1, 0, 0), (0, 0, -1)),
        ((0, A, 0), (0, 90, 0)),
        ((0, 0, B), (90, 0, 0)),
        ((0, 0, B + 1), (90, 0, 1)),
        ((0, 0, B - 1), (90, 0, -1)),
        ((0, 0, 0.1 * B), (90, 0, -0.9 * B)),
        ((0.1 * A, 0, 0), (0, 0, -0.9 * A)),
        ((-A + 1, 0, 0), (0, 180, -1)),
    ],
)
def test_16_pymap3d_xyzlla(xyz, llh):
    got = geo(xyz)
    assert np.max(np.abs(got[:2] - llh[:2])) <= 1e-12
    assert abs(got[2] - llh[2]) <= 5e-9


def test_17_22_26_principal_solution_near_the_centre():
    """Inside the evolute the smallest-|h| foot point (GeographicLib), not pymap3d's answer."""
    printed(geo([0.001 * A, 0, 0]), "81.437433892187", 0.0, "-6356277.513760840")
    printed(geo([1, 0, 0]), "89.998662604447", 0.0, "-6356752.314233509")
    printed(geo([0, 0, 0]), 90.0, 0.0, "-6356752.314245179")


def test_18_pole_below_surface():
    got = fwd([90, 15, -1])
    assert got[0] == 0.0 and got[1] == 0.0
    printed(got[2:], B - 1)


def test_19_pymap3d_aer():
    printed(
        geodetic_from_aer([33, 77, 1000], [42, -82, 200], degrees=True),
        "42.0016981935",
        "-81.99852",
        "1174.374035",
    )
    got = geodetic_from_aer([0, 90, 10000], [0, 0, 0], degrees=True)
    assert got[0] == 0.0 and got[1] == 0.0
    assert abs(got[2] - 10000) <= 5e-9


def test_20_21_matlab_octave():
    printed(geo([4201e3, 172.46e3, 4780.1e3]), "48.856161619065", "2.350793827567", "67.370042444")
    got = geo([3426949.39675307, 601195.852419885, 5327723.99358255])
    printed(got, "57.02929569", "9.950248114", "56.95")


def test_23_24_25_far_and_deep():  # mpmath digits
    geo_sat = fwd([0, -75, 35786000])
    printed(geo_sat, "10912881.675912", "-40727428.871490", 0.0)
    printed(geo([42164137, 0, 0]), 0.0, 0.0, "35786000.000000")
    printed(fwd([45, 45, 36e6]), "21194419.145061", "21194419.145061", "29943192.531582")
    printed(fwd([0, 0, -6e6]), "378137.000000", 0.0, 0.0)
    printed(geo([378137, 0, 0]), 0.0, 0.0, "-6000000.000000")
    printed(fwd([45, 30, -6e6]), "238113.850813", "137475.095865", "244707.721747")


def test_27_sign_of_zero_longitude():
    assert geo([-A, 0.0, 0])[1] == 180.0
    assert geo([-A, -0.0, 0])[1] == -180.0
    assert np.signbit(fwd([0, -180, 0])[1]) and not np.signbit(fwd([0, 180, 0])[1])


def test_28_axis():
    printed(geo([0, 0, B + 1000]), 90.0, 0.0, "1000.000000")
    printed(geo([1e-3, 0, B]), "89.999999991047", 0.0, "0.000000")


def test_29_sphere_with_other_units():  # PROJ 4D-API_cs2cs-style.gie: a = b = 1000
    sphere = Ellipsoid(1000.0, 0.0)
    np.testing.assert_array_equal(fwd([0, 90, 0], ellipsoid=sphere), [0.0, 1000.0, 0.0])
