"""Kinematics: DH forward kinematics, Puma 560 closed-form and numeric IK, the Panda
(7 joints, URDF-equal modified DH) FK, Jacobians and numeric IK, against peers.

Peers get the SAME robot (the lecture's DH table), never Corke's Puma560:
roboticstoolbox ``DHRobot`` (``fkine`` in Python, ``ets().eval`` in C++, batched where it
accepts a batch, ``ets().ik_LM`` in C++ at ``tol=1e-14``, its only setting with all answers
correct) and pinocchio (a model built from the same table; no batch API, so a Python loop).
roboticstoolbox's ``analytic_ik`` needs a ~5 s symbolic derivation and is not run here; its
measured 0.33 ms per pose (``shared/reference/field.md``) is quoted in ``docs/kinematics.md``.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from typing import Any

import numpy as np

from benchmarks.harness import CPU_CLOCK, Row, numpy_path, optional
from posekit import _fast
from posekit.kinematics import puma560, robots

_TABLE = [
    (-90, 0.0, 0.0),
    (0, 0.43, 0.15),
    (90, 0.0, 0.0),
    (-90, 0.0, 0.43),
    (90, 0.0, 0.0),
    (0, 0.0, 0.06),
]


def _rtb_robot(rtb: Any, qlim: np.ndarray) -> Any:
    links = [
        rtb.RevoluteDH(alpha=np.radians(al), a=a, d=d, qlim=qlim[:, i])
        for i, (al, a, d) in enumerate(_TABLE)
    ]
    return rtb.DHRobot(links, name="lecture Puma")


def _pinocchio_fk(pin: Any) -> Callable[[np.ndarray], np.ndarray]:
    """Pinocchio model of the table: joint i placed at Tx(a_(i-1)) Rx(alpha_(i-1)) Tz(d_i)."""
    model = pin.Model()
    parent, prev = 0, np.eye(4)
    for i, (al, a, d) in enumerate(_TABLE):
        M = prev.copy()
        M[:3, 3] += M[:3, 2] * d
        place = pin.SE3(M[:3, :3].copy(), M[:3, 3].copy())
        parent = model.addJoint(parent, pin.JointModelRZ(), place, f"j{i + 1}")
        c, s = np.cos(np.radians(al)), np.sin(np.radians(al))
        prev = np.array([[1, 0, 0, a], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])
    tool = pin.SE3(prev[:3, :3].copy(), prev[:3, 3].copy())
    fid = model.addFrame(pin.Frame("tool", parent, 0, tool, pin.FrameType.OP_FRAME))
    data = model.createData()

    def fk(q: np.ndarray) -> np.ndarray:
        pin.forwardKinematics(model, data, q)
        return np.asarray(pin.updateFramePlacement(model, data, fid).homogeneous)

    return fk


def _warm() -> None:
    """Load the compiled extra and run its chain kernels once (one element uses them only
    after a batch has: the first run compiles or loads the disk cache)."""
    _fast.load()
    puma = puma560()
    puma.ik_numeric(puma.fk_matrix(puma.random_q(0, 130)), tol=1e-9, rng=0)


def _cycle(fn: Callable[[Any], Any], items: np.ndarray) -> Callable[[], Any]:
    """Each call handles the next item: the timing averages over many different inputs."""
    it = itertools.cycle(items)
    return lambda: fn(next(it))


def rows(smoke: bool) -> list[Row]:
    """The unmarked posekit rows run with the compiled extra loaded (posekit[fast]; numba is
    in the bench requirements); rows marked "numpy path" switch it off for the call."""
    _warm()
    robot = puma560()
    rng = np.random.default_rng(2026)
    n_fk, n_ik, n_num = (200, 50, 10) if smoke else (100_000, 100_000, 1_000)
    q_many = rng.uniform(robot.qlim[0], robot.qlim[1], (n_fk, 6))
    q_one = q_many[0].copy()
    X_ik = robot.fk_matrix(q_many[:n_ik])
    X_num = X_ik[:n_num].copy()
    rtb, pin = optional("roboticstoolbox"), optional("pinocchio")

    fk_one: dict[str, Callable[[], Any]] = {}
    fk_many: dict[str, Callable[[], Any]] = {}
    num_batch: dict[str, Callable[[], Any]] = {}
    num_one: dict[str, Callable[[], Any]] = {}
    if rtb is not None:
        P = _rtb_robot(rtb, robot.qlim)
        ets = P.ets()
        assert np.abs(ets.eval(q_one) - robot.fk_matrix(q_one)).max() < 1e-12  # same robot
        fk_one["rtb DHRobot.fkine"] = lambda: P.fkine(q_one)
        fk_one["rtb C++ ets.eval"] = lambda: ets.eval(q_one)
        fk_many["rtb C++ ets.eval (batched)"] = lambda: ets.eval(q_many)
        num_batch["rtb C++ ik_LM tol=1e-14"] = lambda: [ets.ik_LM(X, tol=1e-14) for X in X_num]
        num_one["rtb C++ ik_LM tol=1e-14"] = _cycle(lambda X: ets.ik_LM(X, tol=1e-14), X_num)
    if pin is not None:
        pfk = _pinocchio_fk(pin)
        assert np.abs(pfk(q_one) - robot.fk_matrix(q_one)).max() < 1e-12
        fk_one["pinocchio (C++)"] = lambda: pfk(q_one)
        fk_many["pinocchio loop"] = lambda: [pfk(q) for q in q_many]

    return _panda_rows(smoke, rtb, pin) + [
        Row("FK (Puma 560, lecture table)", "fk, one configuration (SE3)",
            lambda: robot.fk(q_one), fk_one, targets={"rtb DHRobot.fkine": 0.2},
            abs_target_s=15e-6),
        Row("FK (Puma 560, lecture table)", "fk, one configuration (SE3), numpy path",
            numpy_path(lambda: robot.fk(q_one)), fk_one, abs_target_s=15e-6),
        Row("FK (Puma 560, lecture table)", f"fk, {n_fk:,} configurations",
            lambda: robot.fk(q_many), fk_many, targets={"rtb C++ ets.eval (batched)": 1.0},
            unit="ms"),
        *_closed_form_rows("Puma 560 closed-form IK, all 8 branches", robot, X_ik,
                           _rtb_ikine_a(rtb, smoke), one_target_s=30e-6),
        Row("numeric IK (posekit tol=1e-9 m/rad, verified; q0 = 0)", f"ik_numeric, {n_num:,} targets batched",
            lambda: robot.ik_numeric(X_num, tol=1e-9, rng=0), num_batch,
            targets={"rtb C++ ik_LM tol=1e-14": 1.0}, unit="ms"),
        Row("numeric IK (posekit tol=1e-9 m/rad, verified; q0 = 0)",
            f"ik_numeric, {n_num:,} targets batched, numpy path",
            numpy_path(lambda: robot.ik_numeric(X_num, tol=1e-9, rng=0)), num_batch, unit="ms"),
        Row("numeric IK (posekit tol=1e-9 m/rad, verified; q0 = 0)",
            "ik_numeric, one target (mean over targets)",
            _cycle(lambda X: robot.ik_numeric(X, tol=1e-9, rng=0), X_num), num_one,
            targets={"rtb C++ ik_LM tol=1e-14": 1.0}),
        Row("numeric IK (posekit tol=1e-9 m/rad, verified; q0 = 0)", "ik_numeric, one target (mean), numpy path",
            numpy_path(_cycle(lambda X: robot.ik_numeric(X, tol=1e-9, rng=0), X_num)), num_one),
    ]  # fmt: skip


def _rtb_ikine_a(rtb: Any, smoke: bool) -> dict[str, Callable[[], Any]]:
    """roboticstoolbox's analytic ``ikine_a`` exists for Corke's Puma560 only (another table:
    a speed reference, not the same robot): all eight configurations of one pose."""
    if rtb is None:
        return {}
    P = rtb.models.DH.Puma560()
    poses = [P.fkine(q) for q in np.random.default_rng(7).uniform(-1, 1, (5 if smoke else 50, 6))]
    configs = [a + b + c for a in "lr" for b in "ud" for c in "nf"]

    def eight(T: Any) -> Any:
        return [P.ikine_a(T, config=c) for c in configs]

    return {"rtb ikine_a x 8 configs (Corke's Puma)": _cycle(eight, np.array(poses, dtype=object))}


def _closed_form_rows(
    group: str, robot: Any, X: np.ndarray, one_peers: dict[str, Callable[[], Any]],
    one_target_s: float,
) -> list[Row]:  # fmt: skip
    """Batch (compiled extra, and the numpy path) and one pose (the plain-float path)."""
    n = len(X)
    return [
        Row(group, f"ik, {n:,} poses (compiled extra where installed)", lambda: robot.ik(X), {},
            abs_target_s=n / 300_000, unit="ms"),
        Row(group, f"ik, {n:,} poses (numpy path)", numpy_path(lambda: robot.ik(X)), {},
            unit="ms"),
        Row(group, "ik, one pose (4x4; mean over poses)", _cycle(robot.ik, X[:1000]), one_peers,
            abs_target_s=one_target_s),
    ]  # fmt: skip


def _panda_peers(rtb: Any, pin: Any, robot: Any) -> tuple[Any, Any]:
    """roboticstoolbox's DHRobot of the same modified-DH table, and pinocchio on
    example-robot-data's panda.urdf (frame ``panda_link8``); ``None`` where missing."""
    ets = model = None
    if rtb is not None:
        links = [
            rtb.RevoluteMDH(alpha=lk.alpha, a=lk.a, d=lk.d, qlim=robot.qlim[:, i])
            for i, lk in enumerate(robot.links)
        ]
        import spatialmath as sm

        ets = rtb.DHRobot(links, tool=sm.SE3.Tz(0.107)).ets()
    if pin is not None:
        import sysconfig
        from pathlib import Path

        share = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data"
        urdf = share / "robots/panda_description/urdf/panda.urdf"
        if urdf.is_file():
            model = pin.buildModelFromUrdf(str(urdf))
    return ets, model


