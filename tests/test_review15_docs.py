"""Review 15 (docs lens: the user's first hour): README, tutorial, migrating, conventions,
rotations and the public docstrings, held against the code, the lecture and the peers.

Each test pins one promise. Where the promise was true in spirit and the code wrong, the code
was fixed and the test failed before the fix.
"""

from __future__ import annotations

import numpy as np
import pytest

import posekit as pk


def test_an_out_of_range_stack_axis_is_an_axis_error_without_numpy_exceptions(monkeypatch):
    # pyproject (and the README) promise numpy >= 1.24; `np.exceptions` came in numpy 1.25, and
    # on 1.24 `SO3.stack(..., axis=5)` raised AttributeError("module 'numpy' has no attribute
    # 'exceptions'") from inside its own error path (seen in a numpy 1.24.4 venv). The class is
    # now bound at import, from numpy.exceptions where it lives and from numpy's top level on 1.24.
    AxisError = getattr(np, "exceptions", np).AxisError  # (this test runs on numpy 1.24 too)
    monkeypatch.delattr(np, "exceptions", raising=False)
    R = pk.SO3.random(3, rng=1)
    for group, items in ((pk.SO3, [R, R]), (pk.SE3, [pk.SE3(R), pk.SE3(R)])):
        with pytest.raises(AxisError, match="out of bounds"):
            group.stack(items, axis=5)
        with pytest.raises(AxisError, match="out of bounds"):
            group.concatenate(items, axis=-2)
    assert pk.SO3.stack([R, R], axis=-1).shape == (3, 2)


def test_so2_of_a_matrix_is_that_rotation_as_spatialmath_and_se2_read_it():
    # SO2(M) with a (2, 2) rotation matrix (spatialmath's SO2(R), and how SE2(M, t) reads its
    # first argument) gave a (2, 2) *batch* of rotations by the four entries, in radians.
    # (..., 2, 2) arrays and nested lists are now matrices, checked as SO2.from_matrix.
    import spatialmath as sm

    for theta in (0.3, -2.0, np.pi):
        M = sm.SO2(theta).A
        S = pk.SO2(M)
        assert S.shape == () and S == pk.SO2.from_matrix(M) == pk.SO2(theta)
        assert np.allclose(S.as_matrix(), M, rtol=0, atol=1e-15)
        assert pk.SE2(M, [0.0, 0.0]).rotation == S
    batch = pk.SO2(pk.SO2.from_angle([0.1, 0.2, 0.3]).as_matrix().tolist())  # nested lists too
    assert np.allclose(batch.as_angle(), [0.1, 0.2, 0.3], rtol=0, atol=1e-15)
    assert pk.SO2(np.eye(2), frames=("A", "B")).frames == ("A", "B")
    with pytest.raises(pk.errors.NotARotationError):
        pk.SO2([[0.1, 0.2], [0.3, 0.4]])  # a non-rotation is refused, never read as angles
    with pytest.raises(pk.InputError, match="degrees"):
        pk.SO2(np.eye(2), degrees=True)
    grid = np.array([[0.1, 0.2], [0.3, 0.4]])  # angles of that batch shape: from_angle
    assert pk.SO2.from_angle(grid).shape == (2, 2)
    assert pk.SO2([0.1, 0.2]).shape == (2,) and pk.SO2(np.float64(0.5)) == pk.SO2(0.5)
    with pytest.raises(pk.InputError, match="inhomogeneous"):
        pk.SO2([[1.0, 2.0], [3.0]])  # ragged: from_angle's message, not numpy's


# --- docs/migrating.md's scipy rows, on seeded samples and the edge cases the page names -----

