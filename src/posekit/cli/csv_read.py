"""Reading batch CSV text in blocks of rows: the layout (a header, also a commented one, or
none), the fast parse (``numpy.loadtxt``) and, where it fails, the line and column to name.

CSV: comma separated (a field in double quotes is read without them, ``"10"`` as 10; a quoted
field holding a comma is not one number); blank lines and lines starting with ``#`` are skipped; an optional header
line names the columns (then they may come in any order, and extra columns are ignored). A
comment line before the first data row that names the columns, as ``np.savetxt(f, a,
delimiter=",", header="yaw,pitch,roll")`` writes it (``# yaw,pitch,roll``), is the header
when no plain header comes and it has as many fields as the data rows (as ``np.genfromtxt(...,
names=True)`` reads it): its order, not the canonical one, says which column is which. Text is
UTF-8 (a byte-order mark skipped), or UTF-16 / UTF-32 where a byte-order mark says so (a
Windows "Unicode" export, PowerShell's ``>``).
"""

from __future__ import annotations

import codecs
import io
import itertools
import re
import sys
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import numpy as np

from posekit.cli.errors import DataError
from posekit.cli.grammar import is_number

__all__ = ["RowBlock", "csv_blocks", "fmt_names", "open_text", "stdin_text"]


@dataclass
class RowBlock:
    """One chunk of input rows and where they came from, to name a bad row."""

    data: np.ndarray  # (n, k) float64
    where: Callable[[int], str]  # row index in this block -> "line 17" / "row 16"
    fields: tuple[int, ...]  # the 1-based file column of each kernel column
    text: Callable[[int, int], str] | None = None  # (row, kernel column) -> the field as written


@dataclass
class _Columns:
    """Which input fields feed the kernel's columns, in the kernel's order."""

    names: tuple[str, ...]  # the kernel's columns
    use: tuple[int, ...]  # the field index of each
    n_fields: int  # fields per line
    header: tuple[str, ...] | None = None

    @property
    def usecols(self) -> tuple[int, ...] | None:
        return None if self.use == tuple(range(self.n_fields)) else self.use

    def layout(self) -> str:
        return fmt_names(self.header if self.header is not None else self.names)


def fmt_names(names: Sequence[str]) -> str:
    return ",".join(names)


# ---------------------------------------------------------------------------------------- read


def _clean(line: str) -> str:
    """A CSV line without its comment (``#`` to the end) and surrounding white space; fields
    in double quotes without them (``"10","20","30"``: a spreadsheet's or ``csv.QUOTE_ALL``'s
    export)."""
    text = line.partition("#")[0].strip()
    if '"' in text:
        text = ",".join(_unquoted(f.strip()) for f in text.split(","))
    return text


def _split(line: str) -> list[str] | None:
    """The fields of one CSV line, or None for a blank or comment-only line."""
    text = _clean(line)
    return [f.strip() for f in text.split(",")] if text else None


def _not_a_number(field: str) -> str:
    if any("\udc80" <= c <= "\udcff" for c in field):  # surrogate-escaped bytes
        return f"expected a number, found bytes that are not UTF-8 text: {field!r}"
    return f"expected a number, found {field!r}"


def _header(fields: list[str], families: Sequence[Sequence[str]], src: str, line: int) -> _Columns:
    """Map a header line onto the kernel's columns. ``families`` are complete sets of names for
    the kernel's columns, the canonical first, in order of preference: the first family whose
    names are all in the header is read (other columns are extra). Two complete families that
    name different columns are refused rather than guessed between. A name in double quotes
    is read without them (R's write.csv, Python's csv.QUOTE_ALL: ``"lat","lon","h"``)."""
    names = tuple(families[0])
    fields = [_unquoted(f) for f in fields]
    complete = [tuple(f) for f in families if all(n in fields for n in f)]
    if not complete:
        other = _separator(fields)
        if other is not None and all(is_number(t) for t in _OTHER.split(fields[0].strip())):
            raise DataError(  # data, not a header: np.savetxt's default delimiter is a space
                f"{src}, line {line}: expected {len(names)} comma-separated values "
                f"({fmt_names(names)}), found numbers separated by {other!r}; posekit reads "
                "comma-separated values (numpy: np.savetxt(f, a, delimiter=','))"
            )
        hint = f" (posekit reads comma-separated values; this line is separated by {other!r})"
        missing = [n for n in names if n not in fields]
        raise DataError(
            f"{src}, line {line}: header {fmt_names(fields)!r} lacks the column(s) "
            f"{fmt_names(missing)!r}; expected {fmt_names(names)!r} (in any order)"
            + (hint if other else "")
        )
    chosen = complete[0]
    rival = next((f for f in complete[1:] if set(f) != set(chosen)), None)
    if rival is not None:
        raise DataError(
            f"{src}, line {line}: header {fmt_names(fields)!r} names the columns twice, as "
            f"{fmt_names(chosen)!r} and as {fmt_names(rival)!r}; keep one set"
        )
    dupes = sorted({h for h in chosen if fields.count(h) > 1})
    if dupes:
        raise DataError(f"{src}, line {line}: header names {fmt_names(dupes)!r} more than once")
    use = tuple(fields.index(h) for h in chosen)
    return _Columns(names, use, len(fields), tuple(fields))


