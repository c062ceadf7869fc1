"""The size sweep (issue #16): every batch operation at N = 10³ … 10⁶ and the single element,
posekit as a user calls it (with the compiled extra when installed), posekit's numpy path
(``POSEKIT_NO_COMPILE``), scipy, and the best other peer that has the operation, in one
process; memory-bound rows also against a ``memcpy`` of their input + output.

The compiled kernels are loaded before timing (as in any process that has run one batch of
2048 floats or more; the one-off load is measured by :func:`extra`'s first line).
``python -m benchmarks --only=sweep`` prints the tables; ``--smoke`` runs each once at N = 10;
``POSEKIT_SWEEP_ONLY=apply,inv`` keeps the cases whose name contains one of the words.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from functools import lru_cache
from typing import Any

import numpy as np

from benchmarks.harness import SIZES, Row, SweepCase, memcpy, numpy_path, optional, sweep
from posekit import SE3, SO3, _fast
from posekit.geodesy import ecef_from_geodetic, enu_from_ecef, enu_from_geodetic, geodetic_from_ecef
from posekit.ops import euler, quat, se3, so3

Fns = dict[str, Callable[[], Any]]


def rows(smoke: bool) -> list[Row]:
    return []  # the sweep prints its own tables (extra)


@lru_cache(maxsize=8)  # every case at one size shares its inputs (~0.5 GB at 1e6)
def _data(n: int) -> dict[str, Any]:
    rng = np.random.default_rng(0)
    m = max(n, 1)
    q = quat.normalize(rng.standard_normal((m, 4)))
    R = quat.matrix_from_quat(q)
    pts = rng.standard_normal((m, 3))
    d = {
        "q": q,
        "q2": quat.normalize(rng.standard_normal((m, 4))),
        "R": R,
        "rv": so3.rotvec_from_matrix(R),
        "pts": pts,
        "eul": rng.uniform(-3, 3, (m, 3)),
        "X": se3.from_rt(R, pts),
        "llh": np.stack(
            [rng.uniform(-90, 90, m), rng.uniform(-180, 180, m), rng.uniform(-1e3, 1e4, m)], -1
        ),
    }
    d["R2"] = quat.matrix_from_quat(d["q2"])
    d["xyz"] = ecef_from_geodetic(d["llh"], degrees=True)
    if n == 1:  # the single element: batch shape ()
        d = {k: v[0] for k, v in d.items()}
    return d


def _case(name: str, build: Callable[[dict[str, Any], Any, Any], tuple[Fns, Any]]) -> SweepCase:
    sp, nq = optional("scipy.spatial.transform"), optional("quaternion")

    def make(n: int) -> tuple[Fns, Any]:
        fns, floor = build(_data(n), sp, nq)
        first = next(iter(fns))
        fns = {
            first: fns[first],
            "numpy path": numpy_path(fns[first]),
            **dict(list(fns.items())[1:]),
        }
        return fns, floor if n > 1 else None

    return SweepCase(name, make)


def _apply(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    S, pts = SO3._unchecked(d["R"]), d["pts"]
    fns: Fns = {"posekit": lambda: S.apply(pts)}
    if sp:
        r = sp.Rotation.from_matrix(d["R"])
        fns["scipy"] = lambda: r.apply(pts)
    fns["numpy einsum"] = lambda: np.einsum("...ij,...j->...i", d["R"], pts)
    return fns, memcpy(d["R"], pts, pts)


def _apply_one(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    R0 = d["R"] if np.ndim(d["R"]) == 2 else d["R"][0]
    S, pts = SO3._unchecked(R0), d["pts"]
    fns: Fns = {"posekit": lambda: S.apply(pts)}
    if sp:
        r = sp.Rotation.from_matrix(R0)
        fns["scipy"] = lambda: r.apply(pts)
    # scipy's time here tracks numpy's unblocked product (threaded OpenBLAS: two cores when the
    # machine is quiet, spinning threads when it is loaded); posekit's numpy path keeps one
    fns["numpy R @ pᵀ (BLAS threads)"] = lambda: (R0 @ pts.T).T
    return fns, memcpy(pts, pts)


def _se3_apply(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    T, pts = SE3._unchecked(d["X"]), d["pts"]
    fns: Fns = {"posekit": lambda: T.apply(pts)}
    if sp and hasattr(sp, "RigidTransform"):
        rt = sp.RigidTransform.from_matrix(d["X"])
        fns["scipy"] = lambda: rt.apply(pts)
    return fns, memcpy(d["X"], pts, pts)


def _se3_apply_one(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    X0 = d["X"] if np.ndim(d["X"]) == 2 else d["X"][0]
    T, pts = SE3._unchecked(X0), d["pts"]
    fns: Fns = {"posekit": lambda: T.apply(pts)}
    if sp and hasattr(sp, "RigidTransform"):
        rt = sp.RigidTransform.from_matrix(X0)
        fns["scipy"] = lambda: rt.apply(pts)
    return fns, memcpy(pts, pts)


def _se3_apply_vectors(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    T, pts = SE3._unchecked(d["X"]), d["pts"]
    fns: Fns = {"posekit": lambda: T.apply_vectors(pts)}
    if sp:
        r = sp.Rotation.from_matrix(d["R"])  # scipy: the rotation part
        fns["scipy"] = lambda: r.apply(pts)
    return fns, memcpy(d["X"], pts, pts)


def _compose(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    S1, S2 = SO3._unchecked(d["R"]), SO3._unchecked(d["R2"])
    fns: Fns = {"posekit": lambda: S1 @ S2}
    if sp:
        r1, r2 = sp.Rotation.from_matrix(d["R"]), sp.Rotation.from_matrix(d["R2"])
        fns["scipy"] = lambda: r1 * r2
    fns["numpy matmul"] = lambda: np.matmul(d["R"], d["R2"])
    return fns, memcpy(d["R"], d["R2"], d["R"])


def _se3_compose(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    X1 = SE3._unchecked(d["X"])
    X2 = X1.inv()
    fns: Fns = {"posekit": lambda: X1 @ X2}
    if sp and hasattr(sp, "RigidTransform"):
        t1, t2 = sp.RigidTransform.from_matrix(d["X"]), sp.RigidTransform.from_matrix(X2._m)
        fns["scipy"] = lambda: t1 * t2
    fns["numpy matmul"] = lambda: np.matmul(d["X"], X2._m)
    return fns, memcpy(d["X"], d["X"], d["X"])


def _quat_mul(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    q1, q2 = d["q"], d["q2"]
    fns: Fns = {"posekit": lambda: quat.multiply(q1, q2)}
    if sp:
        r1, r2 = sp.Rotation.from_quat(q1[..., [1, 2, 3, 0]]), sp.Rotation.from_quat(q2)
        fns["scipy"] = lambda: r1 * r2
    if nq:
        a1, a2 = nq.as_quat_array(q1), nq.as_quat_array(q2)
        fns["numpy-quaternion"] = lambda: a1 * a2
    return fns, memcpy(q1, q2, q1)


def _inverse(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    T = SE3._unchecked(d["X"])
    fns: Fns = {"posekit": lambda: T.inv()}
    if sp and hasattr(sp, "RigidTransform"):
        rt = sp.RigidTransform.from_matrix(d["X"])
        fns["scipy"] = lambda: rt.inv()
    ptt = optional("pytransform3d.trajectories")
    if ptt and np.ndim(d["X"]) == 3:
        fns["pytransform3d"] = lambda: ptt.invert_transforms(d["X"])
    return fns, memcpy(d["X"], d["X"])


def _rotvec_to_matrix(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    rv = d["rv"]
    fns: Fns = {"posekit": lambda: SO3.from_rotvec(rv).as_matrix()}
    if sp:
        fns["scipy"] = lambda: sp.Rotation.from_rotvec(rv).as_matrix()
    if nq:
        fns["numpy-quaternion"] = lambda: nq.as_rotation_matrix(nq.from_rotation_vector(rv))
    return fns, memcpy(rv, d["R"])  # reads 24 B, writes 72 B per element (the SIMD loop: #16)


def _matrix_to_rotvec(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    R = d["R"]
    S = SO3._unchecked(R)
    fns: Fns = {"posekit": lambda: S.as_rotvec()}
    if sp:
        fns["scipy"] = lambda: sp.Rotation.from_matrix(R).as_rotvec()
    ptr = optional("pytransform3d.batch_rotations")
    if ptr:
        fns["pytransform3d"] = lambda: ptr.axis_angles_from_matrices(R)
    return fns, None


def _matrix_to_quat(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    R = d["R"]
    S = SO3._unchecked(R)
    fns: Fns = {"posekit": lambda: S.as_quat()}
    if sp:
        fns["scipy"] = lambda: sp.Rotation.from_matrix(R).as_quat()
    ptr = optional("pytransform3d.batch_rotations")
    if ptr:
        fns["pytransform3d"] = lambda: ptr.quaternions_from_matrices(R)
    return fns, memcpy(R, d["q"])


def _quat_to_matrix(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    q = d["q"]
    fns: Fns = {"posekit": lambda: SO3.from_quat(q).as_matrix()}
    if sp:
        xyzw = q[..., [1, 2, 3, 0]]
        fns["scipy"] = lambda: sp.Rotation.from_quat(xyzw).as_matrix()
    if nq:
        a = nq.as_quat_array(q)
        fns["numpy-quaternion"] = lambda: nq.as_rotation_matrix(a)
    return fns, memcpy(q, d["R"])


def _from_matrix(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    R = d["R"]
    fns: Fns = {"posekit": lambda: SO3.from_matrix(R)}
    if sp:
        fns["scipy"] = lambda: sp.Rotation.from_matrix(R)
    return fns, memcpy(R)


def _euler_to_matrix(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    e = d["eul"]
    fns: Fns = {"posekit": lambda: euler.matrix_from_euler(e, "zy'x''")}
    if sp:
        fns["scipy"] = lambda: sp.Rotation.from_euler("ZYX", e).as_matrix()
    nv = optional("nvector")
    if nv and np.ndim(e) == 2:
        fns["nvector"] = lambda: nv.zyx2R(e[:, 0], e[:, 1], e[:, 2])
    return fns, None


def _matrix_to_euler(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    R = d["R"]
    fns: Fns = {"posekit": lambda: euler.euler_from_matrix(R, "zy'x''")}
    if sp:
        fns["scipy"] = lambda: sp.Rotation.from_matrix(R).as_euler("ZYX")
    return fns, None


def _geodetic_to_ecef(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    llh = d["llh"]
    fns: Fns = {"posekit": lambda: ecef_from_geodetic(llh, degrees=True)}
    pyproj = optional("pyproj")
    if pyproj:
        t = pyproj.Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)
        lat, lon, h = np.moveaxis(llh, -1, 0)
        fns["pyproj"] = lambda: t.transform(lon, lat, h)
    return fns, None


def _ecef_to_geodetic(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    xyz = d["xyz"]
    fns: Fns = {"posekit": lambda: geodetic_from_ecef(xyz, degrees=True)}
    pyproj = optional("pyproj")
    if pyproj:
        t = pyproj.Transformer.from_crs("EPSG:4978", "EPSG:4979", always_xy=True)
        x, y, z = np.moveaxis(xyz, -1, 0)
        fns["pyproj"] = lambda: t.transform(x, y, z)
    return fns, None


def _geodetic_to_enu(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    llh, llh0 = d["llh"], np.array([48.1, 11.6, 520.0])
    fns: Fns = {"posekit": lambda: enu_from_geodetic(llh, llh0, degrees=True)}
    pm = optional("pymap3d")
    if pm:
        lat, lon, h = np.moveaxis(llh, -1, 0)
        fns["pymap3d"] = lambda: pm.geodetic2enu(lat, lon, h, *llh0)
    return fns, None


def _ecef_to_enu(d: dict[str, Any], sp: Any, nq: Any) -> tuple[Fns, Any]:
    xyz, llh0 = d["xyz"], np.array([48.1, 11.6, 520.0])
    fns: Fns = {"posekit": lambda: enu_from_ecef(xyz, llh0, degrees=True)}
    pm = optional("pymap3d")
    if pm:
        x, y, z = np.moveaxis(xyz, -1, 0)
        fns["pymap3d"] = lambda: pm.ecef2enu(x, y, z, *llh0)
    return fns, None


CASES = [
    _case("SO3.apply(points), one rotation per point", _apply),
    _case("SO3.apply(points), one rotation for all points", _apply_one),
    _case("SE3.apply(points), one transform per point", _se3_apply),
    _case("SE3.apply(points), one transform for all points", _se3_apply_one),
    _case("SE3.apply_vectors, one transform per vector", _se3_apply_vectors),
    _case("SO3 @ SO3", _compose),
    _case("SE3 @ SE3", _se3_compose),
    _case("quaternion product (ops.quat.multiply)", _quat_mul),
    _case("SE3.inv()", _inverse),
    _case("rotation vector -> matrix (SO3.from_rotvec().as_matrix())", _rotvec_to_matrix),
    _case("matrix -> rotation vector (SO3.as_rotvec)", _matrix_to_rotvec),
    _case("matrix -> quaternion (SO3.as_quat)", _matrix_to_quat),
    _case("quaternion -> matrix (SO3.from_quat().as_matrix())", _quat_to_matrix),
    _case("SO3.from_matrix (checked; scipy orthonormalises)", _from_matrix),
    _case("Euler zy'x'' -> matrix", _euler_to_matrix),
    _case("matrix -> Euler zy'x''", _matrix_to_euler),
    _case("geodetic -> ECEF (degrees)", _geodetic_to_ecef),
    _case("ECEF -> geodetic (degrees)", _ecef_to_geodetic),
    _case("geodetic -> ENU, one origin (degrees)", _geodetic_to_enu),
    _case("ECEF -> ENU, one origin (degrees)", _ecef_to_enu),
]


_FIRST_CALL = (
    "import time, numpy as np; t = time.perf_counter(); import posekit; t1 = time.perf_counter();"
    "posekit.SO3.from_rotvec(np.ones((1000, 3))).as_matrix(); t2 = time.perf_counter();"
    "print(f'{(t1 - t) * 1e3:.0f} {(t2 - t1) * 1e3:.0f}')"
)


def _first_call() -> str:
    """A fresh process: ``import posekit``, then its first batch call (loads the cached kernels)."""
    out = subprocess.run([sys.executable, "-c", _FIRST_CALL], capture_output=True, text=True)
    if out.returncode != 0:
        return "first call: failed"
    imp, first = out.stdout.split()
    return (
        f"fresh process: import posekit {imp} ms, first batch call {first} ms (loads the kernels)"
    )


def extra(smoke: bool) -> Iterator[str]:
    t = time.perf_counter()
    loaded = bool(_fast.load())
    lines = [
        f"compiled extra: {'loaded' if loaded else 'not installed'}"
        f" ({(time.perf_counter() - t) * 1e3:.0f} ms in this process)",
        _first_call(),
    ]
    sizes = (1, 10) if smoke else (1, *SIZES)
    yield from lines
    only = os.environ.get("POSEKIT_SWEEP_ONLY", "")  # e.g. "apply,inv": cases whose name has one
    cases = [c for c in CASES if not only or any(o in c.name for o in only.split(","))]
    yield from sweep(cases, sizes, smoke)
