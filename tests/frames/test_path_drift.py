"""A lookup along a path carries the drift bound of groups' bookkeeping (its edges' bounds
plus one product's rounding per step; before, every lookup claimed a fresh bound), and past
DRIFT_LIMIT it is re-orthonormalised, as a long product of SE3s is, so the documented
|RᵀR − I| ≤ 1e-13 (docs/conventions.md) holds however long the path."""

import numpy as np
import pytest

import posekit as pk
from posekit.groups._base import DRIFT_LIMIT, FRESH_DRIFT, PRODUCT_DRIFT


def _chain(n, rng, stamped_every=0):
    X = pk.SE3.random(n, rng=rng).as_matrix()
    g = pk.FrameGraph()
    for i in range(n):
        frames = (f"f{i}", f"f{i + 1}")
        if stamped_every and i % stamped_every == 0:
            g.add(pk.SE3.from_matrix(np.stack([X[i], X[i]]), frames=frames), stamps=[0.0, 1.0])
        else:
            g.add(pk.SE3.from_matrix(X[i], frames=frames))
    return g, X


def _error(Y):
    R = Y.as_matrix()[..., :3, :3]
    return np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max()


@pytest.mark.parametrize("at", [None, 0.25, np.linspace(0.0, 1.0, 7)])
def test_a_3000_edge_lookup_is_orthonormal_within_the_documented_bound(at):
    g, X = _chain(3000, 5, stamped_every=0 if at is None else 7)
    Y = g.get("f0", "f3000", at=at)
    assert _error(Y) <= 1e-13
    # its bound (3000 edges' drift) passed DRIFT_LIMIT: re-orthonormalised, carrying a fresh
    # bound; before, every lookup claimed a fresh bound however long its path
    assert Y._drift == FRESH_DRIFT <= DRIFT_LIMIT
    # the same pose as the plain product, to the drift the products allow
    ref = np.eye(4)
    for m in X:  # (multi_dot's ordering search is cubic in the count)
        ref = ref @ m
    np.testing.assert_allclose(
        Y.as_matrix()[..., :3, :3], np.broadcast_to(ref[:3, :3], Y.shape + (3, 3)), atol=1e-11
    )


def test_a_short_path_is_left_as_composed_with_its_bound():
    g, X = _chain(3, 6)
    Y = g.get("f0", "f3")
    np.testing.assert_array_equal(Y.as_matrix(), X[0] @ X[1] @ X[2])  # no correction
    assert Y._drift == 3 * FRESH_DRIFT + 2 * PRODUCT_DRIFT  # three fresh edges, two products
    one = g.get("f1", "f2")
    assert one._drift == FRESH_DRIFT and np.array_equal(one.as_matrix(), X[1])