def _unquoted(name: str) -> str:
    """A header name or field without the double quotes around it, if it has them."""
    return name[1:-1].strip() if len(name) >= 2 and name[0] == name[-1] == '"' else name


def _scan(lines: list[str], first_line: int, cols: _Columns, src: str) -> list[int]:
    """Parse ``lines`` by hand: the line number of every data row, or a DataError at the first
    bad field. Used only when the fast parser failed or a row must be named."""
    numbers = []
    for offset, raw in enumerate(lines):
        fields = _split(raw)
        if fields is None:
            continue
        line = first_line + offset
        if len(fields) != cols.n_fields:
            quoted = re.search(r'"[^"]*,[^"]*"', raw) is not None
            raise DataError(
                f"{src}, line {line}: expected {cols.n_fields} comma-separated values "
                f"({cols.layout()}), found {len(fields)}"
                + (" (a field in double quotes holds a comma; posekit reads one number a "
                   "field, with a decimal point)" if quoted else "")
            )  # fmt: skip
        for name, index in zip(cols.names, cols.use, strict=True):
            if not is_number(fields[index]):
                raise DataError(
                    f"{src}, line {line}, column {index + 1} ({name}): "
                    + _not_a_number(fields[index])
                )
        numbers.append(line)
    return numbers


#: separators other than the comma, and a run of them (white space included)
_OTHERS = ";\t| "
_OTHER = re.compile(r"[;|\s]+")


def _separator(fields: list[str]) -> str | None:
    """The separator a one-field line is written with instead of commas, or None."""
    return next((c for c in _OTHERS if len(fields) == 1 and c in fields[0]), None)


def _commented(raw: str, families: Sequence[Sequence[str]]) -> list[str] | None:
    """The names of a comment line that names a complete set of the columns (np.savetxt's
    ``# yaw,pitch,roll``), or None for any other line."""
    text = raw.strip()
    if not text.startswith("#"):
        return None
    fields = [f.strip() for f in text.lstrip("#").split(",")]
    named = any(all(n in fields for n in f) for f in families)
    return fields if named and not any(is_number(f) for f in fields) else None


def _layout(
    stream: Iterator[str],
    src: str,
    families: Sequence[Sequence[str]],
    advance: Callable[[int], Any],
) -> tuple[_Columns | None, list[str], int]:
    """Read up to the first header or data line, which decides the layout: the columns (None
    for an empty file), the data line read (to be converted) and the lines consumed before it.
    Without a header, the last comment line before the data that names the columns (as many
    fields as a data row) is the header."""
    names = tuple(families[0])
    line_no, commented = 0, None
    for raw in stream:
        line_no += 1
        advance(len(raw))
        fields = _split(raw)
        if fields is None:
            named = _commented(raw, families)
            commented = (named, line_no) if named is not None else commented
            continue
        if any(is_number(f) for f in fields):  # data; a header has no number in it
            if commented is not None and len(commented[0]) == len(fields):
                return _header(commented[0], families, src, commented[1]), [raw], line_no - 1
            k = len(names)
            return _Columns(names, tuple(range(k)), k), [raw], line_no - 1
        return _header(fields, families, src, line_no), [], line_no
    return None, [], line_no


def _load(lines: list[str], first: int, cols: _Columns, src: str) -> np.ndarray:
    """The data rows of CSV ``lines`` (the first is line ``first``) as (n, k) float64, read by
    numpy.loadtxt; a DataError naming line and column where it fails."""
    clean = [_clean(s) for s in lines]
    if any(s.count(",") != cols.n_fields - 1 for s in clean if s):
        _scan(lines, first, cols, src)  # a ragged data row raises here
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "input contained no data"
            return np.loadtxt(
                clean, delimiter=",", comments="#", ndmin=2, dtype=np.float64,
                usecols=cols.usecols,
            )  # fmt: skip
    except ValueError as exc:
        _scan(lines, first, cols, src)  # raises the precise DataError
        last = first + len(lines) - 1
        raise DataError(f"{src}, lines {first}-{last}: {exc}") from exc


