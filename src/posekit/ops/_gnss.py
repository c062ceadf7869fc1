"""The per-(epoch, satellite) GNSS formulas in plain Python floats, compiled by numba.

The twins of the numpy batch code of :mod:`posekit.gnss.ephemeris` (the IS-GPS-200 user
algorithm, the clock polynomial), :mod:`posekit.gnss.corrections` (Sagnac, Klobuchar,
Saastamoinen), the model of :mod:`posekit.gnss.positioning` and the closed-form 4x4 normal
equations of :mod:`posekit.gnss._lsq4`, operation for operation in the same order (the numpy
code stays the reference; tests/gnss/test_fast.py holds the compiled loops of
:mod:`posekit._fast._gnss` to it). Leaf functions only: arithmetic, comparisons and ``math``,
what numba's nopython mode compiles; they also run as plain Python (the tests call them).
They live in the ops layer, beside :mod:`posekit.ops._geodetic`, because the compiled loops
(:mod:`posekit._fast`, the ops layer) may not import upward from ``posekit.gnss``.
"""

from __future__ import annotations

import math

__all__ = [
    "SCREEN",
    "STIFF",
    "bancroft_roots1",
    "clock_poly",
    "inverse4",
    "kepler1",
    "klobuchar1",
    "ldl4",
    "ldl_solve4",
    "lorentz",
    "model1",
    "nan_to_num1",
    "qmul4",
    "saastamoinen1",
    "saastamoinen_zenith",
    "sagnac1",
    "satellite1",
    "wrap_half_week1",
]

WEEK = 604800.0  # s (posekit.gnss.time.SECONDS_PER_WEEK)
C = 299792458.0  # m/s (posekit.gnss.ephemeris.C)
MU = 3.986005e14  # m³/s² (ephemeris.MU)
OMEGA_E = 7.2921151467e-5  # rad/s (ephemeris.OMEGA_E)
F_REL = -2.0 * math.sqrt(MU) / C**2  # s/√m (ephemeris.F_REL)
_ROUND = 1.5 * 2.0**52  # (v + _ROUND) - _ROUND: v rounded half to even (np.round), |v| < 2^51
_HUGE = 1.7976931348623157e308  # np.nan_to_num's replacement of +inf
_SIN_1MRAD = math.sin(1e-3)  # positioning._SIN_1MRAD
#: Hadamard's ratio ``det N / ∏ N_kk`` of normal equations at or below which they count as
#: singular: the rank test (gnss._lsq4.factor's default) ...
SCREEN = 1e-24
#: ... and for a Gauss-Newton step (gnss.wls.STIFF): such a step is redone by QR (weights
#: spanning > 1e8, near-flat geometry; >= 2e-3 in every measured epoch, so the hot path never is)
STIFF = 1e-8


def wrap_half_week1(d: float) -> float:
    """``d − 604800·round(d / 604800)`` (:func:`posekit.gnss.time.wrap_half_week`)."""
    return d - WEEK * ((d / WEEK + _ROUND) - _ROUND)


def nan_to_num1(v: float) -> float:
    """``np.nan_to_num`` of one float: NaN -> 0, ±inf -> ±max float."""
    if v != v:
        return 0.0
    if v == math.inf:
        return _HUGE
    if v == -math.inf:
        return -_HUGE
    return v


def clock_poly(af0: float, af1: float, af2: float, toc: float, toc_week: float,
               w: float, s: float) -> float:  # fmt: skip
    """``af0 + dt (af1 + dt af2)`` at ``dt = t − toc`` (half-week wrapped), s
    (ephemeris.clock_from_fields)."""
    dt = wrap_half_week1((w - toc_week) * WEEK + (s - toc))
    return af0 + dt * (af1 + dt * af2)


def kepler1(M: float, e: float) -> float:
    """``E − e sin E = M`` by Newton from ``M + e sin M``, to a step below 1e-15 (1 + |E|)
    (ephemeris.kepler, per element)."""
    E = M + e * math.sin(M)
    for _ in range(30):
        step = (E - e * math.sin(E) - M) / (1.0 - e * math.cos(E))
        E = E - step
        if not abs(step) > 1e-15 * (1.0 + abs(E)):
            break
    return E


