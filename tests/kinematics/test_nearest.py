"""``ClosedFormIKResult.nearest``: the numpy kernel (the reference) and its compiled loop
(kinematics/_nearest.py through posekit._fast) against a plain loop over the branches written
from the docstring, on random Puma poses (one reference and one per pose), unreachable and
NaN targets (NaN slots), wrist-singular slots, hand-made results (no slot valid, no
representative within the limits, two legal representatives of theta6, tied branches), and
``degrees=True``; every solution found reaches its target within the limits."""

from __future__ import annotations

import math

import numpy as np
import pytest

import posekit as pk
from fast_helpers import compiled_on
from posekit import _fast
from posekit.kinematics import ClosedFormIKResult
from posekit.kinematics import results as res
from posekit.kinematics.results import LIMIT_TOL

ATOL = 4e-15  # rad: 4.5 ulp of 2 pi (numpy's cos against the C library's, for the sign only)


compiled = compiled_on()  # both paths compared, whatever POSEKIT_NO_COMPILE says


def loop_nearest(q, valid, sing, ref, qlim):
    """One pose, branch by branch: ``(q (6,), found)``, the docstring's rule in plain Python."""
    best, best_d2 = None, math.inf
    for b in range(8):
        if not valid[b]:
            continue
        x = [float(v) for v in q[b]]
        if sing[b]:  # the self-motion: theta4 from the reference, theta4 +- theta6 kept
            t4 = min(max(float(ref[3]), qlim[0, 3]), qlim[1, 3])
            s = 1.0 if math.cos(x[4]) >= 0.0 else -1.0
            t6 = x[5] - s * (t4 - x[3])
            x[3], x[5] = t4, t6 - 2 * math.pi * round(t6 / (2 * math.pi))
        sol, d2 = [], 0.0
        for j in range(6):
            reps = [x[j] + 2 * math.pi * k for k in (-1, 0, 1)]
            legal = [c for c in reps if qlim[0, j] - LIMIT_TOL <= c <= qlim[1, j] + LIMIT_TOL]
            if not legal:
                d2 = math.inf
                break
            c = min(legal, key=lambda c, j=j: abs(c - ref[j]))  # the first on a tie
            sol.append(c)
            d2 += (c - ref[j]) ** 2
        if d2 < best_d2:
            best, best_d2 = sol, d2
    return (np.array(best), True) if best is not None else (np.full(6, np.nan), False)


def loop_all(sol, ref):
    n = sol.q.shape[0]
    ref = np.broadcast_to(ref, (n, 6))
    out = [loop_nearest(sol.q[i], sol.valid[i], sol.singular_wrist[i], ref[i], sol.qlim)
           for i in range(n)]  # fmt: skip
    return np.array([q for q, _ in out]), np.array([f for _, f in out])


def both_paths(sol, ref):
    """(numpy, compiled) results of ``sol.nearest(ref)``."""
    _fast.disable()
    try:
        a = sol.nearest(ref)
    finally:
        _fast.enable()
    assert _fast.kernel("closed_form") is not None
    return a, sol.nearest(ref)


def check(sol, ref, atol=1e-12):
    """Both paths equal to the loop; the compiled one to numpy's within a few ulp."""
    (qa, fa), (qb, fb) = both_paths(sol, ref)
    q_loop, f_loop = loop_all(sol, ref)
    np.testing.assert_array_equal(fa, f_loop)
    np.testing.assert_array_equal(fb, fa)
    np.testing.assert_allclose(qa, q_loop, rtol=0, atol=atol, equal_nan=True)
    np.testing.assert_allclose(qb, qa, rtol=0, atol=ATOL, equal_nan=True)
    return qb, fb


@pytest.fixture(scope="module")
def puma():
    return pk.puma560()


