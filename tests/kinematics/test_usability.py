"""User-facing polish: table rows, signatures, degrees=, printing, scalar results."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

from posekit.groups import SE3
from posekit.kinematics import DHRobot, Puma560, ik_numeric, puma560

from .conftest import TABLE

Q_DEG = np.array([20.0, -40.0, 60.0, 10.0, 30.0, 45.0])


# --- DHRobot.from_table rows --------------------------------------------------------------


def test_from_table_accepts_mapping_rows(robot, q_random):
    """QA: dict(alpha=-90, a=0, d=0) crashed with a bare KeyError: 0."""
    one = DHRobot.from_table([dict(alpha=-90, a=0, d=0)], degrees=True)
    assert one.n == 1 and one.links[0].alpha == pytest.approx(-np.pi / 2)
    rows = [dict(alpha=al, a=a, d=d, qlim=lim) for al, a, d, lim in TABLE]
    chain = DHRobot.from_table(rows, degrees=True)
    np.testing.assert_allclose(chain.qlim, robot.qlim)
    np.testing.assert_allclose(chain.fk_matrix(q_random[:20]), robot.fk_matrix(q_random[:20]))
    mixed = DHRobot.from_table([TABLE[0], rows[1], *TABLE[2:]], degrees=True)
    np.testing.assert_allclose(mixed.fk_matrix(q_random[:5]), robot.fk_matrix(q_random[:5]))
    off = DHRobot.from_table([dict(alpha=0, a=1.0, d=0, offset=90)], degrees=True)
    assert off.links[0].offset == pytest.approx(np.pi / 2) and off.links[0].qlim is None
    np.testing.assert_allclose(off.fk_matrix([0.0])[:2, 3], [0.0, 1.0], atol=1e-15)
    rad = DHRobot.from_table([dict(alpha=0.5, a=0, d=0, offset=0.25, qlim=(-1, 1))])
    assert rad.links[0].alpha == 0.5 and rad.links[0].qlim == (-1.0, 1.0)
    arr = DHRobot.from_table(np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0]]))  # ndarray rows
    np.testing.assert_allclose(arr.fk_matrix([0.0, 0.0])[:3, 3], [2.0, 0.0, 0.0])


@pytest.mark.parametrize(
    "row",
    [
        dict(alpha=0, a=0),  # d missing
        dict(alpha=0, a=0, d=0, phi=1),  # unknown key
        (0, 0, 0, (-1, 1), 0),  # five columns
        (0, 0),
        "abc",
        5,
        None,
    ],
)
def test_from_table_refuses_unsupported_rows(row):
    with pytest.raises(ValueError, match=r"expected a row \(alpha, a, d\).*mapping"):
        DHRobot.from_table([row])


def test_from_table_bad_limits_are_a_value_error():
    with pytest.raises(ValueError, match=r"qlim as \(low, high\)"):
        DHRobot.from_table([(0, 0, 0, 5)])
    with pytest.raises(ValueError, match=r"qlim as \(low, high\)"):
        DHRobot.from_table([dict(alpha=0, a=0, d=0, qlim=(1, 2, 3))])


# --- ik_numeric's signature ---------------------------------------------------------------


def test_ik_numeric_methods_show_the_full_signature():
    """QA: Puma560.ik_numeric(X, **kwargs) hid its parameters from help() and IDEs."""
    ref = inspect.signature(ik_numeric).parameters
    expected = [(p.name, p.kind, p.default) for p in list(ref.values())[1:]]  # drop robot
    assert [e[0] for e in expected] == [
        "X", "q0", "q_ref", "mask", "tol", "max_iter", "restarts", "rng", "first_index", "degrees"
    ]  # fmt: skip
    for method in (DHRobot.ik_numeric, Puma560.ik_numeric):
        params = list(inspect.signature(method).parameters.values())[1:]  # drop self
        assert [(p.name, p.kind, p.default) for p in params] == expected
        assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in params[1:])


# --- degrees= -----------------------------------------------------------------------------


def test_degrees_on_forward_kinematics_and_limits(robot):
    q = np.radians(Q_DEG)
    batch_deg = np.stack([Q_DEG, -Q_DEG, np.zeros(6)])
    kept = batch_deg.copy()
    np.testing.assert_array_equal(robot.fk(Q_DEG, degrees=True).as_matrix(), robot.fk_matrix(q))
    assert robot.fk(Q_DEG, degrees=True).frames == ("S0", "S6")
    np.testing.assert_allclose(
        robot.fk_matrix(batch_deg, degrees=True), robot.fk_matrix(np.radians(batch_deg)), atol=0
    )
    for F_deg, F in zip(
        robot.fk_all(batch_deg, degrees=True), robot.fk_all(np.radians(batch_deg)), strict=True
    ):
        np.testing.assert_array_equal(F_deg.as_matrix(), F.as_matrix())
    np.testing.assert_array_equal(
        robot.jacobian(batch_deg, degrees=True), robot.jacobian(np.radians(batch_deg))
    )  # the Jacobian stays per radian
    np.testing.assert_array_equal(batch_deg, kept)  # inputs never modified
    edge = np.array([160.0, 0, 0, 0, 0, 0])
    assert robot.within_limits(edge, degrees=True)
    assert not robot.within_limits(edge + [0.5, 0, 0, 0, 0, 0], degrees=True)
    assert robot.within_limits(edge + [0.5, 0, 0, 0, 0, 0], tol=1.0, degrees=True)  # tol in deg
    assert robot.within_limits(batch_deg, degrees=True).tolist() == [True, False, True]  # -60 < -45
    assert not robot.within_limits(edge + [0.5, 0, 0, 0, 0, 0], tol=1.0)  # tol 1 rad, q in rad
    assert not robot.within_limits(Q_DEG)  # degrees read as radians: outside


def test_degrees_on_references_and_nearest(robot):
    q = np.radians(Q_DEG)
    X = robot.fk(q)
    ref_deg = Q_DEG + 3.0
    sol_deg = robot.ik(X, q_ref=ref_deg, degrees=True)
    sol_rad = robot.ik(X, q_ref=np.radians(ref_deg))
    np.testing.assert_array_equal(sol_deg.q, sol_rad.q)  # the result stays in radians
    near_deg, found = sol_deg.nearest(ref_deg, degrees=True)
    near_rad, found_rad = sol_rad.nearest(np.radians(ref_deg))
    assert found and found_rad
    np.testing.assert_allclose(near_deg, np.degrees(near_rad), atol=1e-12)
    np.testing.assert_allclose(near_deg, Q_DEG, atol=1e-9)  # the original, in degrees
    batch = robot.ik(robot.fk(np.stack([q, q])), q_ref=np.stack([ref_deg, ref_deg]), degrees=True)
    q_b, f_b = batch.nearest(ref_deg, degrees=True)
    np.testing.assert_allclose(q_b, [Q_DEG, Q_DEG], atol=1e-9)
    assert f_b.tolist() == [True, True]
    with pytest.raises(ValueError, match=r"finite q_ref \(degrees\)"):
        robot.ik(X, q_ref=np.full(6, np.nan), degrees=True)


def test_degrees_on_numeric_start(robot):
    q = np.radians(Q_DEG)
    X = robot.fk(q)
    start = Q_DEG + 0.5
    res = robot.ik_numeric(X, q0=start, degrees=True, rng=0)
    same = robot.ik_numeric(X, q0=np.radians(start), rng=0)
    assert res.success and res.iterations == same.iterations
    np.testing.assert_array_equal(res.q, same.q)  # radians out
    np.testing.assert_allclose(res.q, q, atol=1e-9)
    chain = DHRobot.from_table(TABLE, degrees=True)
    batch = chain.ik_numeric(robot.fk(np.stack([q, q])), q0=start, degrees=True, rng=0)
    assert batch.success.all()
    fn = ik_numeric(chain, X, q0=start, degrees=True, rng=0)
    np.testing.assert_allclose(fn.q, q, atol=1e-9)
    with pytest.raises(ValueError, match=r"q0"):
        robot.ik_numeric(X, q0=np.zeros(5), degrees=True)


# --- printing -----------------------------------------------------------------------------


def test_str_is_a_readable_dh_table(robot):
    text = str(robot)
    lines = text.splitlines()
    assert "Puma 560" in lines[0] and "6 revolute links" in lines[0]
    assert lines[1].split() == [
        "i", "alpha", "[deg]", "a", "[m]", "d", "[m]", "offset", "[deg]", "limits", "[deg]"
    ]  # fmt: skip
    assert lines[2].split() == ["1", "-90", "0", "0", "0", "-160", "..", "160"]
    assert lines[3].split() == ["2", "0", "0.43", "0.15", "0", "-225", "..", "45"]
    assert lines[7].split() == ["6", "0", "0", "0.06", "0", "-266", "..", "266"]
    assert len(lines) == 8 and "base" not in text and "tool" not in text
    assert repr(robot) == "DHRobot(name='Puma 560 (lecture)', n=6)" and "\n" not in repr(robot)
    tool = SE3.from_matrix(np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.1], [0, 0, 0, 1.0]]))
    fitted = puma560(base=np.eye(4), tool=tool)
    text = str(fitted)
    assert "base X_W0 =" in text and "tool X_nT =" in text and "0.1" in text
    free = DHRobot.from_table([dict(alpha=0.0, a=1.0, d=0.0, offset=0.5)])
    assert str(free).splitlines()[0] == "DHRobot: 1 revolute link, standard DH"
    assert str(free).splitlines()[2].split() == ["1", "0", "1", "0", "28.6479", "none"]


# --- scalars for single results -----------------------------------------------------------


def test_single_results_are_numpy_scalars_batches_arrays(robot):
    X = robot.fk(np.radians(Q_DEG))
    sol = robot.ik(X)
    for name in ("reachable", "singular_shoulder", "singular_elbow"):
        assert type(getattr(sol, name)) is np.bool_, name
    for name in ("distance", "cond_shoulder", "cond_elbow"):
        assert type(getattr(sol, name)) is np.float64, name
    assert type(sol.reason) is str and sol.reason == ""
    assert sol.q.shape == (8, 6) and sol.valid.shape == (8,) and sol.cond_wrist.shape == (8,)
    q, found = sol.nearest(np.zeros(6))
    assert type(found) is np.bool_ and q.shape == (6,)
    nan = robot.ik(np.full((4, 4), np.nan))  # the batched kernel, single pose
    assert type(nan.reason) is str and nan.reason == "not_finite"
    assert type(nan.reachable) is np.bool_ and type(nan.distance) is np.float64
    num = robot.ik_numeric(X, rng=0)
    assert type(num.success) is np.bool_ and type(num.reason) is str and num.reason == ""
    assert type(num.iterations) is np.int64 and type(num.restarts) is np.int64
    assert type(num.pos_error) is np.float64 and type(num.rot_error) is np.float64
    axis = np.eye(4)
    axis[:3, 3] = [0.05, 0.0, 0.3]  # refined by the closed form: still a str
    inside = robot.ik_numeric(axis, max_iter=5, restarts=1, rng=0)
    assert type(inside.reason) is str and inside.reason == "inside_shoulder_cylinder"
    batch = robot.ik(np.stack([X.as_matrix()] * 2))
    assert batch.reason.shape == (2,) and batch.reachable.shape == (2,)
    nb = robot.ik_numeric(np.stack([X.as_matrix()] * 2), rng=0)
    assert nb.success.shape == (2,) and nb.reason.tolist() == ["", ""]
    one_of_batch = robot.ik_numeric(X.as_matrix()[None], rng=0)  # batch shape (1,): arrays
    assert one_of_batch.success.shape == (1,) and one_of_batch.reason.shape == (1,)


def test_single_pose_reference_fast_path_leaves_q_ref_alone(robot):
    """One pose with one q_ref skips broadcasting; theta4 is clipped on a copy."""
    q = np.radians(Q_DEG)
    X = robot.fk_matrix(q)
    ref = q.copy()
    ref[3] = np.radians(300.0)  # beyond theta4's limit (170 deg)
    kept = ref.copy()
    one, batch = robot.ik(X, q_ref=ref), robot.ik(X[None], q_ref=ref[None])
    np.testing.assert_array_equal(ref, kept)
    np.testing.assert_allclose(one.q, batch.q[0], atol=1e-12)  # same branches, theta4 clipped
    ref_deg = np.degrees(ref)
    kept_deg = ref_deg.copy()
    robot.ik(X, q_ref=ref_deg, degrees=True)
    np.testing.assert_array_equal(ref_deg, kept_deg)
