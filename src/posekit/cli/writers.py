"""Writing batch output: CSV rows and .npy blocks as they come, into a file that appears whole
or not at all (``output_file``: a temporary file renamed when the job succeeds)."""

from __future__ import annotations

import contextlib
import os
import re
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np

from posekit._files import replaced_atomically
from posekit.cli.errors import DataError

__all__ = ["CsvWriter", "NpyWriter", "check_output", "npy_header", "output_file"]


def _fmt_names(names: Sequence[str]) -> str:
    return ",".join(names)


def npy_header(rows: int, cols: int) -> bytes:
    """A version 1.0 .npy header of fixed length (128 bytes), so it can be rewritten in place
    once the number of rows is known. Format: numpy.lib.format (NEP 1)."""
    text = f"{{'descr': '<f8', 'fortran_order': False, 'shape': ({rows}, {cols}), }}"
    prefix = b"\x93NUMPY\x01\x00"
    body = text.ljust(_NPY_HEADER - len(prefix) - 2 - 1) + "\n"
    return prefix + len(body).to_bytes(2, "little") + body.encode("latin1")


_NPY_HEADER = 128


#: the sign of a field that printed as zero (``-0.000``, ``-0``), at its start
_NEGATIVE_ZERO = re.compile(r"(?<![^,\n])-(?=0(?:\.0*)?[,\n])")


#: rows formatted at a time (~1 MB of text): bounded memory, whatever one write is handed
ROWS_PER_WRITE = 4096


class CsvWriter:
    """CSV rows after a header line; the header goes out with the first converted rows (or at
    the end), so a job failing on its first block prints nothing to stdout."""

    def __init__(self, stream: IO[str], names: Sequence[str], decimals: int | None) -> None:
        self.stream, self.header = stream, _fmt_names(names) + "\n"
        self.row = None if decimals is None else ",".join([f"%.{decimals}f"] * len(names)) + "\n"

    def write(self, data: np.ndarray) -> None:
        """Rows of ``data`` as text, :data:`ROWS_PER_WRITE` at a time: the text of a whole
        trajectory at once (and its ``tolist``) took 3x the memory of the numbers."""
        for lo in range(0, len(data), ROWS_PER_WRITE):
            self.stream.write(self.header + self._text(data[lo : lo + ROWS_PER_WRITE]))
            self.header = ""

    def _text(self, data: np.ndarray) -> str:
        if self.row is None:  # repr(float): the shortest string that reads back to the same float64
            return "".join(",".join(map(repr, row)) + "\n" for row in data.tolist())
        # printf's correct rounding (np.round first was off by one unit: 0.35 -> 0.4), then a
        # field rounded to zero loses its sign: -1e-17 prints as 0.000, not -0.000
        return _NEGATIVE_ZERO.sub("", "".join([self.row % tuple(r) for r in data.tolist()]))

    def close(self) -> None:
        self.stream.write(self.header)
        self.stream.flush()


class NpyWriter:
    def __init__(self, stream: IO[bytes], names: Sequence[str]) -> None:
        self.stream, self.cols, self.rows = stream, len(names), 0
        stream.write(npy_header(0, self.cols))

    def write(self, data: np.ndarray) -> None:
        self.stream.write(np.ascontiguousarray(data, dtype="<f8").tobytes())
        self.rows += len(data)

    def close(self) -> None:
        self.stream.seek(0)
        self.stream.write(npy_header(self.rows, self.cols))
        self.stream.flush()


def check_output(dest: Path) -> Path:
    """The file ``dest`` will be written to (a symlink's target), or a DataError where it
    cannot be (no such folder, a folder, read-only): a command that computes long before it
    writes (``traj``) checks first, so it does not fail after the work."""
    name = str(dest)
    if dest.is_symlink():  # replace the file it points to, not the link
        dest = Path(os.path.realpath(dest))
    directory = dest.parent
    if not directory.is_dir():
        raise DataError(f"output file {name!r}: the folder {str(directory)!r} does not exist")
    if dest.is_dir():
        raise DataError(f"output file {name!r} is a folder")
    if dest.exists() and not os.access(dest, os.W_OK):
        raise DataError(f"output file {name!r} is read-only")
    return dest


@contextlib.contextmanager
def output_file(dest: Path, binary: bool) -> Iterator[IO[Any]]:
    """A temporary file next to ``dest``, renamed onto it only if the block succeeds."""
    name = str(dest)
    dest = check_output(dest)
    try:
        with (
            replaced_atomically(dest) as tmp,
            open(tmp, "wb") if binary else open(tmp, "w", encoding="utf-8", newline="\n") as f,
        ):
            yield f
            f.flush()
            os.fsync(f.fileno())
    except OSError as exc:
        raise DataError(f"cannot write output file {name!r}: {exc.strerror}") from exc
