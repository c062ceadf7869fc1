"""Chapters 1-9: frames, points and bodies; 2D/3D rotations; homogeneous transforms; Euler
systems and yaw-pitch-roll; index cancellation, coordinate change vs rotation."""

from __future__ import annotations

import textwrap

import numpy as np

import posekit as pk
from posekit.cli.tour._show import (
    DEG,
    WIDTH,
    R_axis,
    check,
    close,
    err,
    fmt,
    hom,
    robot_scene,
    section,
    show,
    table,
)
from posekit.ops import euler


@section("Coordinate systems, points and bodies: a pose is the transform T_B^A")
def _basics() -> None:
    p_A = np.array([1.0, 2.0, 0.5])
    show("a point P as its position vector in the frame A, p^A = (x_p, y_p, z_p)", p_A)
    X_AB = pk.SE3(pk.SO3.rz(30, degrees=True), [2.0, 1.0, 0.0], frames=("A", "B"))
    print("  a body carries its own frame B; its pose in A is T_B^A, in code X_AB:")
    print("    " + repr(X_AB).replace("\n", "\n    "))
    R_AB, t = X_AB.rotation.as_matrix(), X_AB.translation
    show("translation t: the origin of B in A", t)
    show("rotation: the columns of R are B's axes x_B, y_B, z_B expressed in A", R_AB)
    check(
        "B is right-handed too: x_B × y_B = z_B",
        err(np.cross(R_AB[:, 0], R_AB[:, 1]), R_AB[:, 2]) < 1e-14,
    )


@section("2D rotation matrix R(θ): p^A = T_B^A p^B; the properties of SO(2)")
def _rotation_2d() -> None:
    theta = 30 * DEG
    T_AB = pk.SO2.from_angle(theta, frames=("A", "B"))
    R = T_AB.as_matrix()
    show("T_B^A = R(30°)", R)
    c, s = np.cos(theta), np.sin(theta)
    close("R(θ) = [[cos θ, −sin θ], [sin θ, cos θ]]", R, [[c, -s], [s, c]])
    p_B = np.array([2.0, 1.0])
    p_A = T_AB.apply(p_B)
    show("p^B = (2, 1)  ->  p^A = T_B^A p^B", p_A)
    close("p^A = (x cos θ − y sin θ, x sin θ + y cos θ)", p_A, [2 * c - s, 2 * s + c])
    close("orthonormal: RᵀR = RRᵀ = I", np.stack([R.T @ R, R @ R.T]), [np.eye(2)] * 2)
    close("right-handed: det R = 1", np.linalg.det(R), 1.0)
    close("R⁻¹ = Rᵀ  (posekit's inverse against a general one)", T_AB.inv(), np.linalg.inv(R))
    a, b = pk.SO2.from_angle(0.4), pk.SO2.from_angle(1.1)
    check(
        "commutative in 2D: R(α)R(β) = R(β)R(α) = R(α + β)",
        (a @ b).allclose(b @ a) and (a @ b).allclose(pk.SO2.from_angle(1.5)),
    )


@section("3D rotation matrices: the group SO(3), checked; not commutative")
def _so3_properties() -> None:
    R1, R2 = pk.SO3.random(rng=1), pk.SO3.random(rng=2)
    M = R1.as_matrix()
    show("a rotation R (seeded random); its columns are B's unit vectors in A", M)
    close("columns have unit norm", np.linalg.norm(M, axis=0), np.ones(3))
    close("orthonormal: RᵀR = RRᵀ = I", np.stack([M.T @ M, M @ M.T]), [np.eye(3)] * 2)
    close("right-handed: det R = 1", np.linalg.det(M), 1.0)
    close("R⁻¹ = Rᵀ  (posekit's inverse against a general one)", R1.inv(), np.linalg.inv(M))
    P = (R1 @ R2).as_matrix()
    close("closed: R₁R₂ is a rotation again (RᵀR = I)", P.T @ P, np.eye(3))
    A, B = pk.SO3.rx(90, degrees=True), pk.SO3.rz(90, degrees=True)
    d = err(A @ B, B @ A)
    check("not commutative: R(x,90°) R(z,90°) ≠ R(z,90°) R(x,90°)", d > 0.5, f"differ by {d:.0f}")


