"""GNSS pictures: a sky plot of the satellites, the ENU error of the fixes over time.

``sky_plot(result)`` draws each satellite's track (azimuth clockwise from north, elevation
from the horizon at the rim to the zenith at the centre) from an :class:`~posekit.gnss.SppResult`;
``enu_error_plot(result, reference)`` the east / north / up error of each fix in the ENU frame
at the reference, and the 3D distance with its median, 95th percentile and worst (the numbers
RTKLIB comparisons quote). Both return matplotlib objects outside pyplot (headless).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit.errors import InputError
from posekit.gnss.result import SppResult, error_summary
from posekit.plot.axes import new_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["enu_error_plot", "sky_plot"]


def sky_plot(result: SppResult, *, ax: Any = None, mask_deg: float | str | None = "used") -> Any:
    """Satellite tracks seen from the fixes (polar axes; returns it).

    Each satellite is one line (gid ``"sky:G03"``), solid where used in a fix and labelled at
    its last point; ``mask_deg`` draws an elevation mask as a dashed circle: ``"used"`` the one
    the fixes used (``result.elevation_mask``; none where it is below the horizon), a number of
    degrees in [0, 90] (the rim is the horizon: a lower mask could not be seen), None none.
    """
    check_result(result)
    if isinstance(mask_deg, str) and mask_deg == "used":
        mask = math.degrees(result.elevation_mask)
        mask_deg = mask if 0.0 <= mask <= 90.0 else None
    check_mask_deg(mask_deg)
    assert not isinstance(mask_deg, str)  # (check_mask_deg refused any other string)
    if ax is None:
        ax = new_figure((5.0, 5.0)).add_subplot(projection="polar")
    if getattr(ax, "name", None) != "polar":
        raise TypeError(f"expected a polar axes or None, got {type(ax).__name__}")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)  # azimuth clockwise from north
    az, zen = result.azimuth, 90.0 - np.rad2deg(result.elevation)
    for j, sat in enumerate(result.satellites):
        seen = np.isfinite(az[:, j]) & (zen[:, j] <= 90.0) & np.isfinite(zen[:, j])
        if not seen.any():
            continue
        (line,) = ax.plot(az[seen, j], zen[seen, j], lw=1.0, alpha=0.5, gid=f"sky:{sat}")
        used = np.where(result.used[:, j], zen[:, j], np.nan)
        ax.plot(az[:, j], used, lw=2.5, color=line.get_color(), gid=f"sky-used:{sat}")
        last = np.flatnonzero(seen)[-1]
        ax.annotate(sat, (az[last, j], zen[last, j]), fontsize=8, color=line.get_color())
    if mask_deg is not None:
        th = np.linspace(0.0, 2.0 * np.pi, 181)
        ax.plot(th, np.full_like(th, 90.0 - mask_deg), "k--", lw=0.8, gid="sky:mask")
    ax.set_rlim(0.0, 90.0)
    ax.set_rticks([0, 30, 60, 90], labels=["90°", "60°", "30°", "0°"])
    ax.set_rlabel_position(157.5)  # elevation labels off the north axis
    ax.set_title("sky plot (elevation, azimuth from north)")
    return ax


def enu_error_plot(result: SppResult, reference: object, *, label: str = "posekit") -> Figure:
    """East / north / up error (m) over time and the 3D error with its summary (a Figure).

    Time axis: minutes since the first epoch. Lines carry gids ``"enu:e"``, ``"enu:n"``,
    ``"enu:u"`` and ``"err:3d"``; the summary (median / 95 % / worst, as in
    :func:`~posekit.gnss.error_summary`) is drawn as horizontal lines and in the title. A
    result without epochs is refused (there is no first epoch to count minutes from), and so
    is a reference without one finite position (nothing could be drawn); a result whose epochs
    all failed draws NaN lines and "0/T epochs".
    """
    check_result(result)
    enu = result.enu(reference)  # checks the reference's shape
    ref = np.asarray(reference, dtype=float).reshape(-1, 3)
    if not np.all(np.isfinite(ref), axis=-1).any():  # every line NaN: an empty figure
        raise InputError(f"expected a finite reference position (ECEF, m), got {reference!r}")
    minutes = (result.time - result.time[0]) / 60.0
    fig = new_figure((7.0, 5.0))
    top, bottom = fig.subplots(2, 1, sharex=True)
    for k, name in enumerate("enu"):
        top.plot(minutes, enu[:, k], lw=1.2, label=f"{'ENU'[k]}", gid=f"enu:{name}")
    top.axhline(0.0, color="k", lw=0.5)
    top.set_ylabel("error (m)")
    top.legend(loc="upper right", ncols=3, fontsize=8)
    top.set_title("fix minus reference, in the ENU frame at the reference")
    d3 = np.sqrt(np.sum(enu * enu, axis=-1))
    bottom.plot(minutes, d3, "k", lw=1.2, gid="err:3d")
    s = error_summary(result, reference)
    for value, style, what in ((s.median_3d, ":", "median"), (s.p95_3d, "--", "95%")):
        bottom.axhline(value, ls=style, color="tab:red", lw=1.0, gid=f"err:{what}")
    bottom.set_ylabel("3D error (m)")
    bottom.set_xlabel("minutes")
    bottom.set_title(
        f"{label}: median {s.median_3d:.2f} m, 95% {s.p95_3d:.2f} m, worst {s.max_3d:.2f} m "
        f"({s.epochs}/{s.total} epochs)",
        fontsize=9,
    )
    return fig


def check_result(result: Any) -> None:
    """Refuse anything but an :class:`~posekit.gnss.SppResult` with at least one epoch."""
    if not isinstance(result, SppResult):
        raise TypeError(
            f"expected an SppResult (from posekit.gnss.spp), got {type(result).__name__}"
        )
    if len(result) == 0:
        raise InputError("expected an SppResult with at least one epoch, got 0 epochs")


def check_mask_deg(mask_deg: Any) -> None:
    """Refuse an elevation mask that is not None or a finite number of degrees in [0, 90]."""
    if mask_deg is None:
        return
    number = isinstance(mask_deg, int | float | np.integer | np.floating)
    if isinstance(mask_deg, bool) or not number or not 0.0 <= mask_deg <= 90.0:
        raise InputError(
            "expected mask_deg as None or a number of degrees in [0, 90] (the rim of the sky "
            f"plot is the horizon), got {mask_deg!r}"
        )
