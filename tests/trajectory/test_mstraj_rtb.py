"""``mstraj`` against roboticstoolbox's ``mstraj``, sample by sample (same via points, dt, tacc,
segment times).

The two build the same straight segments through the same via-point times but blend
differently (documented in docs/motion.md):

- interior via points: posekit's blend is Craig's parabola (constant acceleration over
  ``tacc``), RTB's a quintic with the same end positions and velocities and zero end
  accelerations. With ``u`` the fraction of the blend elapsed and ``Δv`` the velocity change,
  ``q_posekit − q_rtb = Δv tacc u²(1 − u)²/2`` exactly (derived below), 0 on the lines;
- the first and last via points: RTB reaches the first segment's line at ``tacc/2`` with a
  half quintic blend from rest (its speed peaks at 1.512× the cruise speed, beyond ``qdmax``);
  posekit centres a full parabolic blend on the end points (``tacc`` longer, never faster
  than ``qdmax``);
- timing with ``qdmax``: RTB adds the blend time to each segment (``tacc/2`` to the first,
  ``tacc`` to the others, at least ``2 tacc``); posekit's segments last what the slowest
  joint needs at ``qdmax`` (at least ``tacc``). Fed RTB's segment times, posekit follows RTB.
- sampling: RTB's row ``r`` holds the motion at ``(r + 1) dt`` after the first via point (its
  ``t`` starts at 0 for that row); posekit's sample ``j`` is at ``j dt`` and reaches the first
  via point at ``tacc/2``.
"""

import numpy as np
import pytest
import roboticstoolbox as rtb

from posekit.trajectory import mstraj


def blend_gap(u):
    """Parabola minus quintic in units of ``Δv tacc``, both from ``y(0) = y'(0) = 0`` to
    ``y(1) = 1/2``, ``y'(1) = 1``: the parabola is ``u²/2``; the quintic with ``y'' = 0`` at both
    ends has (Corke's jtraj coefficients for Δ = 1/2, v0 = 0, v1 = 1) C = 1, B = −1/2, A = 0,
    i.e. ``u³ − u⁴/2``; the difference is ``u²(1 − u)²/2`` (largest, 1/32, mid-blend)."""
    return u * u * (1.0 - u) ** 2 / 2.0


def cases(rng):
    for n, m in ((1, 2), (3, 4), (6, 5)):
        via = np.cumsum(rng.uniform(-1.5, 1.5, (m, n)), axis=0)
        dt = rng.choice([0.01, 0.02, 0.05])
        tacc = 2 * dt * rng.integers(2, 8)  # a whole, even number of steps: tacc/2 on the grid
        yield via, float(dt), float(tacc), {"qdmax": rng.uniform(0.5, 2.0, n)}
        tseg = 2 * tacc + dt * rng.integers(0, 80, m - 1)
        yield via, float(dt), float(tacc), {"tsegment": tseg}


def compare(via, dt, tacc, kw):
    """RTB's mstraj and posekit's fed RTB's segment times, on RTB's samples."""
    theirs = rtb.mstraj(via, dt, tacc, **kw)
    seg = np.array([info.segtime for info in theirs.info[:-1]])
    ours = mstraj(via, dt, tacc, tsegment=seg)
    h = tacc / 2
    c = (np.arange(len(theirs.q)) + 1) * dt  # RTB's row times after the first via point
    j = np.rint((c + h) / dt).astype(int)  # the same instants in posekit's samples
    knots = np.concatenate([[0.0], np.cumsum(seg)])  # via-point times on RTB's clock
    v = np.vstack(
        [np.zeros(via.shape[1]), np.diff(via, axis=0) / seg[:, None], np.zeros(via.shape[1])]
    )
    gap, gap_d, gap_dd = np.zeros((3, *theirs.q.shape))
    # blend edges, where q̈ jumps: either side's value is right (a round-off decides)
    jumps = np.isclose(c[:, None], [h, knots[-1] - h], rtol=0, atol=1e-9 * dt).any(axis=1)
    for k in range(1, len(knots) - 1):  # interior via points
        u = (c - (knots[k] - h)) / tacc
        jumps |= np.isclose(u, 0.0, atol=1e-9) | np.isclose(u, 1.0, atol=1e-9)
        inside = (u > 0) & (u < 1)
        dv, ui = v[k + 1] - v[k], u[inside][:, None]
        gap[inside] = dv * tacc * blend_gap(ui)
        gap_d[inside] = dv * ui * (1 - ui) * (1 - 2 * ui)  # d/dt of the gap
        gap_dd[inside] = dv / tacc * (1 - 6 * ui + 6 * ui * ui)
    ends = (c < h - 1e-9 * dt) | (c > knots[-1] - h + 1e-9 * dt)
    return theirs, ours, j, gap, gap_d, gap_dd, ends, jumps, seg


