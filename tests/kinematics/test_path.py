"""IK along a Cartesian path: exact FK, continuous branches, reports, unwrapping, numeric."""

import numpy as np
import pytest

from posekit.errors import InputError
from posekit.groups import SE3
from posekit.kinematics import DHRobot, puma560
from posekit.kinematics.path import ik_path
from posekit.trajectory import ctraj

ROBOT = puma560()
QA = np.radians([0.0, -40.0, 60.0, 10.0, 30.0, 45.0])
QB = np.radians([20.0, -60.0, 100.0, -30.0, 60.0, -45.0])


def line(qa, qb, n):
    return ctraj(ROBOT.fk(qa), ROBOT.fk(qb), n, method="decoupled")


def test_straight_line_exact_fk_one_branch_no_flips():
    X = line(QA, QB, 2001)
    p = X.as_matrix()[:, :3, 3]
    np.testing.assert_allclose(  # it is a straight line
        np.cross(p - p[0], p[-1] - p[0]), 0.0, atol=1e-15
    )
    res = ik_path(ROBOT, X, QA)
    assert res.success.all() and (res.reason == "").all()
    np.testing.assert_allclose(ROBOT.fk_matrix(res.q), X.as_matrix(), rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.q[0], QA, atol=1e-12)
    assert len(np.unique(res.branch)) == 1
    assert res.jumps.size == res.crossings.size == res.unavoidable.size == 0
    assert np.max(np.abs(np.diff(res.q, axis=0))) < 0.01


def test_start_branch_follows_q_start():
    X = line(QA, QB, 101)
    sols = ROBOT.ik(X[0]).q
    for b in range(8):
        if not ROBOT.ik(X[0]).within_limits[b]:
            continue
        res = ik_path(ROBOT, X, sols[b])
        assert res.branch[0] == b
        np.testing.assert_allclose(
            ROBOT.fk_matrix(res.q[res.success]), X.as_matrix()[res.success], atol=1e-12
        )


def test_angles_are_unwrapped_along_a_long_wrist_turn():
    # the tool spins 200 degrees about its axis: theta6 passes 180 degrees without a 2π jump
    X0 = ROBOT.fk(QA)
    turn = SE3.rz(np.linspace(0, np.radians(200.0), 201))
    X = SE3._unchecked(X0.as_matrix() @ turn.as_matrix(), X0.frames)
    res = ik_path(ROBOT, X, QA)
    assert res.success.all()
    assert np.max(np.abs(np.diff(res.q, axis=0))) < 0.05
    assert res.q[-1, 5] - res.q[0, 5] == pytest.approx(np.radians(200.0), abs=1e-9)
    np.testing.assert_allclose(ROBOT.fk_matrix(res.q), X.as_matrix(), atol=1e-12)
    # a 300 degree spin from 45 degrees needs theta6 = 345 > 266: reported, not wrapped back
    turn = SE3.rz(np.linspace(0, np.radians(300.0), 301))
    X = SE3._unchecked(X0.as_matrix() @ turn.as_matrix(), X0.frames)
    res = ik_path(ROBOT, X, QA)
    assert res.success[0] and not res.success[-1] and res.reason[-1] == "joint_limit"
    assert np.max(np.abs(np.diff(res.q, axis=0))) < 0.05


def test_leaving_the_workspace_is_reported():
    X0 = ROBOT.fk(QA)
    far = SE3.from_translation([1.5, 0.0, 0.0]) @ X0.with_frames(None)
    X = ctraj(X0.with_frames(None), far, 201, method="decoupled")
    res = ik_path(ROBOT, X.with_frames(*X0.frames), QA)
    out = ~res.success
    assert out.any() and res.success[0]
    assert set(res.reason[out]) <= {"beyond_reach", "no_branch_within_limits"}
    assert np.isnan(res.q[out]).all()
    np.testing.assert_allclose(ROBOT.fk_matrix(res.q[~out]), X.as_matrix()[~out], atol=1e-12)


def test_jumps_and_unavoidable_branch_changes_are_reported():
    X = line(QA, QB, 401)
    res = ik_path(ROBOT, X, QA, max_step=1e-4)  # every step is a "jump" at this threshold
    assert res.jumps.size > 0 and res.unavoidable.size == 0
    # a path that leaves the workspace and comes back re-enters with a jump from nowhere:
    # no previous branch, so no unavoidable change is claimed, and the gap is NaN
    X0 = ROBOT.fk(QA).with_frames(None)
    far = SE3.from_translation([1.5, 0.0, 0.0]) @ X0
    out_and_back = np.concatenate(
        [
            ctraj(X0, far, 101, method="decoupled").as_matrix(),
            ctraj(far, X0, 101, method="decoupled").as_matrix(),
        ]
    )
    res = ik_path(ROBOT, out_and_back, QA)
    assert res.success[0] and res.success[-1] and not res.success.all()
    np.testing.assert_allclose(res.q[-1], QA, atol=1e-9)  # back on the same branch