def csv_blocks(
    stream: IO[str],
    src: str,
    families: Sequence[Sequence[str]],
    chunk_rows: int,
    advance: Callable[[int], Any],
) -> Iterator[RowBlock]:
    """Blocks of at most ``chunk_rows`` lines from a CSV stream."""
    lines_in = _read(stream, src)
    cols, pending, line_no = _layout(lines_in, src, families, advance)
    if cols is None:
        return
    fields = tuple(i + 1 for i in cols.use)
    while True:
        fresh = list(itertools.islice(lines_in, chunk_rows - len(pending)))
        lines, pending = pending + fresh, []
        if not lines:
            return
        advance(sum(len(s) for s in fresh))
        first, line_no = line_no + 1, line_no + len(lines)
        data = _load(lines, first, cols, src)
        if data.size:
            where, text = _csv_where(lines, first, cols, src)
            yield RowBlock(data, where, fields, text)


def _read(stream: IO[str], src: str) -> Iterator[str]:
    """The lines of ``stream``; a failing read (a disk's I/O error) is a DataError naming the
    input, raised where it is read: inside the job it was taken for the output's."""
    try:
        yield from stream
    except OSError as exc:
        raise DataError(f"cannot read input file {src!r}: {exc.strerror or exc}") from exc


def _csv_where(
    lines: list[str], first: int, cols: _Columns, src: str
) -> tuple[Callable[[int], str], Callable[[int, int], str]]:
    """Where data row ``i`` of a block is (``line 17``), and the text of its field ``j``."""

    def where(i: int) -> str:
        return f"line {_scan(lines, first, cols, src)[i]}"

    def text(i: int, j: int) -> str:
        fields = _split(lines[_scan(lines, first, cols, src)[i] - first]) or []
        return fields[cols.use[j]]

    return where, text


# ------------------------------------------------------------------------------------ encoding

#: byte-order marks and the text codec each says (UTF-32's first: its LE mark starts as UTF-16's)
_BOMS = (
    ((codecs.BOM_UTF32_LE, codecs.BOM_UTF32_BE), "utf-32"),
    ((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE), "utf-16"),
)


def _text(raw: Any, src: str) -> IO[str]:
    """``raw`` bytes as text: UTF-16 or UTF-32 where a byte-order mark says so (bad bytes
    read as U+FFFD, named as not a number), else UTF-8 (a mark skipped, bad bytes kept to be
    named as bytes that are not UTF-8); a DataError for a .npy file's bytes (piped to ``-``,
    or under a CSV name), which would read as a garbled header."""
    if not hasattr(raw, "peek"):  # io.BytesIO (tests): read through a buffer that peeks
        raw = io.BufferedReader(raw)
    head = raw.peek(6)[:6]
    if head == _NPY_MAGIC:
        where = "give the file as --input FILE.npy" if src == "<stdin>" else "name it .npy"
        raise DataError(f"{src} holds a .npy array (binary), not CSV text: {where}")
    codec = next((c for marks, c in _BOMS if head.startswith(marks)), None)
    if codec is None:
        return io.TextIOWrapper(raw, encoding="utf-8-sig", errors="surrogateescape", newline="")
    return io.TextIOWrapper(raw, encoding=codec, errors="replace", newline="")


#: the first bytes of every .npy file (numpy.lib.format)
_NPY_MAGIC = b"\x93NUMPY"


def open_text(path: str | Path) -> IO[str]:
    """The CSV file ``path`` as text (see :func:`_text`); an OSError where it cannot be read."""
    raw = open(path, "rb")  # noqa: SIM115 (the caller closes the text stream, and with it this)
    try:
        return _text(raw, str(path))
    except BaseException:
        raw.close()
        raise


def stdin_text() -> IO[str]:
    """stdin as text (see :func:`_text`)."""
    if sys.stdin is None:  # the process started with stdin closed (`<&-`)
        raise DataError("cannot read input '-': stdin is closed")
    buffer = getattr(sys.stdin, "buffer", None)
    if buffer is None:  # already text, e.g. io.StringIO in tests
        return sys.stdin
    return _text(buffer, "<stdin>")
