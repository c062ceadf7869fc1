"""The command line's own error types and the batch kernel's signature (one definition each)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

#: A batch kernel: ``(n, k_in)`` float64 rows -> ``(n, k_out)`` rows.
Kernel = Callable[[np.ndarray], np.ndarray]


class UsageError(Exception):
    """A command line that does not say what to do (exit status 2, usage printed)."""


class DataError(Exception):
    """Bad data (exit status 1): in an input file, the message names the file, line and column;
    on the command line (``inf``, ``nan``), the value and its position."""
