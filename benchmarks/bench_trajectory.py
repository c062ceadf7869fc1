"""Motion over time (issue #13): splines and slerp vs scipy, stamped frame lookups vs
pytransform3d's TemporalTransformManager, IK along a path, joint trajectories vs RTB."""

from __future__ import annotations

import itertools
import time

import numpy as np

from benchmarks.harness import Row, measure, optional
from posekit import SE3, SO3, FrameGraph
from posekit.kinematics import puma560
from posekit.kinematics.path import ik_path
from posekit.trajectory import RotationSpline, Slerp, ctraj, jtraj, trapezoidal


def _keyframes(K: int) -> tuple[np.ndarray, SO3]:
    rng = np.random.default_rng(5)
    return np.arange(K) * 0.1, SO3.from_rotvec(np.cumsum(rng.normal(0, 0.2, (K, 3)), axis=0))


def _spline_rows(smoke: bool) -> list[Row]:
    g = "splines through 1,000 keyframes"
    t, R = _keyframes(1000)
    tq = np.random.default_rng(6).uniform(t[0], t[-1], 10**3 if smoke else 10**6)
    spline, slerp = RotationSpline(t, R), Slerp(t, R)
    peers_sp: dict = {}
    peers_sl: dict = {}
    st = optional("scipy.spatial.transform")
    if st is not None:
        r = st.Rotation.from_matrix(R.as_matrix())
        ssp, ssl = st.RotationSpline(t, r), st.Slerp(t, r)
        peers_sp["scipy RotationSpline"] = lambda: ssp(tq)
        peers_sl["scipy Slerp"] = lambda: ssl(tq)
    n = f"{len(tq):.0e}".replace("+0", "")
    return [
        Row(g, f"RotationSpline at {n} times", lambda: spline(tq), peers_sp,
            {"scipy RotationSpline": 0.5}, unit="ms"),
        Row(g, f"Slerp at {n} times", lambda: slerp(tq), peers_sl, {"scipy Slerp": 0.5},
            unit="ms"),
    ]  # fmt: skip


def _chain(K: int) -> tuple[FrameGraph, object, np.ndarray]:
    rng = np.random.default_rng(7)
    names = [f"F{i}" for i in range(11)]
    stamps = np.arange(K) * 0.01
    graph = FrameGraph()
    ptm = optional("pytransform3d.transform_manager")
    tm = ptm.TemporalTransformManager() if ptm is not None else None
    for a, b in itertools.pairwise(names):
        rv, p = np.cumsum(rng.normal(0, 0.01, (2, K, 3)), axis=1)
        X = SE3(SO3.from_rotvec(rv), p)
        graph.add(X, a, b, stamps=stamps)
        if tm is not None:
            pqs = np.hstack([p, SO3.from_rotvec(rv).as_quat()])
            tm.add_transform(b, a, ptm.NumpyTimeseriesTransform(stamps, pqs))
    return graph, tm, stamps


def _frame_rows(smoke: bool) -> list[Row]:
    g = "stamped FrameGraph, 10-edge chain, 10^4 stamps per edge"
    graph, tm, stamps = _chain(100 if smoke else 10**4)
    t = float(stamps[len(stamps) // 3] + 0.003)
    graph.get("F0", "F10", at=t)  # build the per-edge tables once
    peers = {}
    if tm is not None:
        peers["pytransform3d TemporalTransformManager"] = lambda: tm.get_transform_at_time(
            "F10", "F0", t
        )
    return [
        Row(g, "get(at=one time), slerp", lambda: graph.get("F0", "F10", at=t), peers,
            abs_target_s=50e-6),
        Row(g, "get(at=one time), screw",
            lambda: graph.get("F0", "F10", at=t, method="screw"), peers),
    ]  # fmt: skip


def _ik_rows(smoke: bool) -> list[Row]:
    g = "IK along a path (lecture Puma 560)"
    robot = puma560()
    qa, qb = np.radians([[0, -40, 60, 10, 30, 45], [20, -60, 100, -30, 60, -45]])
    n = 10**3 if smoke else 10**5
    X = ctraj(robot.fk(qa), robot.fk(qb), n, method="decoupled")
    return [
        Row(g, f"ik_path, {n} samples (target >= 200,000 samples/s)",
            lambda: ik_path(robot, X, qa), {"robot.ik alone (all branches)": lambda: robot.ik(X)},
            abs_target_s=n / 2e5, unit="ms"),
    ]  # fmt: skip


def _joint_rows(smoke: bool) -> list[Row]:
    g = "joint trajectories, 6 joints, 1,000 samples"
    rtb = optional("roboticstoolbox")
    q0, q1 = np.zeros(6), np.linspace(0.5, 2.0, 6)
    t = np.linspace(0.0, 2.0, 1000)
    peers_j = {"roboticstoolbox jtraj": lambda: rtb.jtraj(q0, q1, t)} if rtb else {}
    peers_t = (
        {"roboticstoolbox trapezoidal x6": lambda: [rtb.trapezoidal(0.0, b, t) for b in q1]}
        if rtb
        else {}
    )
    return [
        Row(g, "jtraj", lambda: jtraj(q0, q1, t), peers_j),
        Row(g, "trapezoidal (all joints at once)", lambda: trapezoidal(q0, q1, t), peers_t),
    ]


def rows(smoke: bool) -> list[Row]:
    return _spline_rows(smoke) + _frame_rows(smoke) + _ik_rows(smoke) + _joint_rows(smoke)


def extra(smoke: bool) -> list[str]:
    """10^5 times batched vs pytransform3d's per-time loop (timed on a few times: it is slow)."""
    graph, tm, stamps = _chain(100 if smoke else 10**4)
    tq = np.random.default_rng(8).uniform(stamps[0], stamps[-1], 10**3 if smoke else 10**5)
    if smoke:
        graph.get("F0", "F10", at=tq, method="screw")
        return ["batched stamped lookup: ran"]
    per_pk = measure(lambda: graph.get("F0", "F10", at=tq, method="screw"), smoke=False) / len(tq)
    line = f"batched stamped lookup, {len(tq)} times: {per_pk * 1e6:.2f} us per time"
    if tm is None:
        return [line]
    few = tq[:20]
    t0 = time.perf_counter()
    for x in few:
        tm.get_transform_at_time("F10", "F0", x)
    per_tm = (time.perf_counter() - t0) / len(few)
    ratio = per_pk / per_tm
    verdict = "ok" if ratio <= 0.5 else "MISS"
    return [
        f"{line} | pytransform3d per-time loop {per_tm * 1e6:.0f} us per time -> {ratio:.2g}x"
        f"   [{verdict} <=0.5x]"
    ]
