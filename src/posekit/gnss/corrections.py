"""Signal-path corrections: Klobuchar ionosphere, Saastamoinen troposphere, iono-free, Sagnac.

All batched over leading dimensions, angles in radians unless ``degrees=True``, delays in metres.
Outside a model's domain the delay is NaN (RTKLIB's ``ionmodel``/``tropmodel`` return 0
there; posekit refuses to invent a number): elevation below 0 (Klobuchar) or at/below 0
(Saastamoinen), a receiver height outside [−500 m, 10 km] for Saastamoinen's standard
atmosphere (RTKLIB's lower end is −100 m, above the lowest land: the Dead Sea shore lies at
about −410 m on the ellipsoid).
"""

from __future__ import annotations

import numpy as np

from posekit._array import as_array, broadcast_batch
from posekit._options import flag
from posekit.errors import InputError
from posekit.gnss.ephemeris import OMEGA_E, C
from posekit.ops._gnss import H_LOW, sagnac1

__all__ = [
    "F_L1",
    "F_L2",
    "check_humidity",
    "iono_free",
    "klobuchar_delay",
    "klobuchar_semicircles",
    "saastamoinen_delay",
    "saastamoinen_radians",
    "sagnac_rotate",
]

F_L1 = 1575.42e6  # Hz
F_L2 = 1227.60e6  # Hz


def _radians(x: np.ndarray, degrees: bool) -> np.ndarray:
    return np.deg2rad(x) if flag(degrees, "degrees") else x


def klobuchar_delay(
    ion: object, tow: object, llh: object, azel: object, *, degrees: bool = False
) -> np.ndarray:
    """L1 ionospheric delay (m) of the GPS broadcast model (Klobuchar 1987).

    IS-GPS-200N 20.3.3.5.2.5 and Figure 20-4, computed in semicircles:
    ψ = 0.0137/(E + 0.11) − 0.022, the pierce point φi = φ + ψ cos A (clamped to ±0.416),
    λi = λ + ψ sin A / cos φi, geomagnetic φm = φi + 0.064 cos(λi − 1.617), local time
    t = 43200 λi + tow (mod 86400), slant factor F = 1 + 16 (0.53 − E)³, amplitude
    Σ αn φmⁿ ≥ 0, period Σ βn φmⁿ ≥ 72000 s, x = 2π(t − 50400)/period and
    ``T = F·(5e-9 + AMP (1 − x²/2 + x⁴/24))`` for |x| < 1.57, else ``F·5e-9`` s; times c.
    NaN outside the domain (elevation below 0 or above 90°, latitude beyond ±90°) and for
    non-finite input.

    Parameters
    ----------
    ion : array_like, shape (8,)
        α0..α3, β0..β3 of the navigation message (RINEX ``ION ALPHA``/``ION BETA``).
    tow : array_like, shape (...)
        GPS seconds of week of the signal.
    llh : array_like, shape (..., 3)
        Receiver (lat, lon, h); only lat and lon enter.
    azel : array_like, shape (..., 2)
        Azimuth (clockwise from north) and elevation of the satellite.
    """
    coef = as_array(ion, (8,), "Klobuchar coefficients ion")
    if coef.ndim != 1:
        raise InputError(f"expected ion of shape (8,), got {coef.shape}")
    g = as_array(llh, (3,), "llh")
    ae = as_array(azel, (2,), "azel")
    t = as_array(tow, (), "tow")
    broadcast_batch(("tow", t), ("llh", g, 1), ("azel", ae, 1))
    lat, lon = _radians(g[..., 0], degrees) / np.pi, _radians(g[..., 1], degrees) / np.pi
    az, el = _radians(ae[..., 0], degrees), _radians(ae[..., 1], degrees) / np.pi
    with np.errstate(invalid="ignore"):  # cos(±inf): NaN, and the delay NaN
        cos_az, sin_az = np.cos(az), np.sin(az)
    return klobuchar_semicircles(coef, t, lat, lon, cos_az, sin_az, el)