_TAIT_BRYAN = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
_PROPER = ("xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
_CONVENTIONS = [(s, c) for s in _TAIT_BRYAN + _PROPER for c in ("extrinsic", "intrinsic")]


def _quiet(f, *args, **kwargs):
    """A peer's call with its warnings silenced (scipy's "Gimbal lock detected")."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return f(*args, **kwargs)


@pytest.mark.parametrize(("seq", "conv"), _CONVENTIONS)
def test_scipy_euler_lower_fixed_upper_rotated_and_its_gimbal_lock_rule(seq, conv):
    # "lower case = fixed axes, upper case = rotated axes in scipy"; at gimbal lock "no
    # warning; the same rule (third angle 0)": the same angles as scipy's, not only the same
    # rotation, in radians and degrees; posekit's reproduce the matrix, scipy's warn
    from scipy.spatial.transform import Rotation

    theirs = seq if conv == "extrinsic" else seq.upper()
    rng = np.random.default_rng(15)
    a = rng.uniform(-np.pi, np.pi, (40, 3))
    locks = (np.pi / 2, -np.pi / 2) if seq in _TAIT_BRYAN else (0.0, np.pi)
    a[:20:2, 1], a[1:20:2, 1] = locks
    r = Rotation.from_euler(theirs, a)
    R = pk.SO3.from_euler(a, seq, convention=conv)
    assert np.allclose(R.as_matrix(), r.as_matrix(), rtol=0, atol=1e-14)
    assert R.gimbal_lock(seq, convention=conv)[:20].all()
    ours = R.as_euler(seq, convention=conv)
    assert np.allclose(ours, _quiet(r.as_euler, theirs), rtol=0, atol=1e-9)
    assert np.all(ours[:20, 2] == 0.0)
    deg = R.as_euler(seq, convention=conv, degrees=True)
    assert np.allclose(deg, _quiet(r.as_euler, theirs, degrees=True), rtol=0, atol=1e-7)
    back = pk.SO3.from_euler(ours, seq, convention=conv).as_matrix()
    assert np.abs(back - R.as_matrix()).max() < 4e-15


def test_scipy_quaternion_orders_and_the_canonical_sign_at_half_turns():
    # scalar last by default, scalar_first=True for wxyz; posekit's as_quat is scipy's
    # canonical=True: w >= 0, and at w = 0 the first non-zero of x, y, z positive
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(16)
    q = rng.standard_normal((50, 4))
    q[:6, 0] = 0.0  # half turns, w exactly 0
    q[:2, 1] = 0.0
    q[0, 2] = 0.0
    r = Rotation.from_quat(q, scalar_first=True)
    R = pk.SO3.from_quat(q)
    assert np.allclose(R.as_matrix(), r.as_matrix(), rtol=0, atol=1e-15)
    assert np.allclose(
        pk.SO3.from_xyzw(q).as_matrix(), Rotation.from_quat(q).as_matrix(), atol=1e-15
    )
    canon = r.as_quat(canonical=True, scalar_first=True)
    assert np.allclose(R.as_quat(), canon, rtol=0, atol=1e-15)
    assert np.allclose(R.as_xyzw(), r.as_quat(canonical=True), rtol=0, atol=1e-15)
    assert np.allclose(R.as_quat()[:6, 0], 0.0, atol=1e-15)
    first = np.array([v[np.flatnonzero(np.abs(v) > 1e-12)[0]] for v in R.as_quat()[:6, 1:]])
    assert (first > 0).all()


def test_scipy_apply_matmul_inv_rotvec_and_magnitude_at_zero_and_pi():
    # r.apply(v) = R.apply(v) = R @ v (rows, broadcasting one vector or one rotation),
    # apply(inverse=True) = R.inv().apply, as_rotvec (degrees too) and magnitude = the angle of
    # as_axis_angle, at 0, tiny, near pi and at pi included
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(17)
    axis = rng.standard_normal((6, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    angle = np.array([0.0, 1e-12, 1e-7, 2.0, np.pi - 1e-9, np.pi])
    r = Rotation.from_rotvec(axis * angle[:, None])
    R = pk.SO3.from_rotvec(axis * angle[:, None])
    v = rng.standard_normal((6, 3))
    for theirs, ours in (
        (r.apply(v), R.apply(v)),
        (r.apply(v), R @ v),
        (r.apply(v[0]), R.apply(v[0])),
        (r[2].apply(v), R[2] @ v),
        (r.apply(v, inverse=True), R.inv().apply(v)),
        (r.inv().as_matrix(), R.inv().as_matrix()),
    ):
        assert np.allclose(ours, theirs, rtol=0, atol=1e-14)
    assert np.allclose(R.as_axis_angle()[1], r.magnitude(), rtol=0, atol=1e-15)
    assert np.allclose(R.as_axis_angle()[1], angle, rtol=0, atol=1e-15)
    mine, theirs = R.as_rotvec(), r.as_rotvec()
    assert np.allclose(mine[:5], theirs[:5], rtol=0, atol=1e-15)
    assert np.allclose(np.abs(mine[5]), np.abs(theirs[5]), rtol=0, atol=1e-15)  # +-v at pi
    assert np.allclose(R.as_rotvec(degrees=True)[:5], r.as_rotvec(degrees=True)[:5], atol=1e-12)
    assert np.allclose(
        pk.SO3.from_rotvec([10.0, -20.0, 30.0], degrees=True).as_matrix(),
        Rotation.from_rotvec([10.0, -20.0, 30.0], degrees=True).as_matrix(),
        rtol=0,
        atol=1e-15,
    )


def test_scipy_align_vectors_special_cases_one_pair_and_antiparallel():
    # "the same problem (a ≈ R b) and special cases (one pair, one infinite weight)"
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(18)
    for a, b in (
        (rng.standard_normal((1, 3)), rng.standard_normal((1, 3))),
        (rng.standard_normal(3), rng.standard_normal(3)),
        (np.array([[1.0, 0.0, 0.0]]), np.array([[-1.0, 0.0, 0.0]])),  # antiparallel
        (np.array([[0.0, 2.0, 0.0]]), np.array([[0.0, 3.0, 0.0]])),  # parallel
    ):
        r, rssd = Rotation.align_vectors(a, b)
        R, ours = pk.SO3.align_vectors(a, b)
        assert np.allclose(R.as_matrix(), r.as_matrix(), rtol=0, atol=1e-14)
        assert ours == pytest.approx(rssd, rel=1e-12, abs=1e-15)
        a1, b1 = np.atleast_2d(a)[0], np.atleast_2d(b)[0]
        assert np.allclose(R.apply(b1 / np.linalg.norm(b1)), a1 / np.linalg.norm(a1), atol=1e-15)


@pytest.mark.parametrize("seq", _TAIT_BRYAN + _PROPER)
@pytest.mark.parametrize("frame", ["s", "r"])
def test_transforms3d_euler_axes_strings_and_where_mat2euler_angles_differ(seq, frame):
    # 's' = static = extrinsic, 'r' = rotating = intrinsic, for all 24; mat2euler gives the
    # same rotation, and (docs/migrating.md) other angles only for xzx/yxy/zyz (middle angle
    # in [-pi, 0]) and at gimbal lock of the 'r' sequences (free angle in the third angle)
    from transforms3d import euler

    axes, conv = frame + seq, "extrinsic" if frame == "s" else "intrinsic"
    rng = np.random.default_rng(19)
    for a in rng.uniform(-np.pi, np.pi, (20, 3)):
        M = euler.euler2mat(*a, axes=axes)
        R = pk.SO3.from_euler(a, seq, convention=conv)
        assert np.allclose(R.as_matrix(), M, rtol=0, atol=1e-14)
        theirs, ours = np.array(euler.mat2euler(M, axes=axes)), R.as_euler(seq, convention=conv)
        assert np.allclose(
            pk.SO3.from_euler(theirs, seq, convention=conv).as_matrix(), M, atol=1e-13
        )
        if seq in ("xzx", "yxy", "zyz"):
            assert theirs[1] <= 0.0 <= ours[1]
            alt = np.array([theirs[0] + np.pi, -theirs[1], theirs[2] + np.pi])  # the other triple
            assert np.allclose(np.angle(np.exp(1j * (alt - ours))), 0.0, atol=1e-9)
        else:
            assert np.allclose(theirs, ours, rtol=0, atol=1e-9)
    lock = np.pi / 2 if seq in _TAIT_BRYAN else 0.0
    M = euler.euler2mat(0.7, lock, 0.2, axes=axes)
    theirs, ours = (
        np.array(euler.mat2euler(M, axes=axes)),
        pk.SO3.from_matrix(M).as_euler(seq, convention=conv),
    )
    assert ours[2] == 0.0
    free = 0 if frame == "s" else 2
    assert abs(theirs[2 - free]) < 1e-12
    assert np.allclose(pk.SO3.from_euler(theirs, seq, convention=conv).as_matrix(), M, atol=1e-13)


def test_spatialmath_rpy_in_every_order_and_eul_at_gimbal_lock():
    # RPY(roll, pitch, yaw, order=) and rpy() for zyx / xyz / yxz are posekit's zy'x'' /
    # xy'z'' / yx'z'' with the angles reversed, at lock too (roll 0 in both); Eul / eul() are
    # zy'z'', and at theta = 0 or pi spatialmath puts the free angle into psi, posekit into phi
    import spatialmath.base as smb

    rng = np.random.default_rng(20)
    for order, seq in (("zyx", "zy'x''"), ("xyz", "xy'z''"), ("yxz", "yx'z''")):
        for r, p, y in (
            *rng.uniform(-1.5, 1.5, (10, 3)),
            (0.2, np.pi / 2, 0.7),
            (0.2, -np.pi / 2, 0.7),
        ):
            M = smb.rpy2r(r, p, y, order=order)
            R = pk.SO3.from_euler([y, p, r], seq)
            assert np.allclose(R.as_matrix(), M, rtol=0, atol=1e-15)
            assert np.allclose(R.as_euler(seq)[::-1], smb.tr2rpy(M, order=order), atol=1e-9)
    for theta in (0.0, np.pi):
        M = smb.eul2r(0.7, theta, 0.2)
        theirs, ours = smb.tr2eul(M), pk.SO3.from_matrix(M).as_euler("zy'z''")
        assert theirs[0] == 0.0 and ours[2] == 0.0
        assert np.allclose(pk.SO3.from_euler(theirs, "zy'z''").as_matrix(), M, atol=1e-15)
        assert np.allclose(pk.SO3.from_euler(ours, "zy'z''").as_matrix(), M, atol=1e-15)


def test_readme_geodesy_lines_say_degrees_where_they_give_degrees():
    # the README's last line read `p_ENU = X_ECEF_ENU.inv().apply(p)  # ==
    # pk.geodesy.enu_from_ecef(p, origin)`: `origin` was never defined, and the call as written
    # (without degrees=True) reads 48 as radians and is refused; the line now runs as an assert
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    (block,) = [b for b in re.findall(r"```python\n(.*?)```", text, flags=re.S) if "enu_frame" in b]
    assert "enu_from_ecef(p, origin, degrees=True)" in block and "origin = [" in block
    with pytest.raises(pk.errors.LatitudeError):
        pk.geodesy.enu_from_ecef(np.zeros(3), [48.0, 11.0, 500.0])  # as the comment had it


@pytest.mark.parametrize("cls", [pk.Points, pk.Vectors])
def test_points_of_a_ragged_list_or_a_wrong_width_are_input_errors_naming_both_widths(cls):
    # Points([[1, 2, 3], [1, 2]]) raised numpy's bare ValueError ("setting an array element
    # with a sequence"), not posekit's InputError (conventions.md: a wrong shape is an
    # InputError that says what was expected); a (..., 4) array was told "(..., 3)" only,
    # though (..., 2) planar points are accepted as well
    with pytest.raises(pk.InputError, match=r"expected (points|vectors) as an array"):
        cls([[1.0, 2.0, 3.0], [1.0, 2.0]])
    for bad in ([1.0, 2.0, 3.0, 4.0], np.ones((2, 4)), 5.0, []):
        with pytest.raises(pk.InputError, match=r"of shape \(\.\.\., 3\) or \(\.\.\., 2\)"):
            cls(bad)
    with pytest.raises(pk.InputError, match="swap the last two axes"):
        cls(np.ones((3, 5)))  # three column vectors
    with pytest.raises(TypeError):
        cls([True, False, True])
    with pytest.raises(TypeError, match=r"use \.xyz"):
        cls(pk.Points([1.0, 2.0, 3.0]))
    source = np.array([1, 2, 3])
    p = cls(source, "A")
    assert p.xyz.dtype == np.float64 and p.shape == () and p.frame == "A"
    source[0] = 9
    assert p.xyz[0] == 1.0  # a copy
    assert cls(np.array([1.0, 2.0], dtype=object)).shape == ()
    assert cls(np.zeros((4, 2))).shape == (4,)


def test_se2_and_se3_of_a_ragged_rotation_are_input_errors():
    # SE3([[1, 0, 0], [0, 1]], t), SE3.from_rotation of it and SE2 of a ragged rotation raised
    # numpy's bare ValueError from np.asarray / np.ndim; now the InputError that names what
    # was expected (translations, matrices and angles were already refused that way)
    for call in (
        lambda: pk.SE3([[1.0, 0.0, 0.0], [0.0, 1.0]], [1.0, 2.0, 3.0]),
        lambda: pk.SE3.from_rotation([[1.0, 0.0, 0.0], [0.0, 1.0]]),
        lambda: pk.SE2([[1.0, 0.0], [0.0]], [1.0, 2.0]),
    ):
        with pytest.raises(pk.InputError, match="as an array of shape"):
            call()
    with pytest.raises(TypeError, match="booleans"):
        pk.SE3(np.eye(3, dtype=bool), [1.0, 2.0, 3.0])
    with pytest.raises(pk.InputError, match="from_matrix"):
        pk.SE3(np.eye(4).tolist())
    with pytest.raises(pk.InputError, match="from_matrix"):
        pk.SE2(np.eye(3), [1.0, 2.0])
    R = pk.SO3.from_ypr(0.1, 0.2, 0.3)
    assert pk.SE3(R.as_matrix().tolist(), [1, 2, 3]) == pk.SE3(R, [1.0, 2.0, 3.0])
    assert pk.SE3(R.as_matrix().astype(object), [1, 2, 3]) == pk.SE3(R, [1.0, 2.0, 3.0])
    assert pk.SE2(1, [1, 2]) == pk.SE2(np.float64(1.0), [1.0, 2.0]) == pk.SE2.from_xytheta(1, 2, 1)
    assert pk.SE2(pk.SO2(0.4).as_matrix().tolist(), [0, 0]) == pk.SE2(0.4, [0.0, 0.0])


@pytest.mark.parametrize(
    "X", [pk.SO3.rz(0.1), pk.SE3.rz(0.1), pk.SO2(0.1), pk.SE2(0.1, [1.0, 2.0])], ids=repr
)
def test_matmul_of_a_ragged_list_is_the_input_error_apply_gives(X):
    # `R @ [[1, 2, 3], [1, 2]]` raised numpy's bare ValueError from np.ndim inside `@`, where
    # `R.apply(...)` of the same list gives posekit's InputError; `@` now hands it to apply
    k = X.as_matrix().shape[-1] - (0 if isinstance(X, pk.SO3 | pk.SO2) else 1)
    ragged = [[1.0] * k, [1.0] * (k - 1)]
    with pytest.raises(pk.InputError, match="as an array of shape"):
        X.apply(ragged)
    with pytest.raises(pk.InputError, match="as an array of shape"):
        X @ ragged
    assert np.allclose(X @ [[1.0] * k], X.apply([[1.0] * k]), rtol=0, atol=0)
    with pytest.raises(TypeError):
        X @ 2.0


def test_as_euler_previous_of_a_ragged_list_is_an_input_error():  # (fixed in s15-quat)
    with pytest.raises(pk.InputError):
        pk.SO3.rz(0.1).as_euler("zy'x''", previous=[[0.0], [1.0, 2.0]])


@pytest.mark.parametrize(
    ("start", "rebuild"),
    [
        (lambda: pk.SE3.rz(0.3), lambda X: pk.SE3.from_rotation(X.rotation)),
        (lambda: pk.SE2(0.3), lambda X: pk.SE2.from_rotation(X.rotation)),
        (lambda: pk.SE3.rz(0.3), lambda X: pk.SE3(X.rotation)),  # already kept it
    ],
    ids=["SE3.from_rotation", "SE2.from_rotation", "SE3(S)"],
)
def test_from_rotation_keeps_the_drift_bound_so_squarings_stay_orthonormal(start, rebuild):
    # conventions.md: "after *any* sequence of @ ... every stored rotation block has
    # max |RᵀR − I| ≤ 1e-13". SE3.from_rotation(S) and SE2.from_rotation(S) marked the result
    # fresh whatever S's bound, so four squarings between rebuilds never reached the
    # re-orthonormalisation: the error doubled unchecked to 1.0 and then inf (with numpy's
    # overflow warnings), where SE3(S) kept the bound and stayed at ~4e-15
    X = start()
    n = X.as_matrix().shape[-1] - 1
    for _ in range(30):
        for _ in range(4):
            X = X @ X
            R = X.as_matrix()[:n, :n]
            assert np.abs(R.T @ R - np.eye(n)).max() <= 1e-13
            assert abs(np.linalg.det(R) - 1.0) <= 1e-13
        X = rebuild(X)
    S = pk.SO3.rz(0.3)
    for _ in range(4):
        S = S @ S
    assert pk.SE3.from_rotation(S).rotation.allclose(S, atol=0)
    assert pk.SE3.from_rotation(S.as_matrix()) == pk.SE3(S)  # a matrix: checked, fresh


def test_frame_graph_lookup_at_a_ragged_list_of_times_is_an_input_error():
    """_stamped.seconds called np.asarray on a list before as_array: a ragged list of times
    was numpy's bare ValueError."""
    g = pk.FrameGraph()
    g.add(pk.SE3.rz([0.0, 1.0], frames=("world", "robot")), stamps=[0.0, 1.0])
    assert g.get("world", "robot", at=0.5) == pk.SE3.rz(0.5, frames=("world", "robot"))
    with pytest.raises(pk.InputError):
        g.get("world", "robot", at=[[0.1], [0.2, 0.3]])


@pytest.mark.parametrize("group", ["SE3", "SE2"])
def test_an_infinite_translation_composed_in_a_batch_is_quiet_and_one_pair_is_the_plain_product(
    group,
):
    """conventions.md: batches keep a non-finite translation in the translation, quietly; one
    pair is the plain matrix product (a check would cost the most frequent call 30-50 %; numpy
    may warn there of its inf * 0), which puts NaN into the rotation rows."""
    import warnings

    if group == "SE3":
        X, Y = pk.SE3(pk.SO3.rz(0.3), [np.inf, 1.0, 2.0]), pk.SE3.rx(0.1)
    else:
        X, Y = pk.SE2(0.3, [np.inf, 1.0]), pk.SE2(0.2, [1.0, 1.0])
    n = X.as_matrix().shape[-1] - 1
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Z = type(X).stack([X, X]) @ type(Y).stack([Y, Y])  # a batch: quiet
    z = Z.as_matrix()[0]
    R = X.as_matrix()[:n, :n] @ Y.as_matrix()[:n, :n]
    np.testing.assert_array_equal(z[:n, :n], R)  # the rotation block kept finite
    assert np.isinf(z[0, n])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numpy's own warning of inf * 0, if it gives one
        one = (X @ Y).as_matrix()
        plain = X.as_matrix() @ Y.as_matrix()
    np.testing.assert_array_equal(one, plain)


def _planar_cases(rng):
    """2×2 blocks exact, within PROJECT_ABOVE, projected, refused, reflected, non-finite,
    overflowing; as SO2 matrices and as SE2 matrices with translations and bottom rows."""
    th = rng.uniform(-np.pi, np.pi, 40)
    R = np.stack(
        [np.stack([np.cos(th), -np.sin(th)], -1), np.stack([np.sin(th), np.cos(th)], -1)], -2
    )
    blocks = [R[:10]]
    for scale in (1e-16, 1e-9, 3e-7, 1e-5):
        blocks.append(R[10:15] + scale * rng.standard_normal((5, 2, 2)))
    blocks.append(R[15:18] @ np.diag([1.0, -1.0]))  # det -1
    odd = np.array(
        [
            [[np.nan, 0.0], [0.0, 1.0]],
            [[np.inf, 0.0], [0.0, 1.0]],
            [[1e200, 0.0], [0.0, 1.0]],
            [[-0.0, -1.0], [1.0, -0.0]],
            [[0.0, 0.0], [0.0, 0.0]],
            [[2.0, 0.0], [0.0, 0.5]],
        ]
    )
    blocks.append(odd)
    return np.concatenate(blocks)


def _outcome(make, M, atol):
    try:
        return make(M, atol=atol).as_matrix()
    except pk.InputError as err:
        return f"{type(err).__name__}: {str(err).replace(' at index 0', '')}"


@pytest.mark.parametrize("atol", [1e-6, 1e-3, 1e-12])
def test_one_planar_matrix_is_checked_as_its_batch_row_is(atol):
    # SO2.from_matrix and SE2.from_matrix of ONE matrix took the batch path (29 / 38 µs, the
    # 3D ones 2.6 / 5.8); they now check it in Python floats, with the batch's outcome: the
    # same bits, the same NaN element, the same refusal (its message without the index)
    rng = np.random.default_rng(21)
    blocks = _planar_cases(rng)
    X = np.zeros((len(blocks), 3, 3))
    X[:, :2, :2], X[:, :2, 2], X[:, 2, 2] = blocks, rng.standard_normal((len(blocks), 2)), 1.0
    X[3, 2, :] = (1e-9, -1e-9, 1.0 + 1e-9)  # a bottom row within atol: stored exactly
    X[4, 2, 0] = 0.5  # beyond: refused
    X[5, 0, 2] = np.nan  # a NaN translation: a NaN transform
    for make, mats in ((pk.SO2.from_matrix, blocks), (pk.SE2.from_matrix, X)):
        for i, M in enumerate(mats):
            one = _outcome(make, M, atol)
            row = _outcome(make, M[None], atol)
            if isinstance(one, str) or isinstance(row, str):
                assert one == row, (make, i)
            else:
                assert np.array_equal(one, row[0], equal_nan=True), (make, i)
                if not np.isnan(one).any():
                    R = one[:2, :2]
                    assert np.abs(R.T @ R - np.eye(2)).max() <= 2e-15  # conventions.md
    with pytest.raises(pk.InputError):
        pk.SO2.from_matrix(np.eye(2), atol=-1.0)
    assert pk.SE2.from_matrix(np.eye(3), frames=("A", "B")).frames == ("A", "B")
    M = pk.SE2(0.3, [1.0, 2.0]).as_matrix()
    kept = M.copy()
    assert pk.SE2.from_matrix(M) == pk.SE2(0.3, [1.0, 2.0]) and np.array_equal(M, kept)


def _at_the_first_keyframe(kind, S):
    from posekit.trajectory import RotationSpline, Slerp, ctraj

    if kind in ("Slerp", "RotationSpline"):
        keys = pk.SO3.stack([S, pk.SO3.rz(0.1), pk.SO3.rz(0.2)])
        return (Slerp if kind == "Slerp" else RotationSpline)([0.0, 1.0, 2.0], keys)(0.0)
    X = pk.SE3(S)
    if kind == "ctraj":
        return ctraj(X, pk.SE3.rz(0.1), [0.0, 1.0])[0].rotation
    if kind == "SE3Spline":
        from posekit.trajectory import SE3Spline

        keys = pk.SE3.stack([X, pk.SE3.rz(0.1), pk.SE3.rz(0.2)])
        return SE3Spline([0.0, 1.0, 2.0], keys)(0.0).rotation
    g = pk.FrameGraph()
    g.add(pk.SE3.stack([X, pk.SE3.rz(0.1)]).with_frames("w", "r"), stamps=[0.0, 1.0])
    return g.get("w", "r", at=0.0).rotation.with_frames(None)


@pytest.mark.parametrize(
    "kind", ["Slerp", "RotationSpline", "SE3Spline", "ctraj", "FrameGraph.get"]
)
def test_paths_at_a_keyframe_keep_the_drift_bound(kind):
    """A path's value carries its keyframes' drift bound (groups._base.path_drift; the stamped
    FrameGraph by its own count, s15-frames): marked fresh, a keyframe rebuilt from the path
    after every four squarings hid its drift, and |RᵀR − I| doubled to 1.0."""
    S = pk.SO3.rz(0.3)
    for _ in range(30):
        for _ in range(4):
            S = S @ S
            R = S.as_matrix()
            assert np.abs(R.T @ R - np.eye(3)).max() <= 1e-13
        S = _at_the_first_keyframe(kind, S)
