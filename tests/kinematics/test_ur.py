"""The UR closed form: 8 branches verified by FK, the original among them, singular poses exact."""

from __future__ import annotations

import numpy as np
import pytest

import posekit as pk
from posekit.kinematics import ClosedFormIKResult, robots

from .peers import URDF, Pin


def _angle(d: np.ndarray) -> np.ndarray:
    return np.abs(np.angle(np.exp(1j * d)))


@pytest.mark.parametrize("make", [robots.ur5, robots.ur10])
def test_10000_configurations_every_branch_exact_and_the_original_found(make):
    r = make()
    q = r.random_q(np.random.default_rng(17), 10_000)
    X = r.fk_matrix(q)
    res = r.ik(X)
    assert isinstance(res, ClosedFormIKResult) and res.q.shape == (10_000, 8, 6)
    assert res.reachable.all() and (res.reason == "").all()
    F = r.fk_matrix(np.where(res.valid[..., None], res.q, 0.0))
    err = np.abs(F - X[:, None]).max(axis=(-2, -1))
    assert err[res.valid].max() <= 1e-12
    assert np.isnan(res.q[~res.valid]).all()
    found = np.nanmin(_angle(res.q - q[:, None, :]).max(axis=-1), axis=-1)
    assert (found <= 1e-9).all(), found.max()
    assert res.valid.sum(axis=-1).min() >= 2  # the original's branch and its wrist flip
    # the branch labels: W by the sign of theta5, E by the sign of theta3
    v = res.valid
    assert (res.q[:, 0::2, 4][v[:, 0::2]] >= 0).all() and (res.q[:, 1::2, 4][v[:, 1::2]] <= 0).all()
    assert (np.sin(res.q[:, [0, 1, 4, 5], 2])[v[:, [0, 1, 4, 5]]] >= -1e-15).all()


def test_against_pinocchio_on_the_urdf():
    """Every branch of ur5().ik also reaches the pose in example-robot-data's URDF (pinocchio)."""
    r, peer = robots.ur5(), Pin(URDF["ur5"])
    q = r.random_q(3, 20)
    res = r.ik(r.fk_matrix(q))
    for k in range(20):
        target = peer.fk(q[k], "tool0", "base")
        for b in np.flatnonzero(res.valid[k]):
            assert np.abs(peer.fk(res.q[k, b], "tool0", "base") - target).max() <= 5e-11


@pytest.mark.parametrize(
    ("q", "flag"),
    [
        ([0.3, -1.0, 1.2, 0.4, 0.0, 0.2], "wrist"),  # theta5 = 0: axes 4 and 6 parallel
        ([0.3, -np.pi / 2, 0.0, np.pi / 2, 0.7, 0.2], "shoulder"),  # o5 on the d4 cylinder
        ([0.3, -0.8, 0.0, 0.5, 0.7, 0.2], "elbow"),  # theta3 = 0: stretched
    ],
)
def test_singular_poses_keep_finite_exact_branches(q, flag):
    r = robots.ur5()
    X = r.fk_matrix(q)
    res = r.ik(X, q_ref=q)
    assert res.reachable and np.isfinite(res.q[res.valid]).all()
    F = r.fk_matrix(res.q[res.valid])
    assert np.abs(F - X).max() <= 1e-12
    assert bool(getattr(res, f"singular_{flag}") if flag != "wrist" else res.singular_wrist.any())
    best, found = res.nearest(q)
    assert found and np.abs(r.fk_matrix(best) - X).max() <= 1e-12


def test_unreachable_and_not_finite():
    r = robots.ur5()
    X = np.eye(4)
    X[:3, 3] = [3.0, 0.0, 0.5]
    assert r.ik(X).reason == "beyond_reach" and not r.ik(X).reachable and r.ik(X).distance > 1.0
    X[:3, 3] = [0.0, 0.0, 0.3]  # o5 on the base axis: inside the d4 cylinder
    X[:3, :3] = np.diag([1.0, -1.0, -1.0])
    assert r.ik(X).reason == "inside_shoulder_cylinder"
    bad = np.full((4, 4), np.nan)
    assert r.ik(bad).reason == "not_finite"
    batch = r.ik(np.stack([r.fk_matrix(r.qr), bad]))
    assert batch.reason.tolist() == ["", "not_finite"]
    assert isinstance(pk.robots.ur10(), pk.robots.UR)


