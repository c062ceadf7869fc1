"""Review 12 (revdocs): promises of the documentation that no test checked.

Each test pins one claim of docs/*.md, the README or a public docstring against an independent
computation (numpy written out, or the installed peer the claim is about). Where the claim was
false and the code right, the doc was corrected and the test holds the corrected statement.
"""

from __future__ import annotations

import numpy as np
import pytest

import posekit as pk

PUMA_Q = np.radians([20.0, -40.0, 60.0, 10.0, 30.0, 45.0])


@pytest.mark.parametrize("frame", ["base", "base_aligned", "tool"])
def test_puma_jacobian_determinant_sign_in_posekit_row_order(frame, rng):
    # docs/kinematics.md and PumaIKResult's docstring said det J = a2 d4 c3 r s5; with
    # posekit's rows (omega, v) the determinant is the negative (three row swaps from
    # roboticstoolbox's (v, omega), where the formula holds as written)
    robot = pk.puma560()
    a2 = d4 = 0.43
    for q in [PUMA_Q, *robot.random_q(rng=rng, size=20)]:
        J = robot.jacobian(q, frame=frame)
        r = a2 * np.cos(q[1]) + d4 * np.sin(q[1] + q[2])
        formula = a2 * d4 * np.cos(q[2]) * r * np.sin(q[4])
        assert np.linalg.det(J) == pytest.approx(-formula, rel=1e-9, abs=1e-15)
        assert np.linalg.det(J[[3, 4, 5, 0, 1, 2]]) == pytest.approx(formula, rel=1e-9, abs=1e-15)
