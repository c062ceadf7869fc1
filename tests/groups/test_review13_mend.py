"""The object layer's rotations are finite or NaN throughout, so ``SE3(R, t)`` / ``SE2(R, t)``
check one entry of each (``from_rt(checked=True)``, 0.3 µs less for one element): the whole
element is NaN where its rotation is, for one element, a batch and broadcast batches alike."""

import numpy as np
import pytest

import posekit as pk


@pytest.mark.parametrize("group", ["SE3", "SE2"])
def test_a_nan_rotation_makes_its_elements_whole_nan_under_broadcasting(group):
    if group == "SE3":
        R = pk.SO3.from_rotvec(np.arange(15.0).reshape(5, 1, 3) / 20)
        bad = pk.SO3.from_matrix(np.full((3, 3), np.nan))
        R = pk.SO3.stack([R[i, 0] if i != 2 else bad for i in range(5)]).reshape(5, 1)
        t = np.arange(12.0).reshape(4, 3)
    else:
        R = pk.SO2.from_angle(np.array([[0.1], [0.2], [np.nan], [0.4], [0.5]]))
        t = np.arange(8.0).reshape(4, 2)
    X = getattr(pk, group)(R, t)
    M = X.as_matrix()
    assert X.shape == (5, 4)
    assert np.isnan(M[2]).all()
    assert np.isfinite(np.delete(M, 2, axis=0)).all()
    one = getattr(pk, group)(R[2, 0], t[0])
    assert np.isnan(one.as_matrix()).all()
    ok = getattr(pk, group)(R[0, 0], t)  # one rotation for a batch of translations
    assert np.isfinite(ok.as_matrix()).all() and ok.shape == (4,)
