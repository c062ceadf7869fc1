"""Rotations and rigid transforms: posekit vs scipy, spatialmath, pytransform3d, nvector,
numpy-quaternion, transforms3d and pinocchio, batch (N = 1,000,000) and single element."""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time

import numpy as np

from benchmarks.harness import Row, optional
from posekit import SE2, SE3, SO2, SO3
from posekit.ops import quat, se2, se3, so2, so3


def _batch_rows(n: int) -> list[Row]:
    rng = np.random.default_rng(0)
    eul = rng.uniform(-3, 3, (n, 3))  # (yaw, pitch, roll) = zy'x''
    q = quat.normalize(rng.standard_normal((n, 4)))
    q2 = quat.normalize(rng.standard_normal((n, 4)))
    R = quat.matrix_from_quat(q)
    R2 = quat.matrix_from_quat(q2)
    rv = so3.rotvec_from_matrix(R)
    pts = rng.standard_normal((n, 3))
    X1 = se3.from_rt(R, pts)
    X2 = se3.from_rt(R2, pts[::-1].copy())
    S1, S2 = SO3._unchecked(R), SO3._unchecked(R2)
    T1, T2 = SE3._unchecked(X1), SE3._unchecked(X2)
    g = f"batch N={n:,}"
    rows: list[Row] = []
    sp = optional("scipy.spatial.transform")
    ptr = optional("pytransform3d.batch_rotations")
    ptt = optional("pytransform3d.trajectories")
    nq = optional("quaternion")
    nv = optional("nvector")
    euler = optional("posekit.ops.euler")

    if euler is not None:
        peers = {}
        if sp:
            peers["scipy"] = lambda: sp.Rotation.from_euler("ZYX", eul).as_matrix()
        if nv:
            peers["nvector"] = lambda: nv.zyx2R(eul[:, 0], eul[:, 1], eul[:, 2])
        if ptr:
            peers["pytransform3d"] = lambda: ptr.active_matrices_from_intrinsic_euler_angles(
                2, 1, 0, eul
            )
        rows.append(
            Row(
                g,
                "Euler zy'x'' -> matrices",
                lambda: euler.matrix_from_euler(eul, "zy'x''"),
                peers,
                {"scipy": 0.5},
                unit="ms",
            )
        )
    peers = {}
    if sp:
        peers["scipy"] = lambda: sp.Rotation.from_matrix(R).as_quat()
    # numpy-quaternion's from_rotation_matrix took ~21 s here (a pure-Python fallback): left out
    if ptr:
        peers["pytransform3d"] = lambda: ptr.quaternions_from_matrices(R)
    rows.append(
        Row(
            g,
            "matrices -> quaternions",
            lambda: quat.quat_from_matrix(R),
            peers,
            {"scipy": 0.5},
            unit="ms",
        )
    )

    peers = {}
    if sp:
        r1, r2 = (
            sp.Rotation.from_quat(q[:, [1, 2, 3, 0]]),
            sp.Rotation.from_quat(q2[:, [1, 2, 3, 0]]),
        )
        peers["scipy"] = lambda: r1 * r2
    if nq:
        a1, a2 = nq.from_float_array(q), nq.from_float_array(q2)
        peers["numpy-quaternion"] = lambda: a1 * a2
    rows.append(
        Row(g, "compose rotations (SO3 @ SO3)", lambda: S1 @ S2, peers, {"scipy": 0.2}, unit="ms")
    )
    rows.append(
        Row(
            g,
            "quaternion multiply (ops.quat)",
            lambda: quat.multiply(q, q2),
            dict(peers),
            unit="ms",
        )
    )

    peers = {}
    if sp:
        peers["scipy"] = lambda: r1.apply(pts)
    if nq:
        peers["numpy-quaternion (rotate_vectors, all-pairs: first 1000)"] = lambda: (
            nq.rotate_vectors(a1[:1000], pts[:1000])
        )
    rows.append(
        Row(
            g,
            "rotate N points by N rotations",
            lambda: S1.apply(pts),
            peers,
            {"scipy": 1.0},
            unit="ms",
        )
    )

    peers = {}
    if sp and hasattr(sp, "RigidTransform"):
        rt1, rt2 = sp.RigidTransform.from_matrix(X1), sp.RigidTransform.from_matrix(X2)
        peers["scipy"] = lambda: rt1 * rt2
    if ptt:
        peers["pytransform3d"] = lambda: ptt.concat_many_to_many(X1, X2)
    rows.append(
        Row(g, "SE(3) compose (SE3 @ SE3)", lambda: T1 @ T2, peers, {"scipy": 0.2}, unit="ms")
    )
    peers = {}
    if ptt:
        peers["pytransform3d"] = lambda: ptt.invert_transforms(X1)
    rows.append(Row(g, "SE(3) inverse", lambda: T1.inv(), peers, unit="ms"))

    peers = {}
    if sp:
        peers["scipy"] = lambda: sp.Rotation.from_rotvec(rv).as_matrix()
    if ptr:
        peers["pytransform3d"] = lambda: ptr.matrices_from_compact_axis_angles(rv)
    rows.append(
        Row(
            g,
            "rotation vectors -> matrices",
            lambda: so3.matrix_from_rotvec(rv),
            peers,
            {"scipy": 1.0},
            unit="ms",
        )
    )
    peers = {}
    if sp:
        peers["scipy"] = lambda: sp.Rotation.from_matrix(R).as_rotvec()
    if ptr:
        peers["pytransform3d"] = lambda: ptr.axis_angles_from_matrices(R)
    rows.append(
        Row(
            g,
            "matrices -> rotation vectors",
            lambda: so3.rotvec_from_matrix(R),
            peers,
            {"scipy": 0.5},
            unit="ms",
        )
    )
    return rows


