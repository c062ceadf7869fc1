"""Single point positioning from RINEX observations and broadcast ephemerides, batched over epochs.

The signal path, per epoch and satellite (the loops run over iterations and, for RAIM, over
satellite columns; never over epochs):

1. Transmit time from the pseudorange's own definition, ``t_tx = t_rx − P/c`` in satellite
   time, then ``− Δt_sv`` (the satellite clock, evaluated twice: it depends on its own time).
2. Satellite position, clock (with relativity) at ``t_tx``; ``P + c·Δt_sv`` (L1: − c·TGD).
3. A start from Bancroft's closed form on these ranges (no atmosphere, no Earth rotation);
   then the model at the current iterate: travel time ``τ = ‖s − x‖/c``; the satellite rotated
   into the receive-time ECEF frame (Sagnac); elevation mask; Klobuchar or the L1/L2
   ionosphere-free combination; Saastamoinen; weights ``1/σ²`` of RTKLIB's default error model
   (σ² = 0.09 (1 + 1/sin el) [×9 iono-free] + URA² + 0.3² + (0.5 I)² + (0.3/(sin el + 0.1))²),
   and one weighted Gauss-Newton step (as RTKLIB's ``pntpos``), repeated until a step is below
   1 cm (after a step below 1 m only Saastamoinen is re-evaluated); :func:`solve_position`
   (the existing machinery) then converges the geometry to 0.1 mm with the last model and
   gives DOP, residuals and the verdict.
4. Validation as RTKLIB's ``valsol``: χ² test of the normalised residuals at 0.1 % and
   GDOP ≤ 30 (``"residual_test"``, also for :func:`solve_position`'s ``"large_residuals"``).
   Failing epochs are solved again without each satellite in turn: a passing fix at which
   the left-out one is below the mask is kept (a blunder below the mask drags the
   all-satellite start); with ``raim=True`` (≥ 6 observed) the best passing exclusion that
   leaves ≥ 5. An epoch that the iterate left with < 4 satellites although ≥ 5 have ranges is
   tested at the closed-form start (σ = 100 m, χ² at 0.1 %: a gross blunder is
   ``"residual_test"``); with ≥ 4 above the mask it is ``"outside_atmosphere_model"`` where a
   fix without the troposphere passes (Saastamoinen above 10 km), else ``"residual_test"``.
   docs/gnss.md has the details and the measured cases.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from posekit._fast import kernel
from posekit._options import flag
from posekit.errors import InputError
from posekit.geodesy import WGS84, aer_from_enu, geodetic_from_ecef, rotation_ecef_enu
from posekit.gnss._chi2 import chi2_999
from posekit.gnss._raim import RESIDUAL_TEST
from posekit.gnss._raim import chi2_fails as _chi2_fails
from posekit.gnss._raim import raim as _raim
from posekit.gnss.bancroft import bancroft
from posekit.gnss.corrections import (
    check_humidity,
    iono_free,
    klobuchar_semicircles,
    saastamoinen_delay,
    saastamoinen_radians,
    sagnac_rotate,
)
from posekit.gnss.ephemeris import (
    CLOCK_FIELDS,
    ORBIT_FIELDS,
    STATE_FIELDS,
    C,
    SatelliteState,
    check_max_age,
    clock_from_fields,
    field_table,
    gather_fields,
    select,
    state_from_fields,
)
from posekit.gnss.result import SppResult
from posekit.gnss.rinex_nav import Ephemerides, read_nav
from posekit.gnss.rinex_obs import Observations, read_obs
from posekit.gnss.solve import (
    AMBIGUOUS,
    DEGENERATE,
    DOP,
    INCONSISTENT,
    LARGE_RESIDUALS,
    TOO_FEW,
    solve_position,
)
from posekit.gnss.wls import finite3, norm, row_index, wls_step

__all__ = ["spp"]

L1_CODES = ("C1", "C1C", "P1", "C1P", "C1W", "C1X")  # priority per observation (2.x, then 3.x)
L2_CODES = ("P2", "C2W", "C2P", "C2", "C2L", "C2X", "C2S")
_URA = np.array([2.4, 3.4, 4.85, 6.85, 9.65, 13.65, 24.0, 48.0, 96.0, 192.0, 384.0, 768.0,
                 1536.0, 3072.0, 6144.0])  # fmt: skip  # IS-GPS-200 20.3.3.3.1.3, m
# The model changes by up to ~1e-2 m per metre of receiver position (measured: Saastamoinen
# through the height, ~9e-3 at 5° elevation; Sagnac and Klobuchar < 1e-5): once a step moves the
# fix by less than this, the model at the previous iterate is kept (error < 0.1 mm) and
# solve_position converges the geometry to its 0.1 mm.
_MODEL_TOL = 1e-2
# below this step (m) only the troposphere is re-evaluated: Sagnac and Klobuchar move < 1e-5 m
# per metre, so after a step under 1 m they err < 1e-5 m
_LIGHT_TOL = 1.0
_SIN_1MRAD = np.sin(1e-3)
Rows = np.ndarray | slice  # epochs of the model: an index array, or slice(None) for all
NO_EPHEMERIS = "no_ephemeris"
# >= 4 satellites above the mask at the fix, dropped where an atmosphere model is undefined there
OUTSIDE_MODEL = "outside_atmosphere_model"
_START_SIGMA = 100.0  # m: the closed-form start models no atmosphere (tropo + iono < ~100 m)
_IONO = ("klobuchar", "iono-free", None)
_TROPO = ("saastamoinen", None)


def spp(
    obs: Observations | str | os.PathLike[str],
    nav: Ephemerides | str | os.PathLike[str],
    *,
    elevation_mask: float = np.deg2rad(10.0),
    iono: str | None = "klobuchar",
    tropo: str | None = "saastamoinen",
    sagnac: bool = True,
    raim: bool = False,
    humidity: float = 0.7,
    max_age: float | None = None,
    max_gdop: float = 30.0,
    degrees: bool = False,
) -> SppResult:
    """GPS single point positioning at every epoch of ``obs``.

    Parameters
    ----------
    obs, nav : Observations, Ephemerides, or paths of RINEX files
    elevation_mask : float
        Satellites below it are not used (radians, or degrees with ``degrees=True``).
    iono : "klobuchar", "iono-free" or None
        Klobuchar from the navigation header's coefficients on L1 C/A, or the L1/L2
        ionosphere-free combination, or no correction.
    tropo : "saastamoinen" or None
    sagnac : bool
        Rotate satellites into the receive-time frame (False only to measure its effect).
    raim : bool
        Exclude one satellite of a failing epoch with >= 6 observed satellites (RAIM-FDE):
        the failure may be the residual test or any other (a gross blunder).
    humidity : float
        Relative humidity of Saastamoinen's standard atmosphere (RTKLIB's pntpos: 0.7).
    max_age : float, optional
        Largest ``|t − toe|`` of a usable ephemeris, s; by default half of each record's fit
        interval (4 h where the file gives 0 or nothing: 2 h, RTKLIB's limit).
    max_gdop : float
        Epochs with a larger GDOP fail as ``"degenerate_geometry"``.

    Returns
    -------
    SppResult
    """
    if iono not in _IONO or tropo not in _TROPO:
        raise InputError(
            f"expected iono in {_IONO} and tropo in {_TROPO}, got {iono!r} and {tropo!r}"
        )
    degrees, sagnac, raim = flag(degrees, "degrees"), flag(sagnac, "sagnac"), flag(raim, "raim")
    if isinstance(elevation_mask, bool) or not isinstance(elevation_mask, int | float | np.number):
        raise InputError(f"expected elevation_mask as a number, got {elevation_mask!r}")
    mask = float(np.deg2rad(elevation_mask) if degrees else elevation_mask)
    if not -np.pi / 2 <= mask < np.pi / 2:  # NaN too
        raise InputError(f"expected elevation_mask in [-90°, 90°), got {elevation_mask!r}")
    check_humidity(humidity)
    check_max_age(max_age)
    o = obs if isinstance(obs, Observations) else read_obs(obs)
    n = nav if isinstance(nav, Ephemerides) else read_nav(nav)
    if iono == "klobuchar" and n.ion is None:
        raise InputError(f"{n.source or 'nav'}: no ION ALPHA / ION BETA for iono='klobuchar'")
    return _solve(o, n, mask, iono, tropo, sagnac, raim, humidity, max_age, max_gdop)


def _code(obs: Observations, names: tuple[str, ...], band: str) -> np.ndarray:
    """The pseudoranges of one band ``(T, S)``: for each epoch and satellite the value of the
    first code of ``names`` that has one there (as RTKLIB's code priority), NaN where none is a
    range (a zero, RINEX's "missing", or negative). A file that lists C1 and P1 but fills only
    P1 for a satellite keeps that satellite on P1 (its P1−C1 bias, a few dm, goes with it)."""
    present = [name for name in names if name in obs.data]
    if not present:
        raise InputError(f"{obs.source}: no {band} pseudorange; expected one of {names}")
    P = np.full(np.shape(obs.data[present[0]]), np.nan)
    for name in present:
        v = np.asarray(obs.data[name], dtype=float)
        with np.errstate(invalid="ignore"):
            P = np.where(np.isnan(P) & (v > 0.0), v, P)
    return P


def _solve(
    o: Observations, n: Ephemerides, mask: float, iono: str | None, tropo: str | None,
    sagnac: bool, raim: bool, humidity: float, max_age: float | None, max_gdop: float,
) -> SppResult:  # fmt: skip
    P = _code(o, L1_CODES, "L1")
    if iono == "iono-free":
        P = iono_free(P, _code(o, L2_CODES, "L2"))
    idx = select(n, o.prn, o.week, o.tow, max_age=max_age)
    has_obs = np.isfinite(P)
    sat, rho, acc = _satellites(n, idx, o.week[:, None], o.tow[:, None], P, iono != "iono-free")
    valid = has_obs & (idx >= 0) & np.isfinite(rho) & finite3(sat)
    sig = _URA[np.minimum(np.searchsorted(_URA, acc), _URA.size - 1)]
    sig = np.where(np.isfinite(acc), sig, _URA[-1])
    model = _Model(sat, rho, valid, sig, o.tow, n.ion, iono, tropo, sagnac, humidity)
    fix = model.iterate(mask, max_gdop, slice(None), None)
    fix["excluded"] = np.zeros(P.shape, bool)
    bad = _chi2_fails(fix) | (fix["reason"] == LARGE_RESIDUALS)  # two tests, one verdict
    fix["reason"][bad] = RESIDUAL_TEST
    reason, n_valid = fix["reason"], np.sum(valid, -1)  # (_raim writes into fix's arrays)
    lost = np.flatnonzero((reason == TOO_FEW) & (n_valid >= 5))  # lost on the way: a blunder?
    if lost.size:
        reason[lost[_start_fails(sat[lost], rho[lost], valid[lost])]] = RESIDUAL_TEST
    seen = valid & (fix["el"] >= mask)  # not too few: the models dropped them (a height > 10 km)
    out = np.flatnonzero((reason == TOO_FEW) & (np.sum(seen, -1) >= 4))
    if out.size:  # the receiver is outside the model if a fix without it passes; else a blunder
        ok = _fits_without_tropo(model, out, mask, max_gdop)  # dragged the iterate out of it
        reason[out] = np.where(ok, OUTSIDE_MODEL, RESIDUAL_TEST)
    # the closed-form start uses every satellite (no elevation is known before a position), so
    # a blunder on one below the mask drags the iterate until that one looks above it: such an
    # epoch is solved again without each satellite in turn, and a passing fix at which that one
    # is below the mask is the fix (the mask, not an exclusion)
    retry = np.flatnonzero((reason == RESIDUAL_TEST) & (n_valid >= 5))
    if retry.size:
        _raim(model, fix, retry, mask, max_gdop, True)
    failed = reason != ""  # any failure, as RTKLIB's pntpos (not only the χ² test)
    if raim and failed.any():
        _raim(model, fix, np.flatnonzero(failed & (n_valid >= 6)), mask, max_gdop)
    reason[(np.sum(has_obs, -1) >= 4) & (np.sum(valid, -1) < 4)] = NO_EPHEMERIS
    ok = reason == ""
    used = ok[:, None] & (fix["w"] > 0)
    dop = DOP(
        *(np.where(ok, fix["dop"][k], np.nan) for k in ("gdop", "pdop", "hdop", "vdop", "tdop"))
    )
    return SppResult(
        week=o.week.copy(), tow=o.tow.copy(), time=o.week * 604800.0 + o.tow,
        position=np.where(ok[:, None], fix["position"], np.nan),
        clock_bias=np.where(ok, fix["clock_bias"], np.nan),
        success=ok, reason=reason.astype(str), dop=dop, satellites=o.satellites,
        used=used, excluded=fix["excluded"], residuals=np.where(used, fix["residuals"], np.nan),
        azimuth=fix["az"], elevation=fix["el"], iono_delay=fix["iono"], tropo_delay=fix["tropo"],
        elevation_mask=mask,
    )  # fmt: skip


def _satellites(
    n: Ephemerides, idx: np.ndarray, week: np.ndarray, tow: np.ndarray, P: np.ndarray, l1: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Satellites at transmission ``(T, S, 3)``, the clock-corrected pseudoranges and the
    URA ``(T, S)`` (compiled where :func:`_compiled` says so, else :func:`_satellites_np`)."""
    fast = _compiled("gnss_satellites", P.shape[0])
    if fast is None:
        state, rho = _satellites_np(n, idx, week, tow, P, l1)
        return state.position, rho, state.accuracy
    table = field_table(n, STATE_FIELDS)
    pos, rho = fast(table, idx, week, tow, P, l1)
    return pos, rho, table[-1, np.where(idx >= 0, idx, len(n))]


def _compiled(name: str, epochs: int) -> Any:
    """The compiled kernel ``name`` (:mod:`posekit._fast._gnss`) or None for the numpy path.
    The size given to :func:`posekit._fast.kernel` is the ``(epochs, 4)`` solution's: jobs
    below 512 epochs (the 0759 file's 120) never pay numba's load, unless it is loaded."""
    return kernel(name, 4 * epochs)


def _satellites_np(
    n: Ephemerides, idx: np.ndarray, week: np.ndarray, tow: np.ndarray, P: np.ndarray, l1: bool
) -> tuple[SatelliteState, np.ndarray]:
    """Satellite states at transmission and the clock-corrected pseudoranges ``(T, S)``."""
    t_sv = tow - np.where(np.isfinite(P), P, 0.0) / C  # satellite time of transmission
    fields = gather_fields(n, idx, STATE_FIELDS)  # every ephemeris field, gathered once
    poly = fields[len(ORBIT_FIELDS) : len(ORBIT_FIELDS) + len(CLOCK_FIELDS)]
    dt = np.nan_to_num(clock_from_fields(poly, week, t_sv))
    dt = np.nan_to_num(clock_from_fields(poly, week, t_sv - dt))  # at its own time: < 1e-15 s
    # the relativistic term (< 50 ns) is left out of the time argument only (< 0.2 mm of orbit),
    # as RTKLIB's ephclk; the clock correction below includes it
    state = state_from_fields(fields, week, t_sv - dt, rates=False)  # no velocity: not needed here
    clock = state.clock - state.tgd if l1 else state.clock
    return state, P + C * clock


def _padded(sat: np.ndarray, rho: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, ...]:
    """At least 4 satellite columns (solve_position's shape rule), extra ones unused."""
    extra = max(0, 4 - rho.shape[-1])
    if extra:
        sat = np.concatenate([sat, np.full(sat.shape[:-2] + (extra, 3), np.nan)], axis=-2)
        rho = np.concatenate([rho, np.full(rho.shape[:-1] + (extra,), np.nan)], axis=-1)
        w = np.concatenate([w, np.zeros(w.shape[:-1] + (extra,))], axis=-1)
    return sat, rho, w


class _Model:
    """The measurement model at a receiver position: corrected ranges, weights, geometry."""

    def __init__(
        self, sat: np.ndarray, rho: np.ndarray, valid: np.ndarray, sig_ura: np.ndarray,
        tow: np.ndarray, ion: np.ndarray | None, iono: str | None, tropo: str | None,
        sagnac: bool, humidity: float,
    ) -> None:  # fmt: skip
        self.sat, self.rho, self.valid, self.sig_ura = sat, rho, valid, sig_ura
        self.tow, self.ion, self.iono, self.tropo = tow, ion, iono, tropo
        self.sagnac, self.humidity = sagnac, humidity

    def at(self, rows: Rows, x: np.ndarray, mask: float) -> dict[str, np.ndarray]:
        """Rotated satellites ``(n, S, 3)``, corrected ranges, weights ``(n, S)`` at ``x (n, 3)``."""
        sat0, tow = self.sat[rows], self.tow[rows]
        fast = _compiled("gnss_model", x.shape[0])
        if fast is not None:
            llh = geodetic_from_ecef(x)
            ion = np.zeros(8) if self.ion is None else np.asarray(self.ion, dtype=float)
            code = {None: 0, "klobuchar": 1, "iono-free": 2}[self.iono]
            return fast(
                sat0, x, rotation_ecef_enu(llh), llh, tow, self.rho[rows], self.valid[rows],
                self.sig_ura[rows], ion, code, self.tropo is not None, self.sagnac,
                self.humidity, mask,
            )  # fmt: skip
        tau = norm(sat0 - x[:, None, :]) / C
        sat = sagnac_rotate(sat0, np.where(np.isfinite(tau), tau, 0.0)) if self.sagnac else sat0
        llh = geodetic_from_ecef(x)
        enu = (sat - x[:, None, :]) @ rotation_ecef_enu(llh)  # R_ECEF_ENUᵀ d, row-wise
        enu = np.where(np.isfinite(enu), enu, 1.0)
        aer = aer_from_enu(enu)
        az, el = aer[..., 0], aer[..., 1]
        # the trigonometry of az and el from the ENU vector itself (a few ulp from cos/sin of
        # the angles, and 6 fewer transcendental functions per satellite)
        e, n, u = enu[..., 0], enu[..., 1], enu[..., 2]
        hor2 = e * e + n * n
        hor, sin_el = np.sqrt(hor2), u / np.sqrt(hor2 + u * u)
        flat = hor > 0.0  # at the zenith the azimuth is 0, as aer_from_enu's
        cos_az = np.where(flat, n / np.where(flat, hor, 1.0), 1.0)
        sin_az = np.where(flat, e / np.where(flat, hor, 1.0), 0.0)
        se = np.maximum(sin_el, _SIN_1MRAD)  # sin(max(el, 1e-3))
        lat, h = llh[:, None, 0], llh[:, None, 2]  # per epoch, broadcast over the satellites
        iono = np.zeros(el.shape)
        if self.iono == "klobuchar":
            coef, pi = np.asarray(self.ion, dtype=float), np.pi  # semicircles as klobuchar_delay
            iono = klobuchar_semicircles(
                coef, tow[:, None], lat / pi, llh[:, None, 1] / pi, cos_az, sin_az, el / pi
            )
        tropo = np.zeros(el.shape)
        if self.tropo == "saastamoinen":
            tropo = saastamoinen_radians(lat, h, el, sin_el, self.humidity)
        var = 0.09 * (1.0 + 1.0 / se) * (9.0 if self.iono == "iono-free" else 1.0)
        var += self.sig_ura[rows] ** 2 + 0.09  # ephemeris (URA) and code bias
        var += (0.5 * iono) ** 2 if self.iono == "klobuchar" else (0.0 if self.iono else 25.0)
        var += (0.3 / (se + 0.1)) ** 2 if self.tropo else 9.0
        use = self.valid[rows] & (el >= mask) & np.isfinite(iono) & np.isfinite(tropo)
        return {
            "sat": sat, "rho": np.where(use, self.rho[rows] - iono - tropo, np.nan),
            "w": np.where(use, 1.0 / var, 0.0), "az": az, "el": el, "iono": iono, "tropo": tropo,
        }  # fmt: skip

    def refresh_tropo(self, rows: Rows, x: np.ndarray, m: dict, at: Rows) -> None:
        """After a step below ``_LIGHT_TOL``: only Saastamoinen (through the height) is updated
        in ``m[...][at]``; the rest of the model moves < 1e-5 m per metre (``_MODEL_TOL``)."""
        if self.tropo != "saastamoinen":
            return
        llh = geodetic_from_ecef(x)
        tropo = saastamoinen_delay(llh[:, None, :], m["el"][at], humidity=self.humidity)
        use = m["w"][at] > 0
        m["rho"][at] = np.where(use, self.rho[rows] - m["iono"][at] - tropo, np.nan)
        m["w"][at] = np.where(use & np.isfinite(tropo), m["w"][at], 0.0)
        m["tropo"][at] = tropo

    def iterate(
        self, mask: float, max_gdop: float, rows: Rows, keep: np.ndarray | None
    ) -> dict[str, Any]:
        """Fix the epochs ``rows``: Bancroft's start, weighted Gauss-Newton steps with the model
        re-evaluated until a step is below ``_MODEL_TOL``, then :func:`solve_position`.

        ``keep (n, S)`` multiplies the weights (0 drops a satellite, for RAIM)."""
        w0 = self.valid[rows].astype(float) * (1.0 if keep is None else keep)
        x, b, first = _start(self.sat[rows], self.rho[rows], w0)
        alive = first == ""
        m = self.at(rows, x, mask)
        active = alive.copy()
        for _ in range(10):  # Gauss-Newton steps, the model re-evaluated while the fix moves
            a = np.flatnonzero(active)
            if a.size == 0:
                break
            at = row_index(a, x.shape[0])  # every epoch: views, not copies
            w = m["w"][at] if keep is None else m["w"][at] * keep[at]
            dx = _step(m["sat"][at], m["rho"][at], w, x[at], b[at])
            ok = np.all(np.isfinite(dx), axis=-1)
            x[a[ok]] += dx[ok, :3]
            b[a[ok]] += dx[ok, 3]
            step = norm(dx)
            active[a] = ok & ~(step < _MODEL_TOL)
            again, light = a[active[a] & (step >= _LIGHT_TOL)], a[active[a] & (step < _LIGHT_TOL)]
            n = x.shape[0]
            if again.size == n:  # every epoch: a new model, no scatter
                m.update(self.at(rows, x, mask))
            elif again.size:
                for k, v in self.at(_sub(rows, again), x[again], mask).items():
                    m[k][again] = v
            if light.size:
                at = row_index(light, n)
                self.refresh_tropo(_sub(rows, light) if light.size < n else rows, x[at], m, at)
        w = m["w"] if keep is None else m["w"] * keep
        sat, rho, w_pad = _padded(m["sat"], m["rho"], w)
        fix = solve_position(sat, rho, weights=w_pad, x0=x, max_gdop=max_gdop)
        reason = np.where(alive, np.asarray(fix.reason, dtype=object), first)
        S = self.rho.shape[-1]
        return {
            **m, "position": fix.position, "clock_bias": fix.clock_bias,
            "residuals": fix.residuals[:, :S], "reason": reason, "w": w, "dop": dict(vars(fix.dop)),
        }  # fmt: skip


def _sub(rows: Rows, a: np.ndarray) -> np.ndarray:
    """The model rows of the local epochs ``a`` (``rows`` an index array or ``slice(None)``)."""
    return a if isinstance(rows, slice) else rows[a]


def _start(sat: np.ndarray, rho: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, ...]:
    """Bancroft's closed form on the clock-corrected ranges (nothing else modelled): the start
    ``x (n, 3)``, ``b (n,)`` and ``reason (n,)`` ("" or why no start exists)."""
    use = (w > 0) & np.isfinite(rho) & finite3(sat)
    S = np.where(use[..., None], sat, np.array([2.0e7, 0.0, 0.0]))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        x, b, ok, ambiguous, singular4, inconsistent = bancroft(
            S, np.where(use, rho, 0.0), use.astype(float), 1e3, WGS84
        )
    reason = np.full(rho.shape[0], "", dtype=object)
    reason[~ok] = DEGENERATE
    reason[ambiguous] = AMBIGUOUS
    reason[inconsistent] = INCONSISTENT
    reason[singular4] = DEGENERATE
    reason[np.sum(use, axis=-1) < 4] = TOO_FEW
    good = reason == ""
    return np.where(good[:, None], x, 0.0), np.where(good, b, 0.0), reason


def _step(
    sat: np.ndarray, rho: np.ndarray, w: np.ndarray, x: np.ndarray, b: np.ndarray
) -> np.ndarray:
    """One weighted Gauss-Newton step ``(n, 4)`` (position, clock) at ``x (n, 3)``, ``b (n,)``;
    NaN where the normal equations are singular (fewer than 4 usable satellites)."""
    use = w > 0
    dx, singular = wls_step(sat, rho, np.sqrt(w), use, x, b)
    dx[singular] = np.nan
    return dx


def _fits_without_tropo(model: _Model, rows: np.ndarray, mask: float, gdop: float) -> np.ndarray:
    """True ``(n,)`` where the epochs ``rows`` have a passing fix without the models that can
    be undefined (Saastamoinen, Klobuchar): the receiver itself is outside them (an aircraft
    above 10 km); False where they do not (a 100 m blunder on the satellite near the zenith of a
    5-satellite epoch can drag the iterate out of the model's heights, and only the blunder is
    to blame)."""
    m = model
    iono = None if m.iono == "klobuchar" else m.iono  # (iono-free is in the ranges: defined)
    bare = _Model(m.sat, m.rho, m.valid, m.sig_ura, m.tow, m.ion, iono, None, m.sagnac, m.humidity)
    f = bare.iterate(mask, gdop, rows, None)
    return (f["reason"] == "") & ~_chi2_fails(f)


def _start_fails(sat: np.ndarray, rho: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """χ² test (0.1 %) of the closed-form start's residuals over every valid satellite at
    ``σ = _START_SIGMA``: True ``(n,)`` where the ranges fit no single position (a blunder)."""
    x, b, first = _start(sat, rho, valid.astype(float))
    r = np.where(valid, rho - norm(sat - x[:, None, :]) - b[:, None], 0.0)
    chi2 = np.sum(r * r, axis=-1) / _START_SIGMA**2
    with np.errstate(invalid="ignore"):
        return (first == "") & ~(chi2 <= chi2_999(np.sum(valid, axis=-1) - 4))
