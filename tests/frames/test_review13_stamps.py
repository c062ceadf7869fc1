"""Review 13 (frames, motion over time): the extrapolation refusal where a margin was given.

With ``extrapolate=0.5`` the refusal of a time 1 s past the last stamp still says "posekit
does not extrapolate unless asked (pass extrapolate=seconds for a margin ...)": the caller
did ask, and is told to do what they did, without how far beyond the margin the time is.
The wording lives in ``posekit.errors.ExtrapolationError`` (outside this review's files).
"""

from __future__ import annotations

import pytest

from posekit import SE3, FrameGraph
from posekit.errors import ExtrapolationError


def _graph():
    g = FrameGraph()
    g.add(SE3.from_translation([[0.0, 0, 0], [1, 0, 0]], frames=("a", "b")), stamps=[0.0, 1.0])
    return g


def test_without_a_margin_the_refusal_says_how_to_ask():
    with pytest.raises(ExtrapolationError, match="does not extrapolate unless asked") as err:
        _graph().get("a", "b", at=2.0)
    assert (err.value.time, err.value.last, err.value.extrapolate) == (2.0, 1.0, 0.0)


def test_with_a_margin_the_refusal_names_how_far_beyond_it_the_time_is():
    with pytest.raises(ExtrapolationError) as err:
        _graph().get("a", "b", at=2.0, extrapolate=0.5)
    text = str(err.value)
    assert "unless asked" not in text
    assert "1 s after" in text and "0.5 s beyond extrapolate=0.5 s" in text
