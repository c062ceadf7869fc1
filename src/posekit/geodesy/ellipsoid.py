"""Reference ellipsoids of revolution, stored by their defining constants.

An :class:`Ellipsoid` is defined by its semi-major axis ``a`` (metres) and flattening ``f``
(``b = a (1 - f)``); everything else is derived once. ``f = 0`` is a sphere, ``0 < f < 1`` an
oblate and ``-1e6 ≤ f < 0`` a prolate ellipsoid (all three are supported by the conversions).

Sources: WGS84 (NIMA TR8350.2), GRS80 (Moritz 1980), WGS72; the spheres and planetary bodies are
the IAU 2015 values as listed by PROJ (``pyproj.CRS("IAU_2015:...")``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from posekit.errors import InputError

__all__ = [
    "ELLIPSOIDS",
    "GRS80",
    "MARS",
    "MOON",
    "SPHERE",
    "WGS72",
    "WGS84",
    "Ellipsoid",
]


_MOST_PROLATE = -1e6  # f below it: b > 1e6 a, where the closed-form inverse loses every digit
_SMALLEST_A = 2.0**-1022  # a below it is subnormal: 1/a overflows (Ellipsoid(1e-310, 0.1) gave
# the latitude 0.424 for 0.5 rad)


@dataclass(frozen=True)
class Ellipsoid:
    """An ellipsoid of revolution given by ``a`` (m) and flattening ``f`` (``-1e6 ≤ f < 1``).

    Derived constants (``b``, ``e2``, ...) are computed once in float64. Use
    :meth:`from_inverse_flattening` or :meth:`from_axes` for the usual ways of writing one.

    Raises
    ------
    TypeError
        ``a`` or ``f`` is not a real number.
    ValueError
        ``a`` is not finite and positive (or is subnormal, below 2^-1022 m), or ``f`` is not
        finite and below 1, or ``f < -1e6`` (prolate beyond b = 1e6 a).
    """

    a: float
    f: float
    name: str = ""
    b: float = field(init=False, repr=False)  #: semi-minor (polar) axis b = a (1 - f)
    e2: float = field(init=False, repr=False)  #: first eccentricity squared f (2 - f) (< 0 prolate)
    e2m: float = field(init=False, repr=False)  #: 1 - e2 = (1 - f)^2 = (b / a)^2
    ep2: float = field(init=False, repr=False)  #: second eccentricity squared e2 / (1 - e2)

    def __post_init__(self) -> None:
        a, f = _real(self.a, "a"), _real(self.f, "f")
        if not (math.isfinite(a) and a >= _SMALLEST_A):
            raise InputError(
                f"expected a finite semi-major axis a > 0 (metres), got {a!r}"
                + (" (subnormal: 1/a, the conversions' scale, overflows)" if a > 0 else "")
            )
        if not (math.isfinite(f) and f < 1):
            raise InputError(f"expected a finite flattening f < 1, got {f!r}")
        if f < _MOST_PROLATE:  # (1 - f) ** 2 overflowed past ~-1e154 (OverflowError)
            raise InputError(
                f"expected a flattening f >= {_MOST_PROLATE:g} (prolate up to b = 1e6 a, where "
                f"the conversions are verified to round-off), got {f!r}"
            )
        e2 = f * (2 - f)
        derived = dict(a=a, f=f, b=a * (1 - f), e2=e2, e2m=(1 - f) ** 2, ep2=e2 / (1 - f) ** 2)
        if not all(math.isfinite(v) for v in derived.values()):  # a = 1e300 and f = -1e6
            raise InputError(f"expected a and f whose b = a (1 - f) is finite, got {a!r}, {f!r}")
        for key, value in derived.items():
            object.__setattr__(self, key, value)

    @classmethod
    def from_inverse_flattening(cls, a: float, inv_f: float, name: str = "") -> Ellipsoid:
        """Ellipsoid from ``a`` and ``1/f`` (``inv_f = inf`` gives a sphere)."""
        inv_f = _real(inv_f, "inv_f")
        if not (inv_f > 1 or inv_f < 0):  # f = 1/inv_f < 1; NaN and 0 too
            raise InputError(
                f"expected an inverse flattening 1/f > 1 (or < 0, prolate), got {inv_f!r}"
            )
        return cls(a, 1.0 / inv_f, name)

    @classmethod
    def from_axes(cls, a: float, b: float, name: str = "") -> Ellipsoid:
        """Ellipsoid from its semi-major and semi-minor axes (``b > a`` is prolate; ``b / a``
        above 2^-53, where ``f = 1 - b/a`` is below 1 in float64)."""
        a, b = _real(a, "a"), _real(b, "b")
        if not (math.isfinite(a) and a > 0):
            raise InputError(f"expected a finite semi-major axis a > 0 (metres), got {a!r}")
        if not (math.isfinite(b) and b > 0):
            raise InputError(f"expected a finite semi-minor axis b > 0 (metres), got {b!r}")
        f = (a - b) / a
        if f >= 1.0:  # b/a below ~2^-53: f = 1 - b/a rounds to 1 (the message would say f = 1.0)
            raise InputError(
                f"expected b / a above 2^-53, got a = {a!r}, b = {b!r}: the flattening "
                "f = 1 - b/a rounds to 1 in float64"
            )
        return cls(a, f, name)

    @property
    def is_sphere(self) -> bool:
        """True when ``f == 0``."""
        return self.f == 0.0


def _real(x: object, name: str) -> float:
    text_or_flag = (bool, np.bool_, complex, np.complexfloating, str, bytes)  # np.True_: f = 1
    if isinstance(x, text_or_flag) or not hasattr(x, "__float__"):
        raise TypeError(f"expected {name} as a real number, got {type(x).__name__}")
    return float(x)  # type: ignore[arg-type, unused-ignore]


#: World Geodetic System 1984 (GPS): a = 6378137 m, 1/f = 298.257223563.
WGS84 = Ellipsoid.from_inverse_flattening(6378137.0, 298.257223563, "WGS84")
#: Geodetic Reference System 1980 (ITRF, ETRS89): 1/f = 298.257222101.
GRS80 = Ellipsoid.from_inverse_flattening(6378137.0, 298.257222101, "GRS80")
#: World Geodetic System 1972 (SGP4 / TLE work).
WGS72 = Ellipsoid.from_inverse_flattening(6378135.0, 298.26, "WGS72")
#: Sphere of the WGS84 mean radius R1 = (2a + b) / 3 = 6371008.7714 m.
SPHERE = Ellipsoid(6371008.7714, 0.0, "WGS84 mean sphere")
#: Moon, IAU 2015 sphere (IAU_2015:30100), R = 1737400 m.
MOON = Ellipsoid(1737400.0, 0.0, "Moon (IAU 2015)")
#: Mars, IAU 2015 planetographic ellipsoid (IAU_2015:49901): a = 3396190 m, b = 3376200 m.
MARS = Ellipsoid.from_axes(3396190.0, 3376200.0, "Mars (IAU 2015)")

#: Named ellipsoids by lower-case key; the classical ones are from PROJ's ``get_ellps_map()``.
ELLIPSOIDS: dict[str, Ellipsoid] = {
    "wgs84": WGS84,
    "grs80": GRS80,
    "wgs72": WGS72,
    "sphere": SPHERE,
    "moon": MOON,
    "mars": MARS,
    "wgs66": Ellipsoid.from_inverse_flattening(6378145.0, 298.25, "WGS66"),
    "pz90": Ellipsoid.from_inverse_flattening(6378136.0, 298.25784, "PZ-90"),
    "intl1924": Ellipsoid.from_inverse_flattening(6378388.0, 297.0, "International 1924"),
    "bessel": Ellipsoid.from_inverse_flattening(6377397.155, 299.1528128, "Bessel 1841"),
    "clarke1866": Ellipsoid.from_axes(6378206.4, 6356583.8, "Clarke 1866"),
    "krassovsky": Ellipsoid.from_inverse_flattening(6378245.0, 298.3, "Krassovsky 1940"),
    "airy": Ellipsoid.from_inverse_flattening(6377563.396, 299.3249646, "Airy 1830"),
}
