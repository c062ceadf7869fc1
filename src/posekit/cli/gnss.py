"""``posekit gnss OBS NAV``: GPS single point positioning from RINEX files, per epoch.

Prints (or writes with ``--output``, atomically) one row per epoch: GPS time, ECEF, lat/lon/h,
the ENU error from a reference, clock bias, satellites used, PDOP; then the summary (median /
95th percentile / worst 3D error, as RTKLIB comparisons quote it). ``--json`` prints both as
one JSON object. The library: :func:`posekit.gnss.spp` (docs/gnss.md).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from posekit.cli._common import numbers, subparser
from posekit.cli.errors import DataError, UsageError
from posekit.cli.parsing import Once
from posekit.cli.writers import output_file

EPILOG = """\
examples:
  posekit gnss tests/data/gnss/07590920.05o tests/data/gnss/07590920.05n --reference-from-header
  posekit gnss OBS NAV --reference -3976219.5082 3382372.5671 3652512.9849 --output fixes.csv
  posekit gnss OBS NAV --iono iono-free --mask 15 --raim --json
"""
COLUMNS = (
    "time_gps",
    "x",
    "y",
    "z",
    "lat",
    "lon",
    "h",
    "e",
    "n",
    "u",
    "clock_bias",
    "sats",
    "pdop",
    "reason",
)
_GPS_EPOCH = np.datetime64("1980-01-06T00:00:00", "ms")


def register(sub: Any) -> None:
    p = subparser(sub, "gnss", "GPS fixes from a RINEX observation and navigation file.", EPILOG)
    p.add_argument("obs", help="RINEX 2.x/3.x observation file")
    p.add_argument("nav", help="RINEX 2.x/3.x GPS navigation file (same day)")
    ref = p.add_mutually_exclusive_group()
    ref.add_argument("--reference", nargs=3, action=Once, metavar=("X", "Y", "Z"),
                     help="known ECEF position (m) for the ENU errors and the summary")  # fmt: skip
    ref.add_argument("--reference-from-header", action="store_true",
                     help="use the observation header's APPROX POSITION XYZ as the reference")  # fmt: skip
    p.add_argument("--iono", choices=("klobuchar", "iono-free", "none"), default="klobuchar",
                   action=Once, help="ionosphere: broadcast Klobuchar on L1 (default), the L1/L2 "
                   "ionosphere-free combination, or none")  # fmt: skip
    p.add_argument("--tropo", choices=("saastamoinen", "none"), default="saastamoinen",
                   action=Once, help="troposphere: Saastamoinen (default) or none")  # fmt: skip
    p.add_argument(
        "--mask",
        default="10",
        action=Once,
        metavar="DEG",
        help="elevation mask, degrees (default 10)",
    )
    p.add_argument("--raim", action="store_true", help="exclude one bad satellite (RAIM-FDE)")
    p.add_argument(
        "--output",
        action=Once,
        metavar="FILE",
        help="write the per-epoch fixes as CSV (atomically)",
    )
    p.add_argument("--json", action="store_true", help="print the fixes and summary as JSON")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from posekit.gnss import error_summary, read_nav, read_obs, spp

    mask = float(numbers([args.mask], "--mask")[0])
    if not 0.0 <= mask < 90.0:
        raise UsageError(f"expected --mask in [0, 90) degrees, got {args.mask}")
    _check_output_is_not_an_input(args)
    obs, nav = read_obs(args.obs), read_nav(args.nav)
    reference = _reference(args, obs)
    iono = None if args.iono == "none" else args.iono
    tropo = None if args.tropo == "none" else args.tropo
    if iono == "klobuchar" and nav.ion is None:  # the library's message names iono='klobuchar'
        raise DataError(
            f"{args.nav}: no ION ALPHA / ION BETA in the header for --iono klobuchar (the "
            "default); give --iono iono-free or --iono none"
        )
    fix = spp(obs, nav, elevation_mask=mask, degrees=True, iono=iono, tropo=tropo, raim=args.raim)
    table = _table(fix, reference)
    summary = _summary(fix, reference, error_summary)
    if args.output is not None:
        with output_file(Path(args.output), binary=False) as f:  # folder checked, fsynced
            f.write(_csv(table))
    if args.json:
        doc: dict[str, Any] = {"command": "gnss", "summary": summary}
        if args.output is None:
            doc["epochs"] = [dict(zip(COLUMNS, row, strict=True)) for row in table]
        sys.stdout.write(json.dumps(doc, allow_nan=False, default=_nan_as_null) + "\n")
        return 0
    if args.output is None:
        sys.stdout.write(_text(table))
    sys.stdout.write(_summary_text(summary))
    return 0


def _check_output_is_not_an_input(args: argparse.Namespace) -> None:
    """``--output`` naming the observation or navigation file would replace it with the CSV;
    its suffix must say CSV (``.csv``, ``.txt``), as for the batch commands."""
    if args.output is None:
        return
    out = Path(args.output).resolve()
    for name in (args.obs, args.nav):
        if Path(name).resolve() == out:
            raise UsageError(f"--output {args.output} is an input file; it would be replaced")
    if Path(args.output).suffix.lower() not in (".csv", ".txt"):  # as the batch commands
        raise UsageError(
            f"--output {args.output}: expected a .csv or .txt file (the fixes are CSV text)"
        )


def _reference(args: argparse.Namespace, obs: Any) -> np.ndarray | None:
    if args.reference is not None:
        return numbers(args.reference, "--reference X Y Z")
    if args.reference_from_header:
        ref = obs.header.approx_position
        if not np.all(np.isfinite(ref)):
            raise UsageError(f"{args.obs}: no APPROX POSITION XYZ in the header")
        if not np.any(ref):  # writers put 0 0 0 where the position is unknown
            raise UsageError(
                f"{args.obs}: APPROX POSITION XYZ is 0 0 0 (unknown), not a reference; "
                "give --reference X Y Z"
            )
        return np.asarray(ref, dtype=float)
    return None


def _table(fix: Any, reference: np.ndarray | None) -> list[list[Any]]:
    stamps = _GPS_EPOCH + np.round(fix.time * 1e3).astype("timedelta64[ms]")
    llh = fix.geodetic(degrees=True)
    enu = fix.enu(reference) if reference is not None else np.full(fix.position.shape, np.nan)
    out = []
    for t in range(len(fix)):
        row = [str(stamps[t]), *fix.position[t], *llh[t], *enu[t], fix.clock_bias[t]]
        out.append(row + [int(fix.used[t].sum()), float(fix.dop.pdop[t]), str(fix.reason[t])])
    return [[_clean(v) for v in row] for row in out]


def _clean(v: Any) -> Any:
    return None if isinstance(v, float | np.floating) and not math.isfinite(v) else v


def _summary(fix: Any, reference: np.ndarray | None, error_summary: Any) -> dict[str, Any]:
    doc: dict[str, Any] = {"epochs": len(fix), "fixed": int(np.sum(fix.success))}
    if reference is not None:
        s = error_summary(fix, reference)
        doc.update({k: _clean(float(getattr(s, k))) for k in
                    ("median_3d", "p95_3d", "max_3d", "median_h", "p95_h", "max_h")})  # fmt: skip
    reasons = [str(r) for r in fix.reason if r]
    doc["failures"] = {r: reasons.count(r) for r in sorted(set(reasons))}
    return doc


def _fmt(v: Any, digits: int) -> str:
    if v is None:
        return "nan"
    return f"{v:.{digits}f}" if isinstance(v, float) else str(v)


_DIGITS = (None, 3, 3, 3, 9, 9, 3, 3, 3, 3, 3, None, 2, None)


def _text(table: list[list[Any]]) -> str:
    cells = [list(COLUMNS)] + [
        [_fmt(v, d or 0) for v, d in zip(row, _DIGITS, strict=True)] for row in table
    ]
    widths = [max(len(r[i]) for r in cells) for i in range(len(COLUMNS))]
    return "".join(
        "  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)).rstrip() + "\n" for r in cells
    )


def _csv(table: list[list[Any]]) -> str:
    lines = [",".join(COLUMNS)]
    lines += [
        ",".join(
            "" if v is None else repr(float(v)) if isinstance(v, float) else str(v) for v in row
        )
        for row in table
    ]
    return "\n".join(lines) + "\n"


def _summary_text(s: dict[str, Any]) -> str:
    head = f"fixed {s['fixed']} of {s['epochs']} epochs"
    if s["failures"]:
        head += " (" + ", ".join(f"{k}: {v}" for k, v in s["failures"].items()) + ")"
    if "median_3d" not in s:
        return head + "; no --reference, so no errors\n"
    return (
        f"{head}\n3D error from the reference: median {_fmt(s['median_3d'], 3)} m, "
        f"95% {_fmt(s['p95_3d'], 3)} m, worst {_fmt(s['max_3d'], 3)} m "
        f"(horizontal median {_fmt(s['median_h'], 3)} m)\n"
    )


def _nan_as_null(obj: Any) -> Any:
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return None if not math.isfinite(obj) else float(obj)
    raise TypeError(f"not JSON: {type(obj).__name__}")
