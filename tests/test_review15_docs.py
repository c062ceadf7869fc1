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
