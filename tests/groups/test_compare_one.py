"""``==`` and ``allclose`` of one pair in Python floats against the same pair as a batch of one:
the same answer on seeded pairs close, far, NaN, inf and ECEF-sized translations, labels
agreeing or not, for the four groups."""

import numpy as np
import pytest

from posekit import SE2, SE3, SO2, SO3


def one_of(cls, rng):
    if cls in (SE3, SO3):
        return cls.random(rng=rng)
    return (
        SE2(rng.uniform(-3, 3), rng.standard_normal(2)) if cls is SE2 else SO2(rng.uniform(-3, 3))
    )


@pytest.mark.parametrize("cls", [SE3, SO3, SE2, SO2])
def test_one_pair_answers_as_its_batch(cls, rng):
    for k in range(600):
        M = one_of(cls, rng).as_matrix()
        M2 = M.copy()
        kind = k % 5
        if kind == 0:
            M2 = M + 10.0 ** rng.uniform(-14, -10) * rng.standard_normal(M.shape)
        elif kind == 1:
            M2.flat[rng.integers(M.size)] = np.nan
        elif kind == 2 and cls in (SE3, SE2):
            M[:-1, -1] *= 1e7  # ECEF-sized: within 1e-12 |p|
            M2 = M.copy()
            M2[:-1, -1] *= 1.0 + rng.choice([1e-13, 1e-11])
        elif kind == 3:
            M2.flat[rng.integers(M.size)] = np.inf
            if rng.random() < 0.5:
                M = M2.copy()
        A, B = cls._unchecked(M), cls._unchecked(M2)
        Ab, Bb = cls._unchecked(M[None]), cls._unchecked(M2[None])
        assert (A == B) is bool((Ab == Bb)[0])
        assert (A != B) is (not bool((Ab == Bb)[0]))
        for atol in (1e-12, 1e-9):
            assert A.allclose(B, atol=atol) is Ab.allclose(Bb, atol=atol)


def test_labels_decide_first(rng):
    X = SE3.random(rng=rng)
    assert (X.with_frames("A", "B") == X.with_frames("A", "B")) is True
    assert (X.with_frames("A", "B") == X.with_frames("A", "C")) is False
    assert (X.with_frames("A", "B") == X) is True  # unlabelled: unchecked
    assert X.with_frames("A", "B").allclose(X.with_frames("A", "C")) is False
    assert X.__eq__(SO3.identity()) is NotImplemented  # another group: Python says False
