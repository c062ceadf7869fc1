"""Review 12 (revdocs): promises of the documentation that no test checked.

Each test pins one claim of docs/*.md, the README or a public docstring against an independent
computation (numpy written out, or the installed peer the claim is about). Where the claim was
false and the code right, the doc was corrected and the test holds the corrected statement.
"""

from __future__ import annotations

import numpy as np
import pytest

import posekit as pk

PUMA_Q = np.radians([20.0, -40.0, 60.0, 10.0, 30.0, 45.0])


@pytest.mark.parametrize("frame", ["base", "base_aligned", "tool"])
def test_puma_jacobian_determinant_sign_in_posekit_row_order(frame, rng):
    # docs/kinematics.md and PumaIKResult's docstring said det J = a2 d4 c3 r s5; with
    # posekit's rows (omega, v) the determinant is the negative (three row swaps from
    # roboticstoolbox's (v, omega), where the formula holds as written)
    robot = pk.puma560()
    a2 = d4 = 0.43
    for q in [PUMA_Q, *robot.random_q(rng=rng, size=20)]:
        J = robot.jacobian(q, frame=frame)
        r = a2 * np.cos(q[1]) + d4 * np.sin(q[1] + q[2])
        formula = a2 * d4 * np.cos(q[2]) * r * np.sin(q[4])
        assert np.linalg.det(J) == pytest.approx(-formula, rel=1e-9, abs=1e-15)
        assert np.linalg.det(J[[3, 4, 5, 0, 1, 2]]) == pytest.approx(formula, rel=1e-9, abs=1e-15)


def _pymap3d_round_trip_miss(r, seed=0, n=200):
    import pymap3d

    d = np.random.default_rng(seed).standard_normal((n, 3))
    p = d / np.linalg.norm(d, axis=1, keepdims=True) * r
    llh = np.stack(pymap3d.ecef2geodetic(p[:, 0], p[:, 1], p[:, 2]), axis=-1)
    theirs = np.linalg.norm(pk.geodesy.ecef_from_geodetic(llh, degrees=True) - p, axis=1)
    ours = pk.geodesy.ecef_from_geodetic(pk.geodesy.geodetic_from_ecef(p))
    return theirs.max(), np.linalg.norm(ours - p, axis=1).max()


@pytest.mark.parametrize(
    ("r", "miss"), [(300e3, 1e4), (1000e3, 1e3), (4000e3, 0.5), (26_560e3, 10.0), (42_164e3, 30.0)]
)
def test_pymap3d_inverse_misses_far_beyond_the_evolute(r, miss):
    # docs/migrating.md confined pymap3d's failed round trip to the evolute (within ~43 km of
    # the centre); over random directions it misses by kilometres out to 1000 km and by tens
    # of metres at the GPS orbits and GEO, where posekit round-trips to ~1e-9 m
    theirs, ours = _pymap3d_round_trip_miss(r)
    assert theirs > miss
    assert ours < 1e-6


def test_pymap3d_round_trip_near_the_surface():
    # ... and holds to 1e-4 m near the surface, as the page says
    theirs, ours = _pymap3d_round_trip_miss(6_378e3, seed=1)
    assert theirs < 1e-4 and ours < 1e-6


def test_fk_all_is_fkine_all_without_its_base_frame():
    # docs/migrating.md mapped fkine_all to fk_all without saying that RTB's list starts with
    # the base frame (n + 1 poses) where posekit's holds the n link frames
    import roboticstoolbox as rtb

    corke = rtb.models.DH.Puma560()
    rows = [
        dict(alpha=np.rad2deg(L.alpha), a=L.a, d=L.d, qlim=tuple(np.rad2deg(L.qlim)))
        for L in corke.links
    ]
    same = pk.DHRobot.from_table(rows, degrees=True)
    ours, theirs = same.fk_all(PUMA_Q), corke.fkine_all(PUMA_Q)
    assert len(ours) == 6 and len(theirs) == 7
    assert np.array_equal(theirs[0].A, np.eye(4))
    for i in range(6):
        assert np.allclose(ours[i].as_matrix(), theirs[i + 1].A, rtol=0, atol=1e-12)


