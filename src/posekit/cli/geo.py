"""``posekit geo``: geodetic ⇄ ECEF ⇄ ENU / NED / AER, one point or many, any preset ellipsoid.

Every conversion goes through ECEF: ``FROM -> ECEF -> each --to``; the local frames (ENU, NED,
AER) are those of ``--origin lat lon h`` (``posekit.geodesy.enu_frame``).
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from posekit import geodesy
from posekit.cli._common import (
    Block,
    add_output_options,
    block_json,
    check_batch,
    dedupe,
    digits,
    echo,
    emit_json,
    numbers,
    refuse_duplicate_outputs,
    render,
    rows,
    run_batch,
    source_and_tokens,
    spread_to,
    subparser,
    units,
)
from posekit.cli.errors import DataError, Kernel, UsageError
from posekit.geodesy import ELLIPSOIDS, Ellipsoid

#: representation -> its columns
COLUMNS: dict[str, list[str]] = {
    "geodetic": ["lat", "lon", "h"],
    "ecef": ["x", "y", "z"],
    "enu": ["e", "n", "u"],
    "ned": ["n", "e", "d"],
    "aer": ["az", "el", "range"],
}
_ALIASES = {"llh": "geodetic", "lla": "geodetic", "geo": "geodetic"}
#: long-form header names a batch file may give geodetic columns (whole sets, after the prefixed)
_GEODETIC_LONG = (
    ("lat", "lon", "alt"),
    ("lat", "lon", "height"),
    ("latitude", "longitude", "height"),
    ("latitude", "longitude", "alt"),
    ("latitude", "longitude", "h"),
)


def aliases(name: str) -> list[tuple[str, ...]]:
    """Other complete header name sets for the columns of ``name``, in order of preference:
    the prefixed names written on a clash (``enu.e``; for geodetic also ``llh.``/``lla.``/
    ``geo.``), then for geodetic the long forms (``latitude,longitude,height``, ``alt``)."""
    prefixes = [name, *(a for a, n in _ALIASES.items() if n == name)]
    out = [tuple(f"{p}.{c}" for c in COLUMNS[name]) for p in prefixes]
    return out + list(_GEODETIC_LONG if name == "geodetic" else ())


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
    p.add_argument("--from", dest="source", metavar="FROM", help="the input representation")
    p.add_argument(
        "--to",
        action="append",
        metavar="REPR",
        help="outputs, one or more (default: geodetic ecef)",
    )
    p.add_argument(
        "--origin", nargs=3, metavar=("LAT", "LON", "H"), help="origin of enu / ned / aer"
    )
    p.add_argument(
        "--ellipsoid", default="wgs84", type=str.lower, choices=sorted(ELLIPSOIDS),
        metavar="NAME", help="reference ellipsoid (default wgs84)",
    )  # fmt: skip
    add_output_options(p)
    p.set_defaults(run=run, prepare=prepare)


def _width(token: str, next_token: str | None) -> int:
    return 1 if _ALIASES.get(token.lower(), token.lower()) in COLUMNS else 0


def prepare(argv: list[str]) -> list[str]:
    """``--to`` stops at the first token that is not a representation (see spread_to)."""
    return spread_to(argv, _width)


def rep(spec: str) -> str:
    name = _ALIASES.get(spec.lower(), spec.lower())
    if name not in COLUMNS:
        raise UsageError(
            f"unknown point representation {spec!r}; expected one of "
            "geodetic (llh), ecef, enu, ned, aer"
        )
    return name


def to_ecef(name: str, a: np.ndarray, origin: Any, ell: Ellipsoid, degrees: bool) -> np.ndarray:
    """ECEF ``(n, 3)`` of rows ``a (n, 3)`` in representation ``name``."""
    if name == "geodetic":
        return geodesy.ecef_from_geodetic(a, ellipsoid=ell, degrees=degrees)
    if name == "ecef":
        return a
    if name == "enu":
        return geodesy.ecef_from_enu(a, origin, ellipsoid=ell, degrees=degrees)
    if name == "ned":
        return geodesy.ecef_from_ned(a, origin, ellipsoid=ell, degrees=degrees)
    return geodesy.ecef_from_enu(
        geodesy.enu_from_aer(a, degrees=degrees), origin, ellipsoid=ell, degrees=degrees
    )


def from_ecef(name: str, p: np.ndarray, origin: Any, ell: Ellipsoid, degrees: bool) -> np.ndarray:
    """Rows ``(n, 3)`` in representation ``name`` of ECEF points ``p (n, 3)``."""
    if name == "geodetic":
        return geodesy.geodetic_from_ecef(p, ellipsoid=ell, degrees=degrees)
    if name == "ecef":
        return np.array(p, dtype=np.float64)
    if name == "enu":
        return geodesy.enu_from_ecef(p, origin, ellipsoid=ell, degrees=degrees)
    if name == "ned":
        return geodesy.ned_from_ecef(p, origin, ellipsoid=ell, degrees=degrees)
    return geodesy.aer_from_enu(
        geodesy.enu_from_ecef(p, origin, ellipsoid=ell, degrees=degrees), degrees=degrees
    )


def make_kernel(
    source: str, outputs: list[str], origin: Any, ell: Ellipsoid, degrees: bool
) -> Kernel:
    """``(n, 3)`` rows of ``source`` -> ``(n, 3 * len(outputs))``."""

    def kernel(a: np.ndarray) -> np.ndarray:
        p = to_ecef(source, a, origin, ell, degrees)
        return np.concatenate([from_ecef(o, p, origin, ell, degrees) for o in outputs], axis=-1)

    return kernel


def _label(name: str, u: str) -> str:
    return {
        "geodetic": f"geodetic [{u}, m]", "ecef": "ecef [m]", "enu": "enu [m]",
        "ned": "ned [m]", "aer": f"aer [{u}, {u}, m]",
    }[name]  # fmt: skip


def run(args: argparse.Namespace) -> int:
    spec, tokens = source_and_tokens(args, "geo", "llh 48 11 500")
    source = rep(spec)
    outputs = [rep(s) for s in (args.to or ["geodetic", "ecef"])]
    refuse_duplicate_outputs(outputs)
    degrees = not args.radians
    ell = ELLIPSOIDS[args.ellipsoid]
    origin = None
    local = source in LOCAL or any(o in LOCAL for o in outputs)
    if args.origin is not None and not local:
        raise UsageError("--origin is for enu, ned and aer; neither FROM nor --to names one")
    if args.origin is not None:
        origin = numbers(args.origin, "--origin")
        limit = 90.0 if degrees else np.pi / 2
        if abs(origin[0]) > limit:
            raise DataError(
                f"expected the --origin latitude in [-{limit:g}, {limit:g}] "
                f"({'degrees' if degrees else 'radians'}), got {origin[0]:g}"
            )
    elif local:
        raise UsageError("enu, ned and aer need --origin LAT LON H (the local frame's origin)")
    kernel = make_kernel(source, outputs, origin, ell, degrees)
    if check_batch(args, tokens):
        cols = dedupe([(o, COLUMNS[o]) for o in outputs])
        out_cols = [c for cs in cols for c in cs]
        return run_batch(args, kernel, COLUMNS[source], out_cols, aliases=aliases(source))
    a = rows(numbers(tokens, source), 3, f"{source} ({', '.join(COLUMNS[source])})")
    p = to_ecef(source, a, origin, ell, degrees)
    u = units(args)
    blocks = [
        Block(o, _label(o, u), COLUMNS[o], from_ecef(o, p, origin, ell, degrees)) for o in outputs
    ]
    if args.json:
        emit_json(
            {
                "command": "geo",
                "units": {"angles": u, "lengths": "m"},
                "ellipsoid": {"name": args.ellipsoid, "a": ell.a, "f": ell.f},
                "origin": origin,
                "from": {"repr": source, "columns": COLUMNS[source], "values": a},
                "to": {b.key: block_json(b) for b in blocks},
            }
        )
        return 0
    where = "" if origin is None else f", origin ({echo(origin)})"
    print(f"ellipsoid {ell.name}{where}")
    print(render(blocks, digits(args)))
    return 0