def _squarings(X: object, times: int, scipy: bool = False) -> object:
    for _ in range(times):
        X = X * X if scipy else X @ X  # type: ignore[operator]
    return X


def _drift_rows(n: int) -> list[Row]:
    """Products where the drift control works: 6 squarings (one correction) vs scipy's."""
    q = quat.normalize(np.random.default_rng(3).standard_normal((n, 4)))
    S = SO3.from_quat(q)
    peers = {}
    sp = optional("scipy.spatial.transform")
    if sp:
        r = sp.Rotation.from_quat(q[:, [1, 2, 3, 0]])
        peers["scipy"] = lambda: _squarings(r, 6, scipy=True)
    g = f"batch N={n:,}"
    row = Row(g, "6 squarings (SO3 @ SO3, one drift correction)", lambda: _squarings(S, 6), peers)
    row.targets, row.unit = {"scipy": 0.2}, "ms"
    return [row]


def _validation_rows(n: int) -> list[Row]:
    """Validated batch constructors (issue #10 §3: <= 0.3x scipy's from_matrix)."""
    rng = np.random.default_rng(1)
    R = quat.matrix_from_quat(quat.normalize(rng.standard_normal((n, 4))))
    X = se3.from_rt(R, rng.standard_normal((n, 3)))
    th = rng.uniform(-3, 3, n)
    R2, X2 = so2.matrix_from_angle(th), se2.from_xytheta(th, th[::-1], th)
    sp = optional("scipy.spatial.transform")
    g = f"validated constructors, N={n:,}"
    rot: dict = {"scipy": lambda: sp.Rotation.from_matrix(R)} if sp else {}
    rigid: dict = {}
    if sp and hasattr(sp, "RigidTransform"):
        rigid["scipy RigidTransform"] = lambda: sp.RigidTransform.from_matrix(X)
    # scipy has no planar groups: its 3D from_matrix on N matrices is the closest peer
    t3, tr = {"scipy": 0.3}, {"scipy RigidTransform": 0.3}
    return [
        Row(g, "SO3.from_matrix", lambda: SO3.from_matrix(R), rot, t3, unit="ms"),
        Row(g, "SE3.from_matrix", lambda: SE3.from_matrix(X), rigid, tr, unit="ms"),
        Row(g, "SO2.from_matrix (peer: scipy 3D)", lambda: SO2.from_matrix(R2), rot, t3, unit="ms"),
        Row(g, "SE2.from_matrix (peer: scipy 3D)", lambda: SE2.from_matrix(X2), rot, t3, unit="ms"),
    ]