def test_spatialmath_unit_quaternion_keeps_its_sign_posekit_w_nonnegative():
    # docs/migrating.md: UnitQuaternion(R).vec and R.as_quat() "both scalar first"; they differ
    # in sign for about half of all rotations (spatialmath's s may be negative)
    from spatialmath import UnitQuaternion

    R = pk.SO3.random(40, rng=3)
    flipped = 0
    for Ri in R:
        ours, theirs = Ri.as_quat(), UnitQuaternion(Ri.as_matrix()).vec
        assert ours[0] >= 0
        assert np.allclose(ours, theirs, atol=1e-12) or np.allclose(ours, -theirs, atol=1e-12)
        flipped += theirs[0] < 0
    assert flipped > 0


def test_numeric_ik_result_fields_as_migrating_lists_them():
    import dataclasses

    from posekit.kinematics import NumericIKResult

    names = [f.name for f in dataclasses.fields(NumericIKResult)]
    assert names == [
        "q",
        "success",
        "iterations",
        "restarts",
        "pos_error",
        "rot_error",
        "reason",
        "tol",
    ]


@pytest.mark.parametrize("t", [11, np.linspace(0.0, 2.0, 17)])
def test_roboticstoolbox_ctraj_is_decoupled_with_trapezoidal_scaling(t, rng):
    # docs/motion.md called method="decoupled" "roboticstoolbox's ctraj", but ctraj's default
    # quintic scaling puts the poses 0.04 m from RTB's, which scales time trapezoidally
    import roboticstoolbox as rtb
    import spatialmath as sm

    from posekit.trajectory import ctraj

    X0 = pk.SE3.exp(rng.standard_normal(6))
    X1 = pk.SE3.exp(rng.standard_normal(6))
    T = rtb.ctraj(sm.SE3(X0.as_matrix(), check=False), sm.SE3(X1.as_matrix(), check=False), t)
    theirs = np.array(T.A)
    ours = ctraj(X0, X1, t, method="decoupled", scaling="trapezoidal").as_matrix()
    assert np.allclose(ours, theirs, rtol=0, atol=1e-13)
    quintic = ctraj(X0, X1, t, method="decoupled").as_matrix()
    assert np.abs(quintic - theirs).max() > 1e-3


@pytest.mark.parametrize("batch", [False, True])
def test_bottom_row_within_atol_is_taken_as_exact(batch):
    # docs/kinematics.md said any bottom row other than (0, 0, 0, 1) raises; SE3/SE2.from_matrix
    # (and so ik, ik_numeric) accept a row within atol per entry and store it exactly
    robot = pk.puma560()
    M = robot.fk_matrix(PUMA_Q).copy()
    M[3, 0], M[3, 3] = 4e-7, 1.0 + 9e-7
    X = np.stack([M, M]) if batch else M
    ours = pk.SE3.from_matrix(X).as_matrix()
    assert np.array_equal(
        ours[..., 3, :], np.broadcast_to([0.0, 0.0, 0.0, 1.0], ours[..., 3, :].shape)
    )
    assert np.all(robot.ik(X).within_limits[..., 2])
    M[3, 0] = 2e-6
    with pytest.raises(pk.InputError, match="bottom row"):
        robot.ik(np.stack([M, M]) if batch else M)
    assert np.array_equal(pk.SE3.from_matrix(M, atol=1e-5).as_matrix()[3], [0.0, 0.0, 0.0, 1.0])
    H = np.array([[0.0, -1.0, 0.5], [1.0, 0.0, 0.2], [3e-7, 0.0, 1.0]])
    assert np.array_equal(pk.SE2.from_matrix(H).as_matrix()[2], [0.0, 0.0, 1.0])


@pytest.mark.parametrize(
    "argv",
    [
        ["rot", "quat", "1", "0", "0", "0", "0", "0", "0", "0"],
        ["rot", "axis-angle", "1", "0", "0", "10", "0", "0", "0", "10", "--to", "quat"],
    ],
)
def test_cli_names_the_second_item_as_item_2_for_every_refusal(argv, capsys):
    from posekit.cli.main import main

    two = np.concatenate([np.eye(3).ravel(), 2.0 * np.eye(3).ravel()])
    assert main(["rot", "matrix", *[f"{v:g}" for v in two]]) == 1
    assert "(item 2)" in capsys.readouterr().err  # the structured refusals count from 1
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert "(item 2)" in err and "index 1" not in err


