"""The process's standard streams for the command line: an answer that cannot be written is an
error (a closed stdout, a full disk), and any stream that cannot encode a character (a Windows
console, ``PYTHONIOENCODING=cp1252``) gets an ASCII spelling of it instead of a crash."""

from __future__ import annotations

import codecs
import contextlib
import os
import sys
import unicodedata
from collections.abc import Iterator
from typing import IO, Any

__all__ = ["OutputError", "ascii_spelling", "guarded_stdout", "silence_stdout"]

#: ASCII spellings of the characters posekit prints (others: their decomposition, or "?")
_ASCII = {
    "←": "<-", "→": "->", "↔": "<->", "⇄": "<->", "✓": "OK", "✗": "X", "−": "-", "–": "-",
    "—": "--", "‖": "||", "…": "...", "⋯": "...", "√": "sqrt", "≠": "!=", "≤": "<=", "≥": ">=",
    "±": "+-", "×": "x", "·": "*", "°": " deg", "′": "'", "″": "''", "’": "'", "─": "-",
    "│": "|", "└": "`-", "├": "|-", "⟨": "<", "⟩": ">", "\u0303": "~", "ö": "oe", "ä": "ae",
    "ü": "ue", "ß": "ss", "½": "1/2", "§": "S",
}  # fmt: skip
#: superscripts and subscripts without an ASCII decomposition
_RAISED = {"ᵀ": "T", "⁻": "-", "⁺": "+"}
_GREEK = "GREEK SMALL LETTER ", "GREEK CAPITAL LETTER "


def _spelling(ch: str) -> tuple[str, str]:
    """An ASCII stand-in for one character and its place: ``"^"`` raised, ``"_"`` lowered,
    ``""`` on the line."""
    if ch in _RAISED:
        return _RAISED[ch], "^"
    if ch in _ASCII:
        return _ASCII[ch], ""
    name = unicodedata.name(ch, "")
    for prefix in _GREEK:
        if name.startswith(prefix):
            word = name.removeprefix(prefix).lower()
            return (word.capitalize() if prefix.startswith("GREEK CAPITAL") else word), ""
    plain = "".join(c for c in unicodedata.normalize("NFKD", ch) if c.isascii())
    place = "^" if "SUPERSCRIPT" in name else "_" if "SUBSCRIPT" in name else ""
    return (plain, place) if plain else ("?", "")


def ascii_spelling(text: str) -> str:
    """``text`` in ASCII: a table (``←`` ``<-``, ``✓`` ``OK``), Greek letter names
    (``theta``), raised and lowered runs (``R⁻¹`` ``R^-1``, ``x₁₂`` ``x_12``), a decomposition
    (``é`` ``e``), else ``?``."""
    out, place = [], ""
    for ch in text:
        if ch.isascii():
            out.append(ch)
            place = ""
            continue
        spelled, where = _spelling(ch)
        out.append(spelled if where == place or not where else where + spelled)
        place = where
    return "".join(out)


def _replace(exc: UnicodeError) -> tuple[str, int]:
    if not isinstance(exc, UnicodeEncodeError):
        raise exc
    return ascii_spelling(exc.object[exc.start : exc.end]), exc.end


codecs.register_error("posekit-ascii", _replace)
_PROBE = "←✓ᵀ−θ"  # characters posekit prints that every UTF encoding holds


def ascii_fallback(stream: Any) -> None:
    """Make ``stream`` write ASCII spellings where its encoding has no character."""
    encoding = getattr(stream, "encoding", None)
    if encoding is None or not hasattr(stream, "reconfigure"):
        return
    try:
        _PROBE.encode(encoding)
    except UnicodeEncodeError:
        stream.reconfigure(errors="posekit-ascii")
    except LookupError:  # pragma: no cover - an encoding Python does not know
        return


class OutputError(Exception):
    """The answer could not be written to stdout (closed, a full disk): exit status 1."""


class _Guarded:
    """stdout, with its write errors (other than a broken pipe) raised as :class:`OutputError`;
    ``None`` (the process started with stdout closed) refuses every write."""

    def __init__(self, stream: IO[str] | None) -> None:
        self._stream = stream

    def _target(self) -> IO[str]:
        if self._stream is None:
            raise OutputError("stdout is closed; redirect it (> FILE) or use --output FILE")
        return self._stream

    def write(self, text: str) -> int:
        try:
            return self._target().write(text)
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise OutputError(f"cannot write to stdout: {exc.strerror or exc}") from exc

    def flush(self) -> None:
        if self._stream is None:
            return
        try:
            self._stream.flush()
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise OutputError(f"cannot write to stdout: {exc.strerror or exc}") from exc

    def __getattr__(self, name: str) -> Any:
        return getattr(self._target(), name)


@contextlib.contextmanager
def guarded_stdout() -> Iterator[None]:
    """``sys.stdout`` guarded (see :class:`_Guarded`) inside the block, then restored."""
    real = sys.stdout
    sys.stdout = _Guarded(real)  # type: ignore[assignment,unused-ignore]
    try:
        yield
    finally:
        sys.stdout = real


def silence_stdout() -> None:
    """Point stdout's file descriptor at /dev/null so the interpreter's final flush of what is
    left in its buffer cannot fail again (after a broken pipe or a full disk)."""
    stream = sys.stdout
    try:
        fd = stream.fileno()
    except (AttributeError, OSError, ValueError, OutputError):  # closed, captured, replaced
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)
