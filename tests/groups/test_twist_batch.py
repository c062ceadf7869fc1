"""Twist batches index, slice, iterate and have a length like the group objects: over the
batch axes only, the frame kept, the coordinates never indexable, clear errors."""

import pickle

import numpy as np
import pytest

from posekit import SE3, Twist


@pytest.fixture
def twists():
    return Twist(np.arange(60.0).reshape(2, 5, 6), "B")


def test_len_index_slice_and_iteration(twists):
    assert len(twists) == 2 and twists.shape == (2, 5)
    one = twists[1, 3]
    assert one.shape == () and one.frame == "B"
    assert np.array_equal(one.xi, np.arange(60.0).reshape(2, 5, 6)[1, 3])
    assert twists[:, 1:4].shape == (2, 3) and twists[..., 0].shape == (2,)
    assert twists[None].shape == (1, 2, 5)
    mask = np.array([True, False, True, False, True])
    assert np.array_equal(twists[1][mask].xi, twists.xi[1][mask])
    assert np.array_equal(twists[:, [4, 0]].xi, twists.xi[:, [4, 0]])
    rows = list(twists[0])
    assert len(rows) == 5 and all(r.frame == "B" and r.shape == () for r in rows)
    assert np.array_equal(np.stack([r.xi for r in rows]), twists.xi[0])


def test_an_indexed_twist_is_a_twist_everywhere(twists, rng):
    X = SE3.exp(rng.standard_normal(6)).with_frames("A", "B")
    moved = X.adjoint(twists[0, 2])
    assert moved.frame == "A"
    assert np.allclose(moved.xi, X.adjoint(twists).xi[0, 2], rtol=0, atol=1e-12)
    assert pickle.loads(pickle.dumps(twists[1:])) == twists[1:]


def test_the_source_array_stays_unchanged_and_views_cannot_write_back(twists):
    before = twists.xi
    part = twists[0]
    part.xi[:] = -1.0  # .xi is a copy
    assert np.array_equal(twists.xi, before)


@pytest.mark.parametrize(
    ("index", "error", "message"),
    [
        (5, IndexError, "index 5 is out of bounds"),
        ((0, 1, 2), IndexError, r"2 batch axes; the coordinate axis is not indexable"),
        ("a", IndexError, "only integers"),
        (1.5, IndexError, "only integers"),
    ],
)
def test_bad_indices_say_why(twists, index, error, message):
    with pytest.raises(error, match=message):
        twists[index]


def test_a_single_twist_has_no_len_and_no_index():
    one = Twist(np.zeros(6))
    with pytest.raises(TypeError, match=r"len\(\) of a single Twist"):
        len(one)
    with pytest.raises(TypeError, match="a single Twist cannot be indexed"):
        one[0]
    with pytest.raises(TypeError):
        iter(one).__next__()
