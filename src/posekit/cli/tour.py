"""The guided tour: the lecture "Position und Orientierung", chapter by chapter, computed live.

Every number printed is computed from built-in data; every line marked ✓ (or ✗) is a computed
comparison, usually against the lecture's formula written out with numpy.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

import posekit as pk
from posekit.ops import euler, quat

SECTIONS: list[tuple[str, Callable[[], None]]] = []
DEG = np.pi / 180
SITE = np.array([48.137, 11.575, 519.0])  # Munich: latitude, longitude [deg], height [m]


def section(title: str) -> Callable[[Callable[[], None]], Callable[[], None]]:
    def register(fn: Callable[[], None]) -> Callable[[], None]:
        SECTIONS.append((title, fn))
        return fn

    return register


def show(label: str, value: object) -> None:
    """``label: value``; arrays with 4 digits, matrices indented below the label."""
    text = (
        np.array2string(value, precision=4, suppress_small=True)
        if isinstance(value, np.ndarray)
        else str(value)
    )
    pad = "\n    " if "\n" in text else " "
    print(f"  {label}:{pad}{text.replace(chr(10), chr(10) + '    ')}")


def check(claim: str, ok: object, detail: str = "") -> None:
    """Print a computed comparison: ✓ where it holds, ✗ where it does not."""
    mark = "✓" if bool(ok) else "✗"
    indent = " " * (len(claim) - len(claim.lstrip()))
    print(f"  {indent}{mark} {claim.lstrip()}" + (f"   ({detail})" if detail else ""))


def err(a: object, b: object) -> float:
    """Largest absolute entry difference (of the matrices, for group elements)."""
    a, b = (x.as_matrix() if hasattr(x, "as_matrix") else x for x in (a, b))
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))))


def close(claim: str, a: object, b: object, tol: float = 1e-14) -> None:
    """Check ``a == b`` entrywise to ``tol`` and print the largest difference."""
    e = err(a, b)
    check(claim, e <= tol, "exact" if e == 0 else f"max difference {e:.1e}")


def table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> None:
    """An aligned text table, indented under the section: numbers right, text left."""
    cells = [list(headers), *[[str(c) for c in r] for r in rows]]
    widths = [max(len(r[k]) for r in cells) for k in range(len(headers))]
    numeric = [all(_is_number(r[k]) for r in cells[1:]) for k in range(len(headers))]
    for i, r in enumerate(cells):
        line = (
            c.rjust(w) if num else c.ljust(w) for c, w, num in zip(r, widths, numeric, strict=True)
        )
        print("    " + "  ".join(line).rstrip())
        if i == 0:
            print("    " + "  ".join("-" * w for w in widths))


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def fmt(values: object, digits: int = 1) -> str:
    """Numbers as a compact tuple, e.g. ``(20.0, -40.0)``."""
    return (
        "(" + ", ".join(f"{v:.{digits}f}" for v in np.ravel(np.asarray(values, dtype=float))) + ")"
    )


def R_axis(axis: str, a: float) -> np.ndarray:
    """The lecture's elementary rotation R(x|y|z, a), written out."""
    c, s = np.cos(a), np.sin(a)
    return np.array(
        {
            "x": [[1, 0, 0], [0, c, -s], [0, s, c]],
            "y": [[c, 0, s], [0, 1, 0], [-s, 0, c]],
            "z": [[c, -s, 0], [s, c, 0], [0, 0, 1]],
        }[axis],
        dtype=float,
    )


def hom(R: ArrayLike | None = None, t: ArrayLike = (0.0, 0.0, 0.0)) -> np.ndarray:
    """[[R, t], [0, 1]]: the lecture's Tl(t) = hom(t=t) and R̃ = hom(R), written out."""
    T = np.eye(4)
    T[:3, :3] = np.eye(3) if R is None else R
    T[:3, 3] = t
    return T


@section("Coordinate systems, points and bodies: a pose is the transform T_B^A")
def _basics() -> None:
    p_A = np.array([1.0, 2.0, 0.5])
    show("a point P as its position vector in the frame A, p^A = (x_p, y_p, z_p)", p_A)
    ex, ey, ez = np.eye(3)
    check("A is right-handed: e_x × e_y = e_z", np.array_equal(np.cross(ex, ey), ez))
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
    close("R⁻¹ = Rᵀ", T_AB.inv(), R.T)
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
    close("R⁻¹ = Rᵀ", R1.inv(), M.T)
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