def satellite1(
    f: tuple[float, ...], w: float, tow: float, p: float, l1: bool
) -> tuple[float, float, float, float]:
    """One satellite at transmission (positioning._satellites): ECEF ``x, y, z`` (m, the frame
    at transmit time) and the clock-corrected pseudorange ``p + c (Δt_sv [− TGD])``.

    ``f``: the fields of ``ephemeris.STATE_FIELDS`` in that order (NaN without an ephemeris); ``w``
    the week (as a float), ``tow`` the epoch's receive time, ``p`` the pseudorange.
    """
    (sqrt_a, dn, m0, e, omega, cus, cuc, crs, crc, cis, cic, i0, idot, om0, omdot, toe, wk,
     af0, af1, af2, toc, toc_week, tgd) = f  # fmt: skip
    t_sv = tow - (p if math.isfinite(p) else 0.0) / C
    dt = nan_to_num1(clock_poly(af0, af1, af2, toc, toc_week, w, t_sv))
    dt = nan_to_num1(clock_poly(af0, af1, af2, toc, toc_week, w, t_sv - dt))
    s = t_sv - dt
    A = sqrt_a * sqrt_a
    n = math.sqrt(MU / (A * A * A)) + dn
    tk = wrap_half_week1((w - wk) * WEEK + (s - toe))
    E = kepler1(m0 + n * tk, e)
    sinE, cosE = math.sin(E), math.cos(E)
    q = math.sqrt(1.0 - e * e)
    phi = math.atan2(q * sinE, cosE - e) + omega
    s2, c2 = math.sin(2.0 * phi), math.cos(2.0 * phi)
    u = phi + cus * s2 + cuc * c2
    r = A * (1.0 - e * cosE) + crs * s2 + crc * c2
    inc = i0 + idot * tk + cis * s2 + cic * c2
    Om = om0 + (omdot - OMEGA_E) * tk - OMEGA_E * toe
    cu, su = math.cos(u), math.sin(u)
    xp, yp = r * cu, r * su
    cO, sO, ci, si = math.cos(Om), math.sin(Om), math.cos(inc), math.sin(inc)
    x, y, z = xp * cO - yp * ci * sO, xp * sO + yp * ci * cO, yp * si
    dtc = wrap_half_week1((w - toc_week) * WEEK + (s - toc))
    rel = F_REL * e * sqrt_a
    clock = af0 + dtc * (af1 + dtc * af2) + rel * sinE
    if l1:
        clock = clock - tgd
    return x, y, z, p + C * clock


def sagnac1(x: float, y: float, tau: float) -> tuple[float, float]:
    """``R_z(−Ω̇e τ)`` on the first two coordinates (corrections.sagnac_rotate)."""
    theta = OMEGA_E * tau
    if abs(theta) < 1e-3:
        t2 = theta * theta
        c, sn = 1.0 - t2 * (0.5 - t2 / 24.0), theta * (1.0 - t2 * (1.0 / 6.0 - t2 / 120.0))
    else:
        c, sn = math.cos(theta), math.sin(theta)
    return c * x + sn * y, c * y - sn * x