def _panda_rows(smoke: bool, rtb: Any, pin: Any) -> list[Row]:
    robot = robots.panda()
    n_fk, n_num = (200, 10) if smoke else (100_000, 1_000)
    q_many = robot.random_q(2027, n_fk)
    q_one = q_many[0].copy()
    X_num = robot.fk_matrix(q_many[:n_num])
    ets, model = _panda_peers(rtb, pin, robot)
    fk_one: dict[str, Callable[[], Any]] = {}
    fk_many: dict[str, Callable[[], Any]] = {}
    jac_many: dict[str, Callable[[], Any]] = {}
    jac_one: dict[str, Callable[[], Any]] = {}
    num_one: dict[str, Callable[[], Any]] = {}
    num_batch: dict[str, Callable[[], Any]] = {}
    if ets is not None:
        assert np.abs(ets.eval(q_one) - robot.fk_matrix(q_one)).max() < 1e-12  # same robot
        fk_one["rtb C++ ets.eval"] = lambda: ets.eval(q_one)
        fk_many["rtb C++ ets.eval (batched)"] = lambda: ets.eval(q_many)
        jac_many["rtb C++ jacob0 loop"] = lambda: [ets.jacob0(q) for q in q_many]
        jac_one["rtb C++ jacob0"] = lambda: ets.jacob0(q_one)
        num_one["rtb C++ ik_LM tol=1e-14"] = _cycle(lambda X: ets.ik_LM(X, tol=1e-14), X_num)
        num_batch["rtb C++ ik_LM tol=1e-14"] = lambda: [ets.ik_LM(X, tol=1e-14) for X in X_num]
    if model is not None:
        data, fid = model.createData(), model.getFrameId("panda_link8")
        full = np.zeros((n_fk, model.nq))
        full[:, :7] = q_many

        def pfk(q: np.ndarray) -> np.ndarray:
            pin.framesForwardKinematics(model, data, q)
            return np.asarray(data.oMf[fid].homogeneous)

        def pjac(q: np.ndarray) -> np.ndarray:
            return np.asarray(pin.computeFrameJacobian(model, data, q, fid, pin.WORLD))

        assert np.abs(pfk(full[0]) - robot.fk_matrix(q_one)).max() < 1e-12
        fk_one["pinocchio (C++)"] = lambda: pfk(full[0])
        fk_many["pinocchio loop"] = lambda: [pfk(q) for q in full]
        jac_many["pinocchio computeFrameJacobian loop"] = lambda: [pjac(q) for q in full]
        jac_one["pinocchio computeFrameJacobian"] = lambda: pjac(full[0])
    ur = robots.ur5()
    X_ur = ur.fk_matrix(ur.random_q(2028, 200 if smoke else 100_000))
    g = "Panda (7 joints; URDF-equal modified DH)"
    return [
        *_closed_form_rows("UR5 closed-form IK, all 8 branches", ur, X_ur, {}, one_target_s=50e-6),
        Row(g, "fk, one configuration (4x4)", lambda: robot.fk_matrix(q_one), fk_one,
            abs_target_s=15e-6),
        Row(g, "fk, one configuration (4x4), numpy path", numpy_path(lambda: robot.fk_matrix(q_one)),
            fk_one, abs_target_s=15e-6),
        Row(g, "jacobian (base), one configuration", lambda: robot.jacobian(q_one), jac_one,
            abs_target_s=15e-6),
        Row(g, "jacobian (base), one configuration, numpy path",
            numpy_path(lambda: robot.jacobian(q_one)), jac_one, abs_target_s=15e-6),
        Row(g, f"fk, {n_fk:,} configurations", lambda: robot.fk_matrix(q_many), fk_many,
            targets={"pinocchio loop": 0.5, "rtb C++ ets.eval (batched)": 1.0}, unit="ms"),
        Row(g, f"fk, {n_fk:,} configurations, numpy path", numpy_path(lambda: robot.fk_matrix(q_many)),
            fk_many, targets={"pinocchio loop": 0.5, "rtb C++ ets.eval (batched)": 1.0}, unit="ms"),
        Row(g, f"jacobian (base), {n_fk:,} configurations",
            lambda: robot.jacobian(q_many), jac_many,
            targets={"pinocchio computeFrameJacobian loop": 0.5}, unit="ms"),
        Row(g, f"jacobian (base), {n_fk:,} configurations, numpy path",
            numpy_path(lambda: robot.jacobian(q_many)), jac_many,
            targets={"pinocchio computeFrameJacobian loop": 0.5}, unit="ms"),
        Row(g, "ik_numeric, one target (tol=1e-9, q0 = qz, verified)",
            _cycle(lambda X: robot.ik_numeric(X, q0=robot.qz, tol=1e-9, rng=0), X_num),
            num_one, targets={"rtb C++ ik_LM tol=1e-14": 1.0}),
        Row(g, "ik_numeric, one target (tol=1e-9, q0 = qz, verified), numpy path",
            numpy_path(_cycle(lambda X: robot.ik_numeric(X, q0=robot.qz, tol=1e-9, rng=0), X_num)),
            num_one, targets={"rtb C++ ik_LM tol=1e-14": 1.0}),
        Row(g, f"ik_numeric, {n_num:,} targets batched",
            lambda: robot.ik_numeric(X_num, q0=robot.qz, tol=1e-9, rng=0), num_batch,
            targets={"rtb C++ ik_LM tol=1e-14": 0.5}, unit="ms"),
        Row(g, f"ik_numeric, {n_num:,} targets batched, numpy path",
            numpy_path(lambda: robot.ik_numeric(X_num, q0=robot.qz, tol=1e-9, rng=0)), num_batch,
            targets={"rtb C++ ik_LM tol=1e-14": 0.5}, unit="ms"),
    ]  # fmt: skip


