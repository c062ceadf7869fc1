"""Session 13 review (numeric IK and joint limits): solutions at a joint limit, one limit
tolerance, infinite limits, the 2 pi rule for huge angles and references, one target = its
batch row."""

from __future__ import annotations

import math

import numpy as np
import pytest

import posekit as pk
from fast_helpers import compiled_solver, on_path
from posekit._fast import _chain
from posekit.errors import InputError
from posekit.kinematics import DHLink, DHRobot, Joint, Robot, _chain_limits, results, ur
from posekit.kinematics._chain_limits import wrap_to_limits

compiled = compiled_solver("chain_solve")
PATHS = ["numpy", "compiled"]
INF = math.inf


def _at_limits(robot, seed, trials):
    """Targets whose solution has one joint exactly at a limit, and q0 0.05 inside it."""
    rng = np.random.default_rng(seed)
    q_true, q0 = [], []
    for _ in range(trials):
        q = robot.random_q(rng)
        for j in range(robot.n):
            for side, into in ((0, 0.05), (1, -0.05)):
                qq = q.copy()
                qq[j] = robot.qlim[side, j]
                q_true.append(qq)
                q0.append(qq + into)
    return np.array(q_true), np.array(q0)


@pytest.mark.parametrize("path", PATHS)
def test_a_solution_exactly_at_a_joint_limit_costs_no_restart(path):
    """It converged a few ulp to ~1e-9 rad past the limit (the other joints compensating) and
    was refused: 10 of these 36 Puma targets restarted (one 5 times, 69 steps), some ending
    on another branch 0.1-4 rad away. Now accepted at the limit, from q0, on both paths."""
    robot = pk.puma560()
    q_true, q0 = _at_limits(robot, 1, 3)
    X = robot.fk_matrix(q_true)
    for i in range(len(X)):  # one target at a time (the case that restarted), and the batch
        sol = on_path(path, lambda i=i: robot.ik_numeric(X[i], q0=q0[i], rng=0, tol=1e-10))
        assert sol.success and sol.restarts == 0, i
        assert robot.within_limits(sol.q)
        np.testing.assert_allclose(sol.q, q_true[i], atol=1e-8)
    batch = on_path(path, lambda: robot.ik_numeric(X, q0=q0, rng=0, tol=1e-10))
    assert np.all(batch.success) and np.all(batch.restarts == 0)
    assert np.all(robot.within_limits(batch.q))


def test_a_solution_at_a_limit_is_polished_and_still_verified():
    """The acceptance is checked by FK after the clip: the returned q lies inside the limits
    and meets tol (no answer past the limit, nothing reported solved that is not)."""
    robot = pk.robots.ur5()
    q_true, q0 = _at_limits(robot, 7, 2)
    X = robot.fk_matrix(q_true)
    for path in PATHS:
        sol = on_path(path, lambda: robot.ik_numeric(X, q0=q0, rng=1, tol=1e-10))
        assert np.all(sol.success)
        assert np.all((sol.q >= robot.qlim[0]) & (sol.q <= robot.qlim[1]))
        err = np.abs(robot.fk_matrix(sol.q) - X).max()
        assert err < 1e-9


def test_one_limit_tolerance_for_every_ik():
    """The closed forms (results, UR), numeric IK (numpy and compiled, which receives it in its
    settings) take one LIMIT_TOL; the compiled 2 pi rule has the numpy rule's constants."""
    assert results.LIMIT_TOL is _chain_limits.LIMIT_TOL
    assert ur.LIMIT_TOL is _chain_limits.LIMIT_TOL
    assert _chain.TURN_LIMIT == _chain_limits.TURN_LIMIT


