"""Cross-check against roboticstoolbox built with the SAME (lecture) DH table (skips without it).

The only test module that imports roboticstoolbox (~2 s). Corke's own Puma560 model is a
different robot and is deliberately not used.
"""

from __future__ import annotations

import numpy as np
import pytest

from .conftest import TABLE

rtb = pytest.importorskip("roboticstoolbox")


@pytest.fixture(scope="module")
def rtb_puma():
    links = [
        rtb.RevoluteDH(alpha=np.radians(al), a=a, d=d, qlim=np.radians(lim))
        for al, a, d, lim in TABLE
    ]
    return rtb.DHRobot(links, name="lecture Puma")


def test_fk_matches_rtb(robot, rtb_puma, q_random):
    q = q_random[:300]
    ours = robot.fk_matrix(q)
    theirs = np.stack([rtb_puma.fkine(qi).A for qi in q[:50]])
    assert np.abs(ours[:50] - theirs).max() < 1e-14
    ets = rtb_puma.ets()
    batch = np.stack([ets.eval(qi) for qi in q])
    assert np.abs(ours - batch).max() < 1e-14
    np.testing.assert_allclose(
        robot.fk(robot.qd).as_matrix(), rtb_puma.fkine(robot.qd).A, atol=1e-15
    )


def test_jacobian_matches_rtb_jacob0(robot, rtb_puma, q_random):
    q = q_random[:50]
    ours = robot.jacobian(q, frame="base_aligned")  # rows (omega, v); jacob0's are (v, omega)
    theirs = np.stack([rtb_puma.jacob0(qi) for qi in q])[:, [3, 4, 5, 0, 1, 2]]
    assert np.abs(ours - theirs).max() < 1e-13


def test_closed_form_solutions_verified_by_rtb(robot, rtb_puma, q_random):
    X = robot.fk_matrix(q_random[:20])
    res = robot.ik(X)
    for i in range(20):
        for b in range(8):
            assert np.abs(rtb_puma.fkine(res.q[i, b]).A - X[i]).max() < 1e-12
