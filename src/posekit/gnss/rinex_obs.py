"""RINEX 2.x / 3.x observation files -> :class:`Observations` (GPS; arrays over epochs × satellites).

Streamed line by line. Header: approximate position, antenna offsets (H/E/N), observation
types (``# / TYPES OF OBSERV`` in 2.x, ``SYS / # / OBS TYPES`` in 3.x), interval, leap seconds,
time system. Epochs with flag 0 or 1 are read; event records (flags 2-5) are skipped with their
header lines (observation types declared there must be the header's, else InputError), and
flag 6 (cycle-slip records, laid out like observations) is read past. Other constellations
(GLONASS, Galileo, ...) are read past and counted in ``skipped``. Missing values are NaN:
blank fields and values written as 0.0 ("missing observations are written as 0.0 or blanks",
RINEX 2.11 Table A2; the 3.0x documents say the same). Observation epochs are taken on the GPS
time scale (the GPS receivers' RINEX default; ``TIME OF FIRST OBS`` must say ``GPS``).
RINEX 3's ``SYS / SCALE FACTOR`` (stored values are the observations times 10, 100 or 1000) is
applied: the values come out divided by it. A GPS satellite listed twice in one epoch must
repeat its observations (a merged file's copy); with other values the file is refused.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from posekit._record import ArrayRecord
from posekit.errors import InputError
from posekit.gnss._rinex import Lines, integer, label, number, optional_number, version_and_type
from posekit.gnss.time import gps_from_calendar_one

__all__ = ["ObsHeader", "Observations", "read_obs"]

_OPTIONAL = ("APPROX POSITION XYZ", "ANTENNA: DELTA H/E/N", "INTERVAL", "LEAP SECONDS")


@dataclass(frozen=True, eq=False)
class ObsHeader(ArrayRecord):
    """Header of an observation file. ``approx_position (3,)`` ECEF m and ``antenna_delta``
    ``(3,)`` (height, east, north) m are NaN when absent; ``obs_types`` maps a system letter
    (``"G"``) to its observation codes in file order; ``interval`` s (NaN when absent);
    ``scale_factors`` maps a system letter to ``{code: factor}`` of RINEX 3's ``SYS / SCALE
    FACTOR`` (the values in :class:`Observations` are divided by it already)."""

    version: float
    marker: str
    approx_position: np.ndarray
    antenna_delta: np.ndarray
    obs_types: dict[str, tuple[str, ...]]
    interval: float
    leap_seconds: int | None
    time_system: str
    scale_factors: dict[str, dict[str, int]] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class Observations(ArrayRecord):
    """GPS observations ``(T epochs, S satellites)``.

    ``week (T,)``, ``tow (T,)`` GPS time of each epoch (receiver clock); ``satellites (S,)``
    ids such as ``"G03"`` and ``prn (S,)``; ``data[code] (T, S)`` the values of each
    observation code (m for pseudoranges, cycles for phases; NaN where missing); ``flags
    (T,)`` epoch flags; ``skipped`` counts satellite records of other systems by letter.
    """

    header: ObsHeader
    week: np.ndarray
    tow: np.ndarray
    satellites: tuple[str, ...]
    prn: np.ndarray
    data: dict[str, np.ndarray]
    flags: np.ndarray
    skipped: dict[str, int] = field(default_factory=dict)
    source: str = ""

    def __len__(self) -> int:
        return int(self.tow.shape[0])


def read_obs(path: str | os.PathLike[str]) -> Observations:
    """Read a RINEX 2.x or 3.x observation file (GPS satellites kept, others counted)."""
    with Lines(path) as lines:
        header = _header(lines)
        epochs = _epochs_v2(lines, header) if header.version < 3 else _epochs_v3(lines, header)
        return _assemble(header, epochs, lines.name)


def _header(lines: Lines) -> ObsHeader:
    first = lines.next("the RINEX VERSION / TYPE line")
    version, kind, _system = version_and_type(first, lines)
    if kind != "O":
        raise lines.error("expected an observation file (type 'O')", first[20:21])
    info: dict[str, object] = {
        "marker": "",
        "approx": np.full(3, np.nan),
        "delta": np.full(3, np.nan),
        "interval": math.nan,
        "leap": None,
        "tsys": "GPS",
    }
    types: dict[str, list[str]] = {}
    pending: tuple[str, int] | None = None  # (system, count) while type lines continue
    scales: list[list[Any]] = []  # [system, factor, count, codes, line number] per record
    for line in lines:
        lab = label(line)
        if lab == "END OF HEADER":
            break
        if lab in ("# / TYPES OF OBSERV", "SYS / # / OBS TYPES"):
            pending = _obs_types(line, lines, version, types, pending)
        elif lab == "COMMENT":  # comments may stand anywhere in the header, even between
            continue  # a system's type lines
        elif pending is not None:  # the declared count not reached: the data would misalign
            raise _types_end_early(lines, pending, types, line)
        elif lab == "SYS / SCALE FACTOR" and version >= 3:
            _scale_factor(line, lines, scales)
        elif lab == "OBS SCALE FACTOR" and integer(line[0:6], lines, "the scale factor") != 1:
            raise lines.error(  # RINEX 2.20 (LEO receivers): not read, so not silently wrong
                "expected no OBS SCALE FACTOR other than 1 (RINEX 2.20 scale factors are not "
                "supported)",
                line[0:6].strip(),
            )
        elif lab == "MARKER NAME":
            info["marker"] = line[:60].strip()
        elif not line[:60].strip() and lab in _OPTIONAL:  # written blank (a moving platform's
            continue  # position, 3.0x: "optional"): absent, not a refused file
        elif lab == "APPROX POSITION XYZ":
            info["approx"] = np.array([number(line[i : i + 14], lines, lab) for i in (0, 14, 28)])
        elif lab == "ANTENNA: DELTA H/E/N":
            info["delta"] = np.array([number(line[i : i + 14], lines, lab) for i in (0, 14, 28)])
        elif lab == "INTERVAL":
            info["interval"] = number(line[0:10], lines, lab)
        elif lab == "LEAP SECONDS":
            info["leap"] = integer(line[0:6], lines, lab)
        elif lab == "TIME OF FIRST OBS":
            info["tsys"] = line[48:51].strip() or "GPS"
    else:
        raise lines.error("file ends early: expected END OF HEADER", "end of file")
    if not types:
        raise lines.error("expected observation types in the header", "none")
    factors = _scale_factors(scales, types, lines)
    if info["tsys"] != "GPS":
        raise InputError(f"{lines.name}: expected GPS time, got time system {info['tsys']!r}")
    return ObsHeader(
        version,
        str(info["marker"]),
        info["approx"],  # type: ignore[arg-type]
        info["delta"],  # type: ignore[arg-type]
        {k: tuple(v) for k, v in types.items()},
        float(info["interval"]),  # type: ignore[arg-type]
        info["leap"],  # type: ignore[arg-type]
        str(info["tsys"]),
        factors,
    )


def _scale_factor(line: str, lines: Lines, scales: list[list[Any]]) -> None:
    """One ``SYS / SCALE FACTOR`` line (RINEX 3.0x: A1, 1X, I4 factor, 2X, I2 number of
    types (0 or blank: all of the system's), 12(1X, A3) codes; continuation lines 10X, 12(1X,
    A3))."""
    codes = [c for c in (line[11 + 4 * i : 14 + 4 * i].strip() for i in range(12)) if c]
    if line[:10].strip():
        factor = integer(line[2:6], lines, "the scale factor")
        if factor not in (1, 10, 100, 1000):
            raise lines.error("expected a scale factor of 1, 10, 100 or 1000", line[2:6])
        count = integer(line[8:10], lines, "the number of types") if line[8:10].strip() else 0
        if not line[0:1].strip():
            raise lines.error("expected a system letter in 'SYS / SCALE FACTOR'", line[0:1])
        scales.append([line[0:1], factor, count, codes, lines.number])
    elif scales and len(scales[-1][3]) < scales[-1][2]:  # a continuation line
        scales[-1][3] += codes
    else:
        raise lines.error("expected a system letter in 'SYS / SCALE FACTOR'", line[0:10])


def _scale_factors(
    scales: list[list[Any]], types: dict[str, list[str]], lines: Lines
) -> dict[str, dict[str, int]]:
    """``{system: {code: factor}}`` of the header's scale-factor records (every type of the
    system where a record lists none); a code that the system does not declare is refused."""
    out: dict[str, dict[str, int]] = {}
    for system, factor, count, codes, at in scales:
        known = types.get(system, [])
        if count and len(codes) != count:
            raise InputError(
                f"{lines.name}, line {at}: expected {count} observation types in "
                f"'SYS / SCALE FACTOR', got {len(codes)}"
            )
        for code in codes or known:
            if code not in known:
                raise InputError(
                    f"{lines.name}, line {at}: 'SYS / SCALE FACTOR' names {code!r}, not an "
                    f"observation type of system {system} ({' '.join(known) or 'none'})"
                )
            out.setdefault(system, {})[code] = factor
    return out


def _obs_types(
    line: str,
    lines: Lines,
    version: float,
    types: dict[str, list[str]],
    pending: tuple[str, int] | None,
) -> tuple[str, int] | None:
    """One observation-types header line (2.x: 9 codes of 6 columns; 3.x: 13 of 4)."""
    if version < 3:
        system, start, width, per = "G", 6, 6, 9
    else:
        system, start, width, per = line[0:1], 7, 4, 13
    if pending is not None and line[:6].strip():  # a new count before the declared codes
        raise _types_end_early(lines, pending, types, line)
    if pending is None:
        count = integer(line[1:6] if version < 3 else line[3:6], lines, "the number of types")
        if version >= 3 and not system.strip():
            raise lines.error("expected a system letter in 'SYS / # / OBS TYPES'", line[0:1])
        pending = (system, count)
        types[system] = []
    system, count = pending
    codes = [line[start + i * width : start + (i + 1) * width].strip() for i in range(per)]
    codes = [c for c in codes if c]
    if len(types[system]) + len(codes) > count:
        raise lines.error(f"expected {count} observation types in all for system {system}", line)
    types[system] += codes
    return pending if len(types[system]) < count else None


def _types_end_early(
    lines: Lines, pending: tuple[str, int], types: dict[str, list[str]], line: str
) -> InputError:
    """The declared count of a system's observation types not reached before ``line``."""
    system, count = pending
    return lines.error(
        f"expected {count} observation types for system {system} as declared, the type lines "
        f"end after {len(types[system])}",
        line,
    )


