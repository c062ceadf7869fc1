"""How the command line is read: one argparse parser per subcommand, public argparse only.

Three rules make ``posekit`` read like the lecture's notation, each in one place:

- **Negative numbers are values.** argparse reads a token starting with ``-`` as an option
  unless its own (private) pattern calls it a number, which misses ``-1e-3``, ``-.5e1`` and
  ``-inf``. :func:`protect` passes every negative number of :mod:`posekit.cli.grammar` on with
  a leading NUL (no command-line argument can hold one), so argparse sees a value;
  :func:`restore` removes it from the parsed namespace. This is the only pass over the
  argument list before argparse, and it changes no other token.
- **Options anywhere**: a subcommand is parsed with ``parse_intermixed_args``.
- **A one-value option given twice is refused** (:class:`Once`), never silently replaced.

``--to NAME ...`` is an ordinary ``nargs="+"`` option; :func:`split_names` reads its list
after parsing (names up to the first number) with a subcommand's representation registry.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from typing import Any

from posekit.cli.grammar import is_number

_MARK = "\0"


class Parser(argparse.ArgumentParser):
    """An argument parser that takes no abbreviated options (``--t`` for ``--to``): every
    parser of the command line, the subcommands' too (``add_subparsers(parser_class=...)``)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs["allow_abbrev"] = False
        super().__init__(*args, **kwargs)


class Once(argparse.Action):
    """``store`` for an option that may be given once: a repeat is a usage error (argparse
    would keep the last value silently)."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        seen: set[str] = namespace.__dict__.setdefault("_given_once", set())
        if self.dest in seen:
            parser.error(f"{option_string} given more than once; give it once")
        seen.add(self.dest)
        setattr(namespace, self.dest, values)


def protect(argv: Sequence[str]) -> list[str]:
    """``argv`` with every negative number marked as a value (see the module docstring)."""
    return [_MARK + a if a.startswith("-") and is_number(a) else a for a in argv]


def unmark(text: str) -> str:
    """A token as it was typed (for ``type=`` functions, which see marked tokens)."""
    return text.removeprefix(_MARK)


def restore(args: argparse.Namespace) -> argparse.Namespace:
    """``args`` with the marks of :func:`protect` removed from every string value."""
    for name, value in vars(args).items():
        if isinstance(value, str):
            setattr(args, name, unmark(value))
        elif isinstance(value, list):
            setattr(args, name, [unmark(v) if isinstance(v, str) else v for v in value])
    args.__dict__.pop("_given_once", None)
    return args


#: how many tokens the representation starting at ``token`` takes (0: not a name), given the
#: token after it
Width = Callable[[str, str | None], int]


def split_names(
    tokens: Sequence[str], width: Width, unknown: Callable[[str], Exception]
) -> tuple[list[list[str]], list[str]]:
    """The representations named at the front of ``tokens`` (each its tokens: ``["quat"]``,
    ``["euler", "zyx"]``) and the tokens after them (from the first number on).

    A token that is neither a number nor a name raises ``unknown(token)``: after ``--to``, a
    word is a representation, so a typo is reported as one (not as a bad number later).
    """
    names: list[list[str]] = []
    i = 0
    while i < len(tokens) and not is_number(tokens[i]):
        n = width(tokens[i], tokens[i + 1] if i + 1 < len(tokens) else None)
        if n == 0:
            raise unknown(tokens[i])
        names.append(list(tokens[i : i + n]))
        i += n
    return names, list(tokens[i:])
