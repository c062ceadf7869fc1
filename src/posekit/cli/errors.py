"""The command line's own error types and the batch kernel's signature (one definition each)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from posekit.errors import InputError

#: A batch kernel: ``(n, k_in)`` float64 rows -> ``(n, k_out)`` rows.
Kernel = Callable[[np.ndarray], np.ndarray]


class UsageError(Exception):
    """A command line that does not say what to do (exit status 2, usage printed)."""


class DataError(Exception):
    """Bad data (exit status 1): in an input file, the message names the file, line and column;
    on the command line (``inf``, ``nan``), the value and its position.

    ``refused``: the library's refusal of a row, whose message follows ``where`` (the file and
    line), so the command line can put its advice in command-line terms.
    """

    def __init__(self, message: str, refused: InputError | None = None) -> None:
        self.where, self.refused = message, refused
        super().__init__(message if refused is None else f"{message}: {refused}")
