"""Review 15 (docs lens: the user's first hour): README, tutorial, migrating, conventions,
rotations and the public docstrings, held against the code, the lecture and the peers.

Each test pins one promise. Where the promise was true in spirit and the code wrong, the code
was fixed and the test failed before the fix.
"""

from __future__ import annotations

import numpy as np
import pytest

import posekit as pk


def test_an_out_of_range_stack_axis_is_an_axis_error_without_numpy_exceptions(monkeypatch):
    # pyproject (and the README) promise numpy >= 1.24; `np.exceptions` came in numpy 1.25, and
    # on 1.24 `SO3.stack(..., axis=5)` raised AttributeError("module 'numpy' has no attribute
    # 'exceptions'") from inside its own error path (seen in a numpy 1.24.4 venv). The class is
    # now bound at import, from numpy.exceptions where it lives and from numpy's top level on 1.24.
    AxisError = np.exceptions.AxisError
    monkeypatch.delattr(np, "exceptions")
    R = pk.SO3.random(3, rng=1)
    for group, items in ((pk.SO3, [R, R]), (pk.SE3, [pk.SE3(R), pk.SE3(R)])):
        with pytest.raises(AxisError, match="out of bounds"):
            group.stack(items, axis=5)
        with pytest.raises(AxisError, match="out of bounds"):
            group.concatenate(items, axis=-2)
    assert pk.SO3.stack([R, R], axis=-1).shape == (3, 2)


def test_so2_of_a_matrix_is_that_rotation_as_spatialmath_and_se2_read_it():
    # SO2(M) with a (2, 2) rotation matrix (spatialmath's SO2(R), and how SE2(M, t) reads its
    # first argument) gave a (2, 2) *batch* of rotations by the four entries, in radians.
    # (..., 2, 2) arrays and nested lists are now matrices, checked as SO2.from_matrix.
    import spatialmath as sm

    for theta in (0.3, -2.0, np.pi):
        M = sm.SO2(theta).A
        S = pk.SO2(M)
        assert S.shape == () and S == pk.SO2.from_matrix(M) == pk.SO2(theta)
        assert np.allclose(S.as_matrix(), M, rtol=0, atol=1e-15)
        assert pk.SE2(M, [0.0, 0.0]).rotation == S
    batch = pk.SO2(pk.SO2.from_angle([0.1, 0.2, 0.3]).as_matrix().tolist())  # nested lists too
    assert np.allclose(batch.as_angle(), [0.1, 0.2, 0.3], rtol=0, atol=1e-15)
    assert pk.SO2(np.eye(2), frames=("A", "B")).frames == ("A", "B")
    with pytest.raises(pk.errors.NotARotationError):
        pk.SO2([[0.1, 0.2], [0.3, 0.4]])  # a non-rotation is refused, never read as angles
    with pytest.raises(pk.InputError, match="degrees"):
        pk.SO2(np.eye(2), degrees=True)
    grid = np.array([[0.1, 0.2], [0.3, 0.4]])  # angles of that batch shape: from_angle
    assert pk.SO2.from_angle(grid).shape == (2, 2)
    assert pk.SO2([0.1, 0.2]).shape == (2,) and pk.SO2(np.float64(0.5)) == pk.SO2(0.5)
    with pytest.raises(pk.InputError, match="inhomogeneous"):
        pk.SO2([[1.0, 2.0], [3.0]])  # ragged: from_angle's message, not numpy's
