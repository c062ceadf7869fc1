"""What :func:`posekit.gnss.spp` returns: per-epoch arrays, geodetic and ENU views, a summary."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from posekit._array import as_array
from posekit._record import ArrayRecord
from posekit.errors import InputError
from posekit.geodesy import enu_frame, geodetic_from_ecef
from posekit.gnss.solve import DOP

__all__ = ["ErrorSummary", "SppResult", "error_summary"]


@dataclass(frozen=True, eq=False)
class SppResult(ArrayRecord):
    """Single point positioning over ``T`` epochs and ``S`` satellites.

    ``week, tow (T,)`` GPS time of each epoch and ``time (T,)`` the same as seconds since the
    GPS epoch (1980-01-06); ``position (T, 3)`` ECEF m and ``clock_bias (T,)`` m (receiver
    clock × c), NaN where ``success (T,)`` is False, with ``reason (T,)`` (``""`` on success,
    else e.g. ``"too_few_satellites"`` (fewer than 4 above the mask, in ranges that fit one
    position), ``"outside_atmosphere_model"`` (4 or more above the mask, dropped because an
    atmosphere model is undefined at the fix: Saastamoinen above 10 km; a fix with
    ``tropo=None`` passes there), ``"no_ephemeris"``, ``"residual_test"`` (the fix's χ² test or RMS residual, or the
    closed-form start's where a blunder dragged the iterate off every satellite; see
    :func:`spp`)); ``dop`` (each ``(T,)``); ``satellites (S,)`` ids; ``used (T, S)`` the
    satellites of each fix, ``excluded (T, S)`` those removed by the residual test (RAIM-FDE);
    ``residuals (T, S)`` m (NaN where not used); ``azimuth, elevation (T, S)`` rad seen from the fix (from the last
    iterate where the fix failed); ``iono_delay, tropo_delay (T, S)`` m, the modelled delays;
    ``elevation_mask`` rad, the mask the fixes used (``sky_plot`` draws it).
    """

    week: np.ndarray
    tow: np.ndarray
    time: np.ndarray
    position: np.ndarray
    clock_bias: np.ndarray
    success: np.ndarray
    reason: np.ndarray
    dop: DOP
    satellites: tuple[str, ...]
    used: np.ndarray
    excluded: np.ndarray
    residuals: np.ndarray
    azimuth: np.ndarray
    elevation: np.ndarray
    iono_delay: np.ndarray
    tropo_delay: np.ndarray
    elevation_mask: float

    def __len__(self) -> int:
        return int(self.tow.shape[0])

    def geodetic(self, *, degrees: bool = False) -> np.ndarray:
        """The fixes as (lat, lon, h) ``(T, 3)``."""
        return geodetic_from_ecef(self.position, degrees=degrees)

    def enu(self, reference: object) -> np.ndarray:
        """The fixes in the ENU frame at ``reference`` (ECEF ``(3,)``, or ``(T, 3)`` for a
        reference per epoch) ``(T, 3)`` m: ``enu_frame(llh_ref).inv().apply(position)`` —
        errors are a frame lookup."""
        ref = as_array(reference, (3,), "reference position")
        if ref.shape[:-1] not in ((), (1,), (len(self),)):  # one reference, or one per epoch
            raise InputError(
                f"expected a reference position of shape (3,) or (T, 3) = ({len(self)}, 3), "
                f"got {ref.shape}"
            )
        X_ECEF_ENU = enu_frame(geodetic_from_ecef(ref))
        return X_ECEF_ENU.inv().apply(self.position)


@dataclass(frozen=True, eq=False)
class ErrorSummary:
    """Distances of the fixes from a reference, m, over the successful epochs: 3D and
    horizontal median, 95th percentile and worst; ``epochs`` fixed of ``total``.

    Compared and hashed by value, NaN (no fix) equal to NaN: the dataclass ``==`` compared
    NaN fields by identity, so a summary of no fixes differed from its own pickle."""

    median_3d: float
    p95_3d: float
    max_3d: float
    median_h: float
    p95_h: float
    max_h: float
    epochs: int
    total: int

    def _key(self) -> tuple[object, ...]:
        return tuple("nan" if v != v else v for v in (getattr(self, f.name) for f in fields(self)))

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())


def error_summary(result: SppResult, reference: object) -> ErrorSummary:
    """Median / 95th percentile / worst distance from ``reference`` (ECEF ``(3,)`` or
    ``(T, 3)``).

    Percentiles use numpy's default (linear interpolation between order statistics).
    """
    enu = result.enu(reference)[result.success]
    d3 = np.sqrt(np.sum(enu * enu, axis=-1))
    dh = np.sqrt(enu[:, 0] ** 2 + enu[:, 1] ** 2)
    if d3.size == 0:
        nan = float("nan")
        return ErrorSummary(nan, nan, nan, nan, nan, nan, 0, len(result))
    return ErrorSummary(
        float(np.median(d3)),
        float(np.percentile(d3, 95)),
        float(np.max(d3)),
        float(np.median(dh)),
        float(np.percentile(dh, 95)),
        float(np.max(dh)),
        int(d3.size),
        len(result),
    )
