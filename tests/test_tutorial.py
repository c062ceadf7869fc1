"""docs/tutorial.md runs as a doctest: every formula of the lecture, reproduced by code."""

import doctest
from pathlib import Path

import numpy as np

TUTORIAL = Path(__file__).resolve().parents[1] / "docs" / "tutorial.md"


def test_tutorial_doctests_pass():
    # The page sets precision=4, suppress=True itself; fix the rest here and restore afterwards.
    with np.printoptions(precision=8, suppress=False, linewidth=75, legacy=False):
        result = doctest.testfile(
            str(TUTORIAL),
            module_relative=False,
            optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS,
            raise_on_error=False,
            report=True,
            verbose=False,
        )
    assert result.attempted > 100  # the whole page ran, not an empty parse
    assert result.failed == 0, f"{result.failed} of {result.attempted} tutorial examples failed"
