"""The Puma 560 and UR closed forms on their three paths, held equal: the numpy batch kernels
(the reference), the plain-float formulas of kinematics/_closed_form.py run as Python for one
pose, and the same formulas compiled by numba for batches (posekit[fast]).

Equal means: q to Q_TOL modulo 2 pi (a joint at +-pi may come out as -pi on another path), the
lengths and conditions to ATOL, and the same valid / within / singular masks and reasons, on
random poses and on the singular and boundary cases: wrist s5 = 0, shoulder r = 0,
elbow at full reach, unreachable (beyond, inside the shoulder cylinder), NaN/inf targets,
q_ref none / per pose / broadcast, joint limits at +-pi.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import posekit as pk
from fast_helpers import compiled_on
from posekit import _fast
from posekit.kinematics import ClosedFormIKResult, robots
from posekit.kinematics.dh import DHLink
from posekit.kinematics.puma560 import Puma560
from posekit.kinematics.ur import UR

from .test_ur import WRIST_CASES, wrist_singular_q

#: The lengths and conditions (<= 1.5 m): 4e-15 measured on AVX2; 6.6e-14 (2.6e-13) with each
#: of numpy's atan2/arccos results moved by 1 (2) ulp, as on AVX-512 (below).
ATOL = 1e-12
#: rad. The paths differ in the last bits of atan2/arccos/hypot: numpy's and the C library's
#: agree on AVX2 (measured there: 4e-15), but on x86 with AVX-512 numpy's float64 arctan2 and
#: arccos are SVML kernels (within 1 ulp of the correctly rounded value, as glibc's: numpy's
#: umath-validation-set-*.csv), and the chain amplifies a 1-ulp change near the wrist and
#: shoulder singularities: up to 3.2e-14 with each numpy result moved by 1 ulp, 1e-12 by
#: 2 ulp (tests/simd_sim.py).
Q_TOL = 1e-11
FIELDS = [f.name for f in dataclasses.fields(ClosedFormIKResult)]


compiled = compiled_on()  # both paths compared, whatever POSEKIT_NO_COMPILE says


def _numpy(r, X, q_ref=None):
    _fast.disable()
    try:
        return r.ik(X, q_ref=q_ref)
    finally:
        _fast.enable()


def _compiled(r, X, q_ref=None):
    assert _fast.kernel("closed_form") is not None
    return r.ik(X, q_ref=q_ref)


def _one_by_one(r, X, q_ref=None):
    """Each pose alone (the Python float path), stacked like a batch result."""
    n = X.shape[0]
    refs = [None] * n if q_ref is None else np.broadcast_to(q_ref, (n, 6))
    out = [r.ik(X[i], q_ref=refs[i]) for i in range(n)]
    for res in out:
        assert isinstance(res.reachable, np.bool_) and isinstance(res.reason, str)
        assert isinstance(res.distance, np.float64) and res.q.shape == (8, 6)
    return {f: np.stack([np.asarray(getattr(o, f)) for o in out]) for f in FIELDS if f != "qlim"}


def _assert_q(x, y, where=""):
    """Joint angles: the same NaNs, elsewhere equal to Q_TOL modulo 2 pi."""
    assert np.array_equal(np.isnan(x), np.isnan(y)), where
    d = np.abs(np.remainder(x - y + np.pi, 2 * np.pi) - np.pi)  # -pi and pi: the same angle
    assert np.nanmax(d, initial=0.0) <= Q_TOL, (where, np.nanmax(d, initial=0.0))


def _assert_equal(a, b, where, loose=None, robot=None):
    """Field by field; on the poses ``loose`` (a wrist within 1e-12 of singular: theta4 and theta6
    alone are ill-conditioned there, a 1-ulp change of one atan2 moves them by up to 0.06 rad)
    the joint angles are held to the pose they reach instead."""
    if loose is not None:
        qa, qb = (np.asarray(c["q"] if isinstance(c, dict) else c.q)[loose] for c in (a, b))
        assert np.array_equal(np.isnan(qa), np.isnan(qb)), where
        ok = ~np.isnan(qa).any(axis=-1)
        Fa, Fb = (robot.fk_matrix(np.where(ok[..., None], c, 0.0)) for c in (qa, qb))
        assert np.abs(Fa - Fb)[ok].max(initial=0.0) <= 1e-12, where
        a, b = ({f: np.asarray(c[f] if isinstance(c, dict) else getattr(c, f))[~loose]
                 for f in FIELDS if f != "qlim"} for c in (a, b))  # fmt: skip
    for f in FIELDS:
        if f == "qlim":
            continue
        x = np.asarray(a[f] if isinstance(a, dict) else getattr(a, f))
        y = np.asarray(b[f] if isinstance(b, dict) else getattr(b, f))
        assert x.shape == y.shape, (where, f, x.shape, y.shape)
        if f == "q":
            _assert_q(x, y, where)
        elif x.dtype.kind == "f":
            np.testing.assert_allclose(
                x, y, rtol=0, atol=ATOL, equal_nan=True, err_msg=f"{where} {f}"
            )
        else:
            np.testing.assert_array_equal(x, y, err_msg=f"{where} {f}")


def _three_paths(r, X, q_ref=None, loose=None):
    X0 = X.copy()
    ref0 = None if q_ref is None else np.array(q_ref, copy=True)
    ref = _numpy(r, X, q_ref)
    _assert_equal(ref, _compiled(r, X, q_ref), "compiled", loose, r)
    _assert_equal(ref, _one_by_one(r, X, q_ref), "one pose", loose, r)
    np.testing.assert_array_equal(X, X0)  # inputs never modified
    if q_ref is not None:
        np.testing.assert_array_equal(q_ref, ref0)
    return ref


def _ur_pi():
    """A UR5 whose joint limits are +-pi: wrapping at the boundary of the principal range."""
    u = robots.ur5()
    h = math.pi / 2
    rows = [(h, 0.0, u.d1), (0.0, u.a2, 0.0), (0.0, u.a3, 0.0), (h, 0.0, u.d4), (-h, 0.0, u.d5),
            (0.0, 0.0, u.d6)]  # fmt: skip
    return UR([DHLink(al, a, d, qlim=(-math.pi, math.pi)) for al, a, d in rows], name="UR5 pi")


ROBOTS = {"puma560": robots.puma560, "ur5": robots.ur5, "ur10": robots.ur10, "ur5_pi": _ur_pi}


def _shoulder_radius(r):
    return r.d2 if isinstance(r, Puma560) else r.d4


def _edge_poses(r, rng):
    """Singular and boundary poses (4x4 arrays): wrist, shoulder, elbow, unreachable, NaN/inf."""
    q = r.random_q(rng, 6)
    q[0, 4:] = 0.0  # wrist singular: theta5 = 0 (and theta6 = 0, the free joint's default)
    q[1, 4] = math.pi if r.qlim[1, 4] >= math.pi else 0.0
    q[2, 2] = 0.0 if isinstance(r, UR) else math.pi / 2  # elbow at full reach (UR) / qd-like
    q[3] = np.clip([math.pi, -math.pi, math.pi, math.pi, -math.pi, math.pi], *r.qlim)  # +-pi
    X = list(r.fk_matrix(q))
    if isinstance(r, Puma560):
        X += [r.fk_matrix(r.qd), r.fk_matrix(r.qz)]
    d6 = r.d6
    for k in range(3):  # shoulder r = 0 (wrist centre on the cylinder), full reach, beyond, inside
        T = r.fk_matrix(r.random_q(rng))
        pw = T[:3, 3] - d6 * T[:3, 2]
        for kind in ("cylinder", "inside", "beyond", "reach"):
            p = pw.copy()
            if kind == "cylinder":
                p[:2] *= _shoulder_radius(r) / np.hypot(*p[:2])
            elif kind == "inside":
                p[:2] *= 0.5 * abs(_shoulder_radius(r)) / np.hypot(*p[:2])
            elif kind == "beyond":
                p *= 3.0 + k
            elif isinstance(r, Puma560):
                p *= math.sqrt(r.d2**2 + (r.a2 + r.d4) ** 2) / np.linalg.norm(p)
            else:
                continue
            Y = T.copy()
            Y[:3, 3] = p + d6 * T[:3, 2]
            X.append(Y)
    bad = np.stack([X[0]] * 4)
    bad[0, 0, 0], bad[1, 1, 3], bad[2, 2, 3], bad[3, 0, 2] = np.nan, np.inf, -np.inf, np.nan
    return np.concatenate([np.stack(X), bad])


@pytest.mark.parametrize("name", list(ROBOTS))
def test_random_poses_three_paths_equal(name):
    r = ROBOTS[name]()
    rng = np.random.default_rng(2026)
    q = rng.uniform(r.qlim[0], r.qlim[1], (400, 6))
    X = r.fk_matrix(q)
    X[:40, :3, 3] *= rng.uniform(0.0, 3.0, (40, 1))  # some beyond reach or inside the cylinder
    res = _three_paths(r, X)
    assert res.reachable[40:].all() and (res.reason[40:] == "").all()
    reasons = set(res.reason[:40].tolist())
    assert reasons & {"beyond_reach", "inside_shoulder_cylinder"}
    # the compiled branches are exact (every within-limit slot reproduces its pose)
    Q = _compiled(r, X).q
    ok = res.valid
    F = r.fk_matrix(np.where(ok[..., None], Q, 0.0))
    assert np.abs(F - X[:, None])[ok].max() <= 1e-12


@pytest.mark.parametrize("name", list(ROBOTS))
def test_singular_and_boundary_poses_three_paths_equal(name):
    r = ROBOTS[name]()
    X = _edge_poses(r, np.random.default_rng(5))
    res = _three_paths(r, X)
    assert set(res.reason[-4:].tolist()) == {"not_finite"}
    assert np.isnan(res.q[-4:]).all() and not res.within_limits[-4:].any()
    assert res.singular_wrist[0].any()  # theta5 = 0
    assert res.singular_shoulder.any() and not np.all(res.reachable)
    if isinstance(r, UR):
        assert res.singular_elbow.any()
    else:
        assert res.singular_elbow.any() and "beyond_reach" in set(res.reason.tolist())


@pytest.mark.parametrize("name", list(ROBOTS))
def test_q_ref_per_pose_broadcast_and_singular_three_paths_equal(name):
    r = ROBOTS[name]()
    rng = np.random.default_rng(9)
    X = np.concatenate([r.fk_matrix(r.random_q(rng, 50)), _edge_poses(r, rng)])
    per_pose = rng.uniform(-7.0, 7.0, (X.shape[0], 6))  # outside the limits too: wrapped in
    _three_paths(r, X, per_pose)
    one = _three_paths(r, X, np.array([3.0, -3.0, 3.0, -3.0, 3.0, -3.0]))
    # the singular wrist takes its free joint from q_ref (theta4 Puma, clipped; theta6 UR)
    j = 5 if isinstance(r, UR) else 3
    sing = (one.singular_wrist & one.within_limits)[:, 0::2]  # W = 0 (Puma: flip = theta4 + pi)
    assert sing.any()
    want = float(np.clip(-3.0, r.qlim[0, j], r.qlim[1, j]))  # q_ref[j] = -3 for both
    np.testing.assert_allclose(one.q[:, 0::2][sing][:, j], want, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["puma560", "ur5"])
def test_one_pose_against_a_batch_of_references(name):
    """X (4, 4) with q_ref (5, 6): the batch path (compiled and numpy) over the references."""
    r = ROBOTS[name]()
    rng = np.random.default_rng(3)
    X = r.fk_matrix(r.random_q(rng))
    refs = rng.uniform(-3.0, 3.0, (5, 6))
    a, b = _numpy(r, X, refs), _compiled(r, X, refs)
    _assert_equal(a, b, "compiled")
    assert a.q.shape == (5, 8, 6) and a.reachable.shape == (5,)
    for i in range(5):
        one = r.ik(X, q_ref=refs[i])
        _assert_q(one.q, a.q[i], "one pose")
        np.testing.assert_array_equal(one.within_limits, a.within_limits[i])


@pytest.mark.parametrize("name", ["puma560", "ur5"])
def test_compiled_batch_shapes_and_small_batches(name):
    r = ROBOTS[name]()
    rng = np.random.default_rng(11)
    X = r.fk_matrix(r.random_q(rng, 24)).reshape(2, 3, 4, 4, 4)
    a, b = _numpy(r, X), _compiled(r, X)
    _assert_equal(a, b, "compiled (2, 3, 4)")
    assert b.q.shape == (2, 3, 4, 8, 6) and b.reason.shape == (2, 3, 4)
    assert b.reason.dtype == a.reason.dtype
    empty = np.zeros((0, 4, 4))
    assert _compiled(r, empty).q.shape == (0, 8, 6)
    one = _compiled(r, X[:1, 0, 0])  # a batch of one pose
    _assert_equal(_numpy(r, X[:1, 0, 0]), one, "batch of one")


def test_se3_and_tool_base_targets_on_the_float_path():
    r = robots.puma560(tool=pk.SE3.from_translation([0.0, 0.0, 0.1]))
    q = np.array([0.3, -0.8, 1.9, 0.4, 0.7, -1.1])
    X = r.fk(q)
    one = r.ik(X)
    _assert_equal(
        _numpy(r, X.as_matrix()[None]),
        {f: np.asarray(getattr(one, f))[None] for f in FIELDS},
        "tool",
    )
    d = np.abs(np.angle(np.exp(1j * (one.q - q)))).max(axis=-1)
    assert d[one.within_limits].min() <= 1e-9


def test_result_constructor_checks_its_fields():
    res = robots.ur5().ik(robots.ur5().fk_matrix(np.zeros(6)))
    kw = {f: getattr(res, f) for f in FIELDS}
    again = ClosedFormIKResult.of(**kw)
    assert all(getattr(again, f) is kw[f] for f in FIELDS)
    with pytest.raises(dataclasses.FrozenInstanceError):
        again.q = None  # type: ignore[misc]
    del kw["q"]
    with pytest.raises(TypeError, match="expected the fields"):
        ClosedFormIKResult.of(**kw)


def _circle_misses(r, q):
    """Poses with theta5 = 0 whose wrist centre moved 2 m away from o1 in the plane normal to
    z1 (o5 . z1 and the tool axis kept): the self-motion's circle misses the annulus."""
    X = r.fk_matrix(q)
    X01 = r.fk_all(q)[0].as_matrix()
    o1, z1 = X01[:, :3, 3], X01[:, :3, 2]
    v = X[:, :3, 3] - r.d6 * X[:, :3, 2] - o1
    v -= np.sum(v * z1, axis=-1, keepdims=True) * z1
    X[:, :3, 3] += 2.0 * v / np.linalg.norm(v, axis=-1, keepdims=True)
    return X


@pytest.mark.parametrize("name", ["ur5", "ur10", "ur5_pi"])
def test_singular_wrist_free_theta6_three_paths_equal(name):
    r = ROBOTS[name]()
    qs = [wrist_singular_q(r, th5, 60, 13 + k) for k, th5 in enumerate(WRIST_CASES)]
    q = np.concatenate(qs)
    q = np.clip(q, *r.qlim)  # ur5_pi: theta3 = pi + ... folded back into the limits
    X = r.fk_matrix(q)
    rng = np.random.default_rng(21)
    moved = q.copy()
    moved[:, 5] += rng.uniform(-np.pi, np.pi, len(q))  # often a theta6 whose arm misses
    loose = np.repeat([th5 not in (0.0, np.pi, -np.pi) for th5 in WRIST_CASES], 60)
    plain = _three_paths(r, X, loose=loose)
    _three_paths(r, X, q, loose=loose)
    res = _three_paths(r, X, moved, loose=loose)
    assert plain.reachable.all() and res.reachable.all()
    assert res.singular_elbow.any() and plain.singular_elbow.any()  # pushed onto the edge
    far = _three_paths(r, _circle_misses(r, q[:60]))
    assert not far.reachable.any() and set(far.reason.tolist()) == {"beyond_reach"}