def _interpolation_cases():
    X0, X1 = pk.SE3.rx(0.3), pk.SE3(pk.SO3.rz(1.0), [1.0, 0.0, 0.0])
    P0, P1 = pk.SE2(0.3, [0.0, 0.0]), pk.SE2(1.0, [1.0, 0.0])
    return [
        pytest.param(X0, X1, "decoupled", id="SE3-decoupled"),
        pytest.param(P0, P1, "decoupled", id="SE2-decoupled"),
    ]


# fixed by the lead (quiet NaN, whole NaN elements)
@pytest.mark.parametrize("t", [np.inf, -np.inf])
@pytest.mark.parametrize(("A", "B", "method"), _interpolation_cases())
def test_interpolate_at_an_infinite_t_is_nan_without_warnings(A, B, method, t):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = A.interpolate(B, t, method=method, extrapolate=True).as_matrix()
    k = out.shape[-1] - 1
    assert np.isnan(out[:k, :]).all()


@pytest.mark.parametrize("t", [np.inf, -np.inf, np.nan])
def test_interpolate_quiet_paths_at_a_non_finite_t(t):
    # the paths that already keep the promise (and NaN t everywhere)
    import warnings

    X0, X1 = pk.SE3.rx(0.3), pk.SE3(pk.SO3.rz(1.0), [1.0, 0.0, 0.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for A, B, method in [
            (X0, X1, "screw"),
            (pk.SO3.rx(0.3), pk.SO3.rz(1.0), "decoupled"),
            (pk.SO2(0.3), pk.SO2(1.0), "screw"),
        ]:
            out = A.interpolate(B, t, method=method, extrapolate=True).as_matrix()
            k = 3 if out.shape[-1] == 4 else out.shape[-1]
            assert np.isnan(out[:k, :k]).all()


_INF_T = pk.SE3.from_translation([np.inf, 0.0, 0.0])  # a translation given on its own stays inf
_WARNING_CASES = {
    "SE3.interpolate": lambda: _INF_T.interpolate(pk.SE3.rx(0.1), 0.5),
    "SE3.compose_uncertain-cov": lambda: pk.SE3.rx(0.3).compose_uncertain(
        np.diag(np.full(6, np.inf)),
        pk.SE3.rx(0.1),
        np.eye(6) * 0.01,  # np.eye * inf warns
    ),
}


# fixed by the lead (quiet NaN, whole NaN elements)
@pytest.mark.parametrize("name", list(_WARNING_CASES))
def test_infinite_input_gives_nan_without_warnings(name):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _WARNING_CASES[name]()


def test_infinite_input_quiet_paths():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isnan(pk.SE3.exp([np.inf, 0, 0, 1, 2, 3]).as_matrix()).all()
        assert np.isnan(pk.SO3.exp([np.inf, 0, 0]).as_matrix()).all()
        assert np.isnan(pk.SE3.jac_right([np.inf, 0, 0, 1, 2, 3])).all()
        assert np.isnan(pk.SO2.exp(np.inf).as_matrix()).all()
        assert np.isnan(_INF_T.log()[3:]).all()


def test_roboticstoolbox_panda_ends_at_its_gripper_posekit_at_the_flange(rng):
    # docs/migrating.md mapped rtb.models.Panda() to pk.robots.panda() without saying that
    # RTB's fkine ends 0.1034 m beyond the flange, turned by -45 deg (its gripper's tool)
    import roboticstoolbox as rtb

    theirs = rtb.models.Panda()
    ours = pk.robots.panda()
    hand = pk.robots.panda(tool=pk.SE3(pk.SO3.rz(-45, degrees=True), [0.0, 0.0, 0.1034]))
    for q in [ours.qr, *rng.uniform(-1.0, 1.0, (5, 7))]:
        flange = theirs.fkine(q, end="panda_link8").A
        assert np.allclose(ours.fk_matrix(q), flange, rtol=0, atol=1e-12)
        assert np.allclose(hand.fk_matrix(q), theirs.fkine(q).A, rtol=0, atol=1e-12)
        assert np.linalg.norm(ours.fk_matrix(q)[:3, 3] - theirs.fkine(q).A[:3, 3]) > 0.1


def test_transforms3d_mat2quat_sign_against_posekit():
    # docs/migrating.md noted "posekit's sign: w >= 0" as if transforms3d differed; both give
    # w >= 0 (the same quaternion), and only half turns (w = 0) have posekit's extra rule
    from transforms3d import quaternions

    for R in pk.SO3.random(200, rng=2):
        theirs, ours = quaternions.mat2quat(R.as_matrix()), R.as_quat()
        assert theirs[0] >= 0 and ours[0] >= 0
        assert np.allclose(theirs, ours, rtol=0, atol=1e-12)
    half_turns = [  # exact entries: about z, about (0, -1, 1)/sqrt 2, about (1, -1, 0)/sqrt 2
        np.diag([-1.0, -1.0, 1.0]),
        np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]]),
        np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]),
    ]
    for M in half_turns:
        theirs, ours = quaternions.mat2quat(M), pk.SO3.from_matrix(M).as_quat()
        assert np.allclose(np.abs(theirs), np.abs(ours), rtol=0, atol=1e-12)
        first = ours[1:][np.abs(ours[1:]) > 1e-12][0]
        assert ours[0] == 0 and first > 0


