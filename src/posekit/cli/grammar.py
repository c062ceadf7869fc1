"""The one number grammar of the command line and of batch CSV files.

A number is what ``numpy.loadtxt`` reads as a float64, in ASCII: an optional sign, digits with
an optional point (or a point and digits), an optional exponent, or ``inf``/``infinity``/
``nan`` in any case. No underscores (``1_0``), no other scripts' digits, no spaces inside.
"""

from __future__ import annotations

import re

#: Anchored at both ends (``NUMBER.match`` reads a whole token), so argparse may use it too.
NUMBER = re.compile(
    r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|inf(?:inity)?|nan)\Z", re.I | re.A
)


def is_number(text: str) -> bool:
    """Whether ``text`` is a number in the grammar above."""
    return NUMBER.match(text) is not None