def _poses(r, n, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(r.qlim[0] - 0.3, r.qlim[1] + 0.3, (n, 6))  # some outside the limits
    return r.fk_matrix(q)


def test_random_poses_one_reference(puma):
    X = _poses(puma, 3000, 0)
    q_ref = np.random.default_rng(1).uniform(puma.qlim[0], puma.qlim[1], 6)
    sol = puma.ik(X, q_ref=q_ref)
    q, found = check(sol, q_ref)
    assert found.mean() > 0.5
    np.testing.assert_allclose(puma.fk_matrix(q[found]), X[found], atol=1e-9)
    assert np.all((q[found] >= puma.qlim[0] - LIMIT_TOL) & (q[found] <= puma.qlim[1] + LIMIT_TOL))


def test_random_poses_reference_per_pose(puma):
    X = _poses(puma, 2000, 2)
    q_ref = np.random.default_rng(3).uniform(-4.0, 4.0, (2000, 6))  # beyond the limits too
    check(puma.ik(X, q_ref=q_ref), q_ref)


def test_unreachable_and_nan_targets_have_nan_slots(puma):
    X = _poses(puma, 40, 4)
    X[:10, :3, 3] *= 10.0  # beyond reach
    X[10:20, :2, 3] = 0.0  # on the shoulder axis: inside the shoulder cylinder
    X[20:25, 0, 0] = np.nan
    sol = puma.ik(X)
    assert not sol.valid[:25].any() and np.isnan(sol.q[:25]).all()
    q, found = check(sol, np.zeros(6))
    assert not found[:25].any() and np.isnan(q[:25]).all()


def test_wrist_singular_slots(puma):
    rng = np.random.default_rng(5)
    q = rng.uniform(puma.qlim[0], puma.qlim[1], (200, 6))
    q[:, 4] = rng.choice([0.0, 1e-15, -1e-14, math.pi], 200)  # s5 = 0: theta4 free
    sol = puma.ik(puma.fk_matrix(q))
    assert sol.singular_wrist.any()
    for q_ref in (np.zeros(6), rng.uniform(-3.0, 3.0, (200, 6))):
        check(sol, q_ref)


def _made(q, valid, sing, qlim):
    """A result with the given slots (the other fields do not enter ``nearest``)."""
    n = q.shape[0]
    f, b = np.zeros(n), np.zeros(n, dtype=bool)
    return ClosedFormIKResult.of(
        q=q, valid=valid, within_limits=valid, reachable=valid.any(-1),
        reason=np.full(n, ""), distance=f, singular_shoulder=b, singular_elbow=b,
        singular_wrist=sing, cond_shoulder=f, cond_elbow=f, cond_wrist=np.ones((n, 8)),
        qlim=qlim,
    )  # fmt: skip


def test_made_cases():
    qlim = np.radians([[-160, -225, -45, -110, -100, -266], [160, 45, 225, 170, 100, 266]])
    q = np.zeros((5, 8, 6))
    valid = np.ones((5, 8), dtype=bool)
    sing = np.zeros((5, 8), dtype=bool)
    valid[0] = False  # pose 0: no slot valid
    q[1, :, 0] = math.radians(170.0)  # pose 1: theta1 out of its limits in every slot ...
    q[1, 5, 0] = math.radians(-150.0)  # ... but slot 5
    q[2, :, 5] = math.radians(-200.0)  # pose 2: theta6 = -200 or +160, both legal
    q[2, 3, 5] = math.radians(-100.0)
    q[3, :, 1] = 0.5  # pose 3: slots 2 and 6 tied nearest: the first wins
    q[3, 2, 1] = q[3, 6, 1] = 0.25
    q[4, :, 2] = np.nan  # pose 4: NaN in all but slot 7, which is wrist-singular
    q[4, 7] = [0.1, -0.2, 0.3, 0.4, 1.7, 1.0]  # q5 97 deg: cos q5 < 0
    sing[4, 7] = True
    sol = _made(q, valid, sing, qlim)
    ref = np.array([0.0, 0.0, 0.0, 0.5, 0.0, 2.5])
    got, found = check(sol, ref, atol=0.0)
    assert found.tolist() == [False, True, True, True, True]
    assert got[1, 0] == pytest.approx(math.radians(-150.0))
    assert got[2, 5] == pytest.approx(math.radians(160.0))  # +2 pi of -200 deg: nearer 2.5
    assert got[3, 1] == 0.25
    assert got[4, 3] == 0.5 and got[4, 5] == pytest.approx(1.0 + (0.5 - 0.4))  # cos q5 < 0


def test_degrees_and_broadcast(puma):
    X = _poses(puma, 50, 6)
    sol = puma.ik(X)
    ref = np.random.default_rng(7).uniform(-90.0, 90.0, 6)
    q_deg, found = sol.nearest(ref, degrees=True)
    q_rad, found_rad = sol.nearest(np.radians(ref))
    np.testing.assert_array_equal(found, found_rad)
    np.testing.assert_allclose(q_deg, np.degrees(q_rad), rtol=0, atol=1e-12, equal_nan=True)
    refs = np.broadcast_to(np.radians(ref), (3, 50, 6))  # the reference's batch broadcasts
    q3, f3 = sol.nearest(refs)
    assert q3.shape == (3, 50, 6) and f3.shape == (3, 50)
    np.testing.assert_array_equal(q3[1], q_rad)


def test_one_pose_is_the_numpy_path(puma):
    X = _poses(puma, 20, 8)
    batch_q, batch_f = puma.ik(X).nearest(np.zeros(6))
    for i in range(20):
        q, found = puma.ik(X[i]).nearest(np.zeros(6))
        assert isinstance(found, np.bool_) and q.shape == (6,)
        assert found == batch_f[i]
        np.testing.assert_allclose(q, batch_q[i], rtol=0, atol=ATOL, equal_nan=True)


def test_compiled_path_is_taken_for_batches(puma):
    sol = puma.ik(_poses(puma, 10, 9))
    assert res._nearest_compiled(sol, np.zeros(6), (10,)) is not None
    assert res._nearest_compiled(puma.ik(_poses(puma, 1, 9)[0]), np.zeros(6), ()) is None
