"""Library messages in command-line terms: the Python advice (``pass atol=``, ``degrees=True``,
``convention='extrinsic'``, ``SO3.nearest(M)``) becomes the option that does it on the command
line. A message that matches none of these is shown as the library wrote it."""

from __future__ import annotations

import math
import re

# the rotation-matrix refusal of SO3.from_matrix: "...det = -1; pass atol= ... rotation"
_MATRIX_ADVICE = re.compile(r"; pass atol=[^;\]]*")
_DET = re.compile(r"det = ([-+]?(?:[0-9.eE+-]+|nan|inf))")
_ERR = re.compile(r"\|RᵀR − I\| = ([-+]?(?:[0-9.eE+-]+|nan|inf))")
#: the largest --atol the command line takes: beyond it a scaled or skewed matrix would pass
MAX_ATOL = 0.1
# the library names a batch element by its 0-based index; the command line counts items from 1
_INDEX = re.compile(r" at index \((\d+),\)")

_CONVENTION = (
    (
        "needs convention='intrinsic' (rotated axes) or 'extrinsic' (fixed axes)",
        "needs a convention: SEQ:intrinsic (rotated axes) or SEQ:extrinsic (fixed axes), "
        "or --intrinsic / --extrinsic",
    ),
    ("convention='intrinsic'|'extrinsic'", "SEQ:intrinsic|SEQ:extrinsic"),
    ("with convention='intrinsic' or 'extrinsic'", "with :intrinsic or :extrinsic"),
    ("but convention='extrinsic'", "but --extrinsic / :extrinsic was given"),
    ("pass degrees=True", "drop --radians"),
    ("; non-finite ones give NaN", ""),  # the command line refuses non-finite numbers first
)


def matrix_advice(err: float, det: float, atol: float | None) -> str:
    """What to do about a refused rotation matrix with ``|RᵀR − I| = err`` and ``det``, given
    the ``--atol`` on the command line (None: not given): a tolerance only where one helps."""
    if not (math.isfinite(err) and math.isfinite(det)):
        return "; the matrix has NaN or inf entries, not a rotation"
    if det == 0.0:
        return "; det = 0: singular, not a rotation"
    if det < 0:
        return "; det < 0 is a reflection, not a rotation, and no tolerance accepts it"
    if err > MAX_ATOL:
        return f"; |RᵀR − I| > {MAX_ATOL:g}: not a rounded rotation matrix, no tolerance accepts it"
    given = "" if atol is None else f" (--atol {atol:g} is too small)"
    return (
        f"; --atol {_round_up(err):g} (at most {MAX_ATOL:g}) accepts it if the matrix is only "
        f"rounded{given}"
    )


def _round_up(x: float) -> float:
    """``x`` (a message's 3-digit value) rounded up to 2 significant digits, with a margin."""
    if x <= 0.0:
        return 1e-12
    scale = 10.0 ** (math.floor(math.log10(x)) - 1)
    return math.ceil(x * 1.01 / scale) * scale


def _number(pattern: re.Pattern[str], text: str) -> float:
    match = pattern.search(text)
    return math.nan if match is None else float(match.group(1))


def cli_terms(text: str, atol: float | None = None) -> str:
    """``text`` with the library's Python advice replaced by the command line's (``atol``: the
    ``--atol`` given, if any, so that a too-small one is not advised again)."""
    match = _MATRIX_ADVICE.search(text)
    if match is not None:
        advice = matrix_advice(_number(_ERR, text), _number(_DET, text), atol)
        text = text[: match.start()] + advice + text[match.end() :]
    for python, cli in _CONVENTION:
        text = text.replace(python, cli)
    return _INDEX.sub(lambda m: f" (item {int(m.group(1)) + 1})", text)


def without_index(text: str) -> str:
    """``text`` without the library's batch index (a batch file's line or row names the item)."""
    return _INDEX.sub("", text)