# -- the singular wrist: theta6 trades against theta234, so it must be one whose planar arm reaches

WRIST_CASES = [0.0, np.pi, -np.pi, 1e-12, -1e-12, np.pi - 1e-12]


def wrist_singular_q(r, th5: float, n: int, seed: int) -> np.ndarray:
    """Random configurations with ``theta5 = th5``; a third of them stretched (theta3 near 0)
    and a third folded (theta3 near +-pi), where the circle of the self-motion leaves the
    annulus the planar arm reaches."""
    rng = np.random.default_rng(seed)
    q = r.random_q(rng, n)
    q[:, 4] = th5
    k = n // 3
    q[:k, 2] = rng.uniform(-0.3, 0.3, k)
    q[k : 2 * k, 2] = np.pi + rng.uniform(-0.25, 0.25, k)
    return q


def self_motion_reach(r, q: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """``(n, m)``: does the planar arm reach when theta6 of ``q (n, 6)`` moves by ``delta (m,)``
    along the singular wrist's self-motion? Independent geometry from FK: the wrist centre o5
    stays, z4 turns about z1 by ``-sign(cos theta5) delta``, the arm's end ``o3`` follows as
    ``o3 + d5 (z4 - z4')``; it is reachable iff ``|o3' - o1|`` lies in the annulus."""
    frames = [X.as_matrix() for X in r.fk_all(q)]
    o1, z1 = frames[0][:, :3, 3], frames[0][:, :3, 2]
    o3, z4 = frames[2][:, :3, 3], frames[3][:, :3, 2]
    ang = -np.sign(np.cos(q[:, 4]))[:, None] * delta  # (n, m)
    c, s = np.cos(ang)[..., None], np.sin(ang)[..., None]
    zc = np.cross(z1, z4)[:, None]  # Rodrigues, z4 perpendicular to z1
    z4r = z4[:, None] * c + zc * s
    end = o3[:, None] + r.d5 * (z4[:, None] - z4r) - o1[:, None]
    rho = np.linalg.norm(end, axis=-1)
    lo, hi = abs(abs(r.a2) - abs(r.a3)), abs(r.a2) + abs(r.a3)
    return (rho >= lo) & (rho <= hi)


def _shoulder_slots(res, q):
    """Slot index 0 or 1 of the original shoulder (theta1 as the original's)."""
    d = np.where(res.valid, _angle(res.q[..., 0] - q[:, None, 0]), np.inf)
    return np.argmin(d, axis=-1) // 4


@pytest.mark.parametrize("make", [robots.ur5, robots.ur10])
@pytest.mark.parametrize("th5", WRIST_CASES)
@pytest.mark.parametrize("ref", ["none", "original", "unreachable"])
def test_singular_wrist_the_original_shoulder_reaches(make, th5, ref):
    r = make()
    q = wrist_singular_q(r, th5, 150, 41)
    X = r.fk_matrix(q)
    delta = np.linspace(-np.pi, np.pi, 20_001)
    step = delta[1] - delta[0]
    ok = self_motion_reach(r, q, delta)
    assert ok[:, 10_000].all()  # the original itself reaches
    q_ref = None if ref == "none" else q.copy()
    if ref == "unreachable":  # theta6 moved (at random) to where the planar arm misses
        keep = (~ok).any(axis=-1)
        assert keep.sum() >= 50
        q, X, ok, q_ref = q[keep], X[keep], ok[keep], q_ref[keep]
        rng = np.random.default_rng(7)
        q_ref[:, 5] += [delta[rng.choice(np.flatnonzero(~row))] for row in ok]
    res = r.ik(X, q_ref=q_ref)
    F = r.fk_matrix(np.where(res.valid[..., None], res.q, 0.0))
    assert np.abs(F - X[:, None]).max(axis=(-2, -1))[res.valid].max() <= 1e-12
    S = _shoulder_slots(res, q)
    mine = np.stack([res.valid[k, 4 * s : 4 * s + 4] for k, s in enumerate(S)])
    exact = abs(np.sin(th5)) < 1e-13
    # the original shoulder: both elbows of the original's wrist (at s5 = 0 both wrists, equal)
    assert mine.all() if exact else mine[:, int(th5 < 0) :: 2].all()
    dist = np.where(res.valid, _angle(res.q - q[:, None, :]).max(axis=-1), np.inf)
    if ref == "original" and exact:  # the original itself
        assert dist.min(axis=-1).max() <= 1e-9
    elif ref == "original":  # 1e-12 off: theta6 alone is ill-conditioned (rounding / s5),
        best = res.q[np.arange(len(q)), np.argmin(dist, axis=-1)]  # theta1, theta5 and
        sg = np.sign(np.cos(th5))  # theta234 + sign(c5) theta6 are not, and a branch has them
        for got, want in ((best[:, 0], q[:, 0]), (best[:, 4], q[:, 4]),
                          (best[:, 1:4].sum(-1) + sg * best[:, 5], q[:, 1:4].sum(-1) + sg * q[:, 5])):  # fmt: skip
            assert _angle(got - want).max() <= 1e-9
    if ref == "unreachable" and exact:  # the nearest theta6 that reaches: on the annulus edge
        got = np.stack([res.q[k, 4 * s, 5] for k, s in enumerate(S)])
        moved = _angle(got - q_ref[:, 5])
        d0 = np.angle(np.exp(1j * (q_ref[:, 5] - q[:, 5])))  # the reference's delta
        near = np.min(np.where(ok, np.abs(np.angle(np.exp(1j * (delta - d0[:, None])))), 9), -1)
        assert (moved <= near + 1e-9).all() and (moved >= near - step - 1e-9).all()
        assert res.singular_elbow.all()


@pytest.mark.parametrize("compiled", [False, True])
def test_ur_results_carry_ur_branch_labels_that_match_the_angles(compiled):
    # regression: UR branches were labelled with the Puma's words (r+ up noflip) on the CLI
    import posekit._fast as fast
    from posekit.kinematics import URIKResult
    from posekit.kinematics.results import BRANCHES, UR_BRANCHES

    r = robots.ur5()
    q = r.random_q(np.random.default_rng(23), 300)
    X = r.fk_matrix(q)
    was = fast.available()
    (fast.enable if compiled else fast.disable)()
    try:
        results = [r.ik(X), r.ik(X[0]), pk.puma560().ik(np.eye(4))]
    finally:
        (fast.enable if was else fast.disable)()
    batch, one, puma = results
    assert type(batch) is URIKResult and type(one) is URIKResult
    assert type(puma) is ClosedFormIKResult and puma.branches == BRANCHES
    assert batch.branches == one.branches == UR_BRANCHES and len(set(UR_BRANCHES)) == 8
    # one pose (Python floats, libm) against the batch (numpy: SVML atan2/arccos on AVX-512)
    np.testing.assert_allclose(one.q, batch.q[0], rtol=0, atol=1e-11)
    for b, label in enumerate(UR_BRANCHES):
        _, elbow, wrist = label.split()
        qb = batch.q[batch.valid[:, b], b]
        s3, s5 = np.sin(qb[:, 2]), np.sin(qb[:, 4])
        clear = (np.abs(s3) > 1e-9) & (np.abs(s5) > 1e-9)  # signs of round-off zeros excluded
        assert clear.sum() > 100
        assert np.all((s3[clear] > 0) == (elbow == "sin3+"))
        assert np.all((s5[clear] > 0) == (wrist == "sin5+"))
