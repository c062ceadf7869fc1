"""The guided tour: the lecture "Position und Orientierung", slide by slide, computed live."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

import numpy as np

import posekit as pk

SECTIONS: list[tuple[str, Callable[[], None]]] = []


def section(title: str) -> Callable[[Callable[[], None]], Callable[[], None]]:
    def register(fn: Callable[[], None]) -> Callable[[], None]:
        SECTIONS.append((title, fn))
        return fn

    return register


def show(label: str, value: object) -> None:
    text = (
        np.array2string(value, precision=4, suppress_small=True)
        if isinstance(value, np.ndarray)
        else str(value)
    )
    pad = "\n    " if "\n" in text else " "
    print(f"  {label}:{pad}{text.replace(chr(10), chr(10) + '    ')}")


@section("2D rotation matrix: p^A = T_B^A p^B")
def _rotation_2d() -> None:
    T_AB = pk.SO2.from_angle(30, degrees=True, frames=("A", "B"))
    show("T_B^A = R(30°)", T_AB.as_matrix())
    show("p^B = (2, 0)  ->  p^A", T_AB.apply([2.0, 0.0]))


@section("Rotation matrices form the group SO(3): RᵀR = I, det R = 1, R⁻¹ = Rᵀ, not commutative")
def _so3_properties() -> None:
    R = pk.SO3.random(rng=1)
    M = R.as_matrix()
    show("max |RᵀR − I|", float(np.abs(M.T @ M - np.eye(3)).max()))
    show("det R", float(np.linalg.det(M)))
    A, B = pk.SO3.rx(np.pi / 2), pk.SO3.rz(np.pi / 2)
    show("R(x,90°) R(z,90°) == R(z,90°) R(x,90°)?", (A @ B).allclose(B @ A))


@section("Homogeneous transforms SE(3): T = Tl(t) R̃, closed-form inverse [Rᵀ, −Rᵀt]")
def _homogeneous() -> None:
    X_AB = pk.SE3.from_translation([1.0, 2.0, 0.0], frames=("A", "C")) @ pk.SE3.from_rotation(
        pk.SO3.rz(90, degrees=True), frames=("C", "B")
    )
    print(f"  {X_AB!r}".replace("\n", "\n  "))
    show("T T⁻¹ == I", (X_AB @ X_AB.inv()).allclose(pk.SE3.identity()))
    p_B = pk.Points([1.0, 0.0, 0.0], frame="B")
    v_B = pk.Vectors([1.0, 0.0, 0.0], frame="B")
    show("point (1,0,0) in B, expressed in A", X_AB.apply(p_B))
    show("free vector (1,0,0) in B, expressed in A (rotated only)", X_AB.apply(v_B))


@section("Euler angles: yaw-pitch-roll zy'x'' = fixed axes xyz in reverse order")
def _euler() -> None:
    psi, theta, phi = np.deg2rad([30.0, 20.0, 10.0])
    R = pk.SO3.from_euler([psi, theta, phi], "zy'x''")
    show("R(zy'x'', 30°, 20°, 10°)", R.as_matrix())
    fixed = pk.SO3.from_euler([phi, theta, psi], "xyz", convention="extrinsic")
    show("equals R(xyz fixed, 10°, 20°, 30°)", R.allclose(fixed))
    lock = pk.SO3.from_ypr(40, 90, 10, degrees=True)
    show(
        "built from yaw 40°, pitch 90°, roll 10° (gimbal lock): as_ypr [deg]",
        lock.as_ypr(degrees=True),
    )
    print("    (at lock only yaw − roll = 30° is defined; posekit's rule puts roll = 0)")
    show("  gimbal lock flagged", bool(lock.gimbal_lock("zy'x''")))
    show(
        "  angles reproduce R to",
        float(np.abs(pk.SO3.from_ypr(lock.as_ypr()).as_matrix() - lock.as_matrix()).max()),
    )


@section("Frames: the index cancellation, checked (Merkhilfe Indexlöschung)")
def _frames() -> None:
    X_WB = pk.SE3.from_translation([1.0, 0.0, 0.0], frames=("world", "base"))
    X_BG = pk.SE3.from_translation([0.0, 0.0, 0.5], frames=("base", "gripper"))
    show("X_WB @ X_BG labelled", (X_WB @ X_BG).frames)
    try:
        X_BG @ X_WB
    except pk.FrameError as exc:
        show("X_BG @ X_WB raises FrameError", exc)
    g = pk.FrameGraph()
    for X in (X_WB, X_BG, pk.SE3.from_translation([0.0, 2.0, 1.0], frames=("world", "camera"))):
        g.add(X)
    print("  " + str(g).replace("\n", "\n  "))
    show("gripper seen from the camera", g.get("camera", "gripper").translation)


@section("Rotation axis: eigenvector of eigenvalue 1; quaternions q (0 + x) q⁻¹")
def _axis_and_quaternions() -> None:
    R = pk.SO3.from_axis_angle([1.0, 1.0, 0.0], 120, degrees=True)
    axis, angle = R.as_axis_angle(degrees=True, method="eig")
    show("eigenvector method: axis, angle [deg]", f"{np.round(axis, 6)}, {angle:.6f}")
    q = R.as_quat()
    show("quaternion (w, x, y, z)", q)
    show("q and −q are the same rotation", pk.SO3.from_quat(q).allclose(pk.SO3.from_quat(-q)))
    from posekit.ops import quat

    x = np.array([0.0, 0.0, 1.0])
    show(
        "q (0 + x) q⁻¹ == R x  (posekit.ops.quat.rotate_sandwich)",
        bool(np.allclose(quat.rotate_sandwich(q, x), R.apply(x))),
    )


@section("Puma 560: the lecture's DH table, forward kinematics, all eight inverse solutions")
def _puma() -> None:
    robot = pk.puma560()
    X = robot.fk(robot.qd)
    show("T_6^0 at the drawn pose θ = (0, 0, 90°, 0, 0, 0)", X.as_matrix())
    show("  labelled", X.frames)
    q_true = np.array([20.0, -40.0, 60.0, 10.0, 30.0, 45.0])
    target = robot.fk(np.deg2rad(q_true))
    show("a target pose: FK of q [deg]", q_true)
    sol = robot.ik(target)
    show(
        "closed form: branches valid / within limits",
        f"{int(sol.valid.sum())} / {int(sol.within_limits.sum())}",
    )
    worst = max(
        float(np.abs(robot.fk(q).as_matrix() - target.as_matrix()).max()) for q in sol.q[sol.valid]
    )
    show("  worst FK(IK(T)) − T over the branches", f"{worst:.1e}")
    q, found = sol.nearest(robot.qz)
    show(f"  the in-limits solution nearest q = 0 [deg] (found: {bool(found)})", np.rad2deg(q))
    num = robot.ik_numeric(target, rng=0)
    show(
        "numeric (damped Newton) success, position error [m]",
        f"{bool(num.success)}, {float(num.pos_error):.1e}",
    )


@section("Geodesy: WGS84 ⇄ ECEF, ENU as a frame, GPS fix from four or more satellites")
def _geodesy() -> None:
    from posekit import geodesy

    site = np.array([48.137, 11.575, 519.0])  # Munich, degrees and metres
    p = geodesy.ecef_from_geodetic(site, degrees=True)
    show("ECEF of (48.137°, 11.575°, 519 m) [m]", p)
    show("  back to geodetic", geodesy.geodetic_from_ecef(p, degrees=True))
    X_ECEF_ENU = geodesy.enu_frame(site, degrees=True)
    print(f"  the ENU frame at that site, X_ECEF_ENU = {X_ECEF_ENU!r}".replace("\n", "\n  "))
    rng = np.random.default_rng(1)
    az = rng.uniform(0, 2 * np.pi, 8)
    el = rng.uniform(np.deg2rad(15), np.deg2rad(85), 8)
    enu = geodesy.enu_from_aer(np.stack([az, el, np.full(8, 2.2e7)], axis=-1))
    sats = X_ECEF_ENU.apply(enu)
    bias = 1.5e-4 * 299_792_458.0
    rho = np.linalg.norm(sats - p, axis=-1) + bias
    fix = geodesy.solve_position(sats, rho)
    show(
        "GPS fix from 8 satellites (4 are the minimum): position error [m]",
        f"{float(np.linalg.norm(fix.position - p)):.1e}",
    )
    show(
        "  clock bias [m]: solved, true (1.5e-4 s × c)", f"{float(fix.clock_bias):.3f}, {bias:.3f}"
    )
    show(
        "  DOP (G, P, H, V, T)",
        np.array([fix.dop.gdop, fix.dop.pdop, fix.dop.hdop, fix.dop.vdop, fix.dop.tdop]),
    )


def tour(out: Path | None = None) -> int:
    """Print every section; with ``out``, also write the tour's figures there. Exit status."""
    print("posekit — a guided tour of the lecture 'Position und Orientierung'\n")
    for i, (title, fn) in enumerate(SECTIONS, 1):
        print(f"{i}. {title}")
        fn()
        print()
    if out is not None:
        from posekit.cli.figures import write_tour_figures

        for path in write_tour_figures(out):
            print(f"  wrote {path}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "tour",
        help="a guided tour through the lecture, computed live",
        description="Walk through the lecture chapter by chapter with computed numbers.",
    )
    p.add_argument("--out", type=Path, metavar="DIR", help="also write the tour's figures to DIR")
    p.set_defaults(run=lambda args: tour(args.out))