def test_same_lines_and_the_documented_blend_gap_sample_by_sample(rng):
    for via, dt, tacc, kw in cases(rng):
        theirs, ours, j, gap, gap_d, gap_dd, ends, jumps, _ = compare(via, dt, tacc, kw)
        scale = 1.0 + np.abs(via).max()
        mid = ~ends
        assert mid.sum() > 0.7 * len(mid)
        for a, b, g in ((ours.q, theirs.q, gap), (ours.qd, theirs.qd, gap_d)):
            np.testing.assert_allclose(a[j][mid] - b[mid], g[mid], rtol=0, atol=1e-12 * scale / dt)
        smooth = mid & ~jumps
        np.testing.assert_allclose(
            ours.qdd[j][smooth] - theirs.qdd[smooth], gap_dd[smooth], rtol=0,
            atol=1e-9 * scale / tacc**2,
        )  # fmt: skip
        # the blends really differ where there is an interior via point (largest mid-blend)
        assert (np.abs(gap).max() > 1e-6) == (len(via) > 2)


def test_via_point_times_and_end_points_agree(rng):
    for via, dt, tacc, kw in cases(rng):
        theirs, ours, *_, seg = compare(via, dt, tacc, kw)
        # the same via-point clock, shifted by tacc/2; posekit ends tacc/2 later, at rest
        assert ours.duration == pytest.approx(seg.sum() + tacc, abs=1e-9)
        assert len(theirs.q) == round(seg.sum() / dt)
        np.testing.assert_allclose(theirs.q[-1], via[-1], atol=1e-12)
        np.testing.assert_allclose(ours.q[[0, -1]], via[[0, -1]], atol=1e-12)
        np.testing.assert_allclose(ours.qd[[0, -1]], 0.0, atol=1e-12)


def test_qdmax_posekit_honours_the_limit_rtb_overshoots_in_its_end_blends(rng):
    for via, dt, tacc, kw in cases(rng):
        if "qdmax" not in kw:
            continue
        qdmax = kw["qdmax"]
        ours, theirs = mstraj(via, dt, tacc, **kw), rtb.mstraj(via, dt, tacc, **kw)
        assert np.all(np.abs(ours.qd) <= qdmax * (1 + 1e-12))
        # posekit: each segment as long as the slowest joint needs (rounded up to dt, ≥ tacc)
        need = np.maximum(np.max(np.abs(np.diff(via, axis=0)) / qdmax, axis=1), tacc)
        steps = np.ceil(need / dt - 1e-9) * dt
        assert ours.duration == pytest.approx(steps.sum() + tacc, abs=1e-9)
        # RTB: blend time added to every segment, at least 2 tacc
        dq = np.abs(np.diff(via, axis=0))
        tb = np.full(len(dq), tacc)
        tb[0] = tacc / 2
        rule = np.maximum((tb[:, None] + np.ceil(dq / qdmax / dt) * dt).max(axis=1), 2 * tacc)
        seg = np.array([info.segtime for info in theirs.info[:-1]])
        np.testing.assert_allclose(seg, rule, atol=1e-9)
        # RTB's first half blend: a quintic from rest to the cruise speed v over tacc/2 and
        # distance v tacc/2, y = 6u³ − 8u⁴ + 3u⁵, speed v (18u² − 32u³ + 15u⁴): 1.512 v at u = 3/5
        v0 = (via[1] - via[0]) / seg[0]
        u = (np.arange(round(tacc / 2 / dt)) + 1) * dt / (tacc / 2)
        speed = (18 * u**2 - 32 * u**3 + 15 * u**4)[:, None] * v0
        np.testing.assert_allclose(
            theirs.qd[: len(u)], speed, rtol=0, atol=1e-12 * (1 + np.abs(v0).max())
        )
