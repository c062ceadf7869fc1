"""Sky plot and ENU error figure: what is drawn is the data."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from gnss_helpers import REFERENCE
from plot_helpers import non_white_fraction
from posekit.gnss import error_summary, spp
from posekit.plot.gnss import enu_error_plot, sky_plot


@pytest.fixture(scope="module")
def result(obs, nav):
    return spp(obs, nav)


def _line(ax, gid):
    found = [ln for ln in ax.lines if ln.get_gid() == gid]
    assert len(found) == 1, gid
    return found[0]


def test_sky_plot_tracks_are_azimuth_and_zenith_angle(result):
    before = result.elevation.copy()
    ax = sky_plot(result)
    j = result.satellites.index("G03")
    theta, r = _line(ax, "sky:G03").get_data()
    seen = np.isfinite(result.azimuth[:, j]) & (result.elevation[:, j] >= 0)  # above the horizon
    np.testing.assert_allclose(theta, result.azimuth[seen, j])
    np.testing.assert_allclose(r, 90.0 - np.rad2deg(result.elevation[seen, j]))
    assert ax.get_theta_direction() == -1  # clockwise from north
    np.testing.assert_allclose(_line(ax, "sky:mask").get_data()[1], 80.0)
    np.testing.assert_array_equal(result.elevation, before)
    assert non_white_fraction(ax.figure)[0] > 0.02
    with pytest.raises(TypeError, match="polar"):
        sky_plot(result, ax=ax.figure.add_subplot(2, 2, 1))


def test_enu_error_plot_shows_the_errors_and_the_summary(result):
    fig = enu_error_plot(result, REFERENCE)
    top, bottom = fig.axes[:2]
    enu = result.enu(REFERENCE)
    np.testing.assert_allclose(_line(top, "enu:u").get_data()[1], enu[:, 2])
    np.testing.assert_allclose(_line(bottom, "err:3d").get_data()[1], np.linalg.norm(enu, axis=-1))
    s = error_summary(result, REFERENCE)
    np.testing.assert_allclose(_line(bottom, "err:median").get_data()[1], s.median_3d)
    assert f"median {s.median_3d:.2f} m" in bottom.get_title()
    assert _line(top, "enu:e").get_data()[0][-1] == pytest.approx(59.5, abs=0.01)  # minutes