# fixed by the lead: a non-finite latitude or longitude gives a whole-NaN frame
@pytest.mark.parametrize(
    ("frame", "origin"),
    [
        ("enu_frame", [np.nan, 0.3, 0.0]),
        ("enu_frame", [np.inf, 0.3, 0.0]),
        ("enu_frame", [0.5, np.nan, 0.0]),
        ("ned_frame", [0.5, np.nan, 0.0]),
    ],
)
def test_local_frame_of_a_non_finite_origin_is_whole_nan(frame, origin):
    X = getattr(pk.geodesy, frame)(origin).as_matrix()
    assert np.isnan(X[:3, :]).all()


def test_gnss_page_figures_of_the_0759_fixes():
    # docs/gnss.md: "6-8 satellites per epoch, PDOP 2.0-2.7" (the PDOP is 1.76-2.71) and
    # "Klobuchar 2.9-10.8 m" (2.85-10.8); Saastamoinen 2.6-13.8 m, medians 4.0 and 3.3 m
    from pathlib import Path

    import posekit.gnss as gnss

    data = Path(__file__).parent / "data" / "gnss"
    fix = gnss.spp(data / "07590920.05o", data / "07590920.05n")
    assert fix.success.all()
    n = fix.used.sum(axis=1)
    assert n.min() == 6 and n.max() == 8
    assert f"{fix.dop.pdop.min():.1f}-{fix.dop.pdop.max():.1f}" == "1.8-2.7"
    iono, tropo = fix.iono_delay[fix.used], fix.tropo_delay[fix.used]
    assert f"{iono.min():.1f}-{iono.max():.1f} {np.median(iono):.1f}" == "2.8-10.8 4.0"
    assert f"{tropo.min():.1f}-{tropo.max():.1f} {np.median(tropo):.1f}" == "2.6-13.8 3.3"


def test_grs80_semi_minor_axis_as_proj_derives_it():
    # docs/geodesy.md said PROJ prints 6356752.314140347 m for GRS80's b; pyproj derives it
    # from 1/f = 298.257222101 as posekit does: 6356752.3141403558 m, the same float
    from pyproj.crs import Ellipsoid

    proj = Ellipsoid.from_epsg(7019)
    assert proj.inverse_flattening == 298.257222101
    assert proj.semi_minor_metre == pk.geodesy.GRS80.b == float("6356752.3141403558")
    assert abs(pk.geodesy.GRS80.b - 6356752.314140347) == pytest.approx(9e-9, abs=1e-9)


