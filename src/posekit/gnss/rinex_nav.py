"""RINEX 2.x / 3.x GPS navigation files -> :class:`Ephemerides` (one row per broadcast record).

Streamed. Header: ``ION ALPHA`` / ``ION BETA`` (2.x) or ``IONOSPHERIC CORR GPSA/GPSB`` (3.x),
the eight Klobuchar coefficients; ``LEAP SECONDS``. Records: the clock line (PRN, toc, af0,
af1, af2) and seven broadcast-orbit lines of four values (RINEX 2.11 Table A4, 3.05 Table
A6). Other constellations' records in a mixed 3.x file are read past and counted (GLONASS:
4 lines, 5 from RINEX 3.05).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from posekit._record import ArrayRecord
from posekit.gnss._rinex import Lines, integer, label, number, optional_number, version_and_type
from posekit.gnss.time import gps_from_calendar_one

__all__ = ["ORBIT_FIELDS", "Ephemerides", "read_nav"]

# the 7 x 4 broadcast-orbit values, in file order (units: s, m, rad, rad/s; IS-GPS-200 names)
ORBIT_FIELDS = (
    "iode", "crs", "delta_n", "m0",
    "cuc", "e", "cus", "sqrt_a",
    "toe", "cic", "omega0", "cis",
    "i0", "crc", "omega", "omega_dot",
    "idot", "l2_codes", "week", "l2p_flag",
    "accuracy", "health", "tgd", "iodc",
    "transmit_time", "fit_interval", "spare1", "spare2",
)  # fmt: skip
_OPTIONAL = {"l2_codes", "l2p_flag", "iodc", "transmit_time", "fit_interval", "spare1", "spare2"}
_LINES_PER_RECORD = {"G": 8, "E": 8, "C": 8, "J": 8, "I": 8, "R": 4, "S": 4}


@dataclass(frozen=True, eq=False)
class Ephemerides(ArrayRecord):
    """GPS broadcast ephemerides, ``N`` records.

    ``prn (N,)``; ``toc_week, toc (N,)`` the clock reference time; ``data[name] (N,)`` for
    ``af0 af1 af2`` and each of :data:`ORBIT_FIELDS` (``week`` is the continuous GPS week of
    ``toe``; ``fit_interval`` NaN when absent); ``ion (8,)`` α0..α3, β0..β3 or None;
    ``leap_seconds`` or None; ``skipped`` counts other systems' records.
    """

    prn: np.ndarray
    toc_week: np.ndarray
    toc: np.ndarray
    data: dict[str, np.ndarray]
    ion: np.ndarray | None = None
    leap_seconds: int | None = None
    skipped: dict[str, int] = field(default_factory=dict)
    source: str = ""

    def __len__(self) -> int:
        return int(self.prn.shape[0])

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]


def read_nav(path: str | os.PathLike[str]) -> Ephemerides:
    """Read a RINEX 2.x GPS or 3.x GPS / mixed navigation file (GPS records kept)."""
    with Lines(path) as lines:
        version, ion, leap = _header(lines)
        rows: list[list[float]] = []
        prns: list[int] = []
        tocs: list[tuple[int, float]] = []
        skipped: dict[str, int] = {}
        for line in lines:
            if not line.strip():
                continue
            system = "G" if version < 3 else line[0:1]
            if system != "G":
                if system not in _LINES_PER_RECORD:
                    raise lines.error("expected a satellite system letter", line[0:3])
                skipped[system] = skipped.get(system, 0) + 1
                # RINEX 3.05 added a fourth broadcast-orbit line to GLONASS records (status flags, ...)
                extra = system == "R" and version >= 3.05
                for _ in range(_LINES_PER_RECORD[system] - 1 + extra):
                    lines.next(f"the rest of a {system} record")
                continue
            prn, toc, clock = _clock_line(line, lines, version)
            values = list(clock)
            start = 3 if version < 3 else 4
            for k in range(7):
                text = lines.next(f"broadcast orbit line {k + 1} of G{prn:02d}")
                for i in range(4):
                    what = ORBIT_FIELDS[4 * k + i]
                    value = optional_number(
                        text[start + 19 * i : start + 19 * (i + 1)], lines, what
                    )
                    if value != value and what not in _OPTIONAL:
                        raise lines.error(f"expected a number for {what} of G{prn:02d}", text)
                    values.append(value)
            rows.append(values)
            prns.append(prn)
            tocs.append(toc)
    table = np.array(rows, dtype=float).reshape(-1, 3 + len(ORBIT_FIELDS))
    names = ("af0", "af1", "af2", *ORBIT_FIELDS)
    return Ephemerides(
        prn=np.array(prns, dtype=np.int64),
        toc_week=np.array([t[0] for t in tocs], dtype=np.int64),
        toc=np.array([t[1] for t in tocs], dtype=float),
        data={n: table[:, k] for k, n in enumerate(names)},
        ion=ion,
        leap_seconds=leap,
        skipped=skipped,
        source=lines.name,
    )


def _header(lines: Lines) -> tuple[float, np.ndarray | None, int | None]:
    first = lines.next("the RINEX VERSION / TYPE line")
    version, kind, system = version_and_type(first, lines)
    if kind != "N" or (version >= 3 and system not in ("G", "M")):
        raise lines.error("expected a GPS navigation file (type 'N', system G or M)", first[20:41])
    alpha: list[float] | None = None
    beta: list[float] | None = None
    leap = None
    for line in lines:
        lab = label(line)
        if lab == "END OF HEADER":
            break
        if lab in ("ION ALPHA", "ION BETA"):
            values = [number(line[2 + 12 * i : 14 + 12 * i], lines, lab) for i in range(4)]
            alpha, beta = (values, beta) if lab == "ION ALPHA" else (alpha, values)
        elif lab == "IONOSPHERIC CORR" and line[0:4] in ("GPSA", "GPSB"):
            values = [number(line[5 + 12 * i : 17 + 12 * i], lines, lab) for i in range(4)]
            alpha, beta = (values, beta) if line[0:4] == "GPSA" else (alpha, values)
        elif lab == "LEAP SECONDS":
            leap = integer(line[0:6], lines, lab)
    else:
        raise lines.error("file ends early: expected END OF HEADER", "end of file")
    ion = None if alpha is None or beta is None else np.array(alpha + beta)
    return version, ion, leap


def _clock_line(
    line: str, lines: Lines, version: float
) -> tuple[int, tuple[int, float], tuple[float, float, float]]:
    """PRN, toc ``(week, tow)`` and ``(af0, af1, af2)`` of a record's first line."""
    if version < 3:
        prn_text, time_text, start = line[0:2], line[2:22], 22
    else:
        prn_text, time_text, start = line[1:3], line[3:23], 23
    prn = integer(prn_text, lines, "the PRN")
    parts = time_text.split()
    if len(parts) != 6:
        raise lines.error("expected the clock line 'PRN yy mm dd hh mm ss'", line)
    try:
        ymdhm = [int(p) for p in parts[:5]]
        y, mo, d, h, mi = ymdhm
        week, tow = gps_from_calendar_one(y, mo, d, h, mi, float(parts[5]))
    except Exception:
        raise lines.error("expected the clock line 'PRN yy mm dd hh mm ss'", line) from None
    clock = tuple(number(line[start + 19 * i : start + 19 * (i + 1)], lines, n)
                  for i, n in enumerate(("af0", "af1", "af2")))  # fmt: skip
    return prn, (int(week), float(tow)), clock  # type: ignore[return-value]