def _chain(X: object, step: object, times: int) -> object:
    for _ in range(times):
        X = X @ step  # type: ignore[operator]
    return X


def _single_rows() -> list[Row]:
    g = "single element through the object API"
    sp = optional("scipy.spatial.transform")
    sm = optional("spatialmath")
    t3 = optional("transforms3d")
    pin = optional("pinocchio")
    rows: list[Row] = []
    A, B = SO3.rz(0.3) @ SO3.rx(0.2), SO3.ry(-0.4)
    X, Y = SE3(A, [1.0, 2.0, 3.0]), SE3(B, [0.5, -1.0, 2.0])
    p = np.array([0.3, 0.2, 0.1])
    Rm = A.as_matrix()
    targets = {"spatialmath": 0.5, "scipy": 0.25}

    def peers_for(op: str) -> dict:
        out = {}
        if sm:
            sA, sB = sm.SO3(A.as_matrix()), sm.SO3(B.as_matrix())
            sX, sY = sm.SE3(X.as_matrix()), sm.SE3(Y.as_matrix())
            out["spatialmath"] = {
                "so3": lambda: sA * sB,
                "se3": lambda: sX * sY,
                "inv": lambda: sX.inv(),
                "apply": lambda: sX * p,
                "euler": lambda: sm.SO3.RPY(0.1, 0.2, 0.3, order="zyx"),
            }[op]
        if sp:
            rA, rB = sp.Rotation.from_matrix(A.as_matrix()), sp.Rotation.from_matrix(B.as_matrix())
            tX, tY = (
                sp.RigidTransform.from_matrix(X.as_matrix()),
                sp.RigidTransform.from_matrix(Y.as_matrix()),
            )
            out["scipy"] = {
                "so3": lambda: rA * rB,
                "se3": lambda: tX * tY,
                "inv": lambda: tX.inv(),
                "apply": lambda: tX.apply(p),
                "euler": lambda: sp.Rotation.from_euler("ZYX", [0.3, 0.2, 0.1]),
            }[op]
        if pin:
            pX, pY = pin.SE3(X.as_matrix()), pin.SE3(Y.as_matrix())
            extra = {
                "se3": lambda: pX * pY,
                "inv": lambda: pX.inverse(),
                "apply": lambda: pX.act(p),
            }
            if op in extra:
                out["pinocchio (C++)"] = extra[op]
        if t3 and op == "euler":
            out["transforms3d"] = lambda: t3.euler.euler2mat(0.3, 0.2, 0.1, "rzyx")
        return out

    rows.append(Row(g, "SO3 compose", lambda: A @ B, peers_for("so3"), targets))
    sm_chain = {}
    if sm:
        sA, sB = sm.SO3(A.as_matrix()), sm.SO3(B.as_matrix())
        sm_chain["spatialmath"] = lambda: _chain(sA, sB, 64)
    rows.append(
        Row(
            g,
            "64 sequential SO3 composes (drift control included)",
            lambda: _chain(A, B, 64),
            sm_chain,
            {"spatialmath": 0.5},
        )
    )
    planar = {}
    if sm:
        s2a, s2b = sm.SO2(0.3), sm.SO2(-0.4)
        planar["spatialmath"] = lambda: s2a * s2b
    a2, b2 = SO2(0.3), SO2(-0.4)
    rows.append(Row(g, "SO2 compose", lambda: a2 @ b2, planar, {"spatialmath": 0.5}))
    rows.append(Row(g, "SE3 compose", lambda: X @ Y, peers_for("se3"), targets))
    rows.append(Row(g, "SE3 inverse", lambda: X.inv(), peers_for("inv"), targets))
    rows.append(Row(g, "SE3 apply to a point", lambda: X.apply(p), peers_for("apply"), targets))
    if hasattr(SO3, "from_euler"):
        ang = [0.3, 0.2, 0.1]
        rows.append(
            Row(
                g,
                "SO3.from_euler zy'x''",
                lambda: SO3.from_euler(ang, "zy'x''"),
                peers_for("euler"),
                targets,
            )
        )
    peers = {}
    if sp:
        peers["scipy"] = lambda: sp.Rotation.from_matrix(Rm).as_quat()
    if sm:
        peers["spatialmath"] = lambda: sm.base.r2q(Rm)
    if t3:
        peers["transforms3d"] = lambda: t3.quaternions.mat2quat(Rm)
    rows.append(
        Row(
            g,
            "3x3 -> quaternion (SO3.from_matrix(R).as_quat())",
            lambda: SO3.from_matrix(Rm).as_quat(),
            peers,
        )
    )
    peers = {}
    if sp:
        peers["scipy"] = lambda: sp.Rotation.from_matrix(Rm).as_rotvec()
    if t3:
        peers["transforms3d"] = lambda: t3.axangles.mat2axangle(Rm)
    rows.append(Row(g, "3x3 -> rotation vector (SO3.as_rotvec)", lambda: A.as_rotvec(), peers))
    q1, q2 = A.as_quat(), B.as_quat()
    peers = {}
    if sp:
        s1, s2 = sp.Rotation.from_quat(A.as_xyzw()), sp.Rotation.from_quat(B.as_xyzw())
        peers["scipy"] = lambda: s1 * s2
    if t3:
        peers["transforms3d"] = lambda: t3.quaternions.qmult(q1, q2)
    rows.append(
        Row(g, "quaternion x quaternion (ops.quat.multiply)", lambda: quat.multiply(q1, q2), peers)
    )
    return rows