def test_align_points_with_fewer_than_two_distinct_points():
    # SE3.align_points' docstring: "fewer than two distinct points: rotation identity"; with
    # with_scale=True it refuses them (no spread to fit a scale), which it did not say
    b = np.array([[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]])
    X = pk.SE3.align_points(b + [1.0, -2.0, 0.5], b)
    assert np.array_equal(X.rotation.as_matrix(), np.eye(3))
    assert np.allclose(X.translation, [1.0, -2.0, 0.5], rtol=0, atol=1e-15)
    with pytest.raises(pk.InputError, match="spread"):
        pk.SE3.align_points(b + 1.0, b, with_scale=True)


def test_migrating_names_the_installed_peer_versions():
    # docs/migrating.md: "checked against the installed version (...)"; a peer upgrade must
    # come with a re-check of the page (and this list)
    import importlib
    import re
    from pathlib import Path

    page = (Path(__file__).resolve().parents[1] / "docs" / "migrating.md").read_text()
    head = page.split("Four differences")[0]
    named = dict(re.findall(r"([a-z0-9]+) (\d+\.\d+\.\d+)", " ".join(head.split())))
    assert len(named) == 7
    for name, ver in named.items():
        assert importlib.import_module(name).__version__ == ver, name


def _corke_puma():
    import roboticstoolbox as rtb

    corke = rtb.models.DH.Puma560()
    rows = [
        dict(alpha=np.rad2deg(L.alpha), a=L.a, d=L.d, qlim=tuple(np.rad2deg(L.qlim)))
        for L in corke.links
    ]
    return corke, pk.DHRobot.from_table(rows, degrees=True)


def test_migrating_rows_jacobe_manipulability_modified_and_prismatic_dh(rng):
    # the roboticstoolbox rows that migrating.md's code block does not run: jacobe is
    # jacobian(frame="tool") reordered, manipulability is Yoshikawa's, RevoluteMDH is
    # convention="modified", PrismaticDH is DHLink(joint="prismatic"), the limits in m
    from roboticstoolbox import DHRobot, PrismaticDH, RevoluteDH, RevoluteMDH

    corke, same = _corke_puma()
    for q in rng.uniform(-1.0, 1.0, (5, 6)):
        J = same.jacobian(q, frame="tool")
        assert np.allclose(J[[3, 4, 5, 0, 1, 2]], corke.jacobe(q), rtol=0, atol=1e-12)
        assert same.manipulability(q) == pytest.approx(corke.manipulability(q), rel=1e-9)
    rows = [(0.3, 0.1, 0.2), (-1.2, 0.4, 0.0), (0.7, 0.0, 0.3), (1.5708, 0.2, 0.1)]
    theirs = DHRobot([RevoluteMDH(alpha=al, a=a, d=d) for al, a, d in rows])
    ours = pk.DHRobot([pk.DHLink(al, a, d) for al, a, d in rows], convention="modified")
    mixed_theirs = DHRobot(
        [
            RevoluteDH(alpha=0.3, a=0.1, d=0.2),
            PrismaticDH(theta=0.4, a=0.2, alpha=-0.5, qlim=[0, 0.5]),
        ]
    )
    mixed_ours = pk.DHRobot(
        [
            pk.DHLink(0.3, 0.1, 0.2),
            pk.DHLink(-0.5, 0.2, 0.0, theta=0.4, joint="prismatic", qlim=(0.0, 0.5)),
        ]
    )
    for q in rng.uniform(-2.0, 2.0, (5, 4)):
        assert np.allclose(ours.fk_matrix(q), theirs.fkine(q).A, rtol=0, atol=1e-12)
        qm = np.array([q[0], 0.25 + 0.1 * q[1]])
        assert np.allclose(mixed_ours.fk_matrix(qm), mixed_theirs.fkine(qm).A, rtol=0, atol=1e-12)
    assert mixed_ours.within_limits([3.0, 0.5]) and not mixed_ours.within_limits([0.0, 0.6])