@pytest.mark.parametrize("robot", [pk.puma560(), pk.robots.panda()], ids=["puma", "panda"])
def test_a_row_of_a_numpy_batch_does_not_depend_on_the_rest_of_the_batch(robot):
    """The numpy batch solver's residual always runs the array kernels: a row solved in a
    batch of 24 and in a batch of two has the same bits, restarts and steps. One target
    alone runs the faster plain-float loop (kinematics/_numeric_lm._solve_one): its batch
    row to rounding (38 of 40 Puma rows differ in the last bits; Panda q by up to 2e-9)."""
    rng = np.random.default_rng(3)
    N = 24
    X = robot.fk_matrix(robot.random_q(rng, N))
    batch = on_path("numpy", lambda: robot.ik_numeric(X, rng=5, tol=1e-10))
    for i in range(0, N - 1, 3):
        pair = on_path("numpy", lambda i=i: robot.ik_numeric(X[i : i + 2], rng=5, first_index=i))
        np.testing.assert_array_equal(pair.q[0], batch.q[i])
        assert (pair.iterations[0], pair.restarts[0]) == (batch.iterations[i], batch.restarts[i])
        assert (pair.pos_error[0], pair.rot_error[0]) == (batch.pos_error[i], batch.rot_error[i])
        one = on_path("numpy", lambda i=i: robot.ik_numeric(X[i], rng=5, first_index=i))
        assert one.success == batch.success[i] and one.restarts == batch.restarts[i]
        np.testing.assert_allclose(one.q, batch.q[i], rtol=0, atol=1e-8)


def test_a_row_of_a_numpy_batch_keeps_its_bits_after_a_large_round():
    """A numpy batch whose restart round holds many candidates (here 16 x 20) kept its rows'
    bits: the residual never switches to the plain-float FK or to compiled kernels."""
    robot = pk.puma560()
    rng = np.random.default_rng(11)
    X = robot.fk_matrix(robot.random_q(rng, 20))
    q0 = np.full(6, 3.0)  # far from most solutions: restarts for many targets
    kw = {"q0": q0, "rng": 2, "max_iter": 4, "tol": 1e-10}
    batch = on_path("numpy", lambda: robot.ik_numeric(X, **kw))
    assert batch.restarts.sum() > 20
    for i in (0, 7, 18):
        pair = on_path("numpy", lambda i=i: robot.ik_numeric(X[i : i + 2], first_index=i, **kw))
        np.testing.assert_array_equal(pair.q[0], batch.q[i])


def _chain3(lims):
    pre = np.eye(4)
    pre[:3, 3] = (0.3, 0.0, 0.1)
    return Robot([Joint("revolute", axis=(0, i % 2, 1 - i % 2), pre=pre, qlim=lim)
                  for i, lim in enumerate(lims)])  # fmt: skip


@pytest.mark.parametrize("lim", [(INF, INF), (-INF, -INF), (INF, 1.0), (0.0, -INF)])
def test_empty_infinite_limits_are_refused_by_name(lim):
    """(inf, inf) passed low <= high: every wrap gave inf and IK answered q = inf,
    'not_converged', with a RuntimeWarning from the restart box."""
    with pytest.raises(InputError, match=r"low < inf and high > -inf"):
        Joint("revolute", qlim=lim, name="j1")
    with pytest.raises(InputError, match=r"DHLink.qlim"):
        DHLink(0.0, 0.3, 0.0, qlim=lim)
    xml = (
        '<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
        f'<parent link="a"/><child link="b"/><limit lower="{lim[0]}" upper="{lim[1]}"/>'
        "</joint></robot>"
    )
    with pytest.raises(InputError, match=r"(lower|upper)=\"a finite number\" in <limit>"):
        Robot.from_urdf(xml)  # a URDF's limit is finite (an absent one: continuous)


def test_infinite_limits_mean_no_limit_on_that_side():
    """(-inf, inf) is stored as None (the DH table said '-inf .. inf' beside 'none' for the
    same thing); one infinite side stays; IK and random_q treat both as documented."""
    assert Joint("revolute", qlim=(-INF, INF)).qlim is None
    assert Joint("revolute", qlim=(0.0, INF)).qlim == (0.0, INF)
    dh = DHRobot([DHLink(0, 0.3, 0.1, qlim=(-INF, INF)), DHLink(0, 0.3, 0.0)])
    assert "-inf" not in str(dh) and dh.links[0].qlim is None
    robot = _chain3([(-INF, INF), (0.0, INF), (-INF, 1.0)])
    q = robot.random_q(0, 50)
    assert np.all(np.isfinite(q)) and np.all(robot.within_limits(q))
    sol = robot.ik_numeric(robot.fk_matrix([0.3, 0.2, 0.1]), mask="position", rng=0)
    assert sol.success and robot.within_limits(sol.q)


