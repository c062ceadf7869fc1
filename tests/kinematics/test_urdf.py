"""URDF chains against pinocchio on example-robot-data's URDFs; malformed files name the line."""

from __future__ import annotations

import numpy as np
import pytest

import posekit as pk
from posekit.errors import InputError
from posekit.kinematics import Robot

from .peers import URDF, Pin


def fd_jacobian(robot: Robot, q: np.ndarray, frame: str, h: float = 1e-6) -> np.ndarray:
    """Central differences of FK in the three frames, twist order (omega, v)."""
    X = robot.fk_matrix(q)
    R, p = X[:3, :3], X[:3, 3]
    J = np.zeros((6, robot.n))
    for i in range(robot.n):
        dq = np.zeros(robot.n)
        dq[i] = h
        Xp, Xm = robot.fk_matrix(q + dq), robot.fk_matrix(q - dq)
        W = (Xp[:3, :3] - Xm[:3, :3]) / (2 * h) @ R.T
        w, v = np.array([W[2, 1], W[0, 2], W[1, 0]]), (Xp[:3, 3] - Xm[:3, 3]) / (2 * h)
        if frame == "base":
            v = v - np.cross(w, p)  # spatial: velocity of the point at the base origin
        if frame == "tool":
            w, v = R.T @ w, R.T @ v
        J[:3, i], J[3:, i] = w, v
    return J


CASES = [
    ("panda", "panda_link8"),
    ("panda", "panda_hand_tcp"),
    ("ur5", "tool0"),
    ("ur10", "ee_link"),
]


@pytest.mark.parametrize(("name", "tip"), CASES)
def test_fk_and_every_jacobian_frame_equal_pinocchio(name, tip):
    robot = Robot.from_urdf(URDF[name], tip=tip)
    peer = Pin(URDF[name])
    q = robot.random_q(np.random.default_rng(12), 1000)
    X = robot.fk_matrix(q)
    Js = {f: robot.jacobian(q, frame=f) for f in ("base", "base_aligned", "tool")}
    err_fk = err_j = 0.0
    for k, qk in enumerate(q):
        err_fk = max(err_fk, np.abs(X[k] - peer.fk(qk, tip)).max())
        for f, J in Js.items():
            err_j = max(err_j, np.abs(J[k] - peer.jacobian(qk, tip, f, robot.n)).max())
    assert err_fk <= 1e-12 and err_j <= 1e-12, (err_fk, err_j)
    one = robot.fk_matrix(q[0])  # the plain-float path: the same kernel
    assert np.abs(one - X[0]).max() <= 1e-15
    for f, J in Js.items():
        assert np.abs(robot.jacobian(q[0], frame=f) - J[0]).max() <= 1e-15
        np.testing.assert_allclose(J[0], fd_jacobian(robot, q[0], f), atol=1e-8)


def test_labels_limits_and_names():
    robot = pk.Robot.from_urdf(URDF["panda"], tip="panda_link8")
    assert robot.frames == ("panda_link0", "panda_link8") and robot.n == 7
    assert robot.joint_names[0] == "panda_joint1" and robot.link_names[-1] == "panda_link7"
    np.testing.assert_allclose(robot.qlim[:, 3], [-3.0718, -0.0698])
    assert [F.frames for F in robot.fk_all(robot.random_q(0))][1] == ("panda_link0", "panda_link2")
    assert robot.meshes["panda_link1"][0].endswith(".stl") or robot.meshes["panda_link1"]
    ur = Robot.from_urdf(URDF["ur5"], base="base_link", tip="tool0")
    assert ur.frames == ("base_link", "tool0") and ur.revolute.all()


def _urdf(joints: str, links: str = "abc") -> str:
    body = "".join(f'<link name="{n}"/>\n' for n in links)
    return f'<?xml version="1.0"?>\n<robot name="t">\n{body}{joints}</robot>\n'


