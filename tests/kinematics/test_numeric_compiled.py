"""The compiled serial-chain kernels (posekit[fast], ``posekit/_fast/_chain.py``) against the
numpy reference: FK and the three Jacobian frames to a few ulp; numeric IK on the same seeded
targets with the same verified successes, steps, restarts and answers (the restart
configurations are a function of target and restart number: test_numeric_restarts.py),
answers verified again here by the numpy FK; masks, q_ref, unreachable targets (no false
success), iteration bounds, NaN/inf; the dispatch rules (one target never loads numba).

numba is installed by ``make test`` (requirements/test.txt): these tests run, never skip.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import posekit as pk
from fast_helpers import compiled_solver
from posekit import _fast
from posekit.kinematics import Joint, Robot
from posekit.ops import so3

from .conftest import mixed_chain

EPS = np.finfo(np.float64).eps


def _gantry() -> Robot:
    """Three prismatic joints (x, y, z; one unbounded) and a z-y-x wrist, on a tilted base."""
    T = np.eye(4)
    T[:3, 3] = (0.0, 0.0, 0.12)
    base = np.eye(4)
    base[:3, :3] = so3.matrix_from_rotvec(np.array([0.0, 0.0, 0.4]))
    base[:3, 3] = (0.5, -0.2, 0.1)
    return Robot(
        [
            Joint("prismatic", (1, 0, 0), qlim=(-1.0, 1.0)),
            Joint("prismatic", (0, 1, 0)),
            Joint("prismatic", (0, 0, -1), qlim=(-0.8, 0.2)),
            Joint("revolute", (0, 0, 1)),
            Joint("revolute", (0, 1, 0), qlim=(-2.0, 2.0)),
            Joint("revolute", (1, 0, 0), post=T),
        ],
        base=base,
    )


ROBOTS = {
    "puma560": pk.puma560,
    "panda": pk.robots.panda,
    "ur5": pk.robots.ur5,
    "gantry": _gantry,
    "mixed": mixed_chain,
}


compiled = compiled_solver("chain_fk", "chain_solve")  # one element compiled too


def both(fn):
    """``fn()`` on the numpy path and on the compiled path."""
    _fast.disable()
    try:
        ref = fn()
    finally:
        _fast.enable()
    return ref, fn()


def _errors(robot, q, X):
    """Position and rotation errors of ``q`` against ``X``, by the numpy FK (independent)."""
    _fast.disable()
    try:
        F = robot.fk_matrix(q)
    finally:
        _fast.enable()
    pos = np.linalg.norm(F[..., :3, 3] - X[..., :3, 3], axis=-1)
    R = X[..., :3, :3] @ np.swapaxes(F[..., :3, :3], -1, -2)
    return pos, np.linalg.norm(so3.rotvec_from_matrix(R), axis=-1)


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_fk_and_jacobians_equal_numpy(name):
    robot = ROBOTS[name]()
    q = robot.random_q(np.random.default_rng(5), 3000)
    q[0] = 0.0
    q[1] = robot.qlim[0].clip(-10, 10)
    ref, got = both(lambda: robot.fk_matrix(q))
    assert got.shape == ref.shape == (3000, 4, 4)
    assert np.abs(got - ref).max() <= 8 * EPS * max(1.0, np.abs(ref).max())
    for frame in ("base", "base_aligned", "tool"):
        ref, got = both(lambda f=frame: robot.jacobian(q, frame=f))
        assert np.abs(got - ref).max() <= 8 * EPS * max(1.0, np.abs(ref).max()), frame
        (X0, J0), (X1, J1) = both(lambda f=frame: robot.pose_and_jacobian(q[7], frame=f))
        assert np.abs(X1 - X0).max() <= 8 * EPS and np.abs(J1 - J0).max() <= 8 * EPS
    one_ref, one = both(lambda: robot.fk_matrix(q[3]))
    assert one.shape == (4, 4) and np.abs(one - one_ref).max() <= 8 * EPS
    assert np.array_equal(one[3], [0, 0, 0, 1])


def test_fk_nan_rows_take_the_numpy_path():
    robot = pk.robots.panda()
    q = robot.random_q(1, (3000,))
    q[5, 2] = np.nan
    q_in = q.copy()
    ref, got = both(lambda: robot.fk_matrix(q))
    assert np.array_equal(np.isnan(got), np.isnan(ref)) and np.isnan(got[5]).any()
    assert np.allclose(got[~np.isnan(got)], ref[~np.isnan(ref)], rtol=0, atol=1e-15)
    assert np.array_equal(q, q_in, equal_nan=True)  # never modifies the caller's array


def _targets(robot, n, seed):
    return robot.fk_matrix(robot.random_q(np.random.default_rng(seed), n))


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_one_target_same_steps_restarts_and_answers(name):
    """One target: the compiled solver takes the numpy reference's steps, with the same
    random restarts (``restart_q(robot, key, 0, r)`` on both paths)."""
    robot = ROBOTS[name]()
    mask = "position" if name == "mixed" else None
    q0 = robot.configurations.get("qr")
    for X in _targets(robot, 12, 3):
        ref, got = both(lambda X=X: robot.ik_numeric(X, q0=q0, mask=mask, tol=1e-9, rng=4))
        assert bool(got.success) == bool(ref.success) and got.reason == ref.reason
        assert got.iterations == ref.iterations and got.restarts == ref.restarts
        assert np.abs(got.q - ref.q).max() <= 1e-6
        if got.success:
            pos, ang = _errors(robot, got.q, X)
            assert pos <= 1e-9 and (mask is not None or ang <= 1e-9)
            assert robot.within_limits(got.q)


@pytest.mark.parametrize("name", ["panda", "puma560", "ur5", "gantry"])
def test_batch_same_verified_successes(name):
    robot = ROBOTS[name]()
    X = _targets(robot, 300, 8)
    ref, got = both(lambda: robot.ik_numeric(X, tol=1e-9, rng=5))
    assert got.success.mean() >= 0.99 and ref.success.mean() >= 0.99
    assert np.array_equal(got.success, ref.success)
    pos, ang = _errors(robot, got.q, X)
    s = got.success
    assert (pos[s] <= 1e-9).all() and (ang[s] <= 1e-9).all()
    assert np.allclose(got.pos_error, pos, rtol=0, atol=1e-12)
    assert robot.within_limits(got.q).all()
    assert (got.iterations <= (got.restarts + 1) * 30).all()  # iteration bound
    assert (got.restarts == 0).mean() > 0.1 and (got.restarts > 0).any()
    assert np.array_equal(got.restarts[s], ref.restarts[s])  # the same restarts, in parallel
    assert np.array_equal(got.iterations[s], ref.iterations[s])  # rounds or in turn
    assert np.abs(got.q - ref.q)[s].max() <= (1e-6 if robot.n > 6 else 1e-10)  # self-motion


def test_panda_accuracy_requirements_compiled():
    """#12: >= 99.5 % verified at 1e-9 on 1,000 Panda targets from qz, no false success on
    1,000 unreachable ones (beyond the shoulder's reach but within the base bound)."""
    panda = pk.robots.panda()
    q = panda.random_q(np.random.default_rng(20261217), 1000)
    X = panda.fk_matrix(q)
    res = panda.ik_numeric(X, q0=panda.qz, tol=1e-9, rng=1)
    assert res.success.mean() >= 0.995, res.success.mean()
    pos, ang = _errors(panda, res.q, X)
    assert (pos[res.success] <= 1e-9).all() and (ang[res.success] <= 1e-9).all()
    rng = np.random.default_rng(7)
    u = rng.standard_normal((1000, 3))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    Y = np.broadcast_to(np.eye(4), (1000, 4, 4)).copy()
    Y[:, :3, :3] = so3.matrix_from_rotvec(rng.uniform(-1, 1, (1000, 3)))
    Y[:, :3, 3] = [0, 0, 0.333] + u * rng.uniform(0.87, 1.0, (1000, 1))
    far = panda.ik_numeric(Y, q0=panda.qz, tol=1e-9, restarts=3, rng=2)
    assert not far.success.any() and set(far.reason) <= {"beyond_reach", "not_converged"}
    assert (far.restarts[far.reason == "not_converged"] == 3).all()
    assert (far.iterations <= 4 * 30).all()


def test_masks_q_ref_and_bad_values():
    panda = pk.robots.panda()
    X = _targets(panda, 150, 21)
    (ref, got) = both(lambda: panda.ik_numeric(X, q0=panda.qr, mask="position", tol=1e-9, rng=0))
    assert got.success.all() and ref.success.all()
    pos, _ = _errors(panda, got.q, X)
    assert (pos <= 1e-9).all()
    q_ref = panda.qr + 0.3
    ref, got = both(lambda: panda.ik_numeric(X[:40], q0=panda.qr, q_ref=q_ref, tol=1e-9, rng=0))
    assert np.array_equal(got.success, ref.success) and got.success.mean() > 0.95
    assert np.abs(got.q - ref.q)[got.restarts == 0].max() <= 1e-6
    bad = X[:4].copy()
    bad[0, 0, 3], bad[1, 2, 2], bad[2, 1, 3] = np.nan, np.inf, 1e300
    bad_in = bad.copy()
    ref, got = both(lambda: panda.ik_numeric(bad, q0=panda.qr, tol=1e-9, rng=0))
    assert list(got.reason) == list(ref.reason) == ["not_finite", "not_finite", "beyond_reach", ""]
    assert np.isnan(got.q[:2]).all() and np.isfinite(got.q[2:]).all()
    assert np.array_equal(bad, bad_in, equal_nan=True)
    one = panda.ik_numeric(bad[1], q0=panda.qr, tol=1e-9)
    assert one.reason == "not_finite" and np.isnan(one.pos_error) and not one.success


def _run(code, **env):
    full = {k: v for k, v in os.environ.items() if k != "POSEKIT_NO_COMPILE"} | env
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=full)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def test_one_element_waits_for_a_batch_to_run_the_kernel():
    """Loaded but not yet run in this process (compile or disk-cache load): one element keeps
    to numpy and never pays that first cost; after a batch has run, it uses the kernel."""
    code = (
        "import numpy as np, posekit as pk; from posekit import _fast;"
        "from posekit.kinematics.chain import _ready; _fast.load(); r = pk.robots.panda();"
        "r.ik_numeric(r.fk_matrix(r.qr), q0=r.qr); r.fk_matrix(r.qr);"
        "a = (_ready('chain_fk'), _ready('chain_solve'));"
        "r.ik_numeric(r.fk_matrix(r.random_q(0, 130)), q0=r.qr, restarts=0);"
        "print(a, (_ready('chain_fk'), _ready('chain_solve')))"
    )
    assert _run(code) == "(False, False) (True, True)"


def test_one_target_never_loads_numba_and_a_large_batch_does():
    setup = (
        "import sys, numpy as np, posekit as pk; r = pk.robots.panda();"
        "X = r.fk_matrix(r.random_q(0, 200));"
    )
    loaded = "print('numba' in sys.modules, pk._fast._KERNELS is not None)"
    one = "s = r.ik_numeric(X[0], q0=r.qr, tol=1e-9); r.fk_matrix(r.qr); r.jacobian(r.qr);"
    assert _run(setup + one + loaded) == "False False"
    batch = "s = r.ik_numeric(X, q0=r.qr, tol=1e-9);"
    assert _run(setup + batch + loaded) == "True True"
    assert _run(setup + batch + loaded, POSEKIT_NO_COMPILE="1") == "False False"