def klobuchar1(
    a0: float, a1: float, a2: float, a3: float, b0: float, b1: float, b2: float, b3: float,
    t: float, lat: float, lon: float, cos_az: float, sin_az: float, el: float,
) -> float:  # fmt: skip
    """L1 delay (m), ``lat, lon, el`` in semicircles (corrections.klobuchar_semicircles)."""
    psi = 0.0137 / (el + 0.11) - 0.022
    phi_i = lat + psi * cos_az
    phi_i = -0.416 if phi_i < -0.416 else (0.416 if phi_i > 0.416 else phi_i)
    lam_i = lon + psi * sin_az / math.cos(phi_i * math.pi)
    phi_m = phi_i + 0.064 * math.cos((lam_i - 1.617) * math.pi)
    local = (43200.0 * lam_i + t) % 86400.0
    s = 0.53 - el
    slant = 1.0 + 16.0 * (s * s * s)
    amp = a0 + phi_m * (a1 + phi_m * (a2 + phi_m * a3))
    amp = 0.0 if amp < 0.0 else amp
    per = b0 + phi_m * (b1 + phi_m * (b2 + phi_m * b3))
    per = 72000.0 if per < 72000.0 else per
    x = 2.0 * math.pi * (local - 50400.0) / per
    x2 = x * x
    day = amp * (1.0 - x2 * (0.5 - x2 / 24.0)) if abs(x) < 1.57 else 0.0
    delay = C * slant * (5e-9 + day)
    return delay if el >= 0.0 else math.nan


#: Saastamoinen's lowest receiver height (m, ellipsoidal): below the lowest land, the Dead Sea
#: shore at about −410 m (RTKLIB's −100 m left it without a fix); heights below 0 count as 0
H_LOW = -500.0


def saastamoinen_zenith(lat: float, h_in: float, humidity: float) -> float:
    """Zenith delay ``dry + wet`` (m) of the standard atmosphere at the receiver, NaN outside
    its heights (corrections.saastamoinen_radians before the division by cos z; per epoch, as the
    numpy path's broadcast computes it once per epoch)."""
    h = 0.0 if h_in < 0.0 else (1e4 if h_in > 1e4 else h_in)
    pressure = 1013.25 * (1.0 - 2.2557e-5 * h) ** 5.2568
    temp = 15.0 - 6.5e-3 * h + 273.16
    e = 6.108 * humidity * math.exp((17.15 * temp - 4684.0) / (temp - 38.45))
    dry = 0.0022768 * pressure / (1.0 - 0.00266 * math.cos(2.0 * lat) - 0.00028 * h / 1e3)
    wet = 0.002277 * (1255.0 / temp + 0.05) * e
    return dry + wet if h_in >= H_LOW and h_in <= 1e4 else math.nan


def saastamoinen1(zenith: float, el: float, sin_el: float) -> float:
    """The slant delay (m) of :func:`saastamoinen_zenith`'s ``zenith`` at elevation ``el``."""
    if not el > 0.0:
        return math.nan
    return zenith / sin_el if sin_el != 0.0 else math.copysign(math.inf, zenith)


def ldl4(n: tuple[float, ...], screen: float) -> tuple[float, ...]:
    """``N = L D Lᵀ`` of the symmetric 4x4 ``n = (n00, n10, n20, n30, n11, n21, n31, n22,
    n32, n33)`` (_lsq4.factor): ``(d0, d1, d2, d3, l10, l20, l30, l21, l31, l32, singular)``
    with the singular screen (Hadamard's ratio ≤ ``screen``, or NaN: :data:`SCREEN` for the
    rank test, gnss.wls.STIFF for a step); a singular ``N`` is factored as I (d = 1, l = 0),
    as there."""
    n00, n10, n20, n30, n11, n21, n31, n22, n32, n33 = n
    l10, l20, l30 = n10 / n00, n20 / n00, n30 / n00
    d1 = n11 - l10 * n10
    u21, u31 = n21 - l20 * n10, n31 - l30 * n10
    l21, l31 = u21 / d1, u31 / d1
    d2 = n22 - l20 * n20 - l21 * u21
    u32 = n32 - l30 * n20 - l31 * u21
    l32 = u32 / d2
    d3 = n33 - l30 * n30 - l31 * u31 - l32 * u32
    det = n00 * d1 * d2 * d3
    if not det > screen * (n00 * n11 * n22 * n33):
        return 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0
    return n00, d1, d2, d3, l10, l20, l30, l21, l31, l32, 0.0