def test_numeric_robot_is_warm_started_and_continuous():
    chain = DHRobot(ROBOT.links, name="Puma without closed form")
    assert not callable(getattr(chain, "ik", None))
    X = line(QA, QB, 15)
    res = ik_path(chain, X, QA)
    assert res.success.all() and (res.branch == -1).all()
    np.testing.assert_allclose(chain.fk_matrix(res.q), X.as_matrix(), atol=1e-9)
    assert res.jumps.size == 0
    # warm starts keep the numeric solver on the closed form's continuous branch
    np.testing.assert_allclose(res.q, ik_path(ROBOT, X, QA).q, atol=1e-8)


def test_refusals():
    X = line(QA, QB, 5)
    with pytest.raises(InputError, match=r"q_start of shape \(6,\)"):
        ik_path(ROBOT, X, [0.0, 1.0])
    with pytest.raises(InputError, match=r"path of poses"):
        ik_path(ROBOT, np.eye(4))
    with pytest.raises(InputError, match="max_step > 0"):
        ik_path(ROBOT, X, max_step=0)
    res = ik_path(ROBOT, X, np.degrees(QA), degrees=True)
    np.testing.assert_allclose(res.q[0], QA, atol=1e-12)


def test_the_puma_method_is_the_function():
    X = line(QA, QB, 11)
    np.testing.assert_array_equal(ROBOT.ik_path(X, QA).q, ik_path(ROBOT, X, QA).q)


def test_wrapped_distance_equals_the_remainder_formula(rng):
    from posekit.kinematics.path import _dist

    for half in (7.8, 12.0):  # |a − b| < 5π (the fast path); some beyond (the fallback)
        a, b = rng.uniform(-half, half, (2, 20000, 6))
        ref = np.max(np.abs(np.remainder(a - b + np.pi, 2 * np.pi) - np.pi), axis=-1)
        np.testing.assert_allclose(_dist(a, b), ref, rtol=0, atol=1e-14)
    assert _dist(np.zeros(6), np.full(6, 2 * np.pi)) < 1e-15


def test_step_filter_equals_the_wrapped_distance_test(rng):
    from posekit.kinematics.path import _dist, _over, _rowmax

    a, b = rng.uniform(-9.0, 9.0, (2, 5000, 6))
    b[::7] = a[::7] + rng.normal(0.0, 0.1, (len(b[::7]), 6))  # small steps
    b[::11] = a[::11] + 2 * np.pi * rng.integers(-2, 3, (len(b[::11]), 6))  # whole turns
    a[3, 2] = np.nan
    for max_step in (0.05, 0.5, 3.0):
        with np.errstate(invalid="ignore"):
            ref = ~(_dist(a, b) <= max_step)
        np.testing.assert_array_equal(_over(a, b, max_step), ref)
    assert _over(a, b, 0.5)[3]  # NaN counts as over, as before
    d = np.abs(a - b)
    np.testing.assert_array_equal(_rowmax(d), np.max(d, axis=-1))  # NaN row included
    np.testing.assert_array_equal(_rowmax(d[:, :1]), d[:, 0])


def test_unwrap_shift_rules_written_out(rng):
    from posekit.kinematics.path import _unwrap

    lo, hi = ROBOT.qlim
    for trial in range(20):
        q = np.cumsum(rng.normal(0.0, 0.3, (50, 6)), axis=0) + rng.uniform(lo, hi)
        q[rng.integers(0, 50, 3)] = np.nan  # rows without a solution stay NaN
        start = None if trial % 2 else rng.uniform(lo, hi)
        got = _unwrap(q, ROBOT, start)
        good = ~np.isnan(q).any(axis=1)
        assert np.isnan(got[~good]).all()
        u = np.unwrap(q[good], axis=0)
        for j in range(6):
            shifts = [u[:, j] + 2 * np.pi * k for k in (0, -1, 1)]
            if start is not None:  # start nearest q_start, within the limits if a turn is
                legal = [lo[j] - 1e-12 <= v[0] <= hi[j] + 1e-12 for v in shifts]
                want = min(
                    zip(shifts, legal, strict=True),
                    key=lambda vl: (not vl[1], abs(vl[0][0] - start[j])),
                )[0]
            else:  # most samples within the limits, then the smallest shift
                fit = [np.sum((v >= lo[j] - 1e-12) & (v <= hi[j] + 1e-12)) for v in shifts]
                want = shifts[max(range(3), key=lambda i: (fit[i], -abs((0, -1, 1)[i])))]
            np.testing.assert_array_equal(got[good, j], want)
    q = np.full((4, 6), np.nan)
    assert np.isnan(_unwrap(q, ROBOT, None)).all()


