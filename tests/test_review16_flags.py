"""Flags and named options that were silently misread (session 16, lens "flags").

``degrees="false"`` (a flag read from a config file or a CSV header as text) was truthy, so
radians silently became degrees; ``0``/``1``, ``None``, arrays and lists were read by their
truth value too. Every flag of the public API now goes through ``posekit._options.flag``:
``True``/``False`` and ``numpy.bool_`` pass, anything else is an InputError naming the option.
"""

import numpy as np
import pytest

import posekit as pk
from posekit import geodesy as geo
from posekit._options import choice, flag, optional_flag
from posekit.ops import align, euler, uncertainty

BAD = ["false", "False", "0", "no", "", "true", 0, 1, 1.0, None, [], [True], np.array(True)]
BAD += [np.array([False]), np.int64(1)]
GOOD = [True, False, np.True_, np.False_]

R0 = pk.SO3.from_euler([0.1, 0.2, 0.3], "zy'x''")
LLH = [0.8, 0.2, 500.0]
P_ECEF = [4.0e6, 1.0e6, 4.8e6]


def _puma():
    return pk.puma560()


def _ur5():
    return pk.robots.ur5()


# name -> (option, call taking the option's value)
CALLS = {
    "ops.matrix_from_euler one": (
        "degrees",
        lambda v: euler.matrix_from_euler([1, 2, 3], "zyx", convention="intrinsic", degrees=v),
    ),
    "ops.matrix_from_euler batch": (
        "degrees",
        lambda v: euler.matrix_from_euler(np.ones((4, 3)), "zy'x''", degrees=v),
    ),
    "ops.euler_from_matrix": (
        "degrees",
        lambda v: euler.euler_from_matrix(R0.as_matrix(), "zy'x''", degrees=v),
    ),
    "SO3.from_euler": (
        "degrees",
        lambda v: pk.SO3.from_euler([10.0, 20.0, 30.0], "zy'x''", degrees=v),
    ),
    "SO3.as_euler": ("degrees", lambda v: R0.as_euler("xyz", convention="extrinsic", degrees=v)),
    "SO3.from_ypr floats": ("degrees", lambda v: pk.SO3.from_ypr(10.0, 20.0, 30.0, degrees=v)),
    "SO3.from_ypr ints": ("degrees", lambda v: pk.SO3.from_ypr(10, 20, 30, degrees=v)),
    "SO3.as_ypr": ("degrees", lambda v: R0.as_ypr(degrees=v)),
    "SO3.rx": ("degrees", lambda v: pk.SO3.rx(30.0, degrees=v)),
    "SO3.rz batch": ("degrees", lambda v: pk.SO3.rz([30.0, 40.0], degrees=v)),
    "SE3.ry": ("degrees", lambda v: pk.SE3.ry(30.0, degrees=v)),
    "SE3.from_euler": ("degrees", lambda v: pk.SE3.from_euler([1, 2, 3], "zx'z''", degrees=v)),
    "SO3.from_rotvec": ("degrees", lambda v: pk.SO3.from_rotvec([10.0, 0, 0], degrees=v)),
    "SO3.from_axis_angle one": (
        "degrees",
        lambda v: pk.SO3.from_axis_angle([0, 0, 1], 30.0, degrees=v),
    ),
    "SO3.from_axis_angle batch": (
        "degrees",
        lambda v: pk.SO3.from_axis_angle([[0, 0, 1]] * 2, [30.0, 1.0], degrees=v),
    ),
    "SO3.as_rotvec": ("degrees", lambda v: R0.as_rotvec(degrees=v)),
    "SO3.as_axis_angle": ("degrees", lambda v: R0.as_axis_angle(degrees=v)),
    "SO2()": ("degrees", lambda v: pk.SO2(30.0, degrees=v)),
    "SO2.from_angle": ("degrees", lambda v: pk.SO2.from_angle([30.0], degrees=v)),
    "SO2.as_angle": ("degrees", lambda v: pk.SO2(0.5).as_angle(degrees=v)),
    "SE2.from_xytheta": ("degrees", lambda v: pk.SE2.from_xytheta(1.0, 2.0, 30.0, degrees=v)),
    "SE2.as_xytheta": ("degrees", lambda v: pk.SE2.from_xytheta(1, 2, 0.5).as_xytheta(degrees=v)),
    "SO3.slerp": ("extrapolate", lambda v: R0.slerp(pk.SO3(), 0.5, extrapolate=v)),
    "SE3.interpolate": (
        "extrapolate",
        lambda v: pk.SE3().interpolate(pk.SE3(), [0.5], extrapolate=v),
    ),
    "SE3.align_points": (
        "with_scale",
        lambda v: pk.SE3.align_points(np.eye(3), np.eye(3) * 2, with_scale=v),
    ),
    "ops.align_points": (
        "with_scale",
        lambda v: align.align_points(np.eye(3), np.eye(3) * 2, with_scale=v),
    ),
    "SE3.compose_uncertain": (
        "second_order",
        lambda v: pk.SE3().compose_uncertain(np.eye(6), pk.SE3(), np.eye(6), second_order=v),
    ),
    "ops.uncertainty.compose": (
        "second_order",
        lambda v: uncertainty.compose(np.eye(4), np.eye(6), np.eye(4), np.eye(6), v),
    ),
    "ecef_from_geodetic one": ("degrees", lambda v: geo.ecef_from_geodetic(LLH, degrees=v)),
    "ecef_from_geodetic batch": ("degrees", lambda v: geo.ecef_from_geodetic([LLH] * 3, degrees=v)),
    "geodetic_from_ecef": ("degrees", lambda v: geo.geodetic_from_ecef(P_ECEF, degrees=v)),
    "rotation_ecef_enu": ("degrees", lambda v: geo.rotation_ecef_enu(LLH, degrees=v)),
    "rotation_ecef_ned batch": ("degrees", lambda v: geo.rotation_ecef_ned([LLH] * 2, degrees=v)),
    "enu_frame": ("degrees", lambda v: geo.enu_frame(LLH, degrees=v)),
    "enu_from_ecef": ("degrees", lambda v: geo.enu_from_ecef(P_ECEF, LLH, degrees=v)),
    "ned_from_ecef batch": ("degrees", lambda v: geo.ned_from_ecef([P_ECEF] * 2, LLH, degrees=v)),
    "ecef_from_enu": ("degrees", lambda v: geo.ecef_from_enu([1.0, 2.0, 3.0], LLH, degrees=v)),
    "enu_from_geodetic batch": (
        "degrees",
        lambda v: geo.enu_from_geodetic([LLH] * 3, LLH, degrees=v),
    ),
    "geodetic_from_ned": (
        "degrees",
        lambda v: geo.geodetic_from_ned([1.0, 2.0, 3.0], LLH, degrees=v),
    ),
    "enu_from_ecef_vector": (
        "degrees",
        lambda v: geo.enu_from_ecef_vector([1, 2, 3], LLH, degrees=v),
    ),
    "aer_from_enu": ("degrees", lambda v: geo.aer_from_enu([1.0, 2.0, 3.0], degrees=v)),
    "enu_from_aer": ("degrees", lambda v: geo.enu_from_aer([1.0, 0.5, 3.0], degrees=v)),
    "aer_from_geodetic": (
        "degrees",
        lambda v: geo.aer_from_geodetic([0.81, 0.2, 0.0], LLH, degrees=v),
    ),
    "Robot.fk": ("degrees", lambda v: _puma().fk(np.full(6, 0.3), degrees=v)),
    "Robot.fk_matrix batch": (
        "degrees",
        lambda v: _puma().fk_matrix(np.full((3, 6), 0.3), degrees=v),
    ),
    "Robot.fk_all": ("degrees", lambda v: _puma().fk_all(np.full(6, 0.3), degrees=v)),
    "Robot.jacobian": ("degrees", lambda v: _puma().jacobian(np.full(6, 0.3), degrees=v)),
    "Robot.within_limits": ("degrees", lambda v: _puma().within_limits(np.full(6, 3.0), degrees=v)),
    "Robot.joint_array": ("degrees", lambda v: _puma().joint_array(np.full(6, 0.3), v)),
    "Puma560.ik": (
        "degrees",
        lambda v: _puma().ik(_puma().fk(np.full(6, 0.3)), q_ref=np.full(6, 20.0), degrees=v),
    ),
    "UR.ik": (
        "degrees",
        lambda v: _ur5().ik(_ur5().fk(np.full(6, 0.3)), q_ref=np.full(6, 20.0), degrees=v),
    ),
    "IKResult.nearest": (
        "degrees",
        lambda v: _puma().ik(_puma().fk(np.full(6, 0.3))).nearest(np.zeros(6), degrees=v)[0],
    ),
    "ik_numeric": (
        "degrees",
        lambda v: _puma().ik_numeric(
            _puma().fk(np.full(6, 0.3)), q0=np.full(6, 0.3), restarts=0, degrees=v
        ),
    ),
    "DHLink": ("degrees", lambda v: pk.kinematics.DHLink(90, 0.4, 0.1, degrees=v)),
    "DHRobot.from_table": ("degrees", lambda v: pk.DHRobot.from_table([(90, 0.4, 0.1)], degrees=v)),
}