@section("Elementary rotations R(x,α), R(y,β), R(z,γ) (right-hand rule)")
def _elementary() -> None:
    a = 30 * DEG
    builders = {"x": pk.SO3.rx, "y": pk.SO3.ry, "z": pk.SO3.rz}
    show("R(y, 30°)  (note: +sin θ top right, the cyclic order z → x)", pk.SO3.ry(a).as_matrix())
    for axis, build in builders.items():
        close(f"R({axis}, 30°) = the lecture's matrix", build(a), R_axis(axis, a))
    e = np.eye(3)
    quarter = [
        pk.SO3.rz(90, degrees=True).apply(e[0]),
        pk.SO3.rx(90, degrees=True).apply(e[1]),
        pk.SO3.ry(90, degrees=True).apply(e[2]),
    ]
    close(
        "positive sense: R(z,90°)e_x = e_y, R(x,90°)e_y = e_z, R(y,90°)e_z = e_x",
        quarter,
        [e[1], e[2], e[0]],
    )


@section("Translation and homogeneous coordinates: Tl(t), R̃")
def _homogeneous() -> None:
    t = np.array([1.0, 2.0, 3.0])
    p_B = np.array([0.5, -1.0, 2.0])
    show("p^A = p^B + t for p^B = (0.5, −1, 2), t = (1, 2, 3)", p_B + t)
    Tl_t = pk.SE3.from_translation(t)
    show("Tl(t) = [[I, t], [0, 1]]", Tl_t.as_matrix())
    p_h = np.append(p_B, 1.0)
    close("p̃^A = Tl(t) p̃^B with p̃ = (x, y, z, 1)", Tl_t.as_matrix() @ p_h, np.append(p_B + t, 1))
    close(
        "posekit applies it to plain points: Tl(t).apply(p^B) = p^B + t", Tl_t.apply(p_B), p_B + t
    )
    R = pk.SO3.from_ypr(30, 20, 10, degrees=True)
    R_h = pk.SE3.from_rotation(R).as_matrix()
    close("R̃ = [[R, 0], [0, 1]] and R̃ p̃ = (R p, 1)", R_h @ p_h, np.append(R.apply(p_B), 1))


@section("Homogeneous transforms SE(2), SE(3): T = Tl(t) R̃, composition, closed-form inverse")
def _transforms() -> None:
    t, R = np.array([1.0, 2.0, 0.0]), pk.SO3.rz(90, degrees=True)
    X_AC = pk.SE3.from_translation(t, frames=("A", "C"))  # C: A shifted by t
    X_CB = pk.SE3.from_rotation(R, frames=("C", "B"))  # B: C rotated by R
    X_AB = X_AC @ X_CB
    show("T_B^A = T_C^A T_B^C = Tl(t) R̃, labelled", X_AB.frames)
    show("  its matrix", X_AB.as_matrix())
    close("  = [[R, t], [0, 1]]", X_AB, hom(t=t) @ hom(R.as_matrix()))
    T2 = pk.SE2.from_xytheta(1.0, 2.0, 30, degrees=True)
    c, s = np.cos(30 * DEG), np.sin(30 * DEG)
    close(
        "2D: T = [[R(θ), t], [0, 1]] for (x, y, θ) = (1, 2, 30°)",
        T2.as_matrix(),
        [[c, -s, 1], [s, c, 2], [0, 0, 1]],
    )
    X_BD = pk.SE3(pk.SO3.rx(0.7), [0.0, 0.3, 0.1], frames=("B", "D"))
    p_D = np.array([0.2, 0.1, -0.4])
    close(
        "composition: p^A = T_D^A p^D = T_B^A (T_D^B p^D)",
        (X_AB @ X_BD).apply(p_D),
        X_AB.apply(X_BD.apply(p_D)),
    )
    X = pk.SE3(pk.SO3.from_ypr(0.3, -0.2, 1.0), [0.4, -1.2, 2.0])
    M, Rm, tv = X.as_matrix(), X.rotation.as_matrix(), X.translation
    closed = np.block([[Rm.T, (-Rm.T @ tv)[:, None]], [np.zeros((1, 3)), np.ones((1, 1))]])
    close("inverse in closed form: T⁻¹ = [[Rᵀ, −Rᵀt], [0, 1]]", X.inv(), closed)
    close("  equals numpy's general inverse", X.inv(), np.linalg.inv(M))
    close("  T T⁻¹ = I", X @ X.inv(), np.eye(4))
    d = err(X @ X_AB, X_AB @ X)
    check("SE(3) is not commutative: T₁T₂ ≠ T₂T₁", d > 0.1, f"differ by {d:.2f}")