def test_no_start_picks_the_first_in_limits_branch_and_is_continuous():
    X = line(QA, QB, 301)
    res = ik_path(ROBOT, X)
    first = int(np.flatnonzero(ROBOT.ik(X[0]).within_limits)[0])
    assert res.branch[0] == first and res.success.all()
    np.testing.assert_allclose(ROBOT.fk_matrix(res.q), X.as_matrix(), rtol=0, atol=1e-12)
    assert res.jumps.size == 0 and np.max(np.abs(np.diff(res.q, axis=0))) < 0.05


def test_any_closed_form_robot_ur5():
    from posekit.kinematics.robots import ur5

    r = ur5()
    qa, qb = np.radians([[10, -60, 80, -100, -90, 20], [40, -80, 100, -110, -80, 60]])
    X = ctraj(r.fk(qa), r.fk(qb), 200, method="decoupled")
    res = ik_path(r, X, qa)
    assert res.success.all() and res.jumps.size == 0 and len(set(res.branch.tolist())) == 1
    np.testing.assert_allclose(r.fk_matrix(res.q), X.as_matrix(), rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.q[0], qa, atol=1e-12)


def test_every_robot_has_the_method_closed_form_or_numeric():
    # regression: only Puma560 had robot.ik_path; the UR family and numeric-only chains now too
    from posekit.kinematics.robots import ur5

    r = ur5()
    qa, qb = np.radians([[10, -60, 80, -100, -90, 20], [40, -80, 100, -110, -80, 60]])
    X = ctraj(r.fk(qa), r.fk(qb), 50, method="decoupled")
    np.testing.assert_array_equal(r.ik_path(X, qa).q, ik_path(r, X, qa).q)
    chain = DHRobot(ROBOT.links, name="Puma without closed form")
    Xp = line(QA, QB, 8)
    mine, ref = chain.ik_path(Xp, QA), ik_path(chain, Xp, QA)
    assert mine.success.all() and (mine.branch == -1).all()
    np.testing.assert_array_equal(mine.q, ref.q)


class _ScriptedNumeric:
    """A robot without a closed form whose numeric IK is scripted per sample (sample k's
    target has x = k): the warm start fails at the samples in ``cold``, where the restart
    finds the scripted solution."""

    def __init__(self, solutions, cold):
        self.solutions, self.cold = solutions, set(cold)
        self.qlim = np.array([[-3.0], [3.0]])
        self.revolute = np.array([True])

    def within_limits(self, q):
        q = np.asarray(q)
        return np.all((q >= self.qlim[0]) & (q <= self.qlim[1]), axis=-1)

    def ik_numeric(self, target, q0, restarts=None, rng=None, first_index=0):
        from types import SimpleNamespace

        k = round(float(target[0, 3]))
        ok = not (restarts == 0 and k in self.cold)
        q = np.array([self.solutions[k]]) if ok else np.full(1, np.nan)
        return SimpleNamespace(success=ok, q=q, reason="" if ok else "not_converged")


def test_numeric_jumps_are_unavoidable_only_where_the_warm_start_failed():
    # a jump at sample 2 from a warm start that converged (a nearer solution may exist) and
    # one at sample 4 where the warm start failed and a restart found the solution: before,
    # both were called unavoidable
    from posekit.kinematics.path import ik_path

    robot = _ScriptedNumeric([0.0, 0.1, 1.5, 1.6, -1.0, -0.9], cold=[4])
    X = np.tile(np.eye(4), (6, 1, 1))
    X[:, 0, 3] = np.arange(6)
    res = ik_path(robot, X, q_start=[0.0], max_step=0.5)
    assert res.success.all()
    np.testing.assert_array_equal(res.q[:, 0], robot.solutions)
    np.testing.assert_array_equal(res.jumps, [2, 4])
    np.testing.assert_array_equal(res.unavoidable, [4])