@pytest.mark.parametrize("name", CALLS)
@pytest.mark.parametrize("bad", BAD, ids=repr)
def test_a_flag_that_is_not_a_bool_is_refused_by_name(name, bad):
    option, call = CALLS[name]
    with pytest.raises(pk.InputError, match=f"expected {option}=True or False, got "):
        call(bad)


def _numbers(x):
    """What a call returned, as a float array to compare."""
    if isinstance(x, tuple):  # (axis, angle), (X, s), (X, cov), (R, t, s): the last
        x = x[-1]
    if isinstance(x, list):  # fk_all: the frames
        x = np.stack([X.as_matrix() for X in x])
    if isinstance(x, pk.kinematics.DHLink):
        return np.array([x.alpha, x.a, x.d, x.theta, x.offset])
    if isinstance(x, pk.Robot):
        return x.fk_matrix(np.full(x.n, 0.3))
    x = x.as_matrix() if hasattr(x, "as_matrix") else getattr(x, "q", x)
    return np.asarray(x, dtype=float)


@pytest.mark.parametrize("name", CALLS)
def test_bools_and_numpy_bools_mean_what_they_say(name):
    _, call = CALLS[name]
    for good in GOOD:
        np.testing.assert_array_equal(_numbers(call(good)), _numbers(call(bool(good))))
    if CALLS[name][0] != "extrapolate":  # (t in [0, 1]: the same either way)
        assert not np.array_equal(_numbers(call(True)), _numbers(call(False)), equal_nan=True)


