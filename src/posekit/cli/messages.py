"""Library messages in command-line terms: the Python advice (``pass atol=``, ``degrees=True``,
``convention='extrinsic'``, ``SO3.nearest(M)``) becomes the option that does it on the command
line. A message that matches none of these is shown as the library wrote it."""

from __future__ import annotations

import re

# the rotation-matrix refusal of SO3.from_matrix: "...det = -1; pass atol= ... rotation"
_MATRIX_ADVICE = re.compile(r"; pass atol=[^;\]]*")
_DET = re.compile(r"det = (-?[0-9.eE+-]+|nan)")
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
)


def cli_terms(text: str) -> str:
    """``text`` with the library's Python advice replaced by the command line's."""
    match = _MATRIX_ADVICE.search(text)
    if match is not None:
        det = _DET.search(text)
        if det is not None and det.group(1) != "nan" and float(det.group(1)) < 0:
            advice = "; det < 0 is a reflection, not a rotation, and no tolerance accepts it"
        else:
            advice = "; --atol TOL accepts rounded matrices (e.g. --atol 1e-3 for 4 decimals)"
        text = text[: match.start()] + advice + text[match.end() :]
    for python, cli in _CONVENTION:
        text = text.replace(python, cli)
    return _INDEX.sub(lambda m: f" (item {int(m.group(1)) + 1})", text)
