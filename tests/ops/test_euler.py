"""posekit.ops.euler: lecture references, properties over seeded samples, curated edge cases."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from posekit.errors import InputError
from posekit.ops.euler import (
    GIMBAL_LOCK_TOL,
    SEQUENCES,
    EulerSequence,
    euler_from_matrix,
    gimbal_lock_mask,
    matrix_from_euler,
    parse_sequence,
)

CONVENTIONS = [(s, c) for s in SEQUENCES for c in ("intrinsic", "extrinsic")]
IDS = [f"{s}-{c[:3]}" for s, c in CONVENTIONS]
REPRO = 4e-15  # max abs matrix entry error of angles -> matrix -> angles -> matrix
PI = np.pi
SETTINGS = settings(max_examples=40, deadline=None, derandomize=True, database=None)
angle = st.floats(-2 * PI, 2 * PI, allow_nan=False)


# Elementary rotations exactly as printed in the lecture ("Elementare Rotationsmatrizen").
def R_x(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def R_y(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def R_z(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


ELEMENTARY = {"x": R_x, "y": R_y, "z": R_z}


def lock_values(seq):
    return (0.0, PI) if seq[0] == seq[2] else (PI / 2, -PI / 2)


def repro_error(angles, R, seq, conv):
    return np.abs(matrix_from_euler(angles, seq, convention=conv) - R).max()


def wrap(d):
    return np.remainder(np.asarray(d) + PI, 2 * PI) - PI


# ----------------------------------------------------------------------------- references


@pytest.mark.parametrize("psi, theta, phi", [(0.3, -0.7, 1.9), (-2.5, 1.2, 0.4), (1.0, 0.0, -3.0)])
def test_lecture_yaw_pitch_roll_multiplied_out(psi, theta, phi):
    C, S = np.cos, np.sin
    expected = np.array(
        [
            [C(psi) * C(theta), C(psi) * S(theta) * S(phi) - S(psi) * C(phi),
             C(psi) * S(theta) * C(phi) + S(psi) * S(phi)],
            [S(psi) * C(theta), S(psi) * S(theta) * S(phi) + C(psi) * C(phi),
             S(psi) * S(theta) * C(phi) - C(psi) * S(phi)],
            [-S(theta), C(theta) * S(phi), C(theta) * C(phi)],
        ]
    )  # fmt: skip
    np.testing.assert_allclose(matrix_from_euler([psi, theta, phi], "zy'x''"), expected, atol=1e-15)


def test_fixed_axes_are_rotated_axes_in_reverse_order():
    phi, theta, psi = 0.4, -1.1, 2.3
    fixed = matrix_from_euler([phi, theta, psi], "xyz", convention="extrinsic")
    rotated = matrix_from_euler([psi, theta, phi], "zy'x''")
    np.testing.assert_allclose(fixed, rotated, atol=1e-15)
    for seq in SEQUENCES:
        a = np.array([0.7, -0.3, 1.9])
        ext = matrix_from_euler(a, seq, convention="extrinsic")
        np.testing.assert_allclose(
            ext, matrix_from_euler(a[::-1], seq[::-1], convention="intrinsic"), atol=1e-15
        )


@pytest.mark.parametrize("seq, conv", CONVENTIONS, ids=IDS)
def test_products_of_lecture_elementary_rotations(seq, conv):
    a, b, c = 0.9, -0.4, 2.7
    Ra, Rb, Rc = (ELEMENTARY[ch](t) for ch, t in zip(seq, (a, b, c), strict=True))
    expected = Ra @ Rb @ Rc if conv == "intrinsic" else Rc @ Rb @ Ra
    np.testing.assert_allclose(
        matrix_from_euler([a, b, c], seq, convention=conv), expected, atol=1e-15
    )


@pytest.mark.parametrize("axis", "xyz")
def test_single_angle_is_the_elementary_rotation(axis):
    seq = {"x": "xyz", "y": "yzx", "z": "zxy"}[axis]
    for t in (0.0, 0.5, -2.0, PI):
        got = matrix_from_euler([t, 0.0, 0.0], seq, convention="intrinsic")
        # 2 ulp of 1: a sin or cos may differ in its last bit between code paths and CPUs
        np.testing.assert_allclose(got, ELEMENTARY[axis](t), atol=5e-16)


# ----------------------------------------------------------------------------- properties


@pytest.mark.parametrize("seq, conv", CONVENTIONS, ids=IDS)
@SETTINGS
@given(a=angle, b=angle, c=angle)
def test_round_trip_and_ranges(seq, conv, a, b, c):
    R = matrix_from_euler([a, b, c], seq, convention=conv)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=4e-16 * 4)
    assert abs(np.linalg.det(R) - 1) < 1e-15
    out = euler_from_matrix(R, seq, convention=conv)
    assert repro_error(out, R, seq, conv) <= REPRO
    assert -PI < out[0] <= PI and -PI < out[2] <= PI
    lo, hi = (0.0, PI) if seq[0] == seq[2] else (-PI / 2, PI / 2)
    assert lo <= out[1] <= hi


@pytest.mark.parametrize("seq, conv", CONVENTIONS, ids=IDS)
def test_batch_round_trip_recovers_angles(seq, conv):
    rng = np.random.default_rng(7)
    a = rng.uniform(-PI, PI, (4, 250, 3))
    lo, hi = (0.05, PI - 0.05) if seq[0] == seq[2] else (-PI / 2 + 0.05, PI / 2 - 0.05)
    a[..., 1] = rng.uniform(lo, hi, a.shape[:-1])
    R = matrix_from_euler(a, seq, convention=conv)
    assert R.shape == (4, 250, 3, 3) and R.flags.c_contiguous
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-15)
    out = euler_from_matrix(R, seq, convention=conv)
    assert out.shape == (4, 250, 3)
    np.testing.assert_allclose(out, a, atol=1e-12)
    assert repro_error(out, R, seq, conv) <= REPRO
    # the single-element path (math) runs the batch path's formulas: equal where numpy's
    # sin/cos/atan2 round as libm does, a few ulp apart where they do not (AVX-512 builds use
    # SVML, numpy#23523), so the comparison allows 16 ulp of the magnitudes (1 and pi)
    tol = 16 * np.finfo(float).eps
    np.testing.assert_allclose(
        matrix_from_euler(a[1, 7], seq, convention=conv), R[1, 7], rtol=0, atol=tol
    )
    np.testing.assert_allclose(
        euler_from_matrix(R[2, 9], seq, convention=conv), out[2, 9], rtol=0, atol=tol * PI
    )


@pytest.mark.parametrize("seq, conv", CONVENTIONS, ids=IDS)
def test_agrees_with_scipy(seq, conv):
    Rotation = pytest.importorskip("scipy.spatial.transform").Rotation
    scipy_seq = seq.upper() if conv == "intrinsic" else seq
    rng = np.random.default_rng(11)
    a = rng.uniform(-PI, PI, (300, 3))
    R = matrix_from_euler(a, seq, convention=conv)
    np.testing.assert_allclose(R, Rotation.from_euler(scipy_seq, a).as_matrix(), atol=1e-14)
    Rs = Rotation.random(300, random_state=3).as_matrix()
    ours = euler_from_matrix(Rs, seq, convention=conv)
    ref = Rotation.from_matrix(Rs).as_euler(scipy_seq)
    assert np.abs(wrap(ours - ref)).max() < 1e-10


# ----------------------------------------------------------------------------- gimbal lock


@pytest.mark.parametrize("seq, conv", CONVENTIONS, ids=IDS)
def test_exactly_at_lock_free_angle_rule(seq, conv):
    rng = np.random.default_rng(5)
    for lock in lock_values(seq):
        a = rng.uniform(-PI, PI, (200, 3))
        a[:, 1] = lock
        R = matrix_from_euler(a, seq, convention=conv)
        out = euler_from_matrix(R, seq, convention=conv)
        assert repro_error(out, R, seq, conv) <= REPRO
        assert np.all(out[:, 2] == 0.0)  # the rule: third angle 0, first carries the rest
        np.testing.assert_allclose(out[:, 1], lock, atol=1e-15)
        assert gimbal_lock_mask(R, seq, convention=conv).all()
        one = euler_from_matrix(R[0], seq, convention=conv)
        assert one[2] == 0.0 and repro_error(one, R[0], seq, conv) <= REPRO


def test_free_angle_rule_values():
    # zy'x'': at pitch +90 deg only yaw - roll is defined, at -90 deg yaw + roll
    out = euler_from_matrix(matrix_from_euler([0.3, PI / 2, 0.2], "zy'x''"), "zy'x''")
    np.testing.assert_allclose(out, [0.1, PI / 2, 0.0], atol=1e-15)
    out = euler_from_matrix(matrix_from_euler([0.3, -PI / 2, 0.2], "zy'x''"), "zy'x''")
    np.testing.assert_allclose(out, [0.5, -PI / 2, 0.0], atol=1e-15)
    # zx'z'': at beta = 0 alpha + gamma, at beta = pi alpha - gamma
    out = euler_from_matrix(matrix_from_euler([0.3, 0.0, 0.2], "zx'z''"), "zx'z''")
    np.testing.assert_allclose(out, [0.5, 0.0, 0.0], atol=1e-15)
    out = euler_from_matrix(matrix_from_euler([0.3, PI, 0.2], "zx'z''"), "zx'z''")
    np.testing.assert_allclose(out, [0.1, PI, 0.0], atol=1e-15)


@pytest.mark.parametrize("seq, conv", CONVENTIONS, ids=IDS)
def test_near_lock_reproduces_to_machine_precision(seq, conv):
    rng = np.random.default_rng(9)
    deltas = np.array([1e-17, 1e-16, 5e-16, 1e-15, 3e-15, 1e-13, 1e-12, 1e-10, 1e-9, 1e-7])
    for lock in lock_values(seq):
        for sign in (1.0, -1.0):
            a = rng.uniform(-PI, PI, (deltas.size, 40, 3))
            a[..., 1] = lock + sign * deltas[:, None]
            R = matrix_from_euler(a, seq, convention=conv)
            out = euler_from_matrix(R, seq, convention=conv)
            assert repro_error(out, R, seq, conv) <= REPRO
            mask = gimbal_lock_mask(R, seq, convention=conv)
            assert not mask[deltas >= 1e-13].any()  # 1e-12 from lock is not lock: gamma kept
            near = deltas >= 1e-9  # there the data still fixes alpha and gamma (to ~eps/delta)
            followed = euler_from_matrix(R[near], seq, convention=conv, previous=a[near])
            np.testing.assert_allclose(followed, a[near], atol=1e-6)


@pytest.mark.parametrize("seq, conv", CONVENTIONS, ids=IDS)
def test_near_lock_matrices_from_scipy_reproduce(seq, conv):
    # matrices built another way (through quaternions), so the lock is not exactly ours
    Rotation = pytest.importorskip("scipy.spatial.transform").Rotation
    rng = np.random.default_rng(4)
    a = rng.uniform(-PI, PI, (300, 3))
    a[:, 1] = rng.choice(lock_values(seq), 300) + rng.choice([0.0, 1e-15, -1e-12, 1e-9], 300)
    R = Rotation.from_euler(seq.upper() if conv == "intrinsic" else seq, a).as_matrix()
    assert repro_error(euler_from_matrix(R, seq, convention=conv), R, seq, conv) <= REPRO


def test_zero_and_pi():
    for seq, conv in CONVENTIONS:
        I3 = matrix_from_euler([0.0, 0.0, 0.0], seq, convention=conv)
        np.testing.assert_array_equal(I3, np.eye(3))
        np.testing.assert_array_equal(euler_from_matrix(np.eye(3), seq, convention=conv), 0.0)
        for a in ([PI, 0.0, 0.0], [0.0, 0.0, PI], [PI, 1.0, PI], [-PI, 0.5, -PI]):
            R = matrix_from_euler(a, seq, convention=conv)
            out = euler_from_matrix(R, seq, convention=conv)
            assert repro_error(out, R, seq, conv) <= REPRO
            assert -PI < out[0] <= PI and -PI < out[2] <= PI


def test_mask_tolerance_and_nan():
    R = matrix_from_euler(
        [[0.1, PI / 2, 0.2], [0.1, PI / 2 - 1e-9, 0.2], [0.1, 0.3, 0.2]], "zy'x''"
    )
    np.testing.assert_array_equal(gimbal_lock_mask(R, "zy'x''"), [True, False, False])
    np.testing.assert_array_equal(gimbal_lock_mask(R, "zy'x''", tol=1e-6), [True, True, False])
    assert 1e-16 < GIMBAL_LOCK_TOL < 2e-15
    assert gimbal_lock_mask(np.full((3, 3), np.nan), "zyz", convention="extrinsic").shape == ()
    assert not gimbal_lock_mask(np.full((3, 3), np.nan), "zyz", convention="extrinsic")


# ----------------------------------------------------------------------------- continuity


def follow(R, seq, conv, start):
    prev, outs = np.asarray(start, float), []
    for Rk in R:
        prev = euler_from_matrix(Rk, seq, convention=conv, previous=prev)
        outs.append(prev)
    return np.array(outs)


@pytest.mark.parametrize(
    "seq, conv, lock",
    [
        ("zyx", "intrinsic", PI / 2),
        ("xzy", "extrinsic", -PI / 2),
        ("zxz", "intrinsic", 0.0),
        ("yzy", "extrinsic", PI),
    ],
)
def test_previous_follows_trajectory_through_lock(seq, conv, lock):
    t = np.linspace(-1.0, 1.0, 201)  # t = 0 is exactly at lock
    true = np.stack([0.4 + 0.6 * t, lock + 0.5 * t, -1.0 + 0.8 * t], axis=-1)
    R = matrix_from_euler(true, seq, convention=conv)
    out = follow(R, seq, conv, true[0])
    assert np.abs(np.diff(out, axis=0)).max() < 0.05  # no 2 pi jumps, no branch flips
    assert repro_error(out, R, seq, conv) <= REPRO
    far = np.abs(t) > 0.02
    np.testing.assert_allclose(out[far], true[far], atol=1e-9)  # the branch follows the truth
    i0 = 100
    assert gimbal_lock_mask(R[i0], seq, convention=conv)
    assert out[i0, 2] == out[i0 - 1, 2]  # at lock the free angle comes from previous
    plain = euler_from_matrix(R, seq, convention=conv)
    assert np.abs(np.diff(plain, axis=0)).max() > 3  # without previous, the branch flips


def test_previous_unwraps_beyond_pi_and_broadcasts():
    t = np.linspace(0, 1, 50)
    true = np.stack([2.5 + 2 * t, 0.3 + 0 * t, -2.8 - 2 * t], axis=-1)  # leaves [-pi, pi]
    R = matrix_from_euler(true, "zy'x''")
    np.testing.assert_allclose(follow(R, "zy'x''", None, true[0]), true, atol=1e-12)
    batch = euler_from_matrix(R, "zy'x''", previous=true + 0.01)  # (50, 3) with (50, 3, 3)
    np.testing.assert_allclose(batch, true, atol=1e-12)
    shared = euler_from_matrix(R[:3], "zy'x''", previous=true[0])  # (3,) broadcasts
    assert shared.shape == (3, 3)
    deg = euler_from_matrix(R[5], "zy'x''", degrees=True, previous=np.degrees(true[4]))
    np.testing.assert_allclose(deg, np.degrees(true[5]), atol=1e-10)
    with pytest.raises(InputError, match=r"shape \(4, 3\) do not broadcast .* \(50, 3, 3\)"):
        euler_from_matrix(R, "zy'x''", previous=true[:4])  # before: numpy's bare ValueError


# ----------------------------------------------------------------------------- notation & bad input


def test_notation_and_parsing():
    assert parse_sequence("zy'x''") == parse_sequence("zyx", "intrinsic")
    assert parse_sequence("zy’x’’") == parse_sequence("zy′x″") == parse_sequence("zyx", "intrinsic")
    assert parse_sequence("zx'z''", "intrinsic").proper
    assert parse_sequence("zyx", "extrinsic").label == "zyx (extrinsic)"
    assert parse_sequence("zyx", "intrinsic").label == "zy'x''"
    sq = parse_sequence("xyz", "extrinsic")
    assert isinstance(sq, EulerSequence)
    np.testing.assert_array_equal(
        matrix_from_euler([1, 2, 3], sq),
        matrix_from_euler([1, 2, 3], "xyz", convention="extrinsic"),
    )


@pytest.mark.parametrize(
    "seq, conv, match",
    [
        ("ZYX", None, "scipy.*MuJoCo"),
        ("Zyx", "intrinsic", "upper-case"),
        ("xyy", "intrinsic", "valid: xyz, xzy"),
        ("abc", "extrinsic", "zyz"),
        ("zyx", None, "convention='intrinsic'"),
        ("zy'x''", "extrinsic", "primed"),
        ("zy''x'", None, "primes"),
        ("zyx", "fixed", "'intrinsic' or 'extrinsic'"),
        ("", "intrinsic", "unknown"),
    ],
)
def test_bad_sequences(seq, conv, match):
    with pytest.raises(ValueError, match=match):
        parse_sequence(seq, conv)
    with pytest.raises(ValueError, match=match):
        matrix_from_euler([0, 0, 0], seq, convention=conv)


def test_bad_types_and_shapes():
    with pytest.raises(TypeError):
        parse_sequence(["z", "y", "x"])  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"\(\.\.\., 3\), got \(4,\)"):
        matrix_from_euler([1, 2, 3, 4], "zy'x''")
    with pytest.raises(ValueError, match=r"\(\.\.\., 3, 3\), got \(3,\)"):
        euler_from_matrix([1, 2, 3], "zy'x''")
    with pytest.raises(ValueError, match=r"got \(2,\)"):
        euler_from_matrix(np.eye(3), "zy'x''", previous=[1, 2])
    with pytest.raises(TypeError):
        matrix_from_euler(["a", "b", "c"], "zy'x''")
    assert matrix_from_euler(np.zeros((0, 3)), "zy'x''").shape == (0, 3, 3)
    assert euler_from_matrix(np.zeros((0, 3, 3)), "zy'x''").shape == (0, 3)


def test_nan_and_inf_propagate_without_warnings():
    bad = np.array([[np.nan, 0, 0], [0, np.inf, 0], [0.1, 0.2, 0.3]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for seq, conv in (("zy'x''", None), ("zxz", "extrinsic")):
            R = matrix_from_euler(bad, seq, convention=conv)
            assert np.isnan(R[:2]).all() and np.isfinite(R[2]).all()
            assert np.isnan(matrix_from_euler(bad[1], seq, convention=conv)).all()
            Rbad = R.copy()
            Rbad[2, 1, 1] = np.inf
            out = euler_from_matrix(Rbad, seq, convention=conv)
            assert np.isnan(out).all()
            assert np.isnan(euler_from_matrix(Rbad[2], seq, convention=conv)).all()
            prev = euler_from_matrix(Rbad, seq, convention=conv, previous=[0.0, np.nan, 0.0])
            assert np.isnan(prev).all()


@SETTINGS
@given(
    a=hnp.arrays(
        np.float64,
        hnp.array_shapes(min_dims=1, max_dims=3, max_side=4).map(lambda s: (*s, 3)),
        elements=st.one_of(angle, st.sampled_from([np.nan, np.inf, -np.inf])),
    ),
    k=st.integers(0, len(CONVENTIONS) - 1),
)
def test_any_batch_shape_nan_rows_and_untouched_input(a, k):
    seq, conv = CONVENTIONS[k]
    before = a.copy()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        R = matrix_from_euler(a, seq, convention=conv)
        out = euler_from_matrix(R, seq, convention=conv)
        mask = gimbal_lock_mask(R, seq, convention=conv)
    np.testing.assert_array_equal(a, before)
    assert R.shape == (*a.shape[:-1], 3, 3) and out.shape == a.shape and mask.shape == a.shape[:-1]
    bad = ~np.isfinite(a).all(axis=-1)
    assert np.isnan(R[bad]).all() and np.isnan(out[bad]).all() and not mask[bad].any()
    assert np.isfinite(R[~bad]).all() and np.isfinite(out[~bad]).all()
    if (~bad).any():
        assert repro_error(out[~bad], R[~bad], seq, conv) <= REPRO


def test_inputs_not_modified_and_read_only_accepted():
    a = np.array([[0.3, -0.2, 1.0], [0.1, 2.0, -3.0]])
    a.setflags(write=False)
    before = a.copy()
    R = matrix_from_euler(a, "zx'z''", degrees=True)
    R.setflags(write=False)
    R_before = R.copy()
    prev = np.array([0.0, 0.0, 0.0])
    prev.setflags(write=False)
    euler_from_matrix(R, "zx'z''", degrees=True, previous=prev)
    euler_from_matrix(R[0], "zx'z''")
    gimbal_lock_mask(R, "zx'z''")
    np.testing.assert_array_equal(a, before)
    np.testing.assert_array_equal(R, R_before)


def test_degrees():
    deg = np.array([[30.0, 90.0, -45.0], [10.0, 20.0, 170.0]])
    R = matrix_from_euler(deg, "yxz", convention="extrinsic", degrees=True)
    np.testing.assert_allclose(
        R, matrix_from_euler(np.radians(deg), "yxz", convention="extrinsic"), atol=1e-15
    )
    np.testing.assert_allclose(
        matrix_from_euler(deg[1], "yxz", convention="extrinsic", degrees=True), R[1], atol=1e-15
    )
    out = euler_from_matrix(R, "yxz", convention="extrinsic", degrees=True)
    np.testing.assert_allclose(out[1], deg[1], atol=1e-12)
    np.testing.assert_allclose(out[0], [-15.0, 90.0, 0.0], atol=1e-12)  # lock: 30 - 45, roll 0


@pytest.mark.parametrize("shape", [(), (4,)])
def test_no_negative_zero_angles(shape):
    # cosmetic regression: the identity's yaw-pitch-roll printed as [-0. -0.  0.]
    for degrees in (False, True):
        a = euler_from_matrix(np.broadcast_to(np.eye(3), (*shape, 3, 3)), "zy'x''", degrees=degrees)
        assert not np.signbit(a).any()


# --- one- and two-axis sequences (scipy's from_euler accepts them; issue #10 §3) --------------
@pytest.mark.parametrize("axes", ["x", "y", "z"])
def test_one_axis_sequence_is_the_elementary_rotation(axes):
    from posekit import SO3

    theta = np.array([-3.0, -0.4, 0.0, 1e-9, 2.5])
    want = {"x": SO3.rx, "y": SO3.ry, "z": SO3.rz}[axes](theta)
    for conv in (None, "intrinsic", "extrinsic"):
        got = SO3.from_euler(theta, axes, convention=conv)
        np.testing.assert_array_equal(got.as_matrix(), want.as_matrix())
    np.testing.assert_array_equal(
        SO3.from_euler(30.0, axes, degrees=True).as_matrix(),
        {"x": SO3.rx, "y": SO3.ry, "z": SO3.rz}[axes](30.0, degrees=True).as_matrix(),
    )


@pytest.mark.parametrize("axes", ["xy", "xz", "yx", "yz", "zx", "zy"])
def test_two_axis_sequences_agree_with_scipy_and_the_lecture_products(axes, rng):
    from scipy.spatial.transform import Rotation

    from posekit import SO3

    ang = rng.uniform(-np.pi, np.pi, (20, 2))
    elem = {"x": SO3.rx, "y": SO3.ry, "z": SO3.rz}
    Ra, Rb = elem[axes[0]](ang[:, 0]), elem[axes[1]](ang[:, 1])
    intr = SO3.from_euler(ang, axes, convention="intrinsic")
    extr = SO3.from_euler(ang, axes, convention="extrinsic")
    assert intr.allclose(Ra @ Rb, atol=1e-15)  # rotated axes: R_a(α) R_b(β)
    assert extr.allclose(Rb @ Ra, atol=1e-15)  # fixed axes: R_b(β) R_a(α)
    primed = SO3.from_euler(ang, f"{axes[0]}{axes[1]}'")
    np.testing.assert_array_equal(primed.as_matrix(), intr.as_matrix())
    ref_i = Rotation.from_euler(axes.upper(), ang).as_matrix()
    ref_e = Rotation.from_euler(axes, ang).as_matrix()
    np.testing.assert_allclose(intr.as_matrix(), ref_i, atol=1e-15)
    np.testing.assert_allclose(extr.as_matrix(), ref_e, atol=1e-15)


def test_short_sequences_refuse_what_is_unclear():
    from posekit import SO3, InputError

    with pytest.raises(InputError, match="needs convention="):
        SO3.from_euler([0.1, 0.2], "zx")
    with pytest.raises(InputError, match="repeats an axis"):
        SO3.from_euler([0.1, 0.2], "zz", convention="intrinsic")
    with pytest.raises(InputError, match=r"primed.*extrinsic"):
        SO3.from_euler([0.1, 0.2], "zx'", convention="extrinsic")
    with pytest.raises(InputError, match=r"\(\.\.\., 2\)"):
        SO3.from_euler([0.1, 0.2, 0.3], "zx", convention="intrinsic")
    with pytest.raises(InputError, match="upper-case"):
        SO3.from_euler([0.1, 0.2], "ZX")
    assert np.isnan(SO3.from_euler([np.nan, 0.2], "zx'").as_matrix()).all()
    with pytest.raises(InputError, match="unknown Euler sequence"):  # as_euler stays 3-axis
        SO3.rz(0.3).as_euler("z", convention="intrinsic")