def import_times(smoke: bool) -> list[str]:
    """``import posekit`` against ``import numpy`` (fresh interpreters, medians of 7).

    As a user's installed copy imports: from bytecode (pip writes numpy's ``.pyc`` at install;
    an editable posekit writes its own on the first import, so one warm-up run first, with
    ``PYTHONDONTWRITEBYTECODE`` cleared). The cost of compiling posekit's sources, paid once
    after a checkout or where bytecode may not be written, is printed beside it.
    """
    cached = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}

    def med(stmt: str, env: dict[str, str]) -> float:
        subprocess.run([sys.executable, "-c", stmt], check=True, env=env)  # warm-up
        runs = []
        for _ in range(1 if smoke else 7):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", stmt], check=True, env=env)
            runs.append(time.perf_counter() - t0)
        return statistics.median(runs)

    base = med("pass", cached)
    t_np, t_pk = med("import numpy", cached) - base, med("import posekit", cached) - base
    compile_s = _compile_time()
    ok = "ok" if t_pk <= t_np + 0.050 else "MISS"
    return [
        f"import numpy {t_np * 1e3:.0f} ms | import posekit {t_pk * 1e3:.0f} ms"
        f"   [{ok} <= numpy + 50 ms]   (no bytecode yet: + {compile_s * 1e3:.0f} ms to compile"
        " posekit's imported sources once)"
    ]


def _compile_time() -> float:
    """Seconds to compile the sources ``import posekit`` loads (what a run without bytecode
    pays on every import)."""
    import posekit

    names = [m for m in sys.modules if m == "posekit" or m.startswith("posekit.")]
    files = [getattr(sys.modules[m], "__file__", None) for m in names]
    t0 = time.perf_counter()
    for f in files:
        if f and f.endswith(".py"):
            with open(f, encoding="utf-8") as fh:
                compile(fh.read(), f, "exec")
    del posekit
    return time.perf_counter() - t0


def rows(smoke: bool) -> list[Row]:
    n = 1000 if smoke else 1_000_000
    sizes = (1000,) if smoke else (200_000, 1_000_000)
    validation = [r for m in sizes for r in _validation_rows(m)]
    return _batch_rows(n) + _drift_rows(n) + validation + _single_rows()


def extra(smoke: bool) -> list[str]:
    return import_times(smoke)
