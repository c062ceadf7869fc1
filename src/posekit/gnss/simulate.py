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

from posekit.geodesy import aer_from_enu, geodetic_from_ecef, rotation_ecef_enu
from posekit.gnss.corrections import F_L1, F_L2, klobuchar_delay, saastamoinen_delay, sagnac_rotate
from posekit.gnss.ephemeris import C, satellite_state, select
from posekit.gnss.rinex_nav import Ephemerides
from posekit.gnss.rinex_obs import Observations, ObsHeader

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

    ``week, tow (T,)`` GPS receive times (the epochs' time tags; the receiver clock is
    ``clock_bias (T,)`` m ahead of them); ``prn (S,)`` the satellites (default: all in
    ``nav``); satellites below ``elevation_mask`` (rad) or without ephemeris are NaN.
    """
    x = np.asarray(receiver, dtype=float).reshape(3)
    w = np.atleast_1d(np.asarray(week, dtype=np.int64))
    t = np.atleast_1d(np.asarray(tow, dtype=float))
    prns = np.unique(nav.prn) if prn is None else np.atleast_1d(np.asarray(prn, dtype=np.int64))
    b = np.broadcast_to(np.asarray(clock_bias, dtype=float), t.shape)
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
    header = ObsHeader(2.11, "SIM", x.copy(), np.zeros(3), {"G": ("C1", "P2")}, np.nan, None, "GPS")
    return Observations(
        header=header,
        week=w,
        tow=t + b / C,
        satellites=tuple(f"G{p:02d}" for p in prns),
        prn=prns,
        data={"C1": np.where(seen, c1, np.nan), "P2": np.where(seen, p2, np.nan)},
        flags=np.zeros(t.shape, dtype=np.int64),
        source="simulated",
    )
