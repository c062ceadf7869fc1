"""Review 11 (kinematics and its command-line tools): defects found by an adversarial hunt.

Each test states the defect it holds fixed; the reference values are independent numpy
computations (singular values from ``np.linalg.svd``, DH products written out).
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit.errors import InputError
from posekit.kinematics import puma560

PUMA_Q = np.radians([20.0, -40.0, 60.0, 10.0, 30.0, 45.0])


@pytest.mark.parametrize("part", ["all", "angular", "linear"])
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_condition_number_of_a_non_finite_configuration_is_nan_not_inf(part, bad):
    # the condition number was inf (the value of an exactly singular Jacobian) for NaN input:
    # a finite-looking claim "singular" instead of NaN in, NaN out
    robot = puma560()
    q = np.array([PUMA_Q, PUMA_Q])
    q[1, 2] = bad
    c = robot.manipulability(q, method="condition", part=part)
    rows = {"all": slice(0, 6), "angular": slice(0, 3), "linear": slice(3, 6)}[part]
    s = np.linalg.svd(robot.jacobian(q[0], frame="base_aligned")[rows], compute_uv=False)
    assert c[0] == pytest.approx(s[0] / s[-1], rel=1e-9)
    assert np.isnan(c[1])
    assert np.isnan(robot.manipulability(q[1], method="condition", part=part))


@pytest.mark.parametrize("bad", [np.nan, np.inf])
@pytest.mark.parametrize("batch", [False, True])
def test_ik_numeric_refuses_a_non_finite_q_ref_by_name(bad, batch):
    # a NaN or inf q_ref reached the null-space step: numpy's LinAlgError "SVD did not
    # converge" instead of an InputError (the closed forms refuse it by name)
    from posekit.kinematics.robots import panda

    robot = panda()
    q = np.asarray(robot.qr) + 0.1
    X = robot.fk_matrix(np.stack([q, q]) if batch else q)
    ref = np.array(robot.qr, dtype=float)
    ref[2] = bad
    ref_before = ref.copy()
    with pytest.raises(InputError, match="finite q_ref"):
        robot.ik_numeric(X, q0=q, q_ref=ref, rng=0)
    np.testing.assert_array_equal(ref, ref_before)
    # a finite q_ref still solves, verified through FK
    res = robot.ik_numeric(X, q0=q, q_ref=robot.qr, rng=0)
    assert np.all(res.success)
    assert np.abs(robot.fk_matrix(res.q) - X).max() < 1e-9
