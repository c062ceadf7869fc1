"""Lie kernels and Lie methods (issue #11): SE(3)/SO(3) exp and log on N = 1,000,000 against
scipy and pytransform3d, and one-element exp / log / adjoint against spatialmath, pytransform3d,
scipy; then the same through the group objects (``SE3.exp``, ``X.log()``, ``X.adjoint()``) with
the kernel itself as a "peer" (the ratio is what the object layer costs), ⊕/⊖, screw
interpolation and the geodesic mean.

Kernel level (posekit.ops): arrays in, arrays out. scipy's batch rows are timed both ways where
it matters: building its object only, and through to the same matrices / vectors posekit returns.
Twists are (ω, v) for posekit, scipy and pytransform3d; spatialmath's are (v, ω).
Where ``posekit[fast]`` (numba) is installed the batch exp/log run compiled; the "numpy path"
peer is the same call with the compiled kernels switched off (the reference implementation).
The fair scipy peer of ``SO3.exp`` (a matrix-backed object) is ``from_rotvec(...).as_matrix()``;
``from_rotvec`` alone builds scipy's quaternion-backed object and is shown beside it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from benchmarks.harness import Row, numpy_path, optional
from posekit import SE3, SO3
from posekit.ops import se3_lie, so3

_VW = [3, 4, 5, 0, 1, 2]


def _twists(rng: np.random.Generator, n: int) -> np.ndarray:
    u = rng.standard_normal((n, 3))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    w = u * rng.uniform(0, np.pi, (n, 1))
    return np.concatenate([w, rng.standard_normal((n, 3))], axis=-1)


def _batch_rows(n: int) -> list[Row]:
    xi = _twists(np.random.default_rng(0), n)
    X = se3_lie.exp(xi)
    rv = np.ascontiguousarray(xi[:, :3])
    R = so3.exp(rv)
    g = f"batch N={n:,}"
    sp = optional("scipy.spatial.transform")
    ptt = optional("pytransform3d.trajectories")
    peers: dict[str, Callable[[], Any]]
    rows = []

    peers = {"numpy path": numpy_path(lambda: se3_lie.exp(xi))}
    if sp is not None and hasattr(sp, "RigidTransform"):
        T = sp.RigidTransform.from_matrix(X)
        peers["scipy from_exp_coords"] = lambda: sp.RigidTransform.from_exp_coords(xi)
        peers["scipy -> as_matrix"] = lambda: sp.RigidTransform.from_exp_coords(xi).as_matrix()
    if ptt is not None:
        peers["pytransform3d"] = lambda: ptt.transforms_from_exponential_coordinates(xi)
    rows.append(Row(g, "SE3 exp: twists -> 4x4", lambda: se3_lie.exp(xi), peers,
                    {k: 0.5 for k in peers if k != "numpy path"}, unit="ms"))  # fmt: skip

    peers = {"numpy path": numpy_path(lambda: se3_lie.log(X))}
    if sp is not None and hasattr(sp, "RigidTransform"):
        peers["scipy as_exp_coords"] = lambda: T.as_exp_coords()
        peers["scipy from_matrix ->"] = lambda: sp.RigidTransform.from_matrix(X).as_exp_coords()
    if ptt is not None:
        peers["pytransform3d"] = lambda: ptt.exponential_coordinates_from_transforms(X)
    rows.append(Row(g, "SE3 log: 4x4 -> twists", lambda: se3_lie.log(X), peers,
                    {k: 0.5 for k in peers if k != "numpy path"}, unit="ms"))  # fmt: skip

    peers = {"numpy path": numpy_path(lambda: so3.exp(rv))}
    if sp is not None:
        r = sp.Rotation.from_matrix(R)
        peers["scipy from_rotvec"] = lambda: sp.Rotation.from_rotvec(rv)
        peers["scipy -> as_matrix"] = lambda: sp.Rotation.from_rotvec(rv).as_matrix()
    rows.append(Row(g, "SO3 exp: rotation vectors -> 3x3", lambda: so3.exp(rv), peers,
                    {k: 0.5 for k in peers if k != "numpy path"}, unit="ms"))  # fmt: skip

    peers = {"numpy path": numpy_path(lambda: so3.log(R))}
    if sp is not None:
        peers["scipy as_rotvec"] = lambda: r.as_rotvec()
        peers["scipy from_matrix ->"] = lambda: sp.Rotation.from_matrix(R).as_rotvec()
    rows.append(Row(g, "SO3 log: 3x3 -> rotation vectors", lambda: so3.log(R), peers,
                    {k: 0.5 for k in peers if k != "numpy path"}, unit="ms"))  # fmt: skip

    peers = {}
    if ptt is not None:
        pt_jac = optional("pytransform3d.transformations")
        if pt_jac is not None and n <= 1000:  # a Python loop in pytransform3d: small N only
            peers["pytransform3d loop"] = lambda: [pt_jac.left_jacobian_SE3(x) for x in xi]
    rows.append(Row(g, "SE3 left Jacobians (6x6)", lambda: se3_lie.jac_left(xi), peers,
                    unit="ms"))  # fmt: skip
    return rows


def _one_rows() -> list[Row]:
    xi = _twists(np.random.default_rng(1), 1)[0]
    X = se3_lie.exp(xi)
    g = "one element"
    sm = optional("spatialmath")
    pt = optional("pytransform3d.transformations")
    sp = optional("scipy.spatial.transform")
    exp_p: dict[str, Callable[[], Any]] = {}
    log_p: dict[str, Callable[[], Any]] = {}
    ad_p: dict[str, Callable[[], Any]] = {}
    if sm is not None:
        tw, S = sm.Twist3(xi[_VW]), sm.SE3(X, check=False)
        exp_p["spatialmath Twist3.exp"] = lambda: tw.exp()
        log_p["spatialmath SE3.log"] = lambda: S.log(twist=True)
        ad_p["spatialmath SE3.Ad"] = lambda: S.Ad()
    if pt is not None:
        exp_p["pytransform3d"] = lambda: pt.transform_from_exponential_coordinates(xi)
        log_p["pytransform3d"] = lambda: pt.exponential_coordinates_from_transform(X)
        ad_p["pytransform3d"] = lambda: pt.adjoint_from_transform(X)
    if sp is not None and hasattr(sp, "RigidTransform"):
        T = sp.RigidTransform.from_matrix(X)
        exp_p["scipy"] = lambda: sp.RigidTransform.from_exp_coords(xi)
        log_p["scipy"] = lambda: T.as_exp_coords()
    target = {"spatialmath Twist3.exp": 0.5, "spatialmath SE3.log": 0.5, "spatialmath SE3.Ad": 0.5}
    jac_p: dict[str, Callable[[], Any]] = {}
    if pt is not None:
        jac_p["pytransform3d"] = lambda: pt.left_jacobian_SE3(xi)
    return [
        Row(g, "SE3 exp (6,) -> (4, 4)", lambda: se3_lie.exp(xi), exp_p, target),
        Row(g, "SE3 log (4, 4) -> (6,)", lambda: se3_lie.log(X), log_p, target),
        Row(g, "SE3 adjoint (4, 4) -> (6, 6)", lambda: se3_lie.adjoint(X), ad_p, target),
        Row(g, "SE3 left Jacobian (6,) -> (6, 6)", lambda: se3_lie.jac_left(xi), jac_p),
    ]


def _object_batch_rows(n: int) -> list[Row]:
    xi = _twists(np.random.default_rng(0), n)
    rv = np.ascontiguousarray(xi[:, :3])
    X, R = SE3.exp(xi), SO3.exp(rv)
    M, Rm = X.as_matrix(), R.as_matrix()
    g = f"objects, batch N={n:,}"
    sp = optional("scipy.spatial.transform")
    ptt = optional("pytransform3d.trajectories")
    ex: dict[str, Callable[[], Any]] = {"kernel": lambda: se3_lie.exp(xi)}
    lg: dict[str, Callable[[], Any]] = {"kernel": lambda: se3_lie.log(M)}
    sex: dict[str, Callable[[], Any]] = {"kernel": lambda: so3.exp(rv)}
    slg: dict[str, Callable[[], Any]] = {"kernel": lambda: so3.log(Rm)}
    if sp is not None and hasattr(sp, "RigidTransform"):
        T = sp.RigidTransform.from_matrix(M)
        ex["scipy from_exp_coords"] = lambda: sp.RigidTransform.from_exp_coords(xi)
        lg["scipy as_exp_coords"] = lambda: T.as_exp_coords()
    if ptt is not None:
        ex["pytransform3d"] = lambda: ptt.transforms_from_exponential_coordinates(xi)
        lg["pytransform3d"] = lambda: ptt.exponential_coordinates_from_transforms(M)
    if sp is not None:
        r = sp.Rotation.from_matrix(Rm)
        sex["scipy from_rotvec"] = lambda: sp.Rotation.from_rotvec(rv)
        sex["scipy -> as_matrix"] = lambda: sp.Rotation.from_rotvec(rv).as_matrix()
        slg["scipy as_rotvec"] = lambda: r.as_rotvec()
    half = {k: 0.5 for k in ("scipy from_exp_coords", "scipy as_exp_coords", "pytransform3d",
                             "scipy from_rotvec", "scipy -> as_matrix", "scipy as_rotvec")}  # fmt: skip
    d = 0.1 * xi
    return [
        Row(g, "SE3.exp(xi)", lambda: SE3.exp(xi), ex, half, unit="ms"),
        Row(g, "X.log()", lambda: X.log(), lg, half, unit="ms"),
        Row(g, "SO3.exp(w)", lambda: SO3.exp(rv), sex, half, unit="ms"),
        Row(g, "R.log()", lambda: R.log(), slg, half, unit="ms"),
        Row(
            g,
            "X.plus(d) (= X @ SE3.exp(d))",
            lambda: X.plus(d),
            {"X @ SE3.exp(d)": lambda: X @ SE3.exp(d)},
            unit="ms",
        ),
        Row(g, "X.minus(X0)", lambda: X.minus(X[0]), unit="ms"),
    ]


def _object_one_rows() -> list[Row]:
    xi = _twists(np.random.default_rng(1), 1)[0]
    X = SE3.exp(xi)
    M = X.as_matrix()
    g = "objects, one element"
    sm = optional("spatialmath")
    pt = optional("pytransform3d.transformations")
    ex: dict[str, Callable[[], Any]] = {"kernel": lambda: se3_lie.exp(xi)}
    lg: dict[str, Callable[[], Any]] = {"kernel": lambda: se3_lie.log(M)}
    ad: dict[str, Callable[[], Any]] = {"kernel": lambda: se3_lie.adjoint(M)}
    sc: dict[str, Callable[[], Any]] = {}
    if sm is not None:
        tw, S = sm.Twist3(xi[_VW]), sm.SE3(M, check=False)
        ex["spatialmath Twist3.exp"] = lambda: tw.exp()
        lg["spatialmath SE3.log"] = lambda: S.log(twist=True)
        ad["spatialmath SE3.Ad"] = lambda: S.Ad()
        S1 = sm.SE3(SE3.random(rng=2).as_matrix(), check=False)
        sc["spatialmath SE3.interp"] = lambda: S.interp(S1, 0.3)
    X1 = SE3.random(rng=2)
    if pt is not None:
        sc["pytransform3d transform_sclerp"] = lambda: pt.transform_sclerp(M, X1.as_matrix(), 0.3)
    target = {"spatialmath Twist3.exp": 0.5, "spatialmath SE3.log": 0.5, "spatialmath SE3.Ad": 0.5}
    return [
        Row(g, "SE3.exp(xi)", lambda: SE3.exp(xi), ex, target),
        Row(g, "X.log()", lambda: X.log(), lg, target),
        Row(g, "X.adjoint()", lambda: X.adjoint(), ad, target),
        Row(g, "X.plus(d)", lambda: X.plus(xi), {"X @ SE3.exp(d)": lambda: X @ SE3.exp(xi)}),
        Row(g, "X.minus(Y, jacobians=True)", lambda: X.minus(X1, jacobians=True)),
        Row(
            g,
            "X.interpolate(Y, t, method='screw')",
            lambda: X.interpolate(X1, 0.3, method="screw"),
            sc,
        ),
    ]


def _mean_rows(n: int) -> list[Row]:
    rng = np.random.default_rng(3)
    R = SO3.exp([0.2, 0.1, -0.3]) @ SO3.exp(0.3 * rng.standard_normal((n, 3)))
    X = SE3.exp([0.2, 0.1, -0.3, 1, 2, 3]) @ SE3.exp(0.3 * rng.standard_normal((n, 6)))
    g = f"means, N={n:,}"
    sp = optional("scipy.spatial.transform")
    peers: dict[str, Callable[[], Any]] = {"chordal R.mean()": lambda: R.mean()}
    if sp is not None:
        r = sp.Rotation.from_matrix(R.as_matrix())
        peers["scipy Rotation.mean (chordal)"] = lambda: r.mean()
    return [
        Row(g, "SO3 geodesic_mean()", lambda: R.geodesic_mean(), peers, unit="ms"),
        Row(g, "SE3 geodesic_mean()", lambda: X.geodesic_mean(), unit="ms"),
    ]


def rows(smoke: bool) -> list[Row]:
    n = 1000 if smoke else 1_000_000
    return (
        _batch_rows(n)
        + _one_rows()
        + _object_batch_rows(n)
        + _object_one_rows()
        + _mean_rows(1000 if smoke else 100_000)
    )
