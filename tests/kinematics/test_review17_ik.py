"""Review 17 (numeric IK that does not fail where a solution exists).

iCub's shoulder-to-hand chain (example-robot-data's ``icub_reduced.urdf``, ``l_shoulder_1`` to
``l_hand``, 6 revolute joints, reach 0.31 m) failed 14 of 2,000 reachable targets (FK of random
``q`` within the limits), all after 51 attempts of 30 steps. Two causes, two fixes:

* The solver's damping constants are in metres and radians (lambda0 = 1e-6, Sugihara's 0.3 E
  with E summing m^2 and rad^2), calibrated on metre-sized arms: a small chain's position rows
  are damped as if it were near-singular (a Panda scaled to a 12 cm reach: 78 % of reachable
  targets). Now the solver weighs the position in units of the chain's size, the power of 2
  nearest its reach (1 for the typical arms: their steps unchanged): iCub 14 -> 0 failures,
  67 -> 30 steps per target.
* Near-singular solutions (condition 1e3-1e6) lie in a narrow valley that the x0.1 / x10
  damping creeps along, every other step rejected; all attempts end at ``max_iter`` short of
  ``tol``. Now a target whose attempts all failed, the best within 1e-4, gets a last resort:
  the best attempt goes on for at most ``10 max_iter`` steps (within the documented bound
  ``2 max_iter (restarts + 1)``) with Nielsen's damping. UR5 (reach 1.19 m, unscaled): 1 of
  2,000 failed (2e-7 m short), none now; iCub with the old weighting (the mask ``OLD``): 14 -> 6.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import posekit as pk
from fast_helpers import on_path
from posekit.kinematics import Joint, Robot
from posekit.ops import so3

from .peers import ERD

ICUB = ERD / "icub_description/robots/icub_reduced.urdf"
UR5 = ERD / "ur_description/urdf/ur5_robot.urdf"
# The mask that gives the shoulder chain (reach 0.31 m: size 1/4) the weighting of before.
OLD = np.array([1.0, 1.0, 1.0, 0.25, 0.25, 0.25])
# Targets k of FK(random_q(default_rng(1), 2000)): near-singular, all failed before.
VALLEY = [23, 163, 726, 906, 1049, 1273, 1321, 1881]
# ... every attempt converges to a twin beyond a joint limit (solved by the box pass).
TWIN = [117, 808, 1220]


@pytest.fixture(scope="module")
def shoulder():
    robot = Robot.from_urdf(ICUB, base="l_shoulder_1", tip="l_hand")
    q = robot.random_q(np.random.default_rng(1), 2000)
    return robot, q, robot.fk_matrix(q)


def _numpy(fn):
    return on_path("numpy", fn)  # (the compiled path on again afterwards)


def _errors(robot, q, X):
    """Position and rotation errors of ``q`` against ``X`` by the numpy FK."""
    F = _numpy(lambda: robot.fk_matrix(q))
    pos = np.linalg.norm(F[..., :3, 3] - X[..., :3, 3], axis=-1)
    R = X[..., :3, :3] @ np.swapaxes(F[..., :3, :3], -1, -2)
    return pos, np.linalg.norm(so3.rotvec_from_matrix(R), axis=-1)


def _pinocchio_fk(robot, q):
    """Pose of ``l_hand`` in ``l_shoulder_1`` by pinocchio, the chain's joints set by name."""
    model = pin.buildModelFromUrdf(str(ICUB))
    data = model.createData()
    full = pin.neutral(model)
    for name, value in zip(robot.joint_names, q, strict=True):
        full[model.joints[model.getJointId(name)].idx_q] = value
    pin.framesForwardKinematics(model, data, full)
    base = data.oMf[model.getFrameId("l_shoulder_1")]
    return np.array(base.actInv(data.oMf[model.getFrameId("l_hand")]).homogeneous)


def test_the_valley_targets_are_near_singular(shoulder):
    robot, q, _ = shoulder
    cond = np.linalg.cond(robot.jacobian(q[VALLEY], frame="base_aligned"))
    assert (cond > 1e3).all() and (cond > 1e5).sum() >= 3, cond