def test_migrating_rows_spatialmath():
    # the spatialmath rows that migrating.md's code block does not run
    import spatialmath as sm

    R, t = pk.SO3.from_ypr(0.1, 0.2, 0.3), [1.0, 2.0, 3.0]
    assert np.allclose(sm.SE3.Rt(R.as_matrix(), t).A, pk.SE3(R, t).as_matrix(), rtol=0, atol=1e-15)
    with pytest.raises(ValueError):
        sm.SE3(R.as_matrix(), t)  # "SE3(R, t) raises there"
    off = pk.SE3(R, t).as_matrix()
    off[0, 0] += 1e-12
    with pytest.raises(ValueError):
        sm.SE3(off)  # spatialmath refuses a rotation off by ~1e-12 ...
    fixed = pk.SE3.from_matrix(off).as_matrix()[:3, :3]  # ... posekit projects it
    assert np.abs(fixed.T @ fixed - np.eye(3)).max() < 1e-15
    drift = sm.SE3(
        pk.SE3(R, t).as_matrix() @ np.diag([1 + 1e-9, 1 + 1e-9, 1 + 1e-9, 1]), check=False
    )
    at, star = (drift @ sm.SE3.Rx(0.3)).R, (drift * sm.SE3.Rx(0.3)).R
    assert (
        np.abs(at.T @ at - np.eye(3)).max()
        < 1e-15
        < 1e-10
        < np.abs(star.T @ star - np.eye(3)).max()
    )
    T = sm.SE3.Rz(0.5) * sm.SE3.Trans(1, 2, 3)
    assert (T * np.array([0.1, 0.2, 0.3])).shape == (3, 1) and (T * np.ones((3, 4))).shape == (3, 4)
    X = pk.SE3.rz(0.5) @ pk.SE3.from_translation([1.0, 2.0, 3.0])
    assert np.allclose(T * np.ones((3, 4)), X.apply(np.ones((3, 4)).T).T, rtol=0, atol=1e-14)
    assert np.allclose(T.t, X.translation) and np.allclose(T.R, X.rotation.as_matrix())
    y, p, r = 0.3, 0.2, 0.1
    assert np.allclose(
        sm.SE3.RPY(r, p, y, order="yxz").R, pk.SO3.from_euler([y, p, r], "yx'z''").as_matrix()
    )
    for ang in ([0.1, 0.2, 0.3], [2.5, 1.0, -2.9], [-1.0, 2.5, 0.5]):
        want = pk.SO3.from_euler(ang, "zy'z''").as_euler("zy'z''")
        assert np.allclose(sm.SE3.Eul(*ang).eul(), want, rtol=0, atol=1e-12)
    batch = sm.SE3.Rz([0.1, 0.2, 0.3])
    assert isinstance(batch.data, list) and len(batch.data) == 3
    assert pk.SE3.rz([0.1, 0.2, 0.3]).as_matrix().shape == (3, 4, 4)
    assert np.allclose(
        np.array(batch.A), pk.SE3.rz([0.1, 0.2, 0.3]).as_matrix(), rtol=0, atol=1e-15
    )
    assert np.allclose(sm.SE3.Rz(90, unit="deg").A, pk.SE3.rz(90, degrees=True).as_matrix())


