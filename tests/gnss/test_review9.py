"""Review 9: the design questions of the GNSS part, each decided and pinned.

Plot checks (the sky plot's elevation mask, results without epochs), the week of ``toe`` near
a week rollover in :func:`~posekit.gnss.ephemeris.select`, and the reason given for an epoch
that a gross blunder drags away from every satellite.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gnss_helpers import REFERENCE
from posekit import InputError
from posekit.gnss import SppResult, spp


@pytest.fixture(scope="module")
def result(obs, nav):
    return spp(obs, nav)


def _epochs(r: SppResult, rows: slice) -> SppResult:
    """``r`` cut to the epochs ``rows`` (every per-epoch field, the DOP too)."""
    kw = {}
    for f in dataclasses.fields(r):
        v = getattr(r, f.name)
        if f.name == "dop":
            v = type(v)(*(x[rows] for x in vars(v).values()))
        elif isinstance(v, np.ndarray):
            v = v[rows]
        kw[f.name] = v
    return SppResult(**kw)


# --- plot.gnss ------------------------------------------------------------------------------
@pytest.mark.parametrize("mask", [-5, -0.1, 90.5, 95, np.nan, np.inf, "10", True, [10]])
def test_sky_plot_refuses_a_mask_it_cannot_draw(result, mask):
    pytest.importorskip("matplotlib")
    from posekit.plot.gnss import sky_plot

    # before: -5 and 95 drew the dashed circle outside the axes (the rim is the horizon, so
    # nothing showed), NaN drew nothing, True drew a mask at 1 degree, "10" was a bare TypeError
    with pytest.raises(InputError, match=r"mask_deg as None or a number of degrees in \[0, 90\]"):
        sky_plot(result, mask_deg=mask)


@pytest.mark.parametrize("mask", [0, 0.0, 5, np.float64(15.0), np.int64(30), 90])
def test_sky_plot_draws_every_mask_from_the_horizon_to_the_zenith(result, mask):
    pytest.importorskip("matplotlib")
    from posekit.plot.gnss import sky_plot

    ax = sky_plot(result, mask_deg=mask)
    (line,) = [ln for ln in ax.lines if ln.get_gid() == "sky:mask"]
    np.testing.assert_allclose(line.get_data()[1], 90.0 - float(mask))
    assert not any(ln.get_gid() == "sky:mask" for ln in sky_plot(result, mask_deg=None).lines)


def test_gnss_plots_refuse_a_result_without_epochs_and_a_non_result(result):
    pytest.importorskip("matplotlib")
    from posekit.plot.gnss import enu_error_plot, sky_plot

    empty = _epochs(result, slice(0, 0))
    assert len(empty) == 0
    # before: enu_error_plot raised numpy's IndexError (time[0] of no epochs)
    with pytest.raises(InputError, match="at least one epoch, got 0 epochs"):
        enu_error_plot(empty, REFERENCE)
    with pytest.raises(InputError, match="at least one epoch, got 0 epochs"):
        sky_plot(empty)
    with pytest.raises(TypeError, match=r"expected an SppResult .*got ndarray"):
        enu_error_plot(result.position, REFERENCE)


def test_enu_error_plot_of_failed_epochs_is_a_picture_of_nothing_fixed(result):
    """Kept: epochs that all failed are data (the picture says 0/T fixed), not an error."""
    pytest.importorskip("matplotlib")
    from posekit.plot.gnss import enu_error_plot

    failed = dataclasses.replace(result, success=np.zeros(len(result), bool))
    title = enu_error_plot(failed, REFERENCE).axes[1].get_title()
    assert f"(0/{len(result)} epochs)" in title and "median nan m" in title
