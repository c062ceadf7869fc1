"""docs/tutorial.md runs as a doctest: every formula of the lecture, reproduced by code."""

from doc_helpers import run_page


def test_tutorial_doctests_pass():
    # The page sets precision=4, suppress=True itself; run_page fixes the rest and restores it.
    result = run_page("tutorial.md")
    assert result.attempted > 100  # the whole page ran, not an empty parse
    assert result.failed == 0, f"{result.failed} of {result.attempted} tutorial examples failed"
