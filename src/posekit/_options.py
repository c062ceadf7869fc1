"""Keyword options of the public API, checked in one place: flags and named choices.

A flag (``degrees=``, ``extrinsic=``, ``with_scale=``, ...) is ``True`` or ``False``: a Python
``bool`` or a ``numpy.bool_`` (what ``arr.any()`` returns). Anything else is refused with an
:class:`~posekit.errors.InputError` naming the option and what came, because Python's truth
value reads it wrongly without a word: ``bool("false")``, ``bool("0")`` and ``bool("no")`` are
True, so an angle whose unit comes from a config file or a CSV header as the text "false"
would silently turn radians into degrees. The integers 0 and 1 are refused too (``degrees=1``
is not a unit; say ``True``), and so are ``None``, arrays and lists: one rule for every flag.

A choice (``method=``, ``part=``, ``frame=``, ...) is one of a few exact lower-case names; a
wrong one is refused with the allowed ones listed, and a name that differs only in letter case
or surrounding spaces is told so (it is not silently matched: posekit's names are exact).

Cost: the hot one-element paths test ``x is not True and x is not False`` inline (two
identity tests, no lookups: ~0 ns measured on ``ecef_from_geodetic`` of one point, where an
inline ``type(x) is bool`` cost ~50 ns, 2 %) and call :func:`flag` only for anything else.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from posekit.errors import InputError

__all__ = ["choice", "flag", "optional_flag"]


def _shown(value: object) -> str:
    """``value`` for a message: its repr (cut at 60 characters) and its type."""
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{text} (of type {type(value).__name__})"


def flag(value: object, name: str) -> bool:
    """``value`` as a Python ``bool``: ``True``/``False`` or a ``numpy.bool_``; anything else
    (a string such as ``"false"``, the integers 0 and 1, ``None``, an array) is an
    :class:`~posekit.errors.InputError` naming the option ``name`` and what came."""
    if type(value) is bool:
        return value
    if type(value) is np.bool_:
        return bool(value)
    hint = ""
    if isinstance(value, str):
        hint = f" (bool({value!r}) is {bool(value)}: parse a text flag before passing it)"
    elif isinstance(value, int | np.integer):
        hint = " (pass True or False, not a number)"
    raise InputError(f"expected {name}=True or False, got {_shown(value)}{hint}")


def optional_flag(value: object, name: str) -> bool | None:
    """:func:`flag`, with ``None`` (the option's "decide for me") passed through."""
    return None if value is None else flag(value, name)


def choice(value: object, name: str, allowed: Sequence[str]) -> str:
    """``value`` if it is one of the names ``allowed`` (exactly), else an
    :class:`~posekit.errors.InputError` listing them; a name off only by letter case or
    spaces is told so."""
    if type(value) is str and value in allowed:
        return value
    names = ", ".join(repr(a) for a in allowed)
    hint = ""
    if isinstance(value, str) and value.strip().lower() in allowed:
        hint = " (names are exact: lower case, no spaces)"
    raise InputError(f"expected {name} one of {names}, got {_shown(value)}{hint}")
