"""Review 9b: the group constructors that take a seed or a size say what was wrong.

Decided: (1) ``SO3.random`` and ``SE3.random`` refuse an ``rng`` that numpy's ``default_rng``
refuses (-1, "x", 1.5) and a bool (numpy takes ``True`` as the seed 1, which hides a mistaken
flag) with posekit's InputError naming ``rng`` and what came; before, numpy's bare
ValueError/TypeError came through ("expected non-negative integer"). (2) Every size that
builds a batch (``random``, ``identity`` of all four groups) refuses a negative size with
InputError (below, once fixed).
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit import SE3, SO3, InputError

RANDOM = [SO3.random, SE3.random]
BAD_RNG = [-1, "x", True, False, 1.5, np.float64(2.0), [-3]]


@pytest.mark.parametrize("random", RANDOM)
@pytest.mark.parametrize("bad", BAD_RNG, ids=repr)
def test_random_refuses_a_bad_rng_by_name(random, bad):
    with pytest.raises(InputError, match="expected rng as None, a seed >= 0 or a numpy") as e:
        random(3, rng=bad)
    assert repr(bad) in str(e.value)  # says what came


@pytest.mark.parametrize("random", RANDOM)
def test_random_still_takes_every_good_rng(random):
    a = random(4, rng=7)
    np.testing.assert_array_equal(
        a.as_matrix(), random(4, rng=np.random.default_rng(7)).as_matrix()
    )
    np.testing.assert_array_equal(a.as_matrix(), random(4, rng=np.int64(7)).as_matrix())
    np.testing.assert_array_equal(
        a.as_matrix(), random(4, rng=np.random.SeedSequence(7)).as_matrix()
    )
    np.testing.assert_array_equal(a.as_matrix(), random(4, rng=np.random.PCG64(7)).as_matrix())
    assert random(4, rng=None).shape == (4,)  # fresh entropy
    assert random(2, rng=[1, 2]).shape == (2,)  # a sequence of seeds, as numpy's


@pytest.mark.parametrize(
    ("random", "draws"), [(SO3.random, [(2, 4)]), (SE3.random, [(2, 4), (2, 3)])]
)
def test_a_generator_is_used_not_copied(random, draws):
    g, h = np.random.default_rng(3), np.random.default_rng(3)
    random(2, rng=g)
    for shape in draws:  # what random draws: quaternions, then translations
        h.standard_normal(shape)
    assert g.standard_normal() == h.standard_normal()
