"""Shared pieces of the RINEX readers: numbered lines, fixed-width numbers, clear errors.

RINEX (Receiver Independent Exchange format, IGS/RTCM; versions 2.11 and 3.05 documents) is
fixed-column text: a header of 60 columns of data plus a label in columns 61-80, ending in
``END OF HEADER``; numbers in Fortran formats (``D`` exponents in navigation files).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from typing import IO

from posekit.errors import InputError

__all__ = ["Lines", "number", "optional_number"]


class Lines:
    """A file's lines, numbered from 1, streamed; errors name the file and the line."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.name = os.fspath(path)
        self.number = 0
        try:
            # RINEX is ASCII; UTF-8 (with or without a BOM) keeps a header's columns where a
            # writer put a letter such as 'ü', any other byte is one replacement character
            self._file: IO[str] = open(self.name, encoding="utf-8-sig", errors="replace")  # noqa: SIM115
        except OSError as exc:
            raise InputError(f"cannot read RINEX file {self.name!r}: {exc.strerror}") from None

    def __enter__(self) -> Lines:
        return self

    def __exit__(self, *exc: object) -> None:
        self._file.close()

    def __iter__(self) -> Iterator[str]:
        for line in self._file:
            self.number += 1
            yield line.rstrip("\r\n")

    def next(self, what: str) -> str:
        """The next line, or an error saying the file ended while ``what`` was expected."""
        line = self._file.readline()
        if not line:
            raise self.error(f"file ends early: expected {what}", "end of file")
        self.number += 1
        return line.rstrip("\r\n")

    def error(self, expected: str, got: str) -> InputError:
        return InputError(f"{self.name}, line {self.number}: {expected}, got {got!r}")


def optional_number(field: str, lines: Lines, what: str) -> float:
    """A fixed-width number (``D`` or ``E`` exponent); blank is NaN."""
    text = field.strip()
    if not text:
        return float("nan")
    try:
        return float(text.replace("D", "E").replace("d", "e"))
    except ValueError:
        raise lines.error(f"expected a number for {what}", field) from None


def number(field: str, lines: Lines, what: str) -> float:
    """A fixed-width number that must be present."""
    value = optional_number(field, lines, what)
    if value != value:
        raise lines.error(f"expected a number for {what}", field)
    return value


def integer(field: str, lines: Lines, what: str) -> int:
    """A fixed-width integer that must be present."""
    try:
        return int(field)
    except ValueError:
        raise lines.error(f"expected an integer for {what}", field) from None


def label(line: str) -> str:
    """The header label (columns 61-80)."""
    return line[60:80].strip()


def version_and_type(first: str, lines: Lines) -> tuple[float, str, str]:
    """``(version, file type, system)`` from the ``RINEX VERSION / TYPE`` line."""
    if label(first) != "RINEX VERSION / TYPE":
        if label(first).startswith("CRINEX VERS"):  # GEONET and IGS serve .d / .crx files
            raise lines.error(
                "expected a RINEX file, got a Hatanaka-compressed one (CRINEX): expand it "
                "with crx2rnx first",
                first,
            )
        if first.startswith("\x1f"):  # the gzip magic number 1f 8b (read as text)
            raise lines.error(
                "expected a RINEX file, got a gzip-compressed one: gunzip it first", first[:8]
            )
        raise lines.error("expected a RINEX file starting with 'RINEX VERSION / TYPE'", first)
    version = number(first[0:9], lines, "the RINEX version")
    if not 2.0 <= version < 4.0:
        raise lines.error("expected RINEX version 2.x or 3.x", first[0:9].strip())
    return version, first[20:21].upper(), (first[40:41].strip() or "G").upper()
