"""Run a docs page as a doctest, with the print options every page is written against."""

import doctest
from pathlib import Path

import numpy as np

DOCS = Path(__file__).resolve().parents[1] / "docs"


def run_page(name: str) -> doctest.TestResults:
    """``docs/<name>`` as a doctest (NORMALIZE_WHITESPACE, ELLIPSIS; numpy's print options set
    here and restored afterwards; a page may set precision itself). Failures are reported."""
    with np.printoptions(precision=8, suppress=False, linewidth=75, legacy=False):
        return doctest.testfile(
            str(DOCS / name),
            module_relative=False,
            optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS,
            raise_on_error=False,
            report=True,
            verbose=False,
        )
