"""Session 15 review, the Python protocols of the GNSS results."""

from __future__ import annotations

import copy
import dataclasses
import pickle

import pytest

from posekit.gnss.result import ErrorSummary

NAN = float("nan")


@pytest.mark.parametrize("protocol", range(pickle.HIGHEST_PROTOCOL + 1))
def test_a_summary_of_no_fixes_equals_its_pickle_and_copies(protocol: int) -> None:
    # NaN fields compared by identity (the dataclass ==): a summary of no fixes was unequal
    # to its own pickle, and to a second summary of the same run
    a = ErrorSummary(NAN, NAN, NAN, NAN, NAN, NAN, 0, 5)
    b = ErrorSummary(*(float("nan") for _ in range(6)), 0, 5)
    for other in (pickle.loads(pickle.dumps(a, protocol)), copy.deepcopy(a), b):
        assert other == a and (other != a) is False and hash(other) == hash(a)
    assert a != dataclasses.replace(a, total=6) and a != ErrorSummary(1.0, *[NAN] * 5, 0, 5)
    assert len({a, b}) == 1


def test_a_summary_compares_by_value_and_not_with_other_types() -> None:
    a = ErrorSummary(0.7, 2.7, 3.2, 0.5, 2.0, 2.5, 10, 12)
    assert a == ErrorSummary(0.7, 2.7, 3.2, 0.5, 2.0, 2.5, 10, 12)
    assert a != (0.7, 2.7, 3.2, 0.5, 2.0, 2.5, 10, 12) and (a == None) is False  # noqa: E711
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.epochs = 3  # type: ignore[misc]