def ldl_solve4(
    n: tuple[float, ...], b: tuple[float, float, float, float], screen: float
) -> tuple[float, float, float, float, bool]:
    """``N x = b`` through :func:`ldl4` (_lsq4.solve) and its singular screen at ``screen``
    (where singular, ``N`` counts as I: ``x = b``)."""
    d0, d1, d2, d3, l10, l20, l30, l21, l31, l32, singular = ldl4(n, screen)
    b0, b1, b2, b3 = b
    z1 = b1 - l10 * b0
    z2 = b2 - l20 * b0 - l21 * z1
    z3 = b3 - l30 * b0 - l31 * z1 - l32 * z2
    x3 = z3 / d3
    x2 = z2 / d2 - l32 * x3
    x1 = z1 / d1 - l21 * x2 - l31 * x3
    x0 = b0 / d0 - l10 * x1 - l20 * x2 - l30 * x3
    return x0, x1, x2, x3, singular != 0.0


def inverse4(n: tuple[float, ...], max_cond: float) -> tuple[tuple[float, ...], bool]:
    """``N⁻¹`` (the same 10 entries, order of ``n``) through :func:`ldl4` (_lsq4.inverse) and
    gnss.wls.inverse_normal's rank test: singular, or ``tr N · tr N⁻¹`` not ≤ ``max_cond``
    (with a singular ``N`` counted as I, as there)."""
    d0, d1, d2, d3, l10, l20, l30, l21, l31, l32, singular = ldl4(n, SCREEN)
    m10, m21, m32 = -l10, -l21, -l32
    m20 = -(l20 + l21 * m10)
    m31 = -(l31 + l32 * m21)
    m30 = -(l30 + l31 * m10 + l32 * m20)
    i0, i1, i2, i3 = 1.0 / d0, 1.0 / d1, 1.0 / d2, 1.0 / d3
    q33 = i3
    q32, q31, q30 = m32 * i3, m31 * i3, m30 * i3
    q22 = i2 + m32 * m32 * i3
    q21 = m21 * i2 + m32 * m31 * i3
    q20 = m20 * i2 + m32 * m30 * i3
    q11 = i1 + m21 * m21 * i2 + m31 * m31 * i3
    q10 = m10 * i1 + m21 * m20 * i2 + m31 * m30 * i3
    q00 = i0 + m10 * m10 * i1 + m20 * m20 * i2 + m30 * m30 * i3
    trn = 4.0 if singular != 0.0 else n[0] + n[4] + n[7] + n[9]
    cond = trn * (q00 + q11 + q22 + q33)
    q = (q00, q10, q20, q30, q11, q21, q31, q22, q32, q33)
    return q, singular != 0.0 or not cond <= max_cond