def test_migrating_rows_lie_peers(rng):
    # the Lie rows beyond the code block: spatialmath's log(twist=True) and interp,
    # pytransform3d's exponential coordinates, adjoint, left Jacobian, ScLERP and the
    # uncertain-transform functions (argument order included)
    import pytransform3d.transformations as pt
    import pytransform3d.uncertainty as pu
    import spatialmath as sm

    vw = [3, 4, 5, 0, 1, 2]
    X, Y = pk.SE3.exp(rng.standard_normal(6)), pk.SE3.exp(rng.standard_normal(6))
    T, T1 = sm.SE3(X.as_matrix(), check=False), sm.SE3(Y.as_matrix(), check=False)
    A, B = X.as_matrix(), Y.as_matrix()
    assert np.allclose(T.log(twist=True), X.log()[vw], rtol=0, atol=1e-12)
    for s in (0.0, 0.3, 1.0):
        assert np.allclose(T.interp(T1, s).A, X.interpolate(Y, s).as_matrix(), atol=1e-12)
        assert np.allclose(
            pt.transform_sclerp(A, B, s),
            X.interpolate(Y, s, method="screw").as_matrix(),
            atol=1e-12,
        )
    xi = X.log()
    assert np.allclose(pt.transform_from_exponential_coordinates(xi), A, rtol=0, atol=1e-12)
    assert np.allclose(pt.exponential_coordinates_from_transform(A), xi, rtol=0, atol=1e-12)
    assert np.allclose(pt.adjoint_from_transform(A), X.adjoint(), rtol=0, atol=1e-12)
    assert np.allclose(pt.left_jacobian_SE3(xi), pk.SE3.jac_left(xi), rtol=0, atol=1e-12)
    M = rng.standard_normal((2, 6, 6)) * 0.1
    S1, S2 = M[0] @ M[0].T + 1e-3 * np.eye(6), M[1] @ M[1].T + 1e-3 * np.eye(6)
    T_ref, C_ref = pu.concat_globally_uncertain_transforms(A, S1, B, S2)  # A2B, B2C
    X_CA, C = Y.compose_uncertain(S2, X, S1)  # X_CB.compose_uncertain(S2, X_BA, S1)
    assert np.allclose(X_CA.as_matrix(), T_ref, rtol=0, atol=1e-12)
    assert np.allclose(C, C_ref, rtol=0, atol=1e-12)
    T_inv, C_inv = pu.invert_uncertain_transform(A, S1)
    X_inv, S_inv = X.inv_uncertain(S1)
    assert np.allclose(X_inv.as_matrix(), T_inv, atol=1e-12) and np.allclose(
        S_inv, C_inv, atol=1e-12
    )


def test_migrating_rows_scipy(rng):
    # the scipy rows that migrating.md's code block does not run
    import warnings

    from scipy.spatial.transform import Rotation

    for M in (2.0 * np.eye(3), np.array([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])):
        Rotation.from_matrix(M)  # scipy projects any det > 0 ...
        with pytest.raises(pk.InputError):
            pk.SO3.from_matrix(M)  # ... posekit refuses beyond atol
    for M in (-np.eye(3), np.diag([1.0, 1.0, 0.0])):
        with pytest.raises(ValueError):
            Rotation.from_matrix(M)  # det <= 0: both refuse
        with pytest.raises(pk.InputError):
            pk.SO3.from_matrix(M)
    with pytest.raises(TypeError):
        pk.SO3.rx(0.1) * pk.SO3.rx(0.2)
    r = Rotation.random(20, rng=3)
    R = pk.SO3.from_scipy(r)
    assert np.allclose(r.magnitude(), R.as_axis_angle()[1], rtol=0, atol=1e-14)
    assert (r.as_quat()[:, 3] < 0).any() and (R.as_quat()[:, 0] >= 0).all()
    batch = pk.SO3.random((4, 5), rng=3)
    w = rng.uniform(0.1, 2.0, (4, 5))
    theirs = Rotation.from_matrix(batch.as_matrix())
    for axis in (None, 0, 1):
        want = theirs.mean(weights=w, axis=axis).as_matrix()
        assert np.allclose(batch.mean(w, axis=axis).as_matrix(), want, rtol=0, atol=1e-12)
    one = pk.SO3.random(rng=5)
    assert np.array_equal(one.mean().as_matrix(), one.as_matrix())  # exact for one element
    a, b = np.array([[1.0, 0, 0], [2.0, 0, 0]]), np.array([[0.0, 1, 0], [0.0, 3, 0]])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        Rotation.align_vectors(a, b)  # collinear: scipy warns ...
    assert any("uniquely" in str(c.message) for c in caught)
    R_fit, _ = pk.SO3.align_vectors(a, b)  # ... posekit takes the shortest rotation
    assert R_fit.allclose(pk.SO3.rz(-np.pi / 2), atol=1e-14)
    a, b = rng.standard_normal((4, 3)), rng.standard_normal((4, 3))
    for wts in ([np.inf, 1.0, 1.0, 1.0], [1.0, 2.0, 3.0, 4.0]):
        r_fit, rssd = Rotation.align_vectors(a, b, weights=wts)
        R_fit, ours = pk.SO3.align_vectors(a, b, wts)
        assert np.allclose(R_fit.as_matrix(), r_fit.as_matrix(), rtol=0, atol=1e-12)
        assert ours == pytest.approx(rssd, rel=1e-12)