@pytest.fixture(scope="module")
def solved(shoulder):
    """The 2,000 targets on both paths (restart r of target k is a function of (k, r)), with
    the weighting of before (``OLD``): the last resort's targets."""
    robot, _, X = shoulder
    run = lambda: robot.ik_numeric(X, rng=2, mask=OLD)  # noqa: E731
    return {"compiled": run(), "numpy": _numpy(run)}


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_the_shoulder_chain_solves_every_reachable_target(shoulder, path):
    """Default settings, the position in units of the chain's size: 14 failures before."""
    robot, _, X = shoulder
    run = lambda: robot.ik_numeric(X, rng=2)  # noqa: E731
    res = _numpy(run) if path == "numpy" else run()
    assert res.success.all(), np.flatnonzero(~res.success)
    pos, ang = _errors(robot, res.q, X)
    assert (pos <= 1e-10).all() and (ang <= 1e-10).all()
    assert robot.within_limits(res.q).all()
    assert res.iterations.mean() < 40 and res.restarts.mean() < 1.0  # 67 and 1.85 before


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_near_singular_reachable_targets_are_solved(shoulder, solved, path):
    robot, _, X = shoulder
    res = solved[path]
    assert res.success[VALLEY].all(), res.pos_error[VALLEY]
    pos, ang = _errors(robot, res.q[VALLEY], X[VALLEY])
    assert (pos <= 1e-10).all() and (ang <= 1e-10).all()
    assert robot.within_limits(res.q).all()
    assert (res.restarts[VALLEY] == 50).all()  # every attempt failed: the last resort
    assert (res.iterations <= 2 * 30 * 51).all()  # the documented bound
    assert res.success.sum() >= 1994  # 1986 before


def test_both_paths_and_one_target_agree(shoulder, solved):
    robot, _, X = shoulder
    assert np.array_equal(solved["compiled"].success, solved["numpy"].success)
    s = solved["compiled"].success
    assert np.array_equal(solved["compiled"].iterations[s], solved["numpy"].iterations[s])
    for k in VALLEY[:3]:  # one target, its batch index as first_index: the batch row
        one = robot.ik_numeric(X[k], rng=2, first_index=k, mask=OLD)
        ref = _numpy(lambda k=k: robot.ik_numeric(X[k], rng=2, first_index=k, mask=OLD))
        assert one.success and ref.success and one.restarts == ref.restarts == 50
        assert one.iterations == solved["compiled"].iterations[k]
        assert robot.within_limits(one.q) and robot.within_limits(ref.q)


def test_solutions_match_pinocchio_fk(shoulder, solved):
    robot, _, X = shoulder
    res = robot.ik_numeric(X[:50], rng=2)
    for q, T in zip([*solved["compiled"].q[VALLEY], *res.q], [*X[VALLEY], *X[:50]], strict=True):
        P = _pinocchio_fk(robot, q)
        assert np.abs(P - T).max() <= 1e-9


def test_ur5_near_singular_target_is_solved():
    ur5 = Robot.from_urdf(UR5, tip="tool0")
    q = ur5.random_q(np.random.default_rng(1), 2000)
    X = ur5.fk_matrix(q)
    res = ur5.ik_numeric(X, rng=2)
    assert res.success.all(), np.flatnonzero(~res.success)
    assert (res.iterations <= 2 * 30 * 51).all()


def test_unreachable_targets_do_not_pay_for_the_last_resort(shoulder):
    """The last resort runs only where the best attempt came within 1e-4: targets a few cm
    beyond the workspace (inside the reach ball) cost what they cost before."""
    robot, _, X = shoulder
    far = X[:40].copy()
    far[:, :3, 3] *= 1.0 + 0.1 / np.linalg.norm(far[:, :3, 3], axis=-1, keepdims=True)
    res = robot.ik_numeric(far, rng=2, restarts=5, mask=OLD)
    assert not res.success.any()
    failed = res.pos_error > 1e-4
    assert (res.iterations[failed] <= 2 * 30 * 6).all()


def test_twin_beyond_a_limit(solved):
    """With the old weighting every attempt converged to a twin beyond a joint limit (by
    0.03-0.26 rad); the box pass (projected LM from those attempts, only for targets whose
    attempts all failed) reaches the in-limit solution (test_review17_limits.py)."""
    assert solved["compiled"].success[TWIN].all()


