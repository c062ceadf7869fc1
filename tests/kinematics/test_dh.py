"""DH links and chains: FK against hand-derived values and a naive implementation, Jacobian."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from posekit.groups import SE3
from posekit.kinematics import DHLink, DHRobot, puma560

from .conftest import TABLE, naive_fk

angles6 = arrays(np.float64, (6,), elements=st.floats(-7, 7, allow_nan=False))


def test_link_degrees_and_validation():
    link = DHLink(-90, 0.0, 0.15, offset=10, qlim=(-45, 45), degrees=True)
    assert link.alpha == pytest.approx(-np.pi / 2)
    assert link.offset == pytest.approx(np.radians(10))
    assert link.qlim == pytest.approx((-np.pi / 4, np.pi / 4))
    with pytest.raises(ValueError, match="low <= high"):
        DHLink(0, 0, 0, qlim=(1, -1))
    with pytest.raises(ValueError, match="finite"):
        DHLink(np.nan, 0, 0)
    with pytest.raises(TypeError, match="DHLink"):
        DHRobot([])


def test_link_offset_and_qlim_keyword_only():
    """The issue's signature DHLink(alpha, a, d, *, offset=0.0, qlim=None)."""
    with pytest.raises(TypeError):
        DHLink(0.0, 0.1, 0.2, 0.3)  # type: ignore[misc]
    with pytest.raises(TypeError):
        DHLink(0.0, 0.1, 0.2, 0.3, (-1.0, 1.0))  # type: ignore[misc]
    link = DHLink(0.0, 0.1, 0.2, offset=0.3, qlim=(-1.0, 1.0))
    assert link.offset == 0.3 and link.qlim == (-1.0, 1.0)


def test_zero_pose_by_hand(robot):
    # q = 0: x1=(1,0,0), z1=(0,1,0); d2 along z1, a2 along x2, d4 along z3=(0,0,1), d6 along z5=z0.
    expected = np.array([[1, 0, 0, 0.43], [0, 1, 0, 0.15], [0, 0, 1, 0.49], [0, 0, 0, 1.0]])
    X = robot.fk(robot.qz)
    assert X.frames == ("S0", "S6")
    np.testing.assert_allclose(X.as_matrix(), expected, atol=1e-15)


def test_drawn_pose_by_hand(robot):
    # theta3 = 90 deg: z3 = x0, so d4 and d6 both point along x0: p = (0.43+0.43+0.06, 0.15, 0);
    # x6 = -z0, y6 = y0, z6 = x0 (the approach vector a points forward).
    expected = np.array([[0, 0, 1, 0.92], [0, 1, 0, 0.15], [-1, 0, 0, 0], [0, 0, 0, 1.0]])
    np.testing.assert_allclose(robot.fk(robot.qd).as_matrix(), expected, atol=1e-15)
    np.testing.assert_allclose(
        robot.fk(np.radians([0, 0, 90, 0, 0, 0])).as_matrix(), expected, atol=1e-15
    )


def test_fk_matches_naive_on_many(robot, q_random):
    q = q_random[:500]
    X = robot.fk(q).as_matrix()
    ref = np.stack([naive_fk(qi) for qi in q])
    assert np.abs(X - ref).max() < 1e-14
    one = np.stack([robot.fk(qi).as_matrix() for qi in q[:50]])  # the plain-float path
    assert np.abs(one - ref[:50]).max() < 1e-14


@settings(max_examples=60, deadline=None, derandomize=True)
@given(angles6)
def test_fk_property_rigid_and_naive(q):
    robot = puma560()
    X = robot.fk(q).as_matrix()
    np.testing.assert_allclose(X, naive_fk(q), atol=1e-14)
    R = X[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)


def test_batch_shapes_and_no_mutation(robot, q_random):
    q = q_random[:35].reshape(5, 7, 6).copy()
    q0 = q.copy()
    X = robot.fk(q)
    assert X.shape == (5, 7)
    assert X.as_matrix().shape == (5, 7, 4, 4)
    np.testing.assert_array_equal(q, q0)
    np.testing.assert_allclose(X.as_matrix()[2, 3], naive_fk(q[2, 3]), atol=1e-14)
    assert robot.fk(np.zeros((0, 6))).shape == (0,)
    assert robot.fk([0, 0, 0, 0, 0, 0]).shape == ()


def test_shape_errors(robot):
    with pytest.raises(ValueError, match=r"\(\.\.\., 6\), got \(5,\)"):
        robot.fk(np.zeros(5))
    with pytest.raises(ValueError, match="joint angles"):
        robot.jacobian(np.zeros((3, 7)))
    with pytest.raises(TypeError):
        robot.fk(["a"] * 6)


def test_nan_in_nan_out(robot):
    q = np.array([[0, np.nan, 0, 0, 0, 0], [0.0] * 6])
    X = robot.fk(q).as_matrix()
    assert np.isnan(X[0, :3]).any() and np.isfinite(X[1]).all()