def model1(
    s: tuple[float, float, float], x: tuple[float, float, float], R: tuple[float, ...],
    lat: float, lon: float, zenith: float, tow: float, ion: tuple[float, ...], iono: int,
    tropo: bool, sagnac: bool, sig_ura: float,
) -> tuple[float, float, float, float, float, float, float, float, float]:  # fmt: skip
    """The measurement model of one satellite at receiver ``x`` (positioning._Model.at).

    ``s``: the satellite at transmission; ``R``: ``R_ECEF_ENU`` at ``(lat, lon)`` row by row;
    ``iono``: 0 none, 1 Klobuchar (``ion`` its 8 coefficients), 2 iono-free; ``zenith``:
    :func:`saastamoinen_zenith` at the receiver (with ``tropo``). Returns the
    rotated satellite ``x, y, z``, azimuth, elevation, ionosphere and troposphere delays (m),
    the sine of the elevation (from the ENU vector) and the weight ``1/σ²`` (before masks).
    """
    dx, dy, dz = s[0] - x[0], s[1] - x[1], s[2] - x[2]
    tau = math.sqrt(dx * dx + dy * dy + dz * dz) / C
    if not math.isfinite(tau):
        tau = 0.0
    sx, sy, sz = s
    if sagnac:
        sx, sy = sagnac1(s[0], s[1], tau)
    dx, dy, dz = sx - x[0], sy - x[1], sz - x[2]
    e = dx * R[0] + dy * R[3] + dz * R[6]
    n = dx * R[1] + dy * R[4] + dz * R[7]
    u = dx * R[2] + dy * R[5] + dz * R[8]
    e = e if math.isfinite(e) else 1.0
    n = n if math.isfinite(n) else 1.0
    u = u if math.isfinite(u) else 1.0
    hor2 = e * e + n * n
    hor = math.sqrt(hor2)
    az = math.atan2(e, n)
    az = az + 2.0 * math.pi if az < 0 else az + 0.0
    if az >= 2.0 * math.pi or (e == 0 and n == 0):
        az = 0.0
    el = math.atan2(u, hor)
    sin_el = u / math.sqrt(hor2 + u * u)
    cos_az, sin_az = (n / hor, e / hor) if hor > 0.0 else (1.0, 0.0)
    se = _SIN_1MRAD if sin_el < _SIN_1MRAD else sin_el
    di = 0.0
    if iono == 1:
        pi = math.pi
        a0, a1, a2, a3, b0, b1, b2, b3 = ion
        di = klobuchar1(a0, a1, a2, a3, b0, b1, b2, b3, tow, lat / pi, lon / pi, cos_az,
                        sin_az, el / pi)  # fmt: skip
    dt = saastamoinen1(zenith, el, sin_el) if tropo else 0.0
    var = 0.09 * (1.0 + 1.0 / se) * (9.0 if iono == 2 else 1.0)
    var += sig_ura * sig_ura + 0.09
    var += (0.5 * di) * (0.5 * di) if iono == 1 else (0.0 if iono == 2 else 25.0)
    var += (0.3 / (se + 0.1)) * (0.3 / (se + 0.1)) if tropo else 9.0
    return sx, sy, sz, az, el, di, dt, sin_el, 1.0 / var


def lorentz(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    """``⟨a, b⟩ = a·b (space) − a₃b₃`` (gnss.bancroft.lorentz)."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] - a[3] * b[3]


def qmul4(q: tuple[float, ...], g: tuple[float, ...]) -> tuple[float, float, float, float]:
    """``Q g`` for the symmetric ``q`` in :func:`ldl4`'s entry order."""
    q00, q10, q20, q30, q11, q21, q31, q22, q32, q33 = q
    return (
        q00 * g[0] + q10 * g[1] + q20 * g[2] + q30 * g[3],
        q10 * g[0] + q11 * g[1] + q21 * g[2] + q31 * g[3],
        q20 * g[0] + q21 * g[1] + q22 * g[2] + q32 * g[3],
        q30 * g[0] + q31 * g[1] + q32 * g[2] + q33 * g[3],
    )


def bancroft_roots1(
    q: tuple[float, ...], g: tuple[float, ...], h: tuple[float, ...]
) -> tuple[float, float, float, float, float, float, float, float]:
    """Both of Bancroft's candidates ``w = u + Λ v`` (4 values each) from ``Q = (BᵀWB)⁻¹``,
    ``g = BᵀW α`` and ``h = BᵀW 1`` (gnss.bancroft.bancroft_roots: ``u = Q g``, ``v = Q h``, the
    stable pair of roots of ``⟨v,v⟩Λ² + 2(⟨u,v⟩ − 1)Λ + ⟨u,u⟩ = 0``)."""
    u, v = qmul4(q, g), qmul4(q, h)
    a2 = lorentz(v, v)
    b2 = lorentz(u, v) - 1.0
    c2 = lorentz(u, u)
    disc = b2 * b2 - a2 * c2
    disc = 0.0 if disc < 0.0 else disc
    qq = -(b2 + math.copysign(math.sqrt(disc), b2))
    l0, l1 = qq / a2, c2 / qq
    return (
        u[0] + l0 * v[0], u[1] + l0 * v[1], u[2] + l0 * v[2], u[3] + l0 * v[3],
        u[0] + l1 * v[0], u[1] + l1 * v[1], u[2] + l1 * v[2], u[3] + l1 * v[3],
    )  # fmt: skip
