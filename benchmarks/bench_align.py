"""Alignment and averaging on 10⁶ vectors / rotations: posekit vs scipy (issue #11: ≤ 1×)."""

from __future__ import annotations

import numpy as np

from benchmarks.harness import Row, optional
from posekit import SE3, SO3


def rows(smoke: bool) -> list[Row]:
    n = 1_000 if smoke else 1_000_000
    g = f"alignment and the chordal mean (N = {n:,})"
    rng = np.random.default_rng(0)
    R = SO3.from_rotvec(0.3 * rng.normal(size=(n, 3))) @ SO3.random(rng=rng)
    w = rng.uniform(0.1, 1.0, n)
    b = rng.normal(size=(n, 3))
    a = SO3.random(rng=rng).apply(b) + 0.01 * rng.normal(size=(n, 3))
    p = a + rng.normal(size=3)
    sp = optional("scipy.spatial.transform")
    mean_peer, wmean_peer, align_peer = {}, {}, {}
    if sp is not None:
        r = R.as_scipy()
        mean_peer = {"scipy Rotation.mean": lambda: r.mean()}
        wmean_peer = {"scipy Rotation.mean": lambda: r.mean(w)}
        align_peer = {"scipy Rotation.align_vectors": lambda: sp.Rotation.align_vectors(a, b)}
    target = {"scipy Rotation.mean": 1.0, "scipy Rotation.align_vectors": 1.0}
    return [
        Row(g, "SO3.mean()", lambda: R.mean(), mean_peer, target, unit="ms"),
        Row(g, "SO3.mean(weights)", lambda: R.mean(w), wmean_peer, target, unit="ms"),
        Row(
            g,
            "SO3.align_vectors(a, b)",
            lambda: SO3.align_vectors(a, b),
            align_peer,
            target,
            unit="ms",
        ),
        Row(
            g,
            "SE3.align_points(p, b, with_scale=True)",
            lambda: SE3.align_points(p, b, with_scale=True),
            {},
            unit="ms",
        ),
    ]