@pytest.mark.parametrize("scale", [1e-4, 7.3, 1e3])
@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_mask_weights_act_by_their_ratios(scale, path):
    """A uniformly scaled mask is the same mask. Before: ``[1e3] * 6`` raised numpy's
    ``LinAlgError: Singular matrix`` on a Panda batch (J^T W^2 J ~1e6 against a damping floor
    of 1e-12, a redundant arm's rank-6 7x7), ``[1e-4] * 6`` solved 96.7 % of Puma targets
    (the damping 1e-6 against J^T W^2 J ~1e-8) in 4x the steps."""
    panda = pk.robots.panda()
    X = panda.fk_matrix(panda.random_q(np.random.default_rng(3), 300))
    weights = np.array([1.0, 1.0, 1.0, 2.0, 2.0, 2.0])
    run = lambda m: panda.ik_numeric(X, mask=m, rng=0)  # noqa: E731
    for base in (np.ones(6), weights):
        ref = _numpy(lambda b=base: run(b)) if path == "numpy" else run(base)
        got = _numpy(lambda b=base: run(b * scale)) if path == "numpy" else run(base * scale)
        assert np.array_equal(got.success, ref.success) and ref.success.mean() >= 0.99
        assert np.array_equal(got.iterations, ref.iterations)
        assert np.array_equal(got.q, ref.q)


@pytest.mark.xfail(
    strict=True,
    reason="targets whose only in-limit solution has every joint at a limit (FK of the limit "
    "box's corners): on the Panda 16 of 300 failed, every converged attempt (19-32 of 51) "
    "beyond the limits on 2+ joints; the box pass (projected LM from those attempts, in the "
    "steps the attempts left) solves 6, 10 still fail (290/300): from most of those attempts "
    "the projected LM ends on a face of the box (2 max_iter each, within the documented "
    "bound: 12 solved, but a failing Puma target then took 1,701 > 30 * 51 steps, the bound "
    "of test_numeric.py) (the UR5, the Puma, the gantry: 100 %)",
)
def test_panda_targets_at_the_limit_corners():
    panda = pk.robots.panda()
    lo, hi = panda.qlim
    q = np.where(np.random.default_rng(4).random((300, panda.n)) < 0.5, lo, hi)
    res = panda.ik_numeric(panda.fk_matrix(q), rng=0)
    assert res.success.mean() >= 0.99, res.success.mean()


def test_redundant_arm_solutions_beyond_the_limits():
    """iCub root_link to l_hand (10 joints): 1 of 2,000 failed, every attempt converged beyond
    the limits; the box pass solves it (test_review17_limits.py)."""
    arm = Robot.from_urdf(ICUB, base="root_link", tip="l_hand")
    X = arm.fk_matrix(arm.random_q(np.random.default_rng(1), 2000))
    res = arm.ik_numeric(X, rng=2)
    assert res.success.all(), np.flatnonzero(~res.success)


def _scaled(robot, k):
    """``robot`` with every translation times ``k``."""

    def sc(M):
        if M is None:
            return None
        M = np.array(M.as_matrix() if hasattr(M, "as_matrix") else M, dtype=float)
        M[:3, 3] *= k
        return M

    joints = [
        Joint(j.kind, j.axis, pre=sc(j.pre), post=sc(j.post), qlim=j.qlim, offset=j.offset)
        for j in robot.joints
    ]
    return Robot(joints, tool=sc(robot.tool), base=sc(robot.base))


@pytest.mark.parametrize("k", [2.0**-3, 2.0**-7, 2.0**6])
@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_a_scaled_arm_solves_as_the_metre_sized_one(k, path):
    """A Panda scaled by a power of 2 (targets and tol alike) solves as the unit Panda, in
    about the same steps (its residual and Jacobian are the unit arm's bits). Before: 1/8
    (15 cm reach) solved 78 % of reachable targets in 717 steps each, 1/128 ~8 %, 64x 98 % in
    226 steps (the unit arm: 100 %, 64)."""
    panda = pk.robots.panda()
    small = _scaled(panda, k)
    q = panda.random_q(np.random.default_rng(3), 200)
    X, Xs = panda.fk_matrix(q), small.fk_matrix(q)
    assert np.array_equal(Xs[:, :3, 3], X[:, :3, 3] * k)
    run = lambda r, T, t: r.ik_numeric(T, rng=0, tol=t)  # noqa: E731
    ref = _numpy(lambda: run(panda, X, 1e-10)) if path == "numpy" else run(panda, X, 1e-10)
    got = (
        _numpy(lambda: run(small, Xs, 1e-10 * k)) if path == "numpy" else run(small, Xs, 1e-10 * k)
    )
    assert got.success.all() and ref.success.all()
    # The same steps but where an attempt's polish or the choice among failed attempts
    # compares squared errors (m^2 + rad^2, unweighted): a step or two on a few targets.
    assert abs(np.median(got.iterations) - np.median(ref.iterations)) <= 2
    assert abs(got.iterations.mean() - ref.iterations.mean()) <= 0.15 * ref.iterations.mean()
    assert np.median(np.abs(got.q - ref.q)) <= 1e-9
