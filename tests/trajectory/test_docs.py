"""docs/motion.md runs as a doctest."""

from doc_helpers import run_page


def test_motion_page_doctests_pass():
    result = run_page("motion.md")
    assert result.attempted > 25
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed"
