"""Synthetic GPS observations from broadcast ephemerides: the forward model of :func:`spp`.

For a receiver at a known ECEF position ``x`` and GPS receive times ``t``, the light time
solves ``c τ = ‖R_z(−Ω̇e τ) s(t − τ) − x‖`` (the satellite at transmission, rotated into the
receive-time frame), iterated to well below a picosecond.
Then ``C1 = c τ + b − c (Δt_sv − TGD) + I + T`` and ``P2 = c τ + b − c (Δt_sv − γ TGD) + γ I + T``
(γ = (f1/f2)², IS-GPS-200 20.3.3.3.3.2), with Klobuchar ``I`` and Saastamoinen ``T`` when
asked, and optional white noise. Satellites below ``elevation_mask`` are NaN. Used by the
benchmarks and as a self-consistency check: :func:`spp` must invert it to round-off.
"""

from __future__ import annotations

import numpy as np

from posekit._array import as_array
from posekit._options import flag
from posekit.errors import InputError
from posekit.geodesy import aer_from_enu, geodetic_from_ecef, rotation_ecef_enu
from posekit.gnss.corrections import F_L1, F_L2, klobuchar_delay, saastamoinen_delay, sagnac_rotate
from posekit.gnss.ephemeris import C, satellite_state, select
from posekit.gnss.rinex_nav import Ephemerides
from posekit.gnss.rinex_obs import Observations, ObsHeader
from posekit.gnss.time import SECONDS_PER_WEEK, whole_numbers

__all__ = ["simulate"]


def simulate(
    nav: Ephemerides,
    receiver: object,
    week: object,
    tow: object,
    *,
    prn: object = None,
    elevation_mask: float = 0.0,
    clock_bias: object = 0.0,
    iono: bool = True,
    tropo: bool = True,
    humidity: float = 0.7,
    noise: float = 0.0,
    seed: int = 0,
) -> Observations:
    """Observations ``C1`` and ``P2`` (m) of a receiver at ``receiver (3,)`` ECEF m.

    ``week, tow (T,)`` GPS receive times (``()`` broadcasts; whole weeks); the receiver clock
    is ``clock_bias (T,)`` m ahead of them, so the epochs' time tags are ``tow + bias / c``
    (carried into the next week past its end); ``prn (S,)`` the satellites (default: all in
    ``nav``); satellites below ``elevation_mask`` (rad) or without ephemeris are NaN;
    ``noise`` (m, ≥ 0) is the standard deviation of the white noise. Bad arguments raise
    :class:`~posekit.InputError`.
    """
    iono, tropo = flag(iono, "iono"), flag(tropo, "tropo")
    x, w, t, prns, b = _inputs(nav, receiver, week, tow, prn, clock_bias)
    _check_settings(elevation_mask, noise)
    idx = select(nav, prns, w, t)
    W, T = w[:, None], t[:, None]
    tau = np.full(idx.shape, 0.075)
    for _ in range(5):  # light time: converges ~1e-4 per step (satellite speed / c)
        state = satellite_state(nav, idx, W, T - tau)
        sat = sagnac_rotate(state.position, tau)
        tau = np.sqrt(np.sum((sat - x) ** 2, axis=-1)) / C
    llh = geodetic_from_ecef(x)
    enu = (sat - x) @ rotation_ecef_enu(llh)
    aer = aer_from_enu(np.where(np.isfinite(enu), enu, 1.0))
    el = aer[..., 1]
    g = np.broadcast_to(llh, el.shape + (3,))
    I = klobuchar_delay(nav.ion, T, g, aer[..., :2]) if iono else np.zeros(el.shape)
    with np.errstate(invalid="ignore"):  # below the horizon: NaN, not observed anyway
        Tr = saastamoinen_delay(g, el, humidity=humidity) if tropo else np.zeros(el.shape)
    gamma = (F_L1 / F_L2) ** 2
    rng = np.random.default_rng(seed)
    base = C * tau + b[:, None] - C * state.clock + Tr
    c1 = base + C * state.tgd + I + noise * rng.standard_normal(el.shape)
    p2 = base + gamma * (C * state.tgd + I) + noise * rng.standard_normal(el.shape)
    seen = (el >= elevation_mask) & (idx >= 0)
    week_tag, tow_tag = _time_tags(w, t + b / C)
    header = ObsHeader(2.11, "SIM", x.copy(), np.zeros(3), {"G": ("C1", "P2")}, np.nan, None, "GPS")
    return Observations(
        header=header,
        week=week_tag,
        tow=tow_tag,
        satellites=tuple(f"G{p:02d}" for p in prns),
        prn=prns,
        data={"C1": np.where(seen, c1, np.nan), "P2": np.where(seen, p2, np.nan)},
        flags=np.zeros(t.shape, dtype=np.int64),
        source="simulated",
    )


def _inputs(
    nav: Ephemerides, receiver: object, week: object, tow: object, prn: object, bias: object
) -> tuple[np.ndarray, ...]:
    """``x (3,)``, ``week (T,)`` int64, ``tow (T,)``, ``prn (S,)`` int64, ``bias (T,)``, or an
    InputError naming the argument (weeks and PRNs must be whole numbers)."""
    x = as_array(receiver, (3,), "receiver")
    if x.shape != (3,):
        raise InputError(f"expected receiver of shape (3,) (ECEF m), got {x.shape}")
    w = np.atleast_1d(whole_numbers(week, "week"))
    t = np.atleast_1d(as_array(tow, (), "tow"))
    if w.ndim != 1 or t.ndim != 1 or (w.size not in (1, t.size) and t.size != 1):
        raise InputError(f"expected week and tow of shape (T,) or (), got {w.shape} and {t.shape}")
    w, t = (np.array(v) for v in np.broadcast_arrays(w, t))
    prns = np.unique(nav.prn) if prn is None else np.atleast_1d(whole_numbers(prn, "prn"))
    if prns.ndim != 1:
        raise InputError(f"expected prn of shape (S,), got {prns.shape}")
    b = as_array(bias, (), "clock_bias")
    if b.ndim > 1 or (b.ndim == 1 and b.shape != t.shape):
        raise InputError(f"expected clock_bias of shape () or {t.shape}, got {b.shape}")
    return x, w, t, prns, np.broadcast_to(b, t.shape)


def _check_settings(elevation_mask: object, noise: object) -> None:
    """A finite elevation mask (rad) and a finite noise level >= 0 (m), else InputError."""
    for name, value, low in (("elevation_mask", elevation_mask, -np.inf), ("noise", noise, 0.0)):
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float | np.integer | np.floating)
            or not low <= float(value) < np.inf
        ):
            want = "a finite number of radians" if low < 0 else "a finite number of metres >= 0"
            raise InputError(f"expected {name} as {want}, got {value!r}")


def _time_tags(week: np.ndarray, tow: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(week, tow)`` with ``tow`` carried into [0, 604800) (a tag past the week's end)."""
    carry = np.floor(tow / SECONDS_PER_WEEK)
    return week + carry.astype(np.int64), tow - carry * SECONDS_PER_WEEK
