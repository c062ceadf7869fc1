"""``posekit geo``: geodetic ⇄ ECEF ⇄ ENU / NED / AER, one point or many, any preset ellipsoid.

Every conversion goes through ECEF: ``FROM -> ECEF -> each --to``; the local frames (ENU, NED,
AER) are those of ``--origin lat lon h`` (``posekit.geodesy.enu_frame``).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import Any

import numpy as np

from posekit import geodesy
from posekit.cli._common import (
    add_output_options,
    add_to,
    check_batch,
    dedupe,
    digits,
    names_and_values,
    numbers,
    rows,
    run_batch,
    subparser,
)
from posekit.cli.errors import DataError, Kernel, UsageError
from posekit.cli.output import answer, echo, emit_json, render, rep_block
from posekit.cli.parsing import Once
from posekit.cli.reps import Entry, Registry, Rep
from posekit.geodesy import ELLIPSOIDS, Ellipsoid
from posekit.geodesy._latitude import top


@dataclass(frozen=True)
class GeoSettings:
    """What the command line says about every point representation."""

    degrees: bool = True
    origin: np.ndarray | None = None  # lat lon h of the local frames (enu, ned, aer)
    ellipsoid: Ellipsoid = geodesy.WGS84

    @property
    def unit(self) -> str:
        return "deg" if self.degrees else "rad"


#: long-form header names a batch file may give geodetic columns (whole sets, after the prefixed)
_GEODETIC_LONG = (
    ("lat", "lon", "alt"),
    ("lat", "lon", "height"),
    ("latitude", "longitude", "height"),
    ("latitude", "longitude", "alt"),
    ("latitude", "longitude", "h"),
)
_GEODETIC_SPELLINGS = ("llh", "lla", "geo")


def _point(
    key: str, cols: tuple[str, ...], label: str, to_ecef: Any, from_ecef: Any, extra: Any = ()
) -> Rep:
    aliases = (tuple(f"{key}.{c}" for c in cols), *extra)
    return Rep(key, key, cols, label, to_ecef, from_ecef, aliases)


def _kw(s: GeoSettings) -> dict[str, Any]:
    return {"ellipsoid": s.ellipsoid, "degrees": s.degrees}


def _geodetic(_: str, s: GeoSettings) -> Rep:
    cols = ("lat", "lon", "h")
    prefixed = tuple(tuple(f"{p}.{c}" for c in cols) for p in _GEODETIC_SPELLINGS)
    kw = _kw(s)
    return _point("geodetic", cols, f"geodetic [{s.unit}, m]",
                  lambda a: geodesy.ecef_from_geodetic(a, **kw),
                  lambda p: geodesy.geodetic_from_ecef(p, **kw), (*prefixed, *_GEODETIC_LONG))  # fmt: skip


def _ecef(_: str, s: GeoSettings) -> Rep:
    return _point("ecef", ("x", "y", "z"), "ecef [m]", lambda a: a,
                  lambda p: np.array(p, dtype=np.float64))  # fmt: skip


def _enu(_: str, s: GeoSettings) -> Rep:
    kw = _kw(s)
    return _point("enu", ("e", "n", "u"), "enu [m]",
                  lambda a: geodesy.ecef_from_enu(a, s.origin, **kw),
                  lambda p: geodesy.enu_from_ecef(p, s.origin, **kw))  # fmt: skip


def _ned(_: str, s: GeoSettings) -> Rep:
    kw = _kw(s)
    return _point("ned", ("n", "e", "d"), "ned [m]",
                  lambda a: geodesy.ecef_from_ned(a, s.origin, **kw),
                  lambda p: geodesy.ned_from_ecef(p, s.origin, **kw))  # fmt: skip


def _aer(_: str, s: GeoSettings) -> Rep:
    kw = _kw(s)
    return _point("aer", ("az", "el", "range"), f"aer [{s.unit}, {s.unit}, m]",
                  lambda a: geodesy.ecef_from_enu(
                      geodesy.enu_from_aer(a, degrees=s.degrees), s.origin, **kw),
                  lambda p: geodesy.aer_from_enu(
                      geodesy.enu_from_ecef(p, s.origin, **kw), degrees=s.degrees))  # fmt: skip


POINTS = Registry(
    "point",
    [
        Entry("geodetic", _geodetic, _GEODETIC_SPELLINGS),
        Entry("ecef", _ecef),
        Entry("enu", _enu),
        Entry("ned", _ned),
        Entry("aer", _aer),
    ],
)
DEFAULT_TO = ("geodetic", "ecef")

LOCAL = ("enu", "ned", "aer")

EPILOG = f"""\
representations (FROM and --to):
  geodetic (llh)  lat lon h: latitude, longitude [deg], height above the ellipsoid [m]
  ecef            x y z [m], Earth-centred Earth-fixed
  enu             e n u [m], east-north-up at --origin
  ned             n e d [m], north-east-down at --origin
  aer             az el range: azimuth clockwise from north, elevation [deg], slant range [m]
