"""Review 9b: the group constructors that take a seed or a size say what was wrong.

Decided: (1) ``SO3.random`` and ``SE3.random`` refuse an ``rng`` that numpy's ``default_rng``
refuses (-1, "x", 1.5) and a bool (numpy takes ``True`` as the seed 1, which hides a mistaken
flag) with posekit's InputError naming ``rng`` and what came; before, numpy's bare
ValueError/TypeError came through ("expected non-negative integer"). (2) Every size that
builds a batch (``random``, ``identity`` of all four groups) refuses a negative size with
InputError; before, numpy's "negative dimensions are not allowed" ValueError came through.
``reshape`` keeps numpy's -1 (one unknown size) and refuses other negatives (numpy read
``reshape(-2, 3)`` as -1, silently).
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit import SE2, SE3, SO2, SO3, InputError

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


GROUPS = [SO2, SE2, SO3, SE3]


@pytest.mark.parametrize("group", GROUPS)
@pytest.mark.parametrize("size", [-3, (2, -1), np.int64(-1), (-2,)], ids=repr)
def test_identity_refuses_a_negative_size(group, size):
    with pytest.raises(InputError, match="expected a batch shape of sizes >= 0") as e:
        group.identity(size)
    assert repr(size) in str(e.value)


@pytest.mark.parametrize("random", RANDOM)
@pytest.mark.parametrize("size", [-3, (2, -1), np.int64(-1)], ids=repr)
def test_random_refuses_a_negative_size(random, size):
    with pytest.raises(InputError, match="expected a batch shape of sizes >= 0"):
        random(size, rng=0)


@pytest.mark.parametrize("group", GROUPS)
def test_zero_sizes_and_non_integer_sizes_as_before(group):
    assert group.identity(0).shape == (0,)
    assert group.identity((2, 0)).shape == (2, 0)
    assert len(group.identity((3,))) == 3
    with pytest.raises(TypeError, match="expected a batch shape"):
        group.identity(1.5)
    with pytest.raises(TypeError, match="expected a batch shape"):
        group.identity("3")


def test_random_of_size_zero_is_empty_and_reshape_keeps_minus_one():
    assert SO3.random(0, rng=0).shape == (0,)
    assert SE3.random((0, 2), rng=0).shape == (0, 2)
    R = SO3.random(6, rng=1)
    np.testing.assert_array_equal(R.reshape(2, -1).as_matrix(), R.as_matrix().reshape(2, 3, 3, 3))
    np.testing.assert_array_equal(R.reshape(-1).as_matrix(), R.as_matrix())
    for bad in [(-2, 3), (-1, -1), (4, -1)]:
        with pytest.raises(InputError, match=r"or one -1\), got|cannot reshape"):
            R.reshape(*bad)


@pytest.mark.parametrize("bad", ["x", True, -1.0, float("nan"), float("inf"), None, [1.0]])
def test_se3_random_scale_checked(bad):
    """A bad ``scale`` was numpy's error, or (NaN, inf) an SE3 with a non-finite translation
    made unchecked: now InputError naming it."""
    with pytest.raises(InputError, match="expected scale as a finite number >= 0"):
        SE3.random(3, rng=0, scale=bad)


def test_se3_random_scale_values():
    a, b = SE3.random(4, rng=1, scale=2.0), SE3.random(4, rng=1, scale=1)
    np.testing.assert_array_equal(a.translation, 2.0 * b.translation)
    assert np.all(SE3.random(2, rng=1, scale=0).translation == 0.0)
