"""Review 12 (robot models: URDF, DH, chains, numeric IK): defects found by an adversarial hunt.

Each test states the defect it holds fixed. Reference values are independent: transforms
multiplied out in numpy, or pinocchio on the same URDF text.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from posekit.errors import InputError
from posekit.kinematics import Robot


def _urdf(joints: str, links: str = "abcde") -> str:
    body = "".join(f'<link name="{n}"/>\n' for n in links)
    return f'<?xml version="1.0"?>\n<robot name="t">\n{body}{joints}</robot>\n'


def _j(name: str, parent: str, child: str, extra: str = '<origin xyz="0.1 0 0"/>') -> str:
    return (
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<axis xyz="0 0 1"/><limit lower="-2" upper="2"/>{extra}</joint>\n'
    )


# a -> b -> c -> d and a -> e: one leaf (d) below b, two (d, e) in the whole tree
TREE = _urdf(_j("j1", "a", "b") + _j("j2", "b", "c") + _j("j3", "c", "d") + _j("j4", "a", "e"))


def test_a_base_without_tip_takes_the_single_leaf_below_the_base():
    # defect: the default tip was the single leaf of the WHOLE tree, so naming a base whose
    # subtree ends in one leaf still failed, listing leaves that lie on other branches
    robot = Robot.from_urdf(TREE, base="b")
    assert robot.frames == ("b", "d") and robot.joint_names == ("j2", "j3")
    q = np.array([0.3, -0.8])
    Rz = [np.array([[np.cos(t), -np.sin(t), 0, 0], [np.sin(t), np.cos(t), 0, 0], [0, 0, 1, 0],
                    [0, 0, 0, 1.0]]) for t in q]  # fmt: skip
    Tx = np.eye(4)
    Tx[0, 3] = 0.1
    np.testing.assert_allclose(robot.fk_matrix(q), Tx @ Rz[0] @ Tx @ Rz[1], atol=1e-15)


def test_a_base_with_several_leaves_below_lists_only_those():
    xml = TREE.replace('<link name="e"/>', '<link name="e"/><link name="f"/>').replace(
        "</robot>", _j("j5", "c", "f") + "</robot>"
    )
    with pytest.raises(InputError, match=r"leaf links below 'b' \['d', 'f'\]"):
        Robot.from_urdf(xml, base="b")
    with pytest.raises(InputError, match=r"leaf links \['d', 'e', 'f'\]"):
        Robot.from_urdf(xml)  # the root: every leaf, as before


def test_a_leaf_base_without_tip_is_refused_by_name():
    with pytest.raises(
        InputError, match=r"expected a link below base 'e' \(it is a leaf\), got none"
    ):
        Robot.from_urdf(TREE, base="e")


def test_two_joints_of_one_name_are_refused_as_urdfdom_refuses_them():
    # defect: link names were checked unique, joint names not: the chain came back with
    # joint_names ('j', 'j'), and which 'j' a caller meant could not be told
    xml = _urdf(_j("j", "a", "b") + _j("j", "b", "c"), "abc")
    with pytest.raises(InputError, match=r"unique joint name on <joint name='j'> at line 7"):
        Robot.from_urdf(xml)


def test_a_robot_without_links_says_so_not_that_the_links_form_a_loop():
    # defect: example-robot-data's ur3.urdf (an empty <robot>, a xacro leftover) was refused
    # as "expected one root link (a tree), got none (a loop)"
    xml = '<?xml version="1.0"?>\n<robot xmlns:xacro="http://wiki.ros.org/xacro">\n</robot>\n'
    with pytest.raises(
        InputError, match=r"expected <link> elements in <robot> at line 2, got none"
    ):
        Robot.from_urdf(xml)


@pytest.mark.parametrize("tol", ["a", None, np.nan, np.inf, [0.1, 0.2]])
def test_within_limits_refuses_a_tol_that_is_not_one_finite_number(tol):
    # defect: a string or None raised numpy's UFuncTypeError / TypeError, and a NaN tol
    # answered False for every configuration (an inf one True), silently
    robot = Robot.from_urdf(TREE, tip="d")
    with pytest.raises(InputError, match=r"expected tol as one finite number"):
        robot.within_limits([0.0, 0.0, 0.0], tol=tol)


def test_within_limits_tol_still_widens_and_narrows_the_limits():
    robot = Robot.from_urdf(TREE, tip="d")  # limits (-2, 2) on every joint
    q = [2.05, 0.0, -1.0]
    assert not robot.within_limits(q) and robot.within_limits(q, tol=0.1)
    assert robot.within_limits(q, tol=np.float32(0.1)) and not robot.within_limits(q, tol=-0.1)
    assert robot.within_limits(q, tol=3, degrees=True)  # 3 deg > 0.05 rad


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(base="b", tip="b"), r"from 'b' to 'b', got none \(base is tip\)"),
        (dict(tip="e"), r"from 'a' to 'e', got only fixed joints \['j4'\]"),
    ],
)
def test_a_chain_without_moving_joints_names_base_and_tip(kwargs, message):
    # defect: the message was Robot's generic "expected a chain with at least one revolute or
    # prismatic joint", naming neither the links chosen nor the joints found
    xml = TREE.replace('name="j4" type="revolute"', 'name="j4" type="fixed"')
    with pytest.raises(InputError, match=message):
        Robot.from_urdf(xml, **kwargs)


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_random_dh_tables_with_prismatic_rows_equal_roboticstoolbox(convention):
    # evidence (no defect found): classic and Craig's DH, revolute and prismatic rows with
    # offsets, a prismatic row's constant theta and d, twists at multiples of 90 degrees
    import roboticstoolbox as rtb

    from posekit.kinematics import DHLink, DHRobot

    kinds = {
        ("standard", "revolute"): rtb.RevoluteDH, ("standard", "prismatic"): rtb.PrismaticDH,
        ("modified", "revolute"): rtb.RevoluteMDH, ("modified", "prismatic"): rtb.PrismaticMDH,
    }  # fmt: skip
    rng = np.random.default_rng(12)
    for _ in range(12):
        ours, theirs = [], []
        for _ in range(rng.integers(1, 8)):
            alpha = rng.choice([rng.uniform(-3, 3), np.pi / 2, -np.pi / 2, np.pi, 0.0])
            a, d, theta, off = rng.normal(), rng.normal(), rng.uniform(-3, 3), rng.uniform(-1, 1)
            kind = "prismatic" if rng.random() < 0.4 else "revolute"
            ours.append(DHLink(alpha, a, d, theta=theta, offset=off, joint=kind, qlim=(-1, 1)))
            peer = kinds[convention, kind]
            theirs.append(
                peer(alpha=alpha, a=a, theta=theta, offset=off + d, qlim=[-1, 1])
                if kind == "prismatic"
                else peer(alpha=alpha, a=a, d=d, offset=off, qlim=[-1, 1])
            )
        robot, peer_robot = DHRobot(ours, convention=convention), rtb.DHRobot(theirs)
        for q in robot.random_q(rng, 8):
            np.testing.assert_allclose(robot.fk_matrix(q), peer_robot.fkine(q).A, atol=1e-13)
            J0 = robot.jacobian(q, frame="base_aligned")[[3, 4, 5, 0, 1, 2]]
            Je = robot.jacobian(q, frame="tool")[[3, 4, 5, 0, 1, 2]]
            np.testing.assert_allclose(J0, peer_robot.jacob0(q), atol=1e-13)
            np.testing.assert_allclose(Je, peer_robot.jacobe(q), atol=1e-13)


def test_a_robots_base_and_tool_are_read_only_like_its_other_arrays():
    # defect: Robot is documented immutable and qlim, offset, revolute, the joints' pre/post
    # are read-only, but robot.base and robot.tool were writable copies: after
    # robot.base[0, 3] = 5 one configuration's FK kept the old base (0.96 m) while a batch on
    # the compiled path took the new one (4.96 m), silently
    from posekit.kinematics.robots import panda

    B = np.eye(4)
    B[0, 3] = 1.0
    robot = panda(base=B)
    for arr in (robot.base, robot.tool):
        assert arr is not None
        with pytest.raises(ValueError, match="read-only"):
            arr[0, 3] = 5.0
    B[0, 3] = 7.0  # the caller's array is copied, not kept
    assert robot.base[0, 3] == 1.0 and robot.fk_matrix(robot.qz)[0, 3] == pytest.approx(1.088)


def _continuous_arm() -> Robot:
    """Six unbounded revolute joints (URDF ``continuous``), a spherical-ish wrist."""
    from posekit.kinematics import Joint

    def tl(x: float, z: float) -> np.ndarray:
        m = np.eye(4)
        m[0, 3], m[2, 3] = x, z
        return m

    axes = [(0, 0, 1), (0, 1, 0), (0, 1, 0), (1, 0, 0), (0, 1, 0), (1, 0, 0)]
    pres = [tl(0, 0.3), tl(0, 0.2), tl(0.4, 0), tl(0.3, 0), tl(0.1, 0), tl(0.1, 0)]
    return Robot([Joint("revolute", a, p) for a, p in zip(axes, pres, strict=True)])


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_numeric_ik_takes_the_2pi_representative_nearest_q0_for_unbounded_joints(path):
    # defect: NumericIKResult.q is documented as "each angle the legal 2 pi representative
    # nearest q0", but a joint without limits was never shifted: an answer found from a random
    # restart came back in [-pi, pi] (|q - q0| up to 22.7 rad for q0 ~ 4 pi), and even one
    # found from q0 could have drifted by more than pi
    from fast_helpers import on_path

    robot = _continuous_arm()
    rng = np.random.default_rng(7)
    q = robot.random_q(rng, 300)
    q0 = q + 4 * np.pi + rng.normal(scale=1.5, size=q.shape)

    def solve(X: np.ndarray, start: np.ndarray) -> Any:
        return robot.ik_numeric(X, q0=start, max_iter=10, rng=0)

    res = on_path(path, solve, robot.fk_matrix(q), q0)
    assert res.success.mean() > 0.9 and np.any(res.restarts[res.success] > 0)
    ok = res.success
    assert np.all(np.abs(res.q[ok] - q0[ok]) <= np.pi + 1e-9)
    one = on_path(path, solve, robot.fk_matrix(q[0]), q0[0])
    assert one.success and np.all(np.abs(one.q - q0[0]) <= np.pi + 1e-9)
    np.testing.assert_allclose(robot.fk_matrix(res.q[ok]), robot.fk_matrix(q[ok]), atol=1e-9)


def test_wrap_moves_an_unbounded_joint_nearest_a_ref_and_leaves_it_without_one():
    robot = _continuous_arm()
    q = np.array([7.0, -7.0, 0.5, 3.5, 20.0, -0.1])
    np.testing.assert_array_equal(robot.wrap(q), q)  # no ref: nothing to be nearer to
    ref = np.array([0.0, 0.0, 2 * np.pi, 0.0, 0.0, -4 * np.pi])
    got = robot.wrap(q, ref=ref)
    np.testing.assert_allclose(got, q + 2 * np.pi * np.round((ref - q) / (2 * np.pi)))
    assert np.all(np.abs(got - ref) <= np.pi)


def test_random_q_of_limits_whose_width_overflows_is_finite_and_inside_them():
    # defect: limits of +-1.7e308 (the largest doubles: pinocchio's and numeric_limits' "no
    # limit", as some exported URDFs write them) have a width that overflows to inf, and
    # random_q (numeric IK's restarts) returned inf for them; such joints now sample the
    # box of an unbounded joint ([-pi, pi] revolute, +-PRISMATIC_BOX prismatic), inside them
    from posekit.kinematics import Joint
    from posekit.kinematics.chain import PRISMATIC_BOX

    big = 1.7e308
    robot = Robot(
        [Joint("revolute", qlim=(-big, big)), Joint("prismatic", (1, 0, 0), qlim=(-big, big)),
         Joint("revolute", (0, 1, 0), np.eye(4), qlim=(-1.0, 2.0))]
    )  # fmt: skip
    q = robot.random_q(0, 1000)
    assert np.all(np.isfinite(q)) and np.all(robot.within_limits(q))
    assert np.abs(q[:, 0]).max() <= np.pi and np.abs(q[:, 1]).max() <= PRISMATIC_BOX
    assert q[:, 2].min() >= -1.0 and q[:, 2].max() <= 2.0 and np.ptp(q[:, 2]) > 2.5