@section("The 12 Euler systems (rotated axes, the lecture's x'y'z'' notation)")
def _euler_systems() -> None:
    R = pk.SO3.random(rng=5)
    print("  one rotation R (seeded random) in each system: angles, and R rebuilt from them")
    rows, worst, fixed = [], 0.0, 0.0
    for axes in euler.SEQUENCES:
        seq = primed(axes)
        angles = R.as_euler(seq)
        e = err(pk.SO3.from_euler(angles, seq), R)
        worst = max(worst, e)
        kind = "proper Euler" if axes[0] == axes[2] else "Cardan (Tait–Bryan)"
        rows.append([seq, kind, fmt(np.rad2deg(angles)), f"{e:.0e}"])
        ext = pk.SO3.from_euler(angles[::-1], axes[::-1], convention="extrinsic")
        fixed = max(fixed, err(ext, R))
    table(["system", "kind", "angles [deg]", "rebuilt R error"], rows)
    check("all 12 systems reproduce R", worst < 1e-14, f"max error {worst:.1e}")
    check(
        "rotated axes abc = fixed axes cba, angles reversed (all 12)",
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
    close("from_ypr and as_ypr: the named shortcut", pk.SO3.from_ypr(R.as_ypr()), R)
    lock = pk.SO3.from_ypr(40, 90, 10, degrees=True)
    show("yaw 40°, pitch 90°, roll 10° (gimbal lock) -> as_ypr [deg]", lock.as_ypr(degrees=True))
    print("    (at lock only yaw − roll is defined; posekit's rule puts roll = 0)")
    check("gimbal lock flagged as data", lock.gimbal_lock("zy'x''"))
    close("the angles still reproduce R", pk.SO3.from_ypr(lock.as_ypr()), lock)


@section("Remarks: index cancellation (Merkhilfe Indexlöschung); coordinate change vs rotation")
def _remarks() -> None:
    X_WB = pk.SE3.from_translation([1.0, 0.0, 0.0], frames=("world", "base"))
    X_BG = pk.SE3.from_translation([0.0, 0.0, 0.5], frames=("base", "gripper"))
    show("X_WB @ X_BG (T_B^W T_G^B) is labelled", (X_WB @ X_BG).frames)
    try:
        X_BG @ X_WB
        check("X_BG @ X_WB is refused", False)
    except pk.FrameError as exc:
        check("X_BG @ X_WB is refused with FrameError", True)
        print("    " + str(exc).split("; ")[-1])
    g = pk.FrameGraph()
    for X in (X_WB, X_BG, pk.SE3.from_translation([0.0, 2.0, 1.0], frames=("world", "camera"))):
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
    close("  the same numbers: p^A = T_B^A q^A = T_B^A p^B", P_A.xyz, p_A.xyz)
    try:
        X_AB.apply(Q_A)
        check("X_AB.apply(points in A) is refused", False)
    except pk.FrameError:
        check("posekit tells the readings apart: X_AB.apply(points in A) raises FrameError", True)


def dh_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """T_i^{i-1} = Tl(0,0,d_i) R(z,θ_i) Tl(a_i,0,0) R(x,α_i), written out."""
    return hom(t=(0, 0, d)) @ hom(R_axis("z", theta)) @ hom(t=(a, 0, 0)) @ hom(R_axis("x", alpha))


@section("Puma 560: the lecture's DH table and forward kinematics T_6^0 = T_1^0 ⋯ T_6^5")
def _puma_fk() -> None:
    robot = pk.puma560()
    print("    " + str(robot).replace("\n", "\n    "))
    q = robot.qd
    show("the drawn pose θ [deg]", np.rad2deg(q))
    X = robot.fk(q)
    show("T_6^0 = robot.fk(θ), labelled", X.frames)
    show("  its matrix", X.as_matrix())
    product = np.eye(4)
    for link, th in zip(robot.links, q, strict=True):
        product = product @ dh_matrix(th + link.offset, link.d, link.a, link.alpha)
    close("  = the product of the six DH matrices, written out", X, product)
    M = X.as_matrix()
    for name, k in (("n (normal)", 0), ("s (sliding)", 1), ("a (approach)", 2)):
        show(f"  end-effector axis {name} in S0", M[:3, k])
    show("  position p_t of S6 in S0 [m]", M[:3, 3])


@section("Puma 560: inverse kinematics, all eight solutions, and the numeric solver")
def _puma_ik() -> None:
    from posekit.kinematics import BRANCHES

    robot = pk.puma560()
    q_true = np.array([20.0, -40.0, 60.0, 10.0, 30.0, 45.0])
    target = robot.fk(q_true, degrees=True)
    show("target pose T = FK(q) for q [deg]", q_true)
    sol = robot.ik(target)
    errors = [err(robot.fk(q), target) for q in sol.q]
    flags = (sol.valid, sol.within_limits, sol.singular_wrist)
    rows = [
        [b, BRANCHES[b], fmt(np.rad2deg(sol.q[b])), *(bool(f[b]) for f in flags), f"{e:.0e}"]
        for b, e in enumerate(errors)
    ]
    header = ["slot", "branch", "θ1 … θ6 [deg]", "valid", "in limits", "wrist sing.", "FK error"]
    table(header, rows)
    worst = max(errors)
    check(
        "all eight branches reproduce T",
        bool(sol.valid.all()) and worst < 1e-12,
        f"max FK error {worst:.1e}",
    )
    found = np.abs(np.rad2deg(sol.q) - q_true).max(axis=-1) < 1e-9
    check("the original q is one of them", found.any(), f"slot {int(np.argmax(found))}")
    q, ok = sol.nearest(robot.qz)
    show(f"the in-limits solution nearest q = 0 [deg] (found: {bool(ok)})", np.rad2deg(q))
    drawn = robot.ik(robot.fk(robot.qd))
    distinct = len({tuple(np.round(r, 9)) for r in drawn.q[drawn.valid]})
    show("at the drawn pose (elbow stretched): distinct solutions", distinct)
    num = robot.ik_numeric(target, rng=0)
    show(
        "numeric (damped Newton on f(θ) − T = 0): success, steps, position / rotation error",
        f"{bool(num.success)}, {int(num.iterations)}, "
        f"{float(num.pos_error):.1e} m / {float(num.rot_error):.1e} rad",
    )


@section("Rotation axis and angle: the eigenvector of the eigenvalue λ₁ = 1")
def _axis() -> None:
    n, theta = np.array([1.0, 1.0, 0.0]) / np.sqrt(2), 120 * DEG
    R = pk.SO3.from_axis_angle(n, theta)
    M = R.as_matrix()
    lam, V = np.linalg.eig(M)
    show("a rotation by 120° about n = (1, 1, 0)/√2: eigenvalues of R", np.round(lam, 4))
    k = int(np.argmin(np.abs(lam - 1)))
    v1 = np.real(V[:, k])
    close("  λ₁ = 1 is one of them, and R v₁ = v₁", M @ v1, v1)
    close(
        "  λ₂,₃ = cos θ ± i sin θ",
        np.sort_complex(np.delete(lam, k)),
        np.sort_complex(np.array([np.exp(-1j * theta), np.exp(1j * theta)])),
    )
    check("  v₁ is the axis n (up to sign)", min(err(v1, n), err(v1, -n)) < 1e-14)
    axis, angle = R.as_axis_angle(degrees=True, method="eig")
    show("posekit, as_axis_angle(method='eig'): axis, angle [deg]", f"{fmt(axis, 4)}, {angle:.4f}")
    show("the rotation vector n θ (as_rotvec)", R.as_rotvec())


@section("Quaternions q = s + v: i² = j² = k² = ijk = −1, and the lecture's operations")
def _quaternions() -> None:
    one, i, j, k = np.eye(4)
    ijk = quat.multiply(quat.multiply(i, j), k)
    close(
        "i² = j² = k² = ijk = −1  (wxyz, Hamilton)",
        [quat.multiply(i, i), quat.multiply(j, j), quat.multiply(k, k), ijk],
        [-one] * 4,
    )
    n, theta = np.array([0.0, 0.6, 0.8]), 70 * DEG
    R = pk.SO3.from_axis_angle(n, theta)
    q = R.as_quat()
    show("q for θ = 70° about n = (0, 0.6, 0.8): (s, v₁, v₂, v₃)", q)
    close("  s = cos θ/2, v = n sin θ/2", q, np.r_[np.cos(theta / 2), n * np.sin(theta / 2)])
    close("  a unit quaternion: s² + v₁² + v₂² + v₃² = 1", q @ q, 1.0)
    R2 = pk.SO3.from_ypr(0.2, -0.5, 0.9)
    q2 = R2.as_quat()
    x = np.array([0.3, -1.0, 2.0])
    print("  operation      rotation matrix     unit quaternion")
    close(
        "  inverse        R⁻¹ = Rᵀ       ↔   q⁻¹ = s − v",
        pk.SO3.from_quat(quat.conjugate(q)),
        R.as_matrix().T,
    )
    close(
        "  frame change   x' = R x       ↔   0 + x' = q (0 + x) q⁻¹",
        quat.rotate_sandwich(q, x),
        R.apply(x),
    )
    close(
        "  composition    R₁R₂           ↔   q₁q₂", pk.SO3.from_quat(quat.multiply(q, q2)), R @ R2
    )
    check("q and −q are the same rotation", pk.SO3.from_quat(q) == pk.SO3.from_quat(-q))


@section("Geodesy: WGS84, a GPS point in ECEF and in local ENU / NED frames")
def _geodesy() -> None:
    from posekit import geodesy

    ell = pk.WGS84
    show("WGS84: a [m], 1/f, b [m], e²", f"{ell.a:.1f}, {1 / ell.f:.9f}, {ell.b:.4f}, {ell.e2:.9e}")
    llh = SITE
    p = geodesy.ecef_from_geodetic(llh, degrees=True)
    show("ECEF of (φ, λ, h) = (48.137°, 11.575°, 519 m) [m]", p)
    phi, lam, h = llh[0] * DEG, llh[1] * DEG, llh[2]
    N = ell.a / np.sqrt(1 - ell.e2 * np.sin(phi) ** 2)
    formula = [
        (N + h) * np.cos(phi) * np.cos(lam),
        (N + h) * np.cos(phi) * np.sin(lam),
        ((1 - ell.e2) * N + h) * np.sin(phi),
    ]
    claim = "  = ((N+h) cos φ cos λ, (N+h) cos φ sin λ, ((1−e²)N+h) sin φ), N = a/√(1−e² sin²φ)"
    close(claim, p, formula, 1e-8)
    back = geodesy.geodetic_from_ecef(p, degrees=True)
    show("  back to (φ, λ, h)", back)
    close("  round trip", back, llh, 1e-9)
    X_ECEF_ENU = geodesy.enu_frame(llh, degrees=True)
    show("the ENU frame at that site is an SE3", X_ECEF_ENU.frames)
    up = X_ECEF_ENU.rotation.as_matrix()[:, 2]
    close(
        "  its z axis (Up) is the ellipsoid normal (cos φ cos λ, cos φ sin λ, sin φ)",
        up,
        [np.cos(phi) * np.cos(lam), np.cos(phi) * np.sin(lam), np.sin(phi)],
    )
    tower = geodesy.ecef_from_geodetic([48.1386, 11.5736, 610.0], degrees=True)
    enu = X_ECEF_ENU.inv().apply(tower)
    show("a second point (48.1386°, 11.5736°, 610 m) in ENU [m] = X_ECEF_ENU.inv().apply(p)", enu)
    close(
        "  = enu_from_ecef(p, origin)", enu, geodesy.enu_from_ecef(tower, SITE, degrees=True), 1e-9
    )
    ned = geodesy.ned_from_ecef(tower, llh, degrees=True)
    show("  in NED [m]", ned)
    close("  NED = (north, east, −up)", ned, [enu[1], enu[0], -enu[2]], 1e-9)
    show("  azimuth, elevation [deg], slant range [m]", geodesy.aer_from_enu(enu, degrees=True))


@section("GPS: a receiver's fix from simulated satellites (ECEF, pseudoranges, clock bias)")
def _gps() -> None:
    from posekit import geodesy

    p = geodesy.ecef_from_geodetic(SITE, degrees=True)
    X_ECEF_ENU = geodesy.enu_frame(SITE, degrees=True)
    m = 8
    az, el = np.random.default_rng(1).uniform([0, 15 * DEG], [2 * np.pi, 85 * DEG], (m, 2)).T
    sats = X_ECEF_ENU.apply(geodesy.enu_from_aer(np.stack([az, el, np.full(m, 2.2e7)], -1)))
    show(f"{m} satellites 22,000 km away, elevations [deg]", np.round(np.rad2deg(el), 1))
    bias = 1.5e-4 * 299_792_458.0
    rho = np.linalg.norm(sats - p, axis=-1) + bias
    fix = geodesy.solve_position(sats, rho)
    e = float(np.linalg.norm(fix.position - p))
    check(
        "fix from the pseudoranges ρ_i = ‖s_i − x‖ + b (4 satellites are the minimum)",
        bool(fix.success) and e < 1e-6,
        f"position error {e:.1e} m",
    )
    show("  clock bias b [m]: solved, true (1.5e-4 s × c)", f"{fix.clock_bias:.3f}, {bias:.3f}")
    dop = np.array([getattr(fix.dop, k) for k in ("gdop", "pdop", "hdop", "vdop", "tdop")])
    show("  DOP (G, P, H, V, T)", dop)
    show("  the fix as (φ, λ, h)", geodesy.geodetic_from_ecef(fix.position, degrees=True))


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