def test_the_text_false_no_longer_turns_radians_into_degrees():
    # the defect: bool("false") is True, so 0.5 rad was read as 0.5 degrees
    R = pk.SO3.rz(0.5)
    np.testing.assert_allclose(R.as_matrix()[0, 0], np.cos(0.5), rtol=1e-15)
    with pytest.raises(pk.InputError, match=r"bool\('false'\) is True"):
        pk.SO3.rz(0.5, degrees="false")
    with pytest.raises(pk.InputError, match="degrees=True or False, got 'false'"):
        geo.ecef_from_geodetic([0.5, 0.2, 0.0], degrees="false")
    with pytest.raises(pk.InputError, match="not a number"):
        geo.ecef_from_geodetic([0.5, 0.2, 0.0], degrees=0)


def test_the_helpers():
    assert flag(True, "x") is True and flag(np.False_, "x") is False
    assert type(flag(np.True_, "x")) is bool
    assert optional_flag(None, "numeric") is None and optional_flag(np.True_, "n") is True
    with pytest.raises(pk.InputError, match=r"expected numeric=True or False, got 'auto'"):
        optional_flag("auto", "numeric")
    long = np.zeros(1000, dtype=bool)
    with pytest.raises(pk.InputError) as info:
        flag(long, "degrees")
    assert len(str(info.value)) < 160 and "ndarray" in str(info.value)
    assert choice("log", "method", ("log", "eig")) == "log"
    with pytest.raises(pk.InputError, match=r"expected method one of 'log', 'eig', got 'Log'"):
        choice("Log", "method", ("log", "eig"))
    with pytest.raises(pk.InputError, match="lower case, no spaces"):
        choice(" eig", "method", ("log", "eig"))
    with pytest.raises(pk.InputError, match="got array"):
        choice(np.array(["log"]), "method", ("log", "eig"))


def test_as_axis_angle_method_is_checked_by_type_too():
    with pytest.raises(pk.InputError, match="expected method one of 'log', 'eig'"):
        R0.as_axis_angle(method=np.array(["eig"]))
    with pytest.raises(pk.InputError, match="got 'EIG'"):
        R0.as_axis_angle(method="EIG")


def test_interpolate_method_array_is_refused():
    # np.array(["screw"]) in ("decoupled", "screw") is an array's truth value: it passed
    with pytest.raises(pk.InputError, match="unknown interpolation method"):
        pk.SE3().interpolate(pk.SE3(), 0.5, method=np.array(["screw"]))


def test_gnss_flags():
    from posekit import gnss
    from posekit.gnss.simulate import simulate

    for option in ("degrees", "sagnac", "raim"):
        with pytest.raises(pk.InputError, match=f"expected {option}=True or False"):
            gnss.spp("no-such-obs.rnx", "no-such-nav.rnx", **{option: "false"})
    for option in ("iono", "tropo"):
        with pytest.raises(pk.InputError, match=f"expected {option}=True or False"):
            simulate(None, [0, 0, 0], 1316, 0.0, **{option: "no"})
    ion = np.zeros(8)
    with pytest.raises(pk.InputError, match="expected degrees=True or False"):
        gnss.klobuchar_delay(ion, 0.0, LLH, [0.1, 0.5], degrees="0")
    with pytest.raises(pk.InputError, match="expected degrees=True or False"):
        gnss.saastamoinen_delay(LLH, 0.5, degrees=1)