def _medians(
    X: np.ndarray, runs: dict[str, Callable[[Any], Any]]
) -> dict[str, tuple[float, float]]:
    """Median seconds per target of each ``runs[k](X[i])`` and its success rate; the solvers
    take turns target by target (one process: the machine's load hits them alike), timed by
    the wall clock or, with ``POSEKIT_BENCH_CPU=1``, the process's CPU clock."""
    import statistics
    import time

    clock = time.process_time if CPU_CLOCK else time.perf_counter
    times: dict[str, list[float]] = {k: [] for k in runs}
    ok = dict.fromkeys(runs, 0)
    for Xi in X:
        for k, solve in runs.items():
            t0 = clock()
            r = solve(Xi)
            times[k].append(clock() - t0)
            ok[k] += bool(r.success)  # posekit: verified by FK; rtb: its own flag
    return {k: (statistics.median(times[k]), ok[k] / len(X)) for k in runs}


def extra(smoke: bool) -> list[str]:
    """The issues' single-solve targets are medians over targets (the harness rows are
    means): posekit compiled and numpy paths and roboticstoolbox's C++ ik_LM (30 steps per
    search as posekit's ``max_iter``), interleaved in one run."""
    _warm()
    rtb = optional("roboticstoolbox")
    lines = [f"numeric IK one target: {'CPU time' if CPU_CLOCK else 'wall clock'}"]
    n = 20 if smoke else 300
    for name, robot, q0 in (("Puma 560", puma560(), None), ("Panda", robots.panda(), "qz")):
        start = None if q0 is None else robot.configurations[q0]
        X = robot.fk_matrix(robot.random_q(7, n))
        runs = {
            "compiled": lambda Xi, r=robot, s=start: r.ik_numeric(Xi, q0=s, tol=1e-9, rng=0),
            "numpy path": _numpy_arg(lambda Xi, r=robot, s=start: r.ik_numeric(Xi, q0=s, tol=1e-9, rng=0)),
        }  # fmt: skip
        if rtb is not None:
            ets = (
                _rtb_robot(rtb, robot.qlim).ets()
                if name == "Puma 560"
                else _panda_peers(rtb, None, robot)[0]
            )
            runs["rtb C++ ik_LM tol=1e-14"] = lambda Xi, e=ets: e.ik_LM(Xi, tol=1e-14)
        med = _medians(X, runs)
        base = med.get("rtb C++ ik_LM tol=1e-14", (float("nan"), 0.0))[0]
        for k, (m, ok) in med.items():
            ratio = "" if k.startswith("rtb") else f"  {m / base:.2f}x rtb"
            lines.append(
                f"{name} ik_numeric one target, {k}: median {m * 1e6:.0f} us over {n} targets, "
                f"success {ok:.1%}{ratio}"
            )
    return lines


def _numpy_arg(fn: Callable[[Any], Any]) -> Callable[[Any], Any]:
    """:func:`_numpy` for a one-argument callable."""

    def run(x: Any) -> Any:
        return numpy_path(lambda: fn(x))()

    return run