def test_prismatic_continuous_and_fixed_by_hand():
    xml = _urdf(
        _j("j1", "a", "b", "prismatic", '<origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/>'
           '<axis xyz="0 0 2"/><limit lower="-0.5" upper="0.5"/>')
        + '<joint name="j2" type="continuous"><parent link="b"/><child link="c"/>'
        '<origin xyz="0 0.2 0"/><axis xyz="1 1 0"/></joint>\n'
        + '<joint name="j3" type="fixed"><parent link="c"/><child link="d"/>'
        '<origin xyz="0 0 0.1"/></joint>\n',
        "abcd",
    )  # fmt: skip
    robot = Robot.from_urdf(xml)
    assert robot.n == 2 and robot.frames == ("a", "d") and not robot.revolute[0]
    np.testing.assert_array_equal(robot.qlim, [[-0.5, -np.inf], [0.5, np.inf]])
    q = np.array([0.3, 0.7])
    Rz = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    u = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    R2 = np.eye(3) + np.sin(0.7) * K + (1 - np.cos(0.7)) * K @ K  # Rodrigues, written out
    X = np.eye(4)
    X[:3, :3] = Rz @ R2
    X[:3, 3] = [1, 0, 0] + Rz @ ([0, 0, 0.3] + np.array([0, 0.2, 0]) + R2 @ [0, 0, 0.1])
    np.testing.assert_allclose(robot.fk_matrix(q), X, atol=1e-15)
    np.testing.assert_allclose(robot.fk_matrix(q[None])[0], X, atol=1e-15)
    # prismatic joints are never wrapped by 2 pi; unbounded revolute joints neither
    np.testing.assert_array_equal(robot.wrap([0.4, 9.0]), [0.4, 9.0])
    np.testing.assert_allclose(
        fd_jacobian(robot, q, "tool"), robot.jacobian(q, frame="tool"), atol=1e-8
    )


def _j(name: str, parent: str, child: str, kind: str = "revolute", extra: str = "") -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f"{extra}</joint>\n"
    )


@pytest.mark.parametrize(
    ("xml", "message"),
    [
        (_urdf(_j("j1", "a", "b", "floating"), "ab"), r"joint type .* <joint name='j1'> at line 5"),
        (_urdf(_j("j1", "a", "b", extra='<mimic joint="j0"/>'), "ab"), r"mimic .*line 5"),
        (_urdf(_j("j1", "a", "z"), "ab"), r"line 5 names the missing link 'z'"),
        (_urdf(_j("j1", "a", "b", extra='<origin xyz="0 0"/>'), "ab"), r"xyz=.*line 5"),
        (_urdf(_j("j1", "a", "b", extra='<axis xyz="0 0 0"/>'), "ab"), r"nonzero axis .*line 5"),
        (_urdf(_j("j1", "a", "b", extra='<limit lower="1" upper="0"/>'), "ab"), r"lower <= upper"),
        (_urdf(_j("j1", "a", "b") + _j("j2", "c", "b")), r"<joint name='j2'> at line 7.* two parents"),
        (_urdf(_j("j1", "a", "b") + _j("j2", "a", "c")), r"leaf links \['b', 'c'\]"),
        (_urdf(_j("j1", "a", "b") + _j("j2", "b", "c") + _j("j3", "c", "a")), r"none \(a loop\)"),
        ("<robot><link name='a'></robot>", r"well-formed .*line 1"),
        ("<robto/>", r"<robot> root"),
    ],
)  # fmt: skip
def test_malformed_files_name_the_element_and_line(xml, message):
    with pytest.raises(InputError, match=message):
        Robot.from_urdf(xml)


def test_base_and_tip_chosen_and_checked(tmp_path):
    xml = _urdf(_j("j1", "a", "b") + _j("j2", "b", "c"))
    path = tmp_path / "two.urdf"
    path.write_text(xml)
    assert Robot.from_urdf(path).frames == ("a", "c")
    assert Robot.from_urdf(str(path), base="b").n == 1
    with pytest.raises(InputError, match="tip as one of the links"):
        Robot.from_urdf(xml, tip="zz")
    with pytest.raises(InputError, match="not an ancestor"):
        Robot.from_urdf(xml, base="c", tip="b")
    with pytest.raises(InputError, match="could not read"):
        Robot.from_urdf(tmp_path / "missing.urdf")
