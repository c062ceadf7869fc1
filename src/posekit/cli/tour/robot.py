"""Chapters 10-11: the Puma 560, its DH table, forward kinematics and all eight inverse solutions."""

from __future__ import annotations

import numpy as np

import posekit as pk
from posekit.cli.tour._show import R_axis, check, close, err, fmt, hom, section, show, table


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
    M = target.as_matrix()
    p_4 = M[:3, 3] - robot.links[5].d * M[:3, 2]
    show("step 1, the wrist centre p_4 = p_t − d6 a [m]", p_4)
    close("  = the origin of S4", p_4, robot.fk_all(np.deg2rad(q_true))[3].translation)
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
    show("at the drawn pose: distinct solutions", distinct)
    check("  the elbow is stretched there: up and down merge (flagged singular)",
          bool(drawn.singular_elbow))  # fmt: skip
    r_plus = [b for b, name in enumerate(BRANCHES) if name.startswith("r+")]
    q_r = drawn.q[r_plus[0]]
    turned = q_r + np.deg2rad([0.0, 0.0, 0.0, 30.0, 0.0, -30.0])  # θ4 + 30°, θ6 − 30°
    d = err(robot.fk(turned), robot.fk(q_r))
    check(
        "  r+: θ5 = 0, wrist singular (flagged): θ4 + 30°, θ6 − 30° is the same pose",
        np.abs(drawn.q[r_plus, 4]).max() < 1e-12
        and drawn.singular_wrist[r_plus].all()
        and d < 1e-14,
        f"max difference {d:.1e}",
    )
    far = robot.ik(pk.SE3.from_translation([2.0, 0.0, 0.0]))
    check(
        "no solution (Es existiert keine Lösung) for a target 2 m away: every slot invalid",
        not far.valid.any() and far.reason == "beyond_reach",
        f"reason {far.reason!r}, {float(far.distance):.3f} m beyond reach",
    )
    num = robot.ik_numeric(target, rng=0)
    show(
        "numeric (damped Newton on f(θ) − T = 0): success, steps, position / rotation error",
        f"{bool(num.success)}, {int(num.iterations)}, "
        f"{float(num.pos_error):.1e} m / {float(num.rot_error):.1e} rad",
    )
