"""The range rule for latitudes (and elevations) shared by the geodesy entry points.

A finite latitude beyond ±90° is refused with a :class:`~posekit.errors.LatitudeError` naming
the value (and its index in a batch; in radians with a hint at ``degrees=True``), except within
:data:`POLE_SLACK` = 2^-23 rad (1.2e-7 rad, 0.76 m on the surface) beyond a pole, which *is*
the pole and is read as ±90°: float32's π/2 (promoted to float64 it is 4.4e-8 rad beyond π/2,
as a float32 latitude of the pole always is), its shortest decimal "1.5707964" (7.3e-8 beyond)
and π/2 rounded up to 8-16 decimals (1.57079633). PROJ reads latitudes within 1e-12 rad of a
pole as the pole the same way; the slack is one float32 ulp at π/2, far below any
degrees-for-radians slip. NaN and ±inf are no latitude and give NaN.
"""

from __future__ import annotations

import math

import numpy as np

from posekit._array import first_index, index_text
from posekit.errors import LatitudeError

__all__ = [
    "POLE_SLACK",
    "latitude_error",
    "latitude_message",
    "of_origins",
    "pole",
    "to_poles",
    "top",
]

POLE_SLACK = 2.0**-23  #: rad beyond ±90° still read as the pole (float32's ulp at π/2)
_HALF_PI = 0.5 * math.pi
_TOP = (_HALF_PI + POLE_SLACK, 90.0 + POLE_SLACK * (180.0 / math.pi))


def pole(degrees: bool) -> float:
    """90 (degrees) or the float nearest π/2 (radians): the largest latitude."""
    return 90.0 if degrees else _HALF_PI


def top(degrees: bool) -> float:
    """The largest |latitude| accepted, :data:`POLE_SLACK` beyond the pole (in the unit)."""
    return _TOP[bool(degrees)]


def to_poles(lat: np.ndarray, degrees: bool, *, indexed: bool = True) -> np.ndarray:
    """``lat`` with the finite latitudes within :data:`POLE_SLACK` beyond ±90° set to ±90° (a
    new array where there are any, else ``lat`` itself), or the refusal of the first one beyond
    that (named by its index in ``lat`` where ``indexed``: a block's own index would name
    another point). Costs one comparison where every |lat| ≤ 90°."""
    beyond = np.abs(lat) > pole(degrees)  # NaN: False (no warning); ±inf: True, not finite
    if not beyond.any():
        return lat
    beyond &= np.isfinite(lat)
    if (np.abs(lat[beyond]) > top(degrees)).any():
        raise latitude_error(lat, degrees, indexed=indexed)
    return np.where(beyond, np.copysign(pole(degrees), lat), lat)


def latitude_error(lat: np.ndarray, degrees: bool, *, indexed: bool = True) -> LatitudeError:
    """The refusal of the first finite latitude of ``lat (...)`` beyond ±90° and the slack."""
    lat = np.asarray(lat)
    with np.errstate(invalid="ignore"):
        outside = np.isfinite(lat) & (np.abs(lat) > top(degrees))
    at = first_index(outside) if lat.ndim else ()
    bad = float(lat[at])
    index = at if indexed and lat.ndim else None
    msg = latitude_message(bad, degrees, index)
    return LatitudeError(msg, value=bad, degrees=degrees, index=index)


def of_origins(exc: LatitudeError) -> LatitudeError:
    """The refusal ``exc`` of a latitude of ``llh0``, saying so: a function of points and
    origins would otherwise name an index without the argument it is in."""
    msg = latitude_message(exc.value, exc.degrees, exc.index, " of the origins llh0")
    return LatitudeError(msg, value=exc.value, degrees=exc.degrees, index=exc.index)


def latitude_message(
    bad: float, degrees: bool, index: tuple[int, ...] | None = None, of: str = ""
) -> str:
    """The refusal of a finite latitude beyond ±90° (of the point at ``index`` of a batch; ``of``
    names the argument, e.g. " of the origins llh0"); in radians, a hint at ``degrees=True``
    when the value is a valid latitude in degrees (pymap3d's users pass degrees by default)."""
    unit = "degrees" if degrees else "radians"
    msg = (
        f"expected latitudes{of} in [-90°, 90°], got {bad!r} ({unit}){index_text(index)}; "
        "non-finite ones give NaN"
    )
    if not degrees and abs(bad) <= 90.0:
        msg += f"; if {bad!r} is in degrees, pass degrees=True"
    return msg