def _epochs_v2(lines: Lines, header: ObsHeader) -> list[tuple[int, float, int, dict]]:
    codes = header.obs_types["G"]
    per_sat_lines = -(-len(codes) // 5)
    out = []
    for line in lines:
        if not line.strip():
            continue
        flag = integer(line[26:29] or "0", lines, "the epoch flag")
        n = integer(line[29:32], lines, "the number of satellites")
        if 1 < flag < 6:  # an event: n header lines follow
            _event_lines(lines, n, header)
            continue
        sats = _sat_list_v2(line, lines, n)
        week, tow = _epoch_time(line[0:26], lines, 2)
        values: dict[str, list[float]] = {}
        for sat in sats:
            fields: list[float] = []
            for _ in range(per_sat_lines):
                text = lines.next(f"the observations of {sat}")
                fields += [_value(text[i : i + 14], lines) for i in range(0, 80, 16)]
            _put(values, sat, fields[: len(codes)], lines, text)
        if flag <= 1:  # flag 6: cycle-slip records, laid out as observations; read past
            out.append((week, tow, flag, values))
    return out


def _sat_list_v2(line: str, lines: Lines, n: int) -> list[str]:
    sats = []
    while True:
        body = line[32:68]
        sats += [body[i : i + 3] for i in range(0, len(body), 3) if body[i : i + 3].strip()]
        if len(sats) >= n:
            break
        line = lines.next("the continued satellite list of an epoch")
    if len(sats) != n:
        raise lines.error(f"expected {n} satellites in the epoch line", line)
    return [_sat_id(s if s[0] != " " else "G" + s[1:], lines, line) for s in sats]


def _sat_id(raw: str, lines: Lines, line: str) -> str:
    """A satellite id ``'G03'`` from its 3 columns (``'G 3'``, ``'g03'``), or a clear error."""
    sat = raw[:1].upper() + raw[1:3].replace(" ", "0")
    if len(sat) != 3 or not sat[0].isalpha() or not (sat[1:].isdigit() and sat[1:].isascii()):
        raise lines.error("expected a satellite id such as 'G03'", line)
    return sat


def _epochs_v3(lines: Lines, header: ObsHeader) -> list[tuple[int, float, int, dict]]:
    out = []
    for line in lines:
        if not line.strip():
            continue
        if line[0] != ">":
            raise lines.error("expected an epoch line starting with '>'", line)
        flag = integer(line[31:32] or "0", lines, "the epoch flag")
        n = integer(line[32:35], lines, "the number of satellites")
        if flag > 1:  # an event (n header lines) or cycle slips (n satellite lines): read past
            _event_lines(lines, n, header)
            continue
        week, tow = _epoch_time(line[1:29], lines, 3)
        values: dict[str, list[float]] = {}
        for _ in range(n):
            text = lines.next("a satellite's observations")
            sat = _sat_id(text[0:3], lines, text)
            count = len(header.obs_types.get(sat[0], ()))
            obs = [_value(text[3 + 16 * i : 17 + 16 * i], lines) for i in range(count)]
            _put(values, sat, obs, lines, text)
        out.append((week, tow, flag, values))
    return out


def _put(
    values: dict[str, list[float]], sat: str, obs: list[float], lines: Lines, text: str
) -> None:
    """``values[sat] = obs``; a GPS satellite listed twice in one epoch must repeat the same
    observations (a merged file's copy), else the file is refused: which record is right is
    not known (the later one silently replaced the earlier, 300 m apart in the test)."""
    was = values.get(sat)
    if was is not None and sat[0] == "G" and was != obs:  # NaN == NaN: compared below
        same = len(was) == len(obs) and all(
            a == b or (a != a and b != b) for a, b in zip(was, obs, strict=True)
        )
        if not same:
            raise lines.error(
                f"expected each satellite once per epoch; {sat} is listed again with other "
                "observations",
                text.rstrip(),
            )
    values[sat] = obs


def _event_lines(lines: Lines, n: int, header: ObsHeader) -> None:
    """Read past the ``n`` lines of an event record. Observation types declared there (flag 4,
    "header information follows") must be the header's (in 3.x: GPS's; the other systems'
    lines are read past): the values that follow are read in the header's order, so other
    types would put them under other codes' names."""
    types: dict[str, list[str]] = {}
    pending: tuple[str, int] | None = None
    for _ in range(n):
        line = lines.next("the lines of an event record")
        if label(line) in ("# / TYPES OF OBSERV", "SYS / # / OBS TYPES"):
            pending = _obs_types(line, lines, header.version, types, pending)
    for system, codes in types.items():
        if pending is None and tuple(codes) == header.obs_types.get(system):
            continue
        if header.version >= 3 and system != "G":  # 3.x: other systems' lines are read past
            continue
        was = " ".join(header.obs_types.get(system, ())) or "none"
        raise lines.error(
            f"expected the header's observation types for system {system} ({was}) in an event "
            "record; types that change inside the file are not supported",
            " ".join(codes),
        )


def _epoch_time(text: str, lines: Lines, version: int) -> tuple[int, float]:
    parts = text.split()
    if len(parts) < 6:
        raise lines.error("expected an epoch time 'yy mm dd hh mm ss.sss'", text)
    try:
        ymdhm = [int(p) for p in parts[:5]]
        second = float(parts[5])
    except ValueError:
        raise lines.error("expected an epoch time 'yy mm dd hh mm ss.sss'", text) from None
    if version >= 3 and ymdhm[0] < 100:
        raise lines.error("expected a four-digit year", text)
    try:
        y, mo, d, h, mi = ymdhm
        week, tow = gps_from_calendar_one(y, mo, d, h, mi, second)
    except InputError:
        raise lines.error("expected a valid calendar date", text) from None
    return int(week), float(tow)


def _value(field: str, lines: Lines) -> float:
    """One observation; blank or 0.0 (RINEX's two spellings of "missing") is NaN."""
    value = optional_number(field, lines, "an observation")
    return value if value != 0.0 else math.nan


def _assemble(header: ObsHeader, epochs: list, source: str) -> Observations:
    skipped: dict[str, int] = {}
    gps: set[str] = set()
    for _, _, _, values in epochs:
        for sat in values:
            if sat[0] == "G":
                gps.add(sat)
            else:
                skipped[sat[0]] = skipped.get(sat[0], 0) + 1
    sats = tuple(sorted(gps))
    column = {s: j for j, s in enumerate(sats)}
    codes = header.obs_types.get("G", ())
    cube = np.full((len(epochs), len(sats), len(codes)), np.nan)
    for t, (_, _, _, values) in enumerate(epochs):
        for sat, v in values.items():
            if sat in column:
                cube[t, column[sat], : len(v)] = v
    factor = header.scale_factors.get("G", {})
    if factor:  # stored = observation x factor (RINEX 3.0x, SYS / SCALE FACTOR)
        cube /= np.array([factor.get(c, 1) for c in codes], dtype=float)
    return Observations(
        header=header,
        week=np.array([e[0] for e in epochs], dtype=np.int64),
        tow=np.array([e[1] for e in epochs], dtype=float),
        satellites=sats,
        prn=np.array([int(s[1:]) for s in sats], dtype=np.int64),
        data={c: cube[:, :, k] for k, c in enumerate(codes)},
        flags=np.array([e[2] for e in epochs], dtype=np.int64),
        skipped=skipped,
        source=source,
    )