def primed(axes: str) -> str:
    """``"zyx"`` -> ``"zy'x''"``: the lecture's notation for rotated axes."""
    return f"{axes[0]}{axes[1]}'{axes[2]}''"


@section("The 12 Euler systems (rotated axes, the lecture's zy'x'' notation)")
def _euler_systems() -> None:
    R = pk.SO3.random(rng=5)
    print("  one rotation R (seeded random) in each system: angles, and R rebuilt from them")
    rows, worst, fixed = [], 0.0, 0.0
    for axes in euler.SEQUENCES:
        seq = primed(axes)
        angles = R.as_euler(seq)
        # the definition: rotated axes a b' c'' = R(a,α) R(b,β) R(c,γ), written out with numpy
        product = (
            R_axis(axes[0], angles[0]) @ R_axis(axes[1], angles[1]) @ R_axis(axes[2], angles[2])
        )
        e = max(err(product, R), err(pk.SO3.from_euler(angles, seq), product))
        worst = max(worst, e)
        kind = "proper Euler" if axes[0] == axes[2] else "Cardan (Tait–Bryan)"
        rows.append([seq, kind, fmt(np.rad2deg(angles)), f"{e:.0e}"])
        # fixed axes c b a (γ, β, α): R(a,α) R(b,β) R(c,γ) again — c turns first, about fixed c
        ext = pk.SO3.from_euler(angles[::-1], axes[::-1], convention="extrinsic")
        fixed = max(fixed, err(ext, product))
    table(["system", "kind", "angles [deg]", "|R(a)R(b)R(c) − R|"], rows)
    check(
        "all 12: R(a,α) R(b,β) R(c,γ) of the angles is R, and from_euler builds exactly that",
        worst < 1e-14,
        f"max error {worst:.1e}",
    )
    check(
        "rotated axes abc = fixed axes cba, angles reversed (all 12, against the product)",
        fixed < 1e-14,
        f"max error {fixed:.1e}",
    )


