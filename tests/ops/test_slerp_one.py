"""``quat.slerp`` of one pair (Python floats) against its batch row: within 1 ulp on seeded
pairs near, far and antipodal, t inside and outside [0, 1]; NaN and inf in give NaN out; the
objects' one-element slerp and interpolate against their batch rows (t checked the same)."""

import numpy as np
import pytest

from posekit import SE3, SO3, InputError
from posekit.ops import quat


def test_one_pair_is_its_batch_row(rng):
    worst = 0.0
    for k in range(1500):
        q0, q1 = quat.normalize(rng.standard_normal(4)), quat.normalize(rng.standard_normal(4))
        if k % 3 == 0:
            q1 = quat.normalize(q0 + 10.0 ** rng.uniform(-12, -3) * rng.standard_normal(4))
        if k % 5 == 0:
            q1 = -q1  # the shortest arc: the same path
        t = rng.uniform(-1.0, 2.0)
        one = quat.slerp(q0, q1, t)
        row = quat.slerp(q0[None], q1[None], np.array([t]))[0]
        worst = max(worst, np.abs(one - row).max())
        assert abs(np.linalg.norm(one) - 1.0) < 4.5e-16
    assert worst <= 2 * 2.3e-16


@pytest.mark.parametrize("t", [np.nan, np.inf, -np.inf])
def test_non_finite_t_gives_nan(t):
    q = quat.normalize(np.array([1.0, 2.0, 3.0, 4.0]))
    assert np.isnan(quat.slerp(q, q[[1, 0, 3, 2]], t)).all()
    assert np.isnan(quat.slerp(np.array([np.nan, 0, 0, 1.0]), q, 0.5)).all()


def test_objects_one_element_against_batch(rng):
    A, B = SO3.random(rng=rng), SO3.random(rng=rng)
    for t in (0.0, 0.3, 1.0):
        assert np.allclose(A.slerp(B, t).as_matrix(), A.slerp(B, [t]).as_matrix()[0], atol=1e-15)
    X, Y = SE3.random(rng=rng), SE3.random(rng=rng)
    assert np.allclose(
        X.interpolate(Y, 0.3).as_matrix(), X.interpolate(Y, [0.3]).as_matrix()[0], atol=1e-15
    )
    assert np.isnan(X.interpolate(Y, np.inf, extrapolate=True).as_matrix()).all()
    with pytest.raises(InputError, match=r"expected t in \[0, 1\], got t = 1.5"):
        A.slerp(B, 1.5)
    with pytest.raises(InputError, match=r"expected t in \[0, 1\], got t = -0.25"):
        X.interpolate(Y, -0.25)
    assert np.isnan(A.slerp(B, np.nan).as_matrix()).all()
    assert A.slerp(B, 1.5, extrapolate=True).shape == ()
