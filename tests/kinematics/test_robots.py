"""Named robots (published parameters) against example-robot-data's URDFs through pinocchio;
modified DH against standard DH; prismatic DH links against hand-written products."""

from __future__ import annotations

import numpy as np
import pytest

import posekit as pk
from posekit.kinematics import DHLink, DHRobot, robots

from .conftest import TABLE, naive_fk, naive_link
from .peers import URDF, Pin

# (robot, URDF, reference frame, tip frame, tolerance in m). The UR URDFs write pi/2 as
# 1.57079632679 and pi as 3.14159265359 (errors 4.9e-12 and 2.1e-12 rad): over arm lengths of
# ~1 m that is up to ~1.5e-11 m against the exact published tables (measured 1.46e-11), so the
# UR rows allow 3e-11; the URDF read by posekit itself equals pinocchio to 1e-12 (test_urdf).
NAMED = [
    (robots.panda, "panda", "panda_link0", "panda_link8", 1e-12),
    (robots.ur5, "ur5", "base", "tool0", 3e-11),
    (robots.ur10, "ur10", "base", "tool0", 3e-11),
]


@pytest.mark.parametrize(("make", "name", "ref", "tip", "tol"), NAMED)
def test_named_robots_equal_the_urdf_through_pinocchio(make, name, ref, tip, tol):
    robot, peer = make(), Pin(URDF[name])
    q = robot.random_q(np.random.default_rng(5), 1000)
    X = robot.fk_matrix(q)
    err = max(np.abs(X[k] - peer.fk(q[k], tip, ref)).max() for k in range(len(q)))
    assert err <= tol, err
    assert robot.within_limits(robot.qr) and robot.configurations["qz"].shape == (robot.n,)


def test_iiwa14_is_the_published_standard_dh_table():
    r = robots.iiwa14()
    table = [(-90, 0.36), (90, 0.0), (90, 0.42), (-90, 0.0), (-90, 0.40), (90, 0.0), (0, 0.126)]
    q = r.random_q(3, 200)
    for qk, Xk in zip(q, r.fk_matrix(q), strict=True):
        X = np.eye(4)
        for t, (al, d) in zip(qk, table, strict=True):
            X = X @ naive_link(t, np.radians(al), 0.0, d)
        assert np.abs(X - Xk).max() <= 1e-15
    np.testing.assert_allclose(np.degrees(r.qlim[1]), [170, 120, 170, 120, 170, 120, 175])


def _iiwa_urdf() -> str:
    """ROS-Industrial's LBR iiwa 14 R820 URDF, as shipped in roboticstoolbox's rtb-data
    (example-robot-data has no iiwa: the closest available, a test dependency through RTB)."""
    from pathlib import Path

    import rtbdata

    path = Path(rtbdata.__file__).parent / "xacro/kuka_description/kuka_lbr_iiwa/urdf"
    path = path / "lbr_iiwa_14_r820.urdf"
    assert path.is_file(), f"rtb-data's {path} is missing (roboticstoolbox-python)"
    return path.read_text()


def test_iiwa14_equals_the_ros_industrial_urdf_through_pinocchio(tmp_path):
    """That URDF differs from KUKA's data sheet only by an x offset of 0.43624 mm at joints 2
    and 4 (-x, then +x): without it, pinocchio's FK equals iiwa14() to 1e-12 m over 1000
    random in-limit configurations; with it, the tool moves by at most the two offsets."""
    import pinocchio as pin

    text = _iiwa_urdf()
    assert text.count("0.00043624") == 2
    robot = robots.iiwa14()
    q = robot.random_q(np.random.default_rng(8), 1000)
    X = robot.fk_matrix(q)
    for urdf, tol in ((text.replace("0.00043624", "0"), 1e-12), (text, 2 * 0.43624e-3)):
        path = tmp_path / "iiwa14.urdf"
        path.write_text(urdf)
        model = pin.buildModelFromUrdf(str(path))
        data, tool = model.createData(), model.getFrameId("tool0")
        err = 0.0
        for qk, Xk in zip(q, X, strict=True):
            pin.framesForwardKinematics(model, data, qk)
            err = max(err, float(np.abs(np.array(data.oMf[tool].homogeneous) - Xk).max()))
        assert err <= tol, err
    # the same file read by posekit itself, offsets included: equal to pinocchio above
    mine = pk.Robot.from_urdf(text, tip="tool0")
    assert np.abs(mine.fk_matrix(q) - X).max() <= 2 * 0.43624e-3
    # the URDF's limits are KUKA's rounded to 1e-4 rad
    np.testing.assert_allclose(mine.qlim, robot.qlim, atol=3e-4)


def test_puma560_is_the_lecture_robot():
    assert isinstance(pk.robots.puma560(), pk.Puma560)
    assert set(robots.NAMED) == {"puma560", "panda", "ur5", "ur10", "iiwa14"}


