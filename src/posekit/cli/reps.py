"""One registry of representations for every subcommand that converts: a name, its columns, and
the functions to and from the subcommand's common form (an ``SO3`` batch for ``rot``, ECEF
points for ``geo``).

A :class:`Registry` holds :class:`Entry` s; parsing a name with the command line's settings
(degrees, ``--xyzw``, ``--origin``...) gives a :class:`Rep`, bound to those settings, that the
single conversion, the JSON and batch mode all read: ``rep.columns`` is the text header, the
JSON block's columns and the batch file's header alike. A new subcommand (``traj``, ``gnss``)
or representation is one more registry or entry, not a new ``if`` chain.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from posekit.cli.errors import UsageError

#: rows ``(n, len(columns))`` -> the common form of the registry, and back
ToBase = Callable[[np.ndarray], Any]
FromBase = Callable[[Any], np.ndarray]


@dataclass(frozen=True)
class Rep:
    """A representation bound to the command line's settings.

    ``key`` is its canonical spelling (the JSON key, the prefix of clashing column names);
    ``family`` the registry entry it came from (``euler`` for every ``euler:SEQ``).
    ``flags(base)`` gives per-row extras (a gimbal-lock mask) or None.
    """

    key: str
    family: str
    columns: tuple[str, ...]
    label: str
    to_base: ToBase
    from_base: FromBase
    header_aliases: tuple[tuple[str, ...], ...] = ()
    flags: Callable[[Any], dict[str, np.ndarray]] | None = None
    shape: tuple[int, int] | None = None  # printed as a grid (a matrix)

    @property
    def size(self) -> int:
        return len(self.columns)


#: ``make(argument, settings) -> Rep``; ``argument`` is what follows ``NAME:`` or, for an
#: entry that takes one, the next token ("" when neither is there)
Make = Callable[[str, Any], Rep]


@dataclass(frozen=True)
class Entry:
    """A registered name: ``make`` builds its :class:`Rep`; ``spellings`` are other names for
    it (``llh`` for ``geodetic``); ``argument`` names what ``NAME ARG`` takes (Euler's
    sequence), or is empty for a name that takes none."""

    name: str
    make: Make
    spellings: tuple[str, ...] = ()
    argument: str = ""
    is_argument: Callable[[str], bool] = field(default=lambda token: False)


class Registry:
    """The representations of one kind (``"rotation"``, ``"point"``), by name."""

    def __init__(self, kind: str, entries: Sequence[Entry]) -> None:
        self.kind = kind
        self.entries = {e.name: e for e in entries}
        self._names = {s: e.name for e in entries for s in (e.name, *e.spellings)}

    @property
    def names(self) -> list[str]:
        return list(self.entries)

    def entry(self, token: str) -> Entry | None:
        """The entry ``token`` names (``NAME`` or ``NAME:ARG``, any case), or None."""
        name = self._names.get(token.partition(":")[0].lower())
        return None if name is None else self.entries[name]

    def width(self, token: str, next_token: str | None) -> int:
        """How many tokens the name starting at ``token`` takes: 0 (no name), 1, or 2 for a
        bare name with an argument (``euler zyx``)."""
        e = self.entry(token)
        if e is None:
            return 0
        takes = e.argument and ":" not in token and next_token is not None
        return 2 if takes and e.is_argument(next_token or "") else 1

    def unknown(self, token: str) -> UsageError:
        """The usage error for a name not in the registry, with the closest one."""
        close = difflib.get_close_matches(token.partition(":")[0].lower(), self._names, 1, 0.6)
        hint = f"; did you mean {self._names[close[0]]!r}?" if close else ""
        listed = ", ".join(
            f"{e.name} ({', '.join(e.spellings)})" if e.spellings and e.argument == "" else
            (f"{e.name} {e.argument}" if e.argument else e.name)
            for e in self.entries.values()
        )  # fmt: skip
        return UsageError(
            f"unknown representation {token!r}{hint} ({self.kind} representations: {listed})"
        )

    def parse(self, tokens: Sequence[str], settings: Any) -> Rep:
        """The :class:`Rep` named by ``tokens`` (``["quat"]``, ``["euler", "zyx"]``,
        ``["euler:zyx:extrinsic"]``), bound to ``settings``."""
        e = self.entry(tokens[0])
        if e is None:
            raise self.unknown(tokens[0])
        _, colon, argument = tokens[0].partition(":")
        if len(tokens) > 1:
            argument = tokens[1]
        if (colon or len(tokens) > 1) and not e.argument:
            raise UsageError(f"{e.name!r} takes no ':...' suffix, got {tokens[0]!r}")
        return e.make(argument, settings)

    def parse_names(self, names: Sequence[Sequence[str]], settings: Any, what: str) -> list[Rep]:
        """Several representations (each as its tokens); naming one twice is a usage error."""
        reps = [self.parse(n, settings) for n in names]
        keys = [r.key for r in reps]
        twice = sorted({k for k in keys if keys.count(k) > 1})
        if twice:
            raise UsageError(f"{what} names {', '.join(twice)} more than once")
        return reps
