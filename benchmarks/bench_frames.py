"""Frame labels and the frame graph: what the checks cost, how fast a lookup is."""

from __future__ import annotations

import itertools

import numpy as np

from benchmarks.harness import Row, optional
from posekit import SE3, FrameGraph


def rows(smoke: bool) -> list[Row]:
    g = "frames (single poses)"
    X, Y = SE3.random(rng=1), SE3.random(rng=2)
    X_AB, X_BC = X.with_frames("A", "B"), Y.with_frames("B", "C")
    unlabelled = lambda: X @ Y  # noqa: E731
    out = [
        Row(
            g,
            "SE3 compose, labelled vs unlabelled",
            lambda: X_AB @ X_BC,
            {"posekit unlabelled": unlabelled},
            {"posekit unlabelled": 1.3},
        ),
    ]
    names = [f"F{i}" for i in range(11)]
    graph = FrameGraph()
    rng = np.random.default_rng(3)
    for a, b in itertools.pairwise(names):
        graph.add(SE3.random(rng=rng, frames=(a, b)))
    peers = {}
    ptm = optional("pytransform3d.transform_manager")
    if ptm is not None:
        tm = ptm.TransformManager()
        for a, b in itertools.pairwise(names):
            tm.add_transform(b, a, graph.get(a, b).as_matrix())  # pytransform3d: from b to a
        peers["pytransform3d TransformManager"] = lambda: tm.get_transform("F10", "F0")
    out.append(
        Row(
            g,
            "FrameGraph.get over a 10-edge chain",
            lambda: graph.get("F0", "F10"),
            peers,
            abs_target_s=25e-6,
        )
    )
    out.append(_stream_row(g, smoke))
    return out


def _stream_row(g: str, smoke: bool) -> Row:
    """One sample added to a dynamic edge of 10⁴ (more as the timing runs) and one lookup
    between the newest two: a sensor stream with tf-style queries. The cost must not grow
    with the samples already stored (O(K²) before session 11: 4.4 ms a step at 4000)."""
    K = 100 if smoke else 10_000
    rng = np.random.default_rng(5)
    poses = SE3.exp(rng.normal(size=(K + 1, 6)) * 0.1, frames=("odom", "base"))
    graph = FrameGraph()
    graph.add(poses[:K], stamps=np.arange(K, dtype=float))
    newest = poses[K]
    clock = [float(K)]

    def step() -> None:
        t = clock[0]
        graph.add(newest, stamps=t)
        graph.get("odom", "base", at=t - 0.5)
        clock[0] = t + 1.0

    return Row(g, f"FrameGraph stream: add one sample + one lookup, {K:,} stored", step,
               abs_target_s=0.5e-3)  # fmt: skip