@section("Yaw-pitch-roll zy'x'' = R(z,ψ) R(y,θ) R(x,φ); fixed axes xyz; gimbal lock")
def _ypr() -> None:
    psi, theta, phi = 30 * DEG, 20 * DEG, 10 * DEG
    R = pk.SO3.from_euler([psi, theta, phi], "zy'x''")
    show("R(zy'x'', ψ = 30°, θ = 20°, φ = 10°)", R.as_matrix())
    product = pk.SO3.rz(psi) @ pk.SO3.ry(theta) @ pk.SO3.rx(phi)
    close("= R(z,ψ) R(y,θ) R(x,φ)", R, product)
    Cp, Sp, Ct, St, Cf, Sf = (f(x) for x in (psi, theta, phi) for f in (np.cos, np.sin))
    slide = [
        [Cp * Ct, Cp * St * Sf - Sp * Cf, Cp * St * Cf + Sp * Sf],
        [Sp * Ct, Sp * St * Sf + Cp * Cf, Sp * St * Cf - Cp * Sf],
        [-St, Ct * Sf, Ct * Cf],
    ]
    close("= the multiplied-out matrix of the slide (C = cos, S = sin)", R, slide)
    fixed = pk.SO3.from_euler([phi, theta, psi], "xyz", convention="extrinsic")
    close("= R(xyz fixed axes, φ, θ, ψ): x first, then y, then z", fixed, R)
    t = [1.0, 2.0, 3.0]
    X = pk.SE3.from_euler([psi, theta, phi], "zy'x''", t)
    close("T(zy'x'', ψ, θ, φ, t) = [[R, t], [0, 1]]", X, hom(t=t) @ hom(R.as_matrix()))
    close(
        "from_ypr(ψ, θ, φ) = from_euler([ψ, θ, φ], \"zy'x''\")", pk.SO3.from_ypr(psi, theta, phi), R
    )
    lock = pk.SO3.from_ypr(40, 90, 10, degrees=True)
    ypr = lock.as_ypr(degrees=True)
    show("yaw 40°, pitch 90°, roll 10° (gimbal lock) -> as_ypr [deg]", ypr)
    close(
        "  at pitch +90° only yaw − roll is defined: (ψ, φ) = (50°, 20°) is the same R",
        pk.SO3.from_ypr(50, 90, 20, degrees=True),
        lock,
    )
    close(
        "  at pitch −90° only yaw + roll: (40°, 10°) and (30°, 20°) are one R",
        pk.SO3.from_ypr(30, -90, 20, degrees=True),
        pk.SO3.from_ypr(40, -90, 10, degrees=True),
    )
    check(
        "  posekit puts roll = 0 and yaw = ψ − φ",
        ypr[2] == 0.0 and abs(ypr[0] - 30.0) < 1e-9,
        f"yaw {ypr[0]:.4f}°, roll {ypr[2]:g}°",
    )
    check("gimbal lock flagged as data", lock.gimbal_lock("zy'x''"))
    close("the angles still reproduce R", pk.SO3.from_ypr(lock.as_ypr()), lock)


@section("Remarks: index cancellation (Merkhilfe Indexlöschung); coordinate change vs rotation")
def _remarks() -> None:
    X_WB, X_BG, X_WC = robot_scene()
    show("X_WB @ X_BG (T_B^W T_G^B) is labelled", (X_WB @ X_BG).frames)
    try:
        X_BG @ X_WB
        check("X_BG @ X_WB is refused", False)
    except pk.FrameError as exc:
        check("X_BG @ X_WB is refused with FrameError", True)
        print(textwrap.indent(textwrap.fill(str(exc).split("; ")[-1], WIDTH - 4), "    "))
    g = pk.FrameGraph()
    for X in (X_WB, X_BG, X_WC):
        g.add(X)
    print("  a FrameGraph of the scene:\n    " + str(g).replace("\n", "\n    "))
    show(
        "  the gripper seen from the camera, X_camera_gripper.translation",
        g.get("camera", "gripper").translation,
    )
    print("  Vorsicht! One matrix T_B^A = R(30°), two readings:")
    X_AB = pk.SO2.from_angle(30, degrees=True, frames=("A", "B"))
    p_A = X_AB.apply(pk.Points([1.0, 0.0], frame="B"))
    show("  change of frame: the same point P, p^B = (1, 0) -> p^A", p_A)
    Q_A = pk.Points([1.0, 0.0], frame="A")  # q^A = p^B, a different point Q
    P_A = X_AB.with_frames("A", "A").apply(Q_A)
    show("  rotation: the point Q with q^A = (1, 0), rotated by 30° inside A", P_A)
    c, s = np.cos(30 * DEG), np.sin(30 * DEG)
    close(
        "  both are (cos 30°, sin 30°), the same numbers",
        np.stack([p_A.xyz, P_A.xyz]),
        [[c, s]] * 2,
    )
    try:
        X_AB.apply(Q_A)
        check("X_AB.apply(points in A) is refused", False)
    except pk.FrameError:
        check("posekit tells the readings apart: X_AB.apply(points in A) raises FrameError", True)