def test_dask_wrappers_refuse_a_bad_flag_when_the_job_is_built():
    pd = pytest.importorskip("posekit.dask")
    rows = np.zeros((4, 3))
    builders = [
        lambda v: pd.ecef_from_geodetic(rows, degrees=v),
        lambda v: pd.geodetic_from_ecef(rows + 7e6, degrees=v),
        lambda v: pd.enu_from_ecef(rows, LLH, degrees=v),
        lambda v: pd.matrix_from_rotvec(rows, degrees=v),
        lambda v: pd.rotvec_from_matrix(np.tile(np.eye(3), (4, 1, 1)), degrees=v),
        lambda v: pd.matrix_from_euler(rows, "zy'x''", degrees=v),
        lambda v: pd.euler_from_matrix(np.tile(np.eye(3), (4, 1, 1)), "zy'x''", degrees=v),
        lambda v: pd.fk(_puma(), np.zeros((4, 6)), degrees=v),
        lambda v: pd.ik(_puma(), np.tile(np.eye(4), (4, 1, 1)), degrees=v),
    ]
    for build in builders:
        with pytest.raises(pk.InputError, match="expected degrees=True or False, got 'false'"):
            build("false")
    with pytest.raises(pk.InputError, match="expected numeric=True or False, got 'yes'"):
        pd.ik(_puma(), np.tile(np.eye(4), (4, 1, 1)), numeric="yes")


def test_to_zarr_overwrite_false_as_text_keeps_the_store(tmp_path):
    pd = pytest.importorskip("posekit.dask")
    da = pytest.importorskip("dask.array")
    zarr = pytest.importorskip("zarr")
    path = tmp_path / "out.zarr"
    pd.to_zarr(da.from_array(np.arange(6.0).reshape(3, 2), chunks=(2, 2)), path)
    # "false" was truthy: the existing store was replaced
    with pytest.raises(pk.InputError, match="expected overwrite=True or False, got 'false'"):
        pd.to_zarr(da.zeros((3, 2), chunks=(2, 2)), path, overwrite="false")
    np.testing.assert_array_equal(
        zarr.open_array(str(path), mode="r")[:], np.arange(6.0).reshape(3, 2)
    )


@pytest.mark.parametrize("axis", ["0", "01", (1.9,), 0.0, True, (0, True), np.array([0.0])])
def test_mean_axis_takes_integers_only(axis):
    # "01" iterated to the axes (0, 1), 1.9 was truncated to axis 1, True read as axis 1
    R = pk.SO3.random((4, 3), rng=5)
    with pytest.raises(pk.InputError, match="expected axis None, an int or a tuple of ints"):
        R.mean(axis=axis)


def test_mean_axis_integers_still_work():
    R = pk.SO3.random((4, 3), rng=5)
    want = R.mean(axis=1).as_matrix()
    for axis in (1, -1, np.int64(1), (1,), [1], np.array([1])):
        np.testing.assert_allclose(R.mean(axis=axis).as_matrix(), want, rtol=0, atol=1e-15)


@pytest.mark.parametrize("tol", [True, np.True_, "1e-3", b"1"])
def test_a_tolerance_is_a_number_not_a_flag_or_text(tol):
    # ik_numeric(tol=True) solved to a 1 m / 1 rad tolerance; within_limits(tol=True) widened
    # every limit by 1 rad; tol="1e-3" was parsed
    rob = _puma()
    with pytest.raises(pk.InputError, match="expected tol as a finite number"):
        rob.ik_numeric(rob.fk(np.full(6, 0.3)), tol=tol)
    with pytest.raises(pk.InputError, match="expected tol as one finite number"):
        rob.within_limits(np.zeros(6), tol=tol)