Angles are degrees unless --radians. Several points: give a multiple of 3 numbers.
ellipsoids (--ellipsoid): {", ".join(ELLIPSOIDS)}

examples:
  posekit geo llh 48.137 11.575 519 --to ecef
  posekit geo ecef 4177536.4 855775.4 4727986.6 --to llh
  posekit geo llh 48.137 11.575 519 --to enu aer --origin 48 11 500
  posekit geo aer 45 30 1000 --origin 0 0 0 --to llh ecef --json
  posekit geo llh 0 0 0 90 0 0 --to ecef --ellipsoid grs80
  posekit geo llh --input track.csv --to enu --origin 48 11 500 --output track_enu.npy
"""


def register(sub: Any) -> None:
    p = subparser(sub, "geo", "Convert points between geodetic, ECEF and local frames.", EPILOG)
    p.add_argument("values", nargs="*", metavar="[FROM] NUMBER", help="representation, numbers")
    p.add_argument(
        "--from", dest="source", action=Once, metavar="FROM", help="the input representation"
    )
    add_to(p, DEFAULT_TO)
    p.add_argument(
        "--origin", nargs=3, action=Once, metavar=("LAT", "LON", "H"),
        help="origin of enu / ned / aer",
    )  # fmt: skip
    p.add_argument(
        "--ellipsoid", default="wgs84", type=str.lower, choices=sorted(ELLIPSOIDS),
        action=Once, metavar="NAME", help="reference ellipsoid (default wgs84)",
    )  # fmt: skip
    add_output_options(p)
    p.set_defaults(run=run)


def make_kernel(source: Rep, outputs: list[Rep]) -> Kernel:
    """``(n, 3)`` rows of ``source`` -> ``(n, 3 * len(outputs))``, through ECEF."""

    def kernel(a: np.ndarray) -> np.ndarray:
        p = source.to_base(a)
        return np.concatenate([o.from_base(p) for o in outputs], axis=-1)

    return kernel


def _origin(args: argparse.Namespace) -> np.ndarray | None:
    """``--origin`` as numbers, its latitude checked (a data error beyond ±90°)."""
    if args.origin is None:
        return None
    origin = numbers(args.origin, "--origin")
    if abs(origin[0]) > top(not args.radians):  # the library's rule: the pole, give or take
        limit = "90" if not args.radians else repr(np.pi / 2)  # float32's ulp there
        raise DataError(
            f"expected the --origin latitude in [-{limit}, {limit}] "
            f"({'radians' if args.radians else 'degrees'}), got {float(origin[0])!r}"
        )
    return origin


def run(args: argparse.Namespace) -> int:
    ell = ELLIPSOIDS[args.ellipsoid]
    s = GeoSettings(not args.radians, _origin(args), ell)
    source, outputs, tokens = names_and_values(args, POINTS, s, "llh 48 11 500", DEFAULT_TO)
    local = any(r.family in LOCAL for r in (source, *outputs))
    if args.origin is not None and not local:
        raise UsageError("--origin is for enu, ned and aer; neither FROM nor --to names one")
    if args.origin is None and local:
        raise UsageError("enu, ned and aer need --origin LAT LON H (the local frame's origin)")
    kernel = make_kernel(source, outputs)
    if check_batch(args, tokens):
        cols = dedupe([(o.key, list(o.columns)) for o in outputs])
        out_cols = [c for cs in cols for c in cs]
        return run_batch(
            args, kernel, list(source.columns), out_cols, aliases=source.header_aliases
        )
    what = f"{source.key} ({', '.join(source.columns)})"
    a = rows(numbers(tokens, source.key), 3, what)
    # one point goes in as (3,): a refusal then names no item (as for one matrix)
    p = source.to_base(a) if len(a) > 1 else source.to_base(a[0])[None]
    blocks = [rep_block(o, p) for o in outputs]
    if args.json:
        ellipsoid = {"name": args.ellipsoid, "a": ell.a, "f": ell.f}
        emit_json(answer(args, "geo", rep_block(source, p, a), blocks, ellipsoid=ellipsoid,
                         origin=s.origin))  # fmt: skip
        return 0
    where = "" if s.origin is None else f", origin ({echo(s.origin)})"
    print(f"ellipsoid {ell.name}{where}")
    print(render(blocks, digits(args)))
    return 0