@pytest.mark.parametrize("big", [1e20, -3e17, 1e300, 12345.678])
def test_wrap_of_a_huge_angle_is_the_same_configuration(big):
    """wrap(1e20) gave 0.0 (q + 2 pi k with k ~ 1.6e19 keeps no digit of the angle): FK of
    the answer differed from FK of q by up to 1.4 in a matrix entry. Now the principal value
    is reduced exactly (atan2(sin, cos)) before the turns."""
    robot = pk.puma560()
    q = np.array([big, 0.1, 0.2, 0.3, 0.4, 0.5])
    w = robot.wrap(q)
    assert robot.within_limits(w)
    np.testing.assert_allclose(robot.fk_matrix(w), robot.fk_matrix(q), atol=1e-12)
    np.testing.assert_allclose([np.cos(w[0]), np.sin(w[0])], [np.cos(big), np.sin(big)],
                               atol=1e-15)  # fmt: skip


@pytest.mark.parametrize("ref", [1e300, -1e300, 1e9, -1.7e308])
def test_wrap_toward_a_huge_reference_on_a_joint_without_limits(ref):
    """A continuous joint with ref = 1e300 came back as 1e300 (cos off by 1.45 from cos q),
    ref = 1e9 as a value 7.5e-9 rad off q: a different configuration. Now the turn nearest
    ref within +-TURN_LIMIT (2**12 rad), the same configuration to 1e-12."""
    lims = [None, (0.0, INF), (-INF, 1.0), (-1.8e308, 1.8e308)]
    robot = _chain3(lims[:3])
    q = np.array([0.5, 0.5, 0.5])
    w = robot.wrap(q, ref=np.full(3, ref))
    assert np.all(np.abs(w) <= _chain_limits.TURN_LIMIT) and robot.within_limits(w)
    np.testing.assert_allclose(np.cos(w), np.cos(q), atol=1e-12)
    np.testing.assert_allclose(np.sin(w), np.sin(q), atol=1e-12)
    turns = (w - q) / (2 * np.pi)
    assert np.all(np.abs(turns - np.round(turns)) < 1e-9)
    wide = wrap_to_limits(q, np.array([[-1.8e308] * 3, [1.8e308] * 3]), np.ones(3, bool),
                          np.full(3, ref))  # fmt: skip
    np.testing.assert_allclose(np.cos(wide), np.cos(q), atol=1e-12)


def test_wrap_keeps_ordinary_bits():
    """Within one turn of the limits (and an angle already in place) nothing changes bits."""
    robot = pk.puma560()
    q = robot.random_q(4, 200)
    np.testing.assert_array_equal(robot.wrap(q), q)
    free = _chain3([None, None, None])
    q3 = np.array([5000.0, -7000.25, 0.5])
    np.testing.assert_array_equal(free.wrap(q3, ref=q3 + 0.1), q3)


@pytest.mark.parametrize("path", PATHS)
def test_numeric_ik_with_a_huge_q0_on_a_continuous_joint_stays_accurate(path):
    """q0 = 1e9 on a joint without limits: the solution (from a restart) was wrapped to the
    turn nearest q0, ~1e9 rad, where it kept ~1e-7 rad of the angle: not verified. Now the
    turn nearest q0 within +-TURN_LIMIT, exact to ~1e-12."""
    robot = _chain3([None, None, None])
    X = robot.fk_matrix([0.3, 0.2, 0.1])
    sol = on_path(path, lambda: robot.ik_numeric(X, q0=[1e9, 1e300, 0.1], mask="position",
                                                 rng=0))  # fmt: skip
    assert sol.success and sol.pos_error <= 1e-10
    assert np.all(np.abs(sol.q) <= _chain_limits.TURN_LIMIT)


