"""Review 11 (kinematics and its command-line tools): defects found by an adversarial hunt.

Each test states the defect it holds fixed; the reference values are independent numpy
computations (singular values from ``np.linalg.svd``, DH products written out).
"""

from __future__ import annotations

import numpy as np
import pytest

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
