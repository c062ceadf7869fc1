"""Observation-type header lines: a system's declared count must be met before the next starts."""

from __future__ import annotations

import pytest

from posekit import InputError
from posekit.gnss import read_obs

CODES = [f"C{k}C" for k in range(1, 10)] + [f"L{k}C" for k in range(1, 7)]  # 15 codes


def _header(type_lines: list[str], version: str = "3.04") -> str:
    kind = "OBSERVATION DATA"
    lines = [
        f"{version:>9}{'':11}{kind:20}{'M':20}RINEX VERSION / TYPE",
        f"{'TEST':60}MARKER NAME",
        *type_lines,
        f"{'  2005     4     2     0     0    0.0000000     GPS':60}TIME OF FIRST OBS",
        f"{'':60}END OF HEADER",
        "> 2005 04 02 00 00  0.0000000  0  1",
        "G03  20000000.000",
    ]
    return "\n".join(lines) + "\n"


def _v3(system: str, codes: list[str], count: int | None = None) -> list[str]:
    """The type lines of one system: 13 codes a line, continuation lines blank in 0-6."""
    out = []
    for i in range(0, len(codes), 13):
        head = f"{system}{count or len(codes):5d} " if i == 0 else " " * 7
        out.append(f"{head}{''.join(f'{c:>4}' for c in codes[i : i + 13]):53}SYS / # / OBS TYPES")
    return out


def test_fifteen_codes_on_two_lines_are_read(tmp_path):
    path = tmp_path / "ok.rnx"
    path.write_text(_header(_v3("G", CODES) + _v3("R", ["C1C", "L1C"])))
    o = read_obs(path)
    assert o.header.obs_types == {"G": tuple(CODES), "R": ("C1C", "L1C")}


def test_a_system_line_before_the_declared_codes_end_is_refused(tmp_path):
    # G declares 15 codes but its continuation line is missing: the R line starts early.
    # Before, G silently kept its first 13 codes and lost the values of the last two.
    path = tmp_path / "early.rnx"
    path.write_text(_header([_v3("G", CODES)[0]] + _v3("R", ["C1C", "L1C"])))
    with pytest.raises(InputError, match=r"expected 15 observation types for system G .* after 13"):
        read_obs(path)


def test_a_rinex2_count_line_before_the_declared_codes_end_is_refused(tmp_path):
    codes = ["C1", "L1", "P2", "L2", "D1", "S1", "S2", "C2", "P1", "L5"]  # 10: two lines
    first = f"{len(codes):6d}" + "".join(f"{c:>6}" for c in codes[:9]) + "# / TYPES OF OBSERV"
    again = f"{2:6d}" + "".join(f"{c:>6}" for c in ["C1", "L1"]).ljust(54) + "# / TYPES OF OBSERV"
    head = [
        f"{'2.11':>9}{'':11}{'OBSERVATION DATA':20}{'G':20}RINEX VERSION / TYPE",
        first,
        again,
        f"{'':60}END OF HEADER",
    ]
    path = tmp_path / "early.05o"
    path.write_text("\n".join(head) + "\n")
    with pytest.raises(InputError, match=r"expected 10 observation types for system G .* after 9"):
        read_obs(path)