def klobuchar_semicircles(
    coef: np.ndarray, t: np.ndarray, lat: np.ndarray, lon: np.ndarray,
    cos_az: np.ndarray, sin_az: np.ndarray, el: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """:func:`klobuchar_delay` on checked arrays: ``lat, lon, el`` in semicircles and the
    azimuth as its cosine and sine (spp has them from the ENU vector, without trigonometry)."""
    with np.errstate(invalid="ignore", over="ignore"):  # non-finite input: NaN below
        psi = 0.0137 / (el + 0.11) - 0.022
        phi_i = np.clip(lat + psi * cos_az, -0.416, 0.416)
        lam_i = lon + psi * sin_az / np.cos(phi_i * np.pi)
        phi_m = phi_i + 0.064 * np.cos((lam_i - 1.617) * np.pi)
        local = np.mod(43200.0 * lam_i + t, 86400.0)
        s = 0.53 - el
        slant = 1.0 + 16.0 * (s * s * s)  # (a cube by multiplication: pow costs ~20x more)
        a, b = coef[:4], coef[4:]
        amp = np.maximum(a[0] + phi_m * (a[1] + phi_m * (a[2] + phi_m * a[3])), 0.0)
        per = np.maximum(b[0] + phi_m * (b[1] + phi_m * (b[2] + phi_m * b[3])), 72000.0)
        x = 2.0 * np.pi * (local - 50400.0) / per
        x2 = x * x
        day = np.where(np.abs(x) < 1.57, amp * (1.0 - x2 * (0.5 - x2 / 24.0)), 0.0)
        delay = C * slant * (5e-9 + day)
        # the domain: elevation 0..90°, latitude within ±90°, everything else finite (a NaN
        # pierce point took the night-time branch |x| < 1.57 False: a finite 5 ns)
        ok = (el >= 0.0) & (el <= 0.5) & (np.abs(lat) <= 0.5) & np.isfinite(local)
        ok &= np.isfinite(cos_az) & np.isfinite(sin_az)
    return np.where(ok, delay, np.nan)


def saastamoinen_delay(
    llh: object, elevation: object, *, humidity: float = 0.5, degrees: bool = False
) -> np.ndarray:
    """Tropospheric delay (m): Saastamoinen's model with a standard atmosphere.

        Saastamoinen (1972), as in RTKLIB's ``tropmodel``: pressure
        ``P = 1013.25 (1 − 2.2557e-5 h)^5.2568`` hPa, temperature ``T = 15 − 6.5e-3 h + 273.16`` K,
        water-vapour pressure ``e = 6.108 RH exp((17.15 T − 4684)/(T − 38.45))`` hPa, zenith angle
        z; hydrostatic ``0.0022768 P / (1 − 0.00266 cos 2φ − 0.00028 h/km) / cos z`` and wet
        ``0.002277 (1255/T + 0.05) e / cos z``. Heights below 0 count as 0, as in RTKLIB (an
    ellipsoidal height below 0 is mostly the geoid's: −106 m at sea level south of Sri Lanka).

        Parameters
        ----------
        llh : array_like, shape (..., 3)
            Receiver (lat, lon, h), h in [−500, 10000] m (else NaN).
        elevation : array_like, shape (...)
            Satellite elevation, in (0, 90°] (else NaN).
        humidity : float
            Relative humidity 0..1.
    """
    check_humidity(humidity)
    g = as_array(llh, (3,), "llh")
    el = _radians(as_array(elevation, (), "elevation"), degrees)
    broadcast_batch(("llh", g, 1), ("elevation", el))
    with np.errstate(invalid="ignore"):  # sin(±inf): NaN, outside the domain below
        sin_el = np.sin(el)
    return saastamoinen_radians(_radians(g[..., 0], degrees), g[..., 2], el, sin_el, humidity)


def check_humidity(humidity: object) -> None:
    """A relative humidity in [0, 1] (a number, not a bool; NaN refused), else InputError."""
    if (
        isinstance(humidity, bool)
        or not isinstance(humidity, int | float | np.integer | np.floating)
        or not 0.0 <= float(humidity) <= 1.0
    ):
        raise InputError(f"expected humidity in [0, 1], got {humidity!r}")


def saastamoinen_radians(
    lat: np.ndarray, h_in: np.ndarray, el: np.ndarray, sin_el: np.ndarray, humidity: float
) -> np.ndarray:
    """:func:`saastamoinen_delay` on checked arrays (radians), with ``sin_el`` given."""
    h = np.clip(h_in, 0.0, 1e4)  # safe values; outside the domain is NaN below
    pressure = 1013.25 * (1.0 - 2.2557e-5 * h) ** 5.2568
    temp = 15.0 - 6.5e-3 * h + 273.16
    e = 6.108 * humidity * np.exp((17.15 * temp - 4684.0) / (temp - 38.45))
    cos_z = sin_el
    with np.errstate(invalid="ignore"):  # cos(±inf): NaN, outside the domain below
        cos_2lat = np.cos(2.0 * lat)
    dry = 0.0022768 * pressure / (1.0 - 0.00266 * cos_2lat - 0.00028 * h / 1e3)
    wet = 0.002277 * (1255.0 / temp + 0.05) * e
    ok = (el > 0.0) & (el <= 0.5 * np.pi) & (np.abs(lat) <= 0.5 * np.pi)
    ok &= (h_in >= H_LOW) & (h_in <= 1e4)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(ok, (dry + wet) / cos_z, np.nan)


def iono_free(p1: object, p2: object, f1: float = F_L1, f2: float = F_L2) -> np.ndarray:
    """The first-order ionosphere-free combination ``(f1² P1 − f2² P2)/(f1² − f2²)`` (m);
    ``f1``, ``f2`` two different finite positive frequencies (Hz), else InputError."""
    for name, f in (("f1", f1), ("f2", f2)):
        if isinstance(f, bool) or not isinstance(f, int | float | np.integer | np.floating):
            raise InputError(f"expected {name} as a frequency in Hz, got {f!r}")
        if not 0.0 < float(f) < np.inf:
            raise InputError(f"expected {name} as a finite frequency > 0 Hz, got {f!r}")
    if float(f1) == float(f2):  # no combination: division by zero
        raise InputError(f"expected two different frequencies, got f1 = f2 = {f1!r}")
    a = as_array(p1, (), "p1")
    b = as_array(p2, (), "p2")
    broadcast_batch(("p1", a), ("p2", b))
    g = (f1 / f2) ** 2
    return (g * a - b) / (g - 1.0)


def sagnac_rotate(sat_ecef: object, travel_time: object) -> np.ndarray:
    """Satellite positions ``(..., 3)`` from the ECEF frame at transmission into the one at
    reception, ``travel_time (...)`` s later: ``R_z(−Ω̇e τ) s`` (the Earth turned by Ω̇e τ
    under the signal; ~20-30 m at GPS ranges). IS-GPS-200N 20.3.3.4.3.4."""
    s = as_array(sat_ecef, (3,), "satellite positions")
    tau = as_array(travel_time, (), "travel time")
    if s.shape == (3,) and tau.shape == () and abs(float(tau)) < 1e300:  # one: Python floats
        x1, y1, z1 = s.tolist()  # (inf − inf is NaN there without numpy's RuntimeWarning)
        return np.array([*sagnac1(x1, y1, float(tau)), z1])
    try:
        batch = np.broadcast_shapes(s.shape[:-1], tau.shape)
    except ValueError:
        raise InputError(
            "expected satellite positions (..., 3) and travel times (...) whose batch shapes "
            f"broadcast, got {s.shape} and {tau.shape}"
        ) from None
    theta = OMEGA_E * tau
    if np.all(np.abs(theta) < 1e-3):  # always for GPS (θ ~ 5e-6): Taylor, exact to round-off
        t2 = theta * theta  # (the next terms, θ⁶/720 and θ⁷/5040, are below 1e-21)
        c, sn = 1.0 - t2 * (0.5 - t2 / 24.0), theta * (1.0 - t2 * (1.0 / 6.0 - t2 / 120.0))
    else:
        with np.errstate(invalid="ignore"):  # an infinite travel time: NaN, no warning
            c, sn = np.cos(theta), np.sin(theta)
    x, y = s[..., 0], s[..., 1]  # R_z(−θ) written out: 3 of its 9 entries are not 0 or 1
    z = np.broadcast_to(s[..., 2], batch)
    with np.errstate(invalid="ignore"):  # an infinite position: inf − inf is NaN, no warning
        return np.stack([c * x + sn * y, c * y - sn * x, z], axis=-1)
