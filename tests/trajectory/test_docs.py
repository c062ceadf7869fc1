"""docs/motion.md runs as a doctest."""

import doctest
from pathlib import Path

import numpy as np

PAGE = Path(__file__).resolve().parents[2] / "docs" / "motion.md"


def test_motion_page_doctests_pass():
    with np.printoptions(precision=8, suppress=False, linewidth=75, legacy=False):
        result = doctest.testfile(
            str(PAGE),
            module_relative=False,
            optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS,
            raise_on_error=False,
            report=True,
            verbose=False,
        )
    assert result.attempted > 25
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed"
