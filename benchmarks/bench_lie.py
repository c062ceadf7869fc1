"""Lie kernels (issue #11): SE(3)/SO(3) exp and log on N = 1,000,000 against scipy and
pytransform3d, and one-element exp / log / adjoint against spatialmath, pytransform3d, scipy.

Kernel level (posekit.ops): arrays in, arrays out. scipy's batch rows are timed both ways where
it matters: building its object only, and through to the same matrices / vectors posekit returns.
Twists are (ω, v) for posekit, scipy and pytransform3d; spatialmath's are (v, ω).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from benchmarks.harness import Row, optional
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

    peers = {}
    if sp is not None and hasattr(sp, "RigidTransform"):
        T = sp.RigidTransform.from_matrix(X)
        peers["scipy from_exp_coords"] = lambda: sp.RigidTransform.from_exp_coords(xi)
        peers["scipy -> as_matrix"] = lambda: sp.RigidTransform.from_exp_coords(xi).as_matrix()
    if ptt is not None:
        peers["pytransform3d"] = lambda: ptt.transforms_from_exponential_coordinates(xi)
    rows.append(Row(g, "SE3 exp: twists -> 4x4", lambda: se3_lie.exp(xi), peers,
                    {k: 0.5 for k in peers}, unit="ms"))  # fmt: skip

    peers = {}
    if sp is not None and hasattr(sp, "RigidTransform"):
        peers["scipy as_exp_coords"] = lambda: T.as_exp_coords()
        peers["scipy from_matrix ->"] = lambda: sp.RigidTransform.from_matrix(X).as_exp_coords()
    if ptt is not None:
        peers["pytransform3d"] = lambda: ptt.exponential_coordinates_from_transforms(X)
    rows.append(Row(g, "SE3 log: 4x4 -> twists", lambda: se3_lie.log(X), peers,
                    {k: 0.5 for k in peers}, unit="ms"))  # fmt: skip

    peers = {}
    if sp is not None:
        r = sp.Rotation.from_matrix(R)
        peers["scipy from_rotvec"] = lambda: sp.Rotation.from_rotvec(rv)
        peers["scipy -> as_matrix"] = lambda: sp.Rotation.from_rotvec(rv).as_matrix()
    rows.append(Row(g, "SO3 exp: rotation vectors -> 3x3", lambda: so3.exp(rv), peers,
                    {k: 0.5 for k in peers}, unit="ms"))  # fmt: skip

    peers = {}
    if sp is not None:
        peers["scipy as_rotvec"] = lambda: r.as_rotvec()
        peers["scipy from_matrix ->"] = lambda: sp.Rotation.from_matrix(R).as_rotvec()
    rows.append(Row(g, "SO3 log: 3x3 -> rotation vectors", lambda: so3.log(R), peers,
                    {k: 0.5 for k in peers}, unit="ms"))  # fmt: skip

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


def rows(smoke: bool) -> list[Row]:
    return _batch_rows(1000 if smoke else 1_000_000) + _one_rows()
