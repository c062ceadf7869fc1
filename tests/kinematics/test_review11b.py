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


@pytest.mark.parametrize("scale", [1e-200, 1e-310, 1e300, 1.0])
def test_a_tiny_or_huge_joint_axis_is_normalised_not_refused_as_zero(scale):
    # the axis norm was taken unscaled: 1e-200 squared underflows to 0 and 1e300 overflows,
    # so a nonzero finite axis was refused as "expected ... a nonzero finite 3-vector"
    from posekit.kinematics import Joint, Robot

    axis = np.array([3.0, 0.0, 4.0]) * scale
    joint = Joint("revolute", axis)
    np.testing.assert_allclose(joint.axis, [0.6, 0.0, 0.8], rtol=0, atol=1e-15)
    # Rodrigues written out for the unit axis: the chain turns about it
    u, t = np.array([0.6, 0.0, 0.8]), 0.7
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    R = np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K
    np.testing.assert_allclose(Robot([joint]).fk_matrix([t])[:3, :3], R, rtol=0, atol=1e-15)


@pytest.mark.parametrize("axis", [(0.0, 0.0, 0.0), (np.nan, 0.0, 1.0), (np.inf, 0.0, 0.0)])
def test_a_zero_or_non_finite_joint_axis_is_still_refused(axis):
    from posekit.kinematics import Joint

    with pytest.raises(InputError, match="nonzero finite 3-vector"):
        Joint("revolute", axis)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_wrap_refuses_a_non_finite_ref_instead_of_leaving_q_outside_the_limits(bad):
    # Robot.wrap(q, ref=NaN) returned q unshifted, outside the limits where a legal 2 pi
    # representative exists (the closed forms refuse such a q_ref by name)
    robot = puma560()
    q = np.array([2.0 + 2 * np.pi, 0.0, 0.0, 0.0, 0.0, 0.0])  # q1 limits +-160 deg
    ref = np.zeros(6)
    ref[0] = bad
    with pytest.raises(InputError, match="finite ref"):
        robot.wrap(q, ref=ref)
    wrapped = robot.wrap(q, ref=np.zeros(6))
    assert wrapped[0] == pytest.approx(2.0, abs=1e-15)
    assert bool(robot.within_limits(wrapped))


@pytest.mark.parametrize("mask", [None, "pose", np.ones(6), [2.0, 2.0, 2.0, 1.0, 1.0, 1.0]])
@pytest.mark.parametrize("batch", [False, True])
def test_puma_numeric_reason_is_the_closed_forms_for_every_whole_pose_mask(mask, batch):
    # only mask=None took the closed form's reason: mask="pose" (the same problem) said
    # "not_converged" for a target inside the shoulder cylinder
    robot = puma560()
    X = np.eye(4) if not batch else np.stack([np.eye(4)] * 2)  # wrist centre at 0.06 m < d2
    assert np.all(robot.ik(X).reason == "inside_shoulder_cylinder")
    res = robot.ik_numeric(X, mask=mask, rng=0, restarts=1)
    assert np.all(res.reason == "inside_shoulder_cylinder")
    assert not np.any(res.success)


def test_puma_numeric_reason_stays_not_converged_for_a_partial_mask():
    # a position-only task is another problem: the closed form's reason does not apply
    robot = puma560()
    res = robot.ik_numeric(np.eye(4), mask="position", rng=0, restarts=1)
    assert res.reason == "not_converged"


def test_printed_table_says_a_prismatic_rows_offset_and_limits_are_metres():
    # the header reads "offset [deg]  limits [deg]"; a prismatic row's offset and limits
    # (metres) were printed under it with nothing saying otherwise
    from posekit.kinematics import DHLink, DHRobot

    link = DHLink(90, 0, 0.1, joint="prismatic", qlim=(0, 0.5), offset=0.05, theta=30, degrees=True)
    row = str(DHRobot([link])).splitlines()[-1]
    assert row.split()[:6] == ["1", "90", "0", "0.1", "0.05", "0"]
    assert row.endswith("0 .. 0.5  prismatic (offset, limits in m), theta 30 deg")