def test_modified_dh_equals_standard_dh_regrouped():
    """Standard ``prod Tz(d_i) Rz(q_i) Tx(a_i) Rx(alpha_i)`` regrouped as Craig's rows
    ``(alpha_(i-1), a_(i-1), d_i)`` with ``Tx(a_n) Rx(alpha_n)`` as the tool (Tx and Rx commute)."""
    std = pk.puma560()
    rows = [(0.0, 0.0, TABLE[0][2])] + [
        (TABLE[i - 1][0], TABLE[i - 1][1], TABLE[i][2]) for i in range(1, 6)
    ]
    tool = naive_link(0.0, np.radians(TABLE[5][0]), TABLE[5][1], 0.0)
    mdh = DHRobot.from_table(rows, degrees=True, convention="modified", tool=tool)
    q = std.random_q(8, 1000)
    assert np.abs(mdh.fk_matrix(q) - std.fk_matrix(q)).max() <= 1e-12
    jm, js = mdh.jacobian(q[:50], frame="base"), std.jacobian(q[:50], frame="base")
    assert np.abs(jm - js).max() <= 1e-12
    assert "modified DH" in str(mdh).splitlines()[0]


def _craig(alpha: float, a: float, theta: float, d: float) -> np.ndarray:
    """Craig's link transform Rx(alpha) Tx(a) Rz(theta) Tz(d), written out as products."""
    ca, sa, c, s = np.cos(alpha), np.sin(alpha), np.cos(theta), np.sin(theta)
    Rx = np.array([[1, 0, 0, 0], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1.0]])
    Tx, Tz = np.eye(4), np.eye(4)
    Tx[0, 3], Tz[2, 3] = a, d
    Rz = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    return Rx @ Tx @ Rz @ Tz


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_prismatic_links_by_hand(convention):
    """A SCARA-like arm: revolute, revolute, prismatic (theta constant 0.3 rad), revolute."""
    links = [
        DHLink(0.0, 0.4, 0.2),
        DHLink(np.pi, 0.3, 0.0, qlim=(-2.0, 2.0)),
        DHLink(0.0, 0.0, 0.05, theta=0.3, joint="prismatic", qlim=(0.0, 0.25), offset=0.01),
        DHLink(0.0, 0.0, 0.1),
    ]
    r = DHRobot(links, convention=convention)
    q = np.array([0.7, -0.4, 0.12, 1.1])
    th = [0.7, -0.4, 0.3, 1.1]
    d = [0.2, 0.0, 0.05 + 0.12 + 0.01, 0.1]
    X = np.eye(4)
    for i, link in enumerate(links):
        if convention == "standard":
            X = X @ naive_link(th[i], link.alpha, link.a, d[i])
        else:
            X = X @ _craig(link.alpha, link.a, th[i], d[i])
    np.testing.assert_allclose(r.fk_matrix(q), X, atol=1e-15)
    np.testing.assert_allclose(r.fk_matrix(q[None])[0], X, atol=1e-15)
    assert not r.revolute[2] and r.qlim[1, 2] == 0.25
    np.testing.assert_array_equal(r.wrap(np.array([9.0, 0.1, 7.0, 0.0]))[2], 7.0)  # never wrapped
    np.testing.assert_allclose(
        r.joint_array([90, 0, 0.1, 0], degrees=True)[[0, 2]], [np.pi / 2, 0.1]
    )
    J = r.jacobian(q, frame="base_aligned")
    np.testing.assert_array_equal(J[:3, 2], 0.0)  # a prismatic column moves, never turns
    res = r.ik_numeric(r.fk_matrix(q), q0=[0.5, -0.3, 0.1, 1.0], mask=[0, 0, 1, 1, 1, 1], rng=0)
    assert res.success and np.abs(r.fk_matrix(res.q)[:3, 3] - X[:3, 3]).max() <= 1e-10


def test_manipulability_methods():
    r = pk.puma560()
    q = r.random_q(4, 50)
    J = r.jacobian(q, frame="base_aligned")
    s = np.linalg.svd(J, compute_uv=False)
    np.testing.assert_allclose(
        r.manipulability(q), np.sqrt(np.abs(np.linalg.det(J @ np.swapaxes(J, -1, -2)))), rtol=1e-9
    )
    np.testing.assert_allclose(r.manipulability(q, method="min_singular"), s[:, -1])
    np.testing.assert_allclose(r.manipulability(q, method="condition"), s[:, 0] / s[:, -1])
    assert r.manipulability(r.qz) == pytest.approx(0.0, abs=1e-15)  # q = 0: wrist-singular
    assert r.manipulability(r.qz, method="condition") > 1e12 or np.isinf(
        r.manipulability(r.qz, method="condition")
    )
    lin = r.manipulability(q, part="linear")
    np.testing.assert_allclose(
        lin, np.sqrt(np.linalg.det(J[:, 3:] @ np.swapaxes(J[:, 3:], -1, -2))), rtol=1e-9
    )
    assert np.isnan(r.manipulability(np.full(6, np.nan)))
    with pytest.raises(pk.InputError, match="method"):
        r.manipulability(q, method="volume")


def test_naive_fk_still_the_reference():
    q = np.array([0.3, -0.2, 0.5, 0.1, -0.4, 0.7])
    np.testing.assert_allclose(pk.puma560().fk_matrix(q), naive_fk(q), atol=1e-15)