def test_migrating_rows_pymap3d():
    # every pymap3d row of migrating.md's table, degrees in and out, and the elevation check
    import pymap3d as pm

    g = pk.geodesy
    llh, llh0 = np.array([48.137, 11.575, 519.0]), [48.0, 11.0, 500.0]
    p = g.ecef_from_geodetic(llh, degrees=True)
    enu, ned = g.enu_from_ecef(p, llh0, degrees=True), g.ned_from_ecef(p, llh0, degrees=True)
    aer = g.aer_from_enu(enu, degrees=True)
    pairs = [
        (pm.enu2ecef(*enu, *llh0), g.ecef_from_enu(enu, llh0, degrees=True)),
        (pm.geodetic2enu(*llh, *llh0), g.enu_from_geodetic(llh, llh0, degrees=True)),
        (pm.ecef2ned(*p, *llh0), ned),
        (pm.geodetic2ned(*llh, *llh0), g.ned_from_geodetic(llh, llh0, degrees=True)),
        (pm.ned2ecef(*ned, *llh0), g.ecef_from_ned(ned, llh0, degrees=True)),
        (pm.ned2geodetic(*ned, *llh0), g.geodetic_from_ned(ned, llh0, degrees=True)),
        (pm.enu2aer(*enu), aer),
        (pm.aer2enu(*aer), g.enu_from_aer(aer, degrees=True)),
        (pm.aer2geodetic(*aer, *llh0), g.geodetic_from_aer(aer, llh0, degrees=True)),
        (pm.aer2ecef(*aer, *llh0), g.ecef_from_aer(aer, llh0, degrees=True)),
        (pm.ecef2aer(*p, *llh0), g.aer_from_ecef(p, llh0, degrees=True)),
        (pm.enu2aer(*enu, deg=False), g.aer_from_enu(enu)),
        (
            pm.geodetic2ecef(*llh, ell=pm.Ellipsoid.from_name("grs80")),
            g.ecef_from_geodetic(llh, degrees=True, ellipsoid=g.ELLIPSOIDS["grs80"]),
        ),
    ]
    for theirs, ours in pairs:
        assert np.allclose(np.asarray(theirs, dtype=float), ours, rtol=0, atol=1e-6)
    assert g.ELLIPSOIDS["grs80"] is g.GRS80
    for bad in ([10.0, 95.0, 5.0], [10.0, -91.0, 5.0]):
        with pytest.raises(pk.errors.OutOfRangeError):
            g.enu_from_aer(bad, degrees=True)
    assert np.array_equal(pm.enu2aer(1.0, np.inf, 3.0), (0.0, 0.0, np.inf))
    assert np.isnan(g.aer_from_enu([1.0, np.inf, 3.0])).all()


_BOOL_SHAPES = {
    "SO3.identity(True)": lambda: pk.SO3.identity(True),
    "SO3.random(True)": lambda: pk.SO3.random(True, rng=1),
    "SE3.identity((2, True))": lambda: pk.SE3.identity((2, True)),
    "reshape(True, 3)": lambda: pk.SO3.random(3, rng=1).reshape(True, 3),
    "random_q(size=True)": lambda: pk.puma560().random_q(rng=0, size=True),
}


# fixed by the lead: groups/_base.batch_shape refuses bools (np.zeros(True) does too)
@pytest.mark.parametrize("name", list(_BOOL_SHAPES))
def test_a_bool_is_not_a_batch_shape(name):
    with pytest.raises(TypeError):
        _BOOL_SHAPES[name]()


def test_batch_shapes_numpy_ints_and_refusals():
    # the rest of the rule holds: numpy integers and lists pass, floats, strings and np.True_
    # are TypeErrors, negative sizes InputErrors
    assert pk.SO3.identity(np.int64(3)).shape == (3,)
    assert pk.SE2.identity([2, 3]).shape == (2, 3)
    for bad in (2.0, (2, 1.5), "3", np.True_):
        with pytest.raises(TypeError):
            pk.SO3.identity(bad)
    with pytest.raises(pk.InputError):
        pk.SE3.random(-1)
