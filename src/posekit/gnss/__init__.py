"""GNSS: GPS positioning from real receiver data (the layer above geodesy).

RINEX observation and navigation readers (:func:`read_obs`, :func:`read_nav`), GPS time, the
satellites from broadcast ephemerides (:func:`satellite_state`), the signal-path corrections
(:func:`klobuchar_delay`, :func:`saastamoinen_delay`, :func:`iono_free`, :func:`sagnac_rotate`)
and single point positioning over epochs (:func:`spp`). ``solve_position`` (moved here from
``posekit.geodesy``, whose old names keep working) solves position and clock from satellite
positions and corrected pseudoranges. Guide: ``docs/gnss.md``.
"""

from posekit.gnss.corrections import (
    F_L1,
    F_L2,
    iono_free,
    klobuchar_delay,
    saastamoinen_delay,
    sagnac_rotate,
)
from posekit.gnss.ephemeris import SatelliteState, kepler, satellite_state, select
from posekit.gnss.positioning import spp
from posekit.gnss.result import ErrorSummary, SppResult, error_summary
from posekit.gnss.rinex_nav import Ephemerides, read_nav
from posekit.gnss.rinex_obs import Observations, ObsHeader, read_obs
from posekit.gnss.solve import DOP, PositionFix, solve_position
from posekit.gnss.time import full_week, gps_from_calendar, seconds_between, wrap_half_week

__all__ = [
    "DOP",
    "F_L1",
    "F_L2",
    "Ephemerides",
    "ErrorSummary",
    "ObsHeader",
    "Observations",
    "PositionFix",
    "SatelliteState",
    "SppResult",
    "error_summary",
    "full_week",
    "gps_from_calendar",
    "iono_free",
    "kepler",
    "klobuchar_delay",
    "read_nav",
    "read_obs",
    "saastamoinen_delay",
    "sagnac_rotate",
    "satellite_state",
    "seconds_between",
    "select",
    "solve_position",
    "spp",
    "wrap_half_week",
]