def test_fk_all_and_labels(robot, q_random):
    q = q_random[:4]
    frames = robot.fk_all(q)
    assert [f.frames for f in frames] == [("S0", f"S{i}") for i in range(1, 7)]
    np.testing.assert_allclose(frames[-1].as_matrix(), robot.fk(q).as_matrix(), atol=1e-15)
    # X_0i @ X_i(i+1) = X_0(i+1): the frame labels cancel
    from .conftest import naive_link

    X_12 = np.stack([naive_link(qi[1], 0.0, 0.43, 0.15) for qi in q])
    X_02 = frames[0] @ SE3.from_matrix(X_12, frames=("S1", "S2"))
    assert X_02.frames == ("S0", "S2")
    np.testing.assert_allclose(X_02.as_matrix(), frames[1].as_matrix(), atol=1e-15)


def test_base_tool_and_offset():
    base = SE3.from_matrix(
        np.array([[0, -1, 0, 1], [1, 0, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1.0]]), frames=("W", "S0")
    )
    tool = np.eye(4)
    tool[2, 3] = 0.1
    links = [DHLink(np.radians(al), a, d, offset=0.2) for al, a, d, _ in TABLE]
    r = DHRobot(links, base=base, tool=tool)
    q = np.array([0.3, -0.2, 0.5, 0.1, -0.4, 0.7])
    expected = base.as_matrix() @ naive_fk(q + 0.2) @ tool
    X = r.fk(q)
    assert X.frames == ("W", "tool")
    np.testing.assert_allclose(X.as_matrix(), expected, atol=1e-14)
    np.testing.assert_allclose(r.fk(q[None]).as_matrix()[0], expected, atol=1e-14)
    J = r.jacobian(q, frame="base_aligned")
    np.testing.assert_allclose(J, _numeric_jacobian(r, q), atol=1e-7)


def _numeric_jacobian(r: DHRobot, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central differences, twist order: angular rows from dR R^T, linear from the tool point."""
    J = np.zeros((6, r.n))
    for i in range(r.n):
        dq = np.zeros(r.n)
        dq[i] = h
        Xp, Xm = r.fk_matrix(q + dq), r.fk_matrix(q - dq)
        J[3:, i] = (Xp[:3, 3] - Xm[:3, 3]) / (2 * h)
        W = (Xp[:3, :3] - Xm[:3, :3]) / (2 * h) @ r.fk_matrix(q)[:3, :3].T
        J[:3, i] = [W[2, 1], W[0, 2], W[1, 0]]
    return J


def test_jacobian_numeric_and_determinant(robot, q_random):
    q = q_random[:20]
    J = robot.jacobian(q, frame="base_aligned")
    assert J.shape == (20, 6, 6)
    for k in range(3):
        np.testing.assert_allclose(J[k], _numeric_jacobian(robot, q[k]), atol=1e-7)
    # det J = a2 d4 c3 (a2 c2 + d4 s23) s5  (reference notes, section 2.8)
    c2, c3, s5 = np.cos(q[:, 1]), np.cos(q[:, 2]), np.sin(q[:, 4])
    s23 = np.sin(q[:, 1] + q[:, 2])
    det = 0.43 * 0.43 * c3 * (0.43 * c2 + 0.43 * s23) * s5
    # (the formula is for rows (v, omega): swapping the two row blocks flips the sign)
    np.testing.assert_allclose(np.linalg.det(J), -det, atol=1e-14)


def test_within_limits(robot):
    assert robot.within_limits(robot.qz)
    q = np.zeros((3, 6))
    q[1, 4] = np.radians(101)
    q[2, 1] = np.radians(45)
    np.testing.assert_array_equal(robot.within_limits(q), [True, False, True])
    assert not robot.within_limits(np.full(6, np.nan))


def test_from_table_as_printed(robot, q_random):
    rows = [(-90, 0, 0, (-160, 160)), (0, 0.43, 0.15, (-225, 45)), (90, 0, 0, (-45, 225)),
            (-90, 0, 0.43, (-110, 170)), (90, 0, 0, (-100, 100)), (0, 0, 0.06, (-266, 266))]  # fmt: skip
    r = DHRobot.from_table(rows, degrees=True, name="lecture")
    np.testing.assert_allclose(r.qlim, robot.qlim)
    np.testing.assert_allclose(r.fk_matrix(q_random[:10]), robot.fk_matrix(q_random[:10]))
    with pytest.raises(ValueError, match="expected a row"):
        DHRobot.from_table([(0, 1)])


def test_inf_gives_nan_not_warnings(robot):
    q = np.array([np.inf, 0, 0, 0, 0, 0])
    assert np.isnan(robot.fk_matrix(q)[:3]).any()
    assert np.isnan(robot.fk_matrix(q[None])[0, :3]).any()
    assert np.isnan(robot.jacobian(q)).any()
    assert len(robot.fk_all(q[None])) == 6