def _ur_pi():
    """A UR5 with +-pi limits (every joint's limit is reachable by a principal angle)."""
    base = pk.robots.ur5()
    links = [DHLink(k.alpha, k.a, k.d, qlim=(-np.pi, np.pi)) for k in base.links]
    return ur.UR(links, name="ur5-pi")


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("make", [pk.puma560, _ur_pi], ids=["puma", "ur5-pi"])
def test_closed_form_within_limits_means_within_the_limits(make, path):
    """A branch counted within the limits (LIMIT_TOL = 1e-12) could lie 1.5e-13 outside: 790
    of 12,815 Puma branches with a joint at a limit had within_limits True while
    robot.within_limits(q) said False. Such angles are set onto the limit now (every path,
    and nearest)."""
    robot = make()
    rng = np.random.default_rng(2)
    Q = robot.random_q(rng, 600)
    j = np.arange(600) % robot.n
    Q[np.arange(600), j] = robot.qlim[(np.arange(600) // robot.n) % 2, j]
    X = robot.fk_matrix(Q)
    for one in (False, True):
        sols = [robot.ik(X[i]) for i in range(40)] if one else [on_path(path, robot.ik, X)]
        for sol in sols:
            w = np.asarray(sol.within_limits)
            assert w.any()
            assert np.all(robot.within_limits(sol.q[w]))
            q, found = sol.nearest(robot.qlim.mean(axis=0))
            assert np.all(robot.within_limits(np.asarray(q)[np.asarray(found)]))


@pytest.mark.parametrize("path", PATHS)
def test_restarts_of_joints_with_huge_finite_limits_stay_where_angles_are_exact(path):
    """Limits of +-1e8 rad (a URDF's 'practically unlimited'): the restarts were drawn from
    the whole box, at angles ~1e8 rad that keep only ~1e-8 rad, and never met tol = 1e-10
    (Puma geometry: 1.7 restarts per target, 2 of 60 failed). The box is cut to +-TURN_LIMIT."""
    p = pk.puma560()
    links = [DHLink(k.alpha, k.a, k.d, offset=k.offset, qlim=(-1e8, 1e8)) for k in p.links]
    robot = DHRobot(links)
    box = robot._sample_box()
    assert np.all(box[0] == -_chain_limits.TURN_LIMIT) and np.all(box[1] == 2**13)
    q = robot.random_q(0, 1000)
    assert np.all(np.abs(q) <= _chain_limits.TURN_LIMIT)
    X = robot.fk_matrix(np.random.default_rng(0).uniform(-3, 3, (60, 6)))
    sol = on_path(path, lambda: robot.ik_numeric(X, q0=np.full(6, 2.5), rng=0, tol=1e-10))
    assert np.all(sol.success) and sol.restarts.mean() < 0.5
    # ordinary limits keep their box (the Puma's joint 6 spans 9.3 rad > 2 pi)
    np.testing.assert_array_equal(p._sample_box()[0], p.qlim[0])


def test_the_compiled_2pi_rule_is_the_numpy_rule_bit_for_bit():
    """Seeded: angles up to 1e20, references up to 1e300, limits infinite, one-sided,
    +-1.8e308, +-1e8, narrow and a point; with and without LIMIT_TOL."""
    rng = np.random.default_rng(0)
    choices = [(-INF, INF), (0.0, INF), (-INF, 1.0), (-1.8e308, 1.8e308), (-np.pi, np.pi),
               (-1.0, 2.0), (-5.0, 8.0), (-1e8, 1e8), (3.0, 3.0)]  # fmt: skip
    for _ in range(1500):
        lims = np.array([choices[i] for i in rng.integers(0, len(choices), 4)]).T
        rev = rng.random(4) < 0.8
        q = rng.uniform(-1, 1, 4) * np.where(
            rng.random(4) < 0.5, 7.0, 10.0 ** rng.uniform(-1, 20, 4)
        )
        ref = rng.uniform(-1, 1, 4) * np.where(
            rng.random(4) < 0.5, 10.0, 10.0 ** rng.uniform(0, 300, 4)
        )
        has_ref = bool(rng.random() < 0.6)
        tol = _chain_limits.LIMIT_TOL if rng.random() < 0.5 else 0.0
        want = wrap_to_limits(q, lims, rev, ref if has_ref else None, tol)
        got = np.empty(4)
        inside = _chain._wrap(q, ref, has_ref, np.vstack([lims, rev.astype(float)]), got, tol)
        np.testing.assert_array_equal(got, want)
        assert inside == bool(np.all((want >= lims[0] - tol) & (want <= lims[1] + tol)))


def _ur_free():
    """A UR5 from a DH table without limits (UR accepts it): every joint unbounded."""
    return ur.UR([DHLink(k.alpha, k.a, k.d) for k in pk.robots.ur5().links], name="ur5-free")


@pytest.mark.parametrize("far", [1e300, -1e300, 1e9, 100.0])
@pytest.mark.parametrize("make", [_ur_free, pk.puma560], ids=["ur5-free", "puma"])
def test_closed_form_with_a_far_reference_agrees_on_every_path(make, far):
    """A UR without limits and a q_ref crashed the one-pose path (OverflowError: math.floor of
    inf); the compiled loop's round() of 1.6e299 turns (q_ref = 1e300) overflowed int64 and
    took the turn at the other end of the limits (the Puma's slots differed from numpy's).
    Now: the limits cut to +-TURN_LIMIT, the turn count bounded before rounding."""
    robot = make()
    X = robot.fk_matrix(np.array([0.3, -1.0, 1.2, 0.4, 0.5, 0.6]))
    ref = np.full(6, far)
    one = robot.ik(X, q_ref=ref)
    small = on_path("numpy", lambda: robot.ik(np.repeat(X[None], 3, 0), q_ref=ref))
    big = on_path("compiled", lambda: robot.ik(np.repeat(X[None], 300, 0), q_ref=ref))
    v = np.asarray(one.valid)
    assert v.any()
    np.testing.assert_array_equal(small.q[0], one.q)
    np.testing.assert_array_equal(big.q[0], one.q)
    np.testing.assert_allclose(robot.fk_matrix(one.q[v]), np.broadcast_to(X, (v.sum(), 4, 4)),
                               atol=5e-12)  # fmt: skip
    assert np.all(np.abs(one.q[v]) <= _chain_limits.TURN_LIMIT)
    if make is _ur_free:  # no limits: every valid slot is within them
        np.testing.assert_array_equal(one.within_limits, v)


@pytest.mark.parametrize("path", PATHS)
def test_redundant_arms_with_narrow_limits_find_the_self_motion_inside(path):
    """A redundant arm converges anywhere on its self-motion, often outside the limits: that
    attempt was refused and restarted. TIAGo's 11-joint chain (example-robot-data): 93.5 % of
    200 reachable targets solved, 11 restarts each on average; PR2's 9-joint arm 94 %, 12.5.
    Now the clipped joints are held while the others keep converging (each step at least
    halving the error): >= 99 %, a few restarts."""
    from .peers import ERD

    for file, tip, n in [("tiago_description/robots/tiago.urdf", "hand_middle_flex_1_link", 11),
                         ("pr2_description/urdf/pr2.urdf", "l_gripper_l_finger_link", 9)]:  # fmt: skip
        robot = Robot.from_urdf(ERD / file, tip=tip)
        assert robot.n == n
        X = robot.fk_matrix(robot.random_q(np.random.default_rng(0), 200))
        sol = on_path(path, lambda r=robot, X=X: r.ik_numeric(X, rng=0, tol=1e-9))
        assert sol.success.mean() >= 0.99 and sol.restarts.mean() < 6, (file, sol.success.mean())
        assert np.all(robot.within_limits(sol.q[sol.success]))
        err = np.abs(robot.fk_matrix(sol.q[sol.success]) - X[sol.success]).max()
        assert err < 1e-8


@pytest.mark.parametrize("case", ["mixed-position", "panda-q_ref", "panda-weights"])
def test_a_row_of_a_numpy_batch_with_masks_starts_and_q_ref(case):
    """The same on the numpy path for a mixed revolute/prismatic chain (position mask), the
    Panda moved toward q_ref in its null space, and a weighted mask, each row with its own q0."""
    from .conftest import mixed_chain

    panda = pk.robots.panda()
    robot, mask, q_ref = {
        "mixed-position": (mixed_chain(), "position", None),
        "panda-q_ref": (panda, None, panda.qr),
        "panda-weights": (panda, (1, 1, 0.5, 1, 2, 1), None),
    }[case]
    rng = np.random.default_rng(1)
    X = robot.fk_matrix(robot.random_q(rng, 10))
    q0 = robot.random_q(rng, 10)
    kw = {"q_ref": q_ref, "mask": mask, "rng": 3}
    batch = on_path("numpy", lambda: robot.ik_numeric(X, q0=q0, **kw))
    for i in range(9):
        pair = on_path(
            "numpy",
            lambda i=i: robot.ik_numeric(X[i : i + 2], q0=q0[i : i + 2], first_index=i, **kw),
        )
        np.testing.assert_array_equal(pair.q[0], batch.q[i])
        assert (pair.iterations[0], pair.restarts[0], pair.pos_error[0], pair.rot_error[0]) == (
            batch.iterations[i], batch.restarts[i], batch.pos_error[i], batch.rot_error[i]
        )  # fmt: skip
        one = on_path("numpy", lambda i=i: robot.ik_numeric(X[i], q0=q0[i], first_index=i, **kw))
        assert one.success == batch.success[i]
        np.testing.assert_allclose(one.q, batch.q[i], rtol=0, atol=1e-8)
