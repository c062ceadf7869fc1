"""Session 15 review, closed forms: the UR wrist singularity's free theta6 taken from a
``q_ref`` outside theta6's limits. The slot took the reference's theta6 as it was, so on an
arm with theta6 limited to [-1, 1] rad and ``q_ref[5] = 2`` every slot of the original
shoulder branch came out "not within limits" and ``nearest`` picked another shoulder branch
(theta1 -2.5 instead of 0.3), though theta6 = 1 on the same self-motion is an exact, legal
solution. Now theta6 is the reference's clipped into its limits where no 2 pi turn of it lies
there (as the Puma's theta4); a reference with a legal turn, and every arm whose theta6 limits
span a turn (the UR5's +-2 pi), keep the old rule."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fast_helpers import compiled_on, on_path
from posekit.kinematics import robots
from posekit.kinematics.dh import DHLink
from posekit.kinematics.ur import UR

H = math.pi / 2
ROWS = [(H, 0.0, 0.089159), (0.0, -0.425, 0.0), (0.0, -0.39225, 0.0), (H, 0.0, 0.10915),
        (-H, 0.0, 0.09465), (0.0, 0.0, 0.0823)]  # fmt: skip


compiled = compiled_on()  # both paths compared, whatever POSEKIT_NO_COMPILE says


def narrow_wrist():
    lims = [(-2 * math.pi, 2 * math.pi)] * 5 + [(-1.0, 1.0)]
    return UR([DHLink(al, a, d, qlim=lim) for (al, a, d), lim in zip(ROWS, lims, strict=True)])


def paths(robot, X, ref):
    """One pose (float path), numpy batch, compiled batch."""
    a = on_path("numpy", robot.ik, X[None], q_ref=ref[None])
    b = robot.ik(np.broadcast_to(X, (200, 4, 4)), q_ref=ref)
    return [robot.ik(X, q_ref=ref), a, b]


@pytest.mark.parametrize(
    ("ref6", "want"), [(2.0, 1.0), (-3.0, -1.0), (7.5, 1.0), (6.2, 6.2 - 2 * math.pi)]
)
def test_singular_theta6_from_a_reference_outside_its_limits_stays_legal(ref6, want):
    robot = narrow_wrist()
    q = np.array([0.3, -1.0, 1.2, -0.5, 0.0, 0.2])  # theta5 = 0: the wrist singularity
    X = robot.fk(q).as_matrix()
    ref = q.copy()
    ref[5] = ref6
    for res in paths(robot, X, ref):
        sing = res.singular_wrist.reshape(-1, 8)[0]
        within = res.within_limits.reshape(-1, 8)[0]
        Q = res.q.reshape(-1, 8, 6)[0]
        assert sing[4:].all()  # the original shoulder root's four slots
        assert within[4:].all()  # before: all False
        np.testing.assert_allclose(Q[4:, 5], want, atol=1e-12)
        F = robot.fk(Q[4:]).as_matrix()
        np.testing.assert_allclose(F, np.broadcast_to(X, F.shape), atol=1e-12)
    qn, found = robot.ik(X, q_ref=ref).nearest(ref)
    assert found and abs(qn[0] - 0.3) < 1e-9  # the original shoulder (before: -2.50)


@pytest.mark.parametrize("ref6", [0.2, 0.2 + 2 * math.pi, 7.0])
def test_an_arm_whose_theta6_spans_a_turn_keeps_the_references_angle(ref6):
    robot = robots.ur5()  # theta6 in +-2 pi: a turn of every reference fits, nothing clipped
    q = np.array([0.3, -1.0, 1.2, -0.5, 0.0, 0.2])
    X = robot.fk(q).as_matrix()
    ref = q.copy()
    ref[5] = ref6
    res = robot.ik(X, q_ref=ref)
    np.testing.assert_allclose(np.sin(res.q[4:, 5] - ref6), 0.0, atol=1e-12)
    res = robot.ik(X, q_ref=q)
    qn, found = res.nearest(q)
    assert found
    np.testing.assert_allclose(qn, q, atol=1e-9)


@pytest.mark.parametrize("link", [1, 2])
def test_a_ur_table_without_an_elbow_link_is_refused_by_name(link):
    """a2 = 0 or a3 = 0: the planar elbow's closed form divides by 2 a2 a3. Before: accepted;
    a batch came back with every slot "valid" holding NaN angles ("no_branch_within_limits"),
    one pose raised ZeroDivisionError."""
    rows = [list(r) for r in ROWS]
    rows[link][1] = 0.0
    with pytest.raises(ValueError, match="nonzero a2 and a3"):
        UR([DHLink(al, a, d) for al, a, d in rows])


def test_a_ur_table_with_links_of_either_sign_solves():
    rows = [list(r) for r in ROWS]
    rows[1][1] = 0.425  # a2 > 0, a3 < 0: still a UR-type elbow
    robot = UR([DHLink(al, a, d) for al, a, d in rows])
    q = np.random.default_rng(3).uniform(-3.0, 3.0, (100, 6))
    X = robot.fk(q).as_matrix()
    res = robot.ik(X)
    F = robot.fk(np.where(res.valid[..., None], res.q, 0.0)).as_matrix()
    err = np.where(res.valid, np.abs(F - X[:, None]).max(axis=(-2, -1)), 0.0)
    assert err.max() <= 1e-12
    d = np.abs(np.angle(np.exp(1j * (res.q - q[:, None]))).max(axis=-1))
    assert np.nanmin(np.where(res.valid, d, np.inf), axis=-1).max() <= 1e-9


@pytest.mark.parametrize(("row", "alpha"), [(3, H + 1.5e-5), (4, -H - 1e-9), (0, 1.5708)])
def test_a_table_whose_alpha_is_not_the_urs_is_refused(row, alpha):
    """np.allclose's default rtol (1e-5) let alpha = 90.0009 deg pass as a UR: every "valid"
    branch then missed its target by 1.5e-5 m, silently. Now an absolute 1e-12 rad."""
    rows = [list(r) for r in ROWS]
    rows[row][0] = alpha
    with pytest.raises(ValueError, match="UR-type standard DH table"):
        UR([DHLink(al, a, d) for al, a, d in rows])


def test_a_table_in_degrees_is_the_ur_exactly():
    rows = [(90, 0.0, 0.089159), (0, -0.425, 0.0), (0, -0.39225, 0.0), (90, 0.0, 0.10915),
            (-90, 0.0, 0.09465), (0, 0.0, 0.0823)]  # fmt: skip
    robot = UR([DHLink(al, a, d, degrees=True) for al, a, d in rows])
    q = np.random.default_rng(5).uniform(-3.0, 3.0, (50, 6))
    X = robot.fk(q).as_matrix()
    res = robot.ik(X)
    F = robot.fk(np.where(res.valid[..., None], res.q, 0.0)).as_matrix()
    assert np.where(res.valid, np.abs(F - X[:, None]).max(axis=(-2, -1)), 0.0).max() <= 1e-12