def test_named_choices_of_the_jacobian_refuse_arrays_and_other_case():
    # np.array(["base"]) in ("base", ...) is an array's truth value: it passed the check and
    # crashed later with "unhashable type: 'numpy.ndarray'"
    rob, q = _puma(), np.full(6, 0.3)
    for call in (
        lambda v: rob.jacobian(q, frame=v),
        lambda v: rob.pose_and_jacobian(q, frame=v),
    ):
        with pytest.raises(pk.InputError, match="expected frame one of 'base', 'base_aligned'"):
            call(np.array(["base"]))
        with pytest.raises(pk.InputError, match="lower case, no spaces"):
            call("Base")
    with pytest.raises(pk.InputError, match="expected part one of 'all', 'angular', 'linear'"):
        rob.manipulability(q, part=np.array(["all"]))
    with pytest.raises(pk.InputError, match="expected method one of 'yoshikawa'"):
        rob.manipulability(q, method="Yoshikawa")
    J = rob.jacobian(q, frame="base_aligned")  # the geometric Jacobian: its linear rows
    dq = 1e-7 * np.eye(6)  # are the tool origin's velocity (central differences)
    p = [rob.fk(q + d).translation - rob.fk(q - d).translation for d in dq]
    np.testing.assert_allclose(J[3:], np.array(p).T / 2e-7, atol=1e-7)


PAIRS = {
    "SO2": (pk.SO2(0.3), pk.SO2(-1.2)),
    "SE2": (pk.SE2.from_xytheta(1, 2, 0.3), pk.SE2.from_xytheta(-1, 0.5, 2.0)),
    "SO3": (pk.SO3.random(rng=3), pk.SO3.random(rng=4)),
    "SE3": (pk.SE3.random(rng=3), pk.SE3.random(rng=4)),
}


@pytest.mark.parametrize("G", PAIRS)
def test_plus_minus_jacobians_is_a_flag_and_side_a_name(G):
    # jacobians="false" returned the tuple (Y, J_Y_X, J_Y_d) where Y was asked for
    X, Y = PAIRS[G]
    d = np.full(X.log().shape[-1], 0.1)
    for bad in ("false", 0, None):
        with pytest.raises(pk.InputError, match="expected jacobians=True or False"):
            X.plus(d, jacobians=bad)
        with pytest.raises(pk.InputError, match="expected jacobians=True or False"):
            X.minus(Y, jacobians=bad)
    with pytest.raises(pk.InputError, match="expected side one of 'right', 'left', got 'Left'"):
        X.plus(d, "Left")
    with pytest.raises(pk.InputError, match="expected side one of 'right', 'left', got array"):
        X.minus(Y, np.array(["left"]))
    # Y ⊕ (X ⊖ Y) = X on either side, with numpy bools
    for side in ("right", "left"):
        tau, _, _ = X.minus(Y, side, jacobians=np.True_)
        np.testing.assert_allclose(
            Y.plus(tau, side, jacobians=np.False_).as_matrix(), X.as_matrix(), atol=1e-14
        )


@pytest.mark.parametrize("option", ["tol", "max_gdop", "max_residual"])
def test_solve_position_settings_are_numbers_not_flags(option):
    # max_gdop=True was a GDOP limit of 1: every fix failed as "degenerate_geometry"
    sat = np.random.default_rng(1).normal(size=(6, 3)) * 2e7
    rho = np.linalg.norm(sat, axis=-1)
    with pytest.raises(pk.InputError, match=f"expected {option} > 0, got True"):
        pk.solve_position(sat, rho, **{option: True})


@pytest.mark.parametrize("bad", [np.True_, np.complex64(0.003)])
def test_ellipsoid_parameters_refuse_numpy_bools_and_complex(bad):
    # np.True_ as f became f = 1.0 and was refused as "a finite flattening f < 1, got 1.0";
    # a complex64 drew numpy's ComplexWarning before being cut to its real part
    from posekit.geodesy import Ellipsoid

    with pytest.raises(TypeError, match="expected f as a real number"):
        Ellipsoid(6378137.0, bad)
    with pytest.raises(TypeError, match="expected inv_f as a real number"):
        Ellipsoid.from_inverse_flattening(6378137.0, bad)


def test_from_rt_checked_flag_is_refused_when_not_a_bool():
    """The ops kernels' fast-path flags: ``checked='false'`` checked one entry of R only, so a
    NaN elsewhere left a partly-NaN transform instead of a whole-NaN one."""
    from posekit.ops import checks, se3, so3

    R = np.eye(3)
    R[0, 1] = np.nan
    with pytest.raises(pk.InputError, match="checked"):
        se3.from_rt(R, np.zeros(3), checked="false")
    with pytest.raises(pk.InputError, match="checked"):
        checks.nan_where_rotation_not_finite(R, np.eye(4), checked=1)
    with pytest.raises(pk.InputError, match="translate"):
        so3.rotate_rows(np.eye(4), np.zeros((5, 3)), translate="no")
    assert np.isnan(se3.from_rt(R, np.zeros(3), checked=False)).all()
    np.testing.assert_array_equal(
        so3.rotate_rows(np.eye(4), np.ones((5, 3)), translate=np.True_), 1
    )
