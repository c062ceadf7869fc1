"""The derived API written once (issue #11, first bullet): `@`, inv, apply, labels, angle_to,
interpolate/slerp behave the same for SO2, SO3, SE2, SE3; the errors are posekit's."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from posekit import SE2, SE3, SO2, SO3, FrameError, InputError, Points, Vectors
from posekit.groups._derived import Group

GROUPS = [SO2, SO3, SE2, SE3]


def sample(cls, shape, rng):
    n = int(np.prod(shape))
    if cls is SO3:
        X = SO3.random(n, rng=rng)
    elif cls is SE3:
        X = SE3.random(n, rng=rng)
    else:
        theta = rng.uniform(-np.pi, np.pi, n)
        X = (
            SO2.from_angle(theta)
            if cls is SO2
            else SE2.from_xytheta(rng.standard_normal(n), rng.standard_normal(n), theta)
        )
    return X.reshape(shape)


@pytest.mark.parametrize("cls", GROUPS, ids=lambda c: c.__name__)
def test_group_axioms_and_matrix_reference(cls, rng):
    a, b, c = (sample(cls, (4, 3), rng) for _ in range(3))
    assert issubclass(cls, Group)
    # the product is the matrix product; the inverse the matrix inverse
    np.testing.assert_allclose((a @ b).as_matrix(), a.as_matrix() @ b.as_matrix(), atol=1e-15)
    np.testing.assert_allclose(a.inv().as_matrix(), np.linalg.inv(a.as_matrix()), atol=1e-13)
    assert ((a @ b) @ c).allclose(a @ (b @ c), atol=1e-14)
    assert (a @ a.inv()).allclose(cls.identity((4, 3)), atol=1e-14)
    # apply = the matrix acting on (homogeneous) points; one element = the matching batch row
    k = cls._rot_n
    p = rng.standard_normal((4, 3, k))
    ph = np.concatenate([p, np.ones((4, 3, 1))], -1) if cls._n > k else p
    want = np.einsum("...ij,...j->...i", a.as_matrix(), ph)[..., :k]
    np.testing.assert_allclose(a.apply(p), want, atol=1e-14)
    np.testing.assert_allclose(a[1, 2].apply(p[1, 2]), want[1, 2], atol=1e-14)
    # one element: numpy's matmul (BLAS, may fuse multiply-adds); a batch: the compiled compose
    # when posekit[fast] is loaded (plain sums): equal to the rounding of a 3-term dot product
    one, row = (a[1, 2] @ b[1, 2]).as_matrix(), (a @ b)[1, 2].as_matrix()
    np.testing.assert_allclose(one, row, rtol=0, atol=4 * np.finfo(float).eps * np.abs(row).max())


@pytest.mark.parametrize("cls", GROUPS, ids=lambda c: c.__name__)
def test_batch_mismatch_is_an_input_error_naming_shapes(cls, rng):
    a, b = sample(cls, (3,), rng), sample(cls, (4,), rng)
    for op in (lambda: a @ b, lambda: a.apply(np.zeros((4, cls._rot_n)))):
        with pytest.raises(InputError, match=r"\(3,\) and \(4,\)"):
            op()
    with pytest.raises(InputError, match=r"\(3,\) and \(4,\)"):
        a.allclose(b)
    with pytest.raises(InputError, match=r"\(3,\) and \(4,\)"):
        a == b  # noqa: B015
    with pytest.raises(InputError, match=r"\(3,\) and \(4,\)"):
        a.angle_to(b)


@pytest.mark.parametrize("cls", GROUPS, ids=lambda c: c.__name__)
def test_labels_follow_the_monogram_rule(cls, rng):
    X_AB = sample(cls, (), rng).with_frames("A", "B")
    X_BC = sample(cls, (), rng).with_frames("B", "C")
    assert (X_AB @ X_BC).frames == ("A", "C")
    assert X_AB.inv().frames == ("B", "A")
    with pytest.raises(FrameError):
        X_AB @ X_AB
    k = cls._rot_n
    p = X_AB.apply(Points(np.ones(k), frame="B"))
    assert p.frame == "A"
    v = X_AB.apply(Vectors(np.ones(k), frame="B"))
    R = X_AB.as_matrix()[:k, :k]
    np.testing.assert_allclose(v.xyz if k == 3 else v.coords(2), R @ np.ones(k), atol=1e-15)
    with pytest.raises(FrameError):
        X_AB.apply(Points(np.ones(k), frame="C"))


@pytest.mark.parametrize("cls", GROUPS, ids=lambda c: c.__name__)
def test_interpolation_end_points_midpoint_and_angle(cls, rng):
    a, b = sample(cls, (5,), rng), sample(cls, (5,), rng)
    assert a.interpolate(b, 0.0).allclose(a, atol=1e-13)
    assert a.interpolate(b, 1.0).allclose(b, atol=1e-13)
    mid = a.interpolate(b, 0.5)
    theta = a.angle_to(b)
    np.testing.assert_allclose(a.angle_to(mid), theta / 2, atol=1e-12)
    np.testing.assert_allclose(mid.angle_to(b), theta / 2, atol=1e-12)
    # angle_to: the angle of the relative rotation, written out
    k = cls._rot_n
    rel = np.swapaxes(a.as_matrix()[..., :k, :k], -1, -2) @ b.as_matrix()[..., :k, :k]
    tr = np.trace(rel, axis1=-2, axis2=-1)
    want = np.arccos(np.clip((tr - 1) / 2 if k == 3 else tr / 2, -1, 1))
    np.testing.assert_allclose(theta, want, atol=1e-7)  # arccos loses digits near 0 and π
    if cls in (SE2, SE3):  # translation linearly
        np.testing.assert_allclose(mid.translation, (a.translation + b.translation) / 2, atol=1e-15)
    # t broadcasts: every t on every element with t[:, None]
    t = np.linspace(0, 1, 7)
    assert a.interpolate(b, t[:, None]).shape == (7, 5)


def test_so3_slerp_agrees_with_scipy(rng):
    a, b = SO3.random(rng=rng), SO3.random(rng=rng)
    t = np.linspace(0, 1, 11)
    ref = Slerp([0, 1], Rotation.from_quat(np.stack([a.as_xyzw(), b.as_xyzw()])))(t)
    assert SO3.from_scipy(ref).allclose(a.slerp(b, t), atol=1e-13)


def test_so2_slerp_is_the_shortest_arc():
    a, b = SO2(3.0), SO2(-3.0)  # 0.283 rad apart across ±π
    mid = a.slerp(b, 0.5)
    np.testing.assert_allclose(abs(mid.as_angle()), np.pi, atol=1e-14)
    np.testing.assert_allclose(a.angle_to(b), 2 * np.pi - 6.0, atol=1e-14)


@pytest.mark.parametrize("cls", GROUPS, ids=lambda c: c.__name__)
def test_t_outside_unit_interval_refused_unless_extrapolate(cls, rng):
    a, b = sample(cls, (3,), rng), sample(cls, (3,), rng)
    with pytest.raises(
        InputError, match=r"t in \[0, 1\], got t = 1\.5 at index \(1,\).*extrapolate=True"
    ):
        a.interpolate(b, np.array([0.5, 1.5, 0.2]))
    with pytest.raises(InputError, match=r"t in \[0, 1\]"):
        a.interpolate(b, -1e-9)
    # rounding of a normalised time is not extrapolation: 1 + 1 ulp and -1 ulp are accepted
    assert a.interpolate(b, np.nextafter(1.0, 2.0)).allclose(b, atol=1e-13)
    assert a.interpolate(b, -np.finfo(float).eps).allclose(a, atol=1e-13)
    # extrapolate=True continues the geodesic: t = 2 is a @ step @ step (step under π/2)
    step = sample(cls, (3,), rng).interpolate(cls.identity(3), 0.9)  # at most 0.1·π from I
    two = a.interpolate(a @ step, 2.0, extrapolate=True)
    if cls in (SO2, SO3):
        assert two.allclose(a @ step @ step, atol=1e-12)
    else:  # decoupled: the rotation continues on its geodesic, the translation on its line
        assert two.rotation.allclose((a @ step @ step).rotation, atol=1e-12)
        p0, p1 = a.translation, (a @ step).translation
        np.testing.assert_allclose(two.translation, p0 + 2 * (p1 - p0), atol=1e-14)
    if cls in (SO2, SO3):
        assert a.slerp(a @ step, -1.0, extrapolate=True).allclose(a @ step.inv(), atol=1e-12)
    nan = a.interpolate(b, np.nan).as_matrix()
    assert np.isnan(nan[..., : cls._rot_n, : cls._rot_n]).all()


@pytest.mark.parametrize("cls", GROUPS, ids=lambda c: c.__name__)
def test_t_that_does_not_broadcast_names_shapes_and_the_fix(cls, rng):
    a, b = sample(cls, (5,), rng), sample(cls, (5,), rng)
    with pytest.raises(
        InputError, match=r"t of shape \(7,\).*batch shape \(5,\).*t\[\.\.\., None\]"
    ):
        a.interpolate(b, np.linspace(0, 1, 7))
    with pytest.raises(InputError, match="unknown interpolation method 'screwy'"):
        a.interpolate(b, 0.5, method="screwy")
    if cls in (SO2, SO3):
        with pytest.raises(InputError, match=r"t of shape \(7,\)"):
            a.slerp(b, np.linspace(0, 1, 7))


@pytest.mark.parametrize("cls", GROUPS, ids=lambda c: c.__name__)
def test_concatenate_single_elements_stacks(cls, rng):
    a, b = sample(cls, (), rng), sample(cls, (), rng)
    both = cls.concatenate([a, b])
    assert both.shape == (2,) and both[0] == a and both[1] == b
    assert cls.concatenate([both, both]).shape == (4,)


def test_elementary_rotations_with_inf_or_nan_are_all_nan():
    for make in (SO3.rx, SO3.ry, SO3.rz, SE3.rx, SE3.ry, SE3.rz):
        for bad in (np.inf, -np.inf, np.nan):
            assert np.isnan(make(bad).as_matrix()).all()
            assert np.isnan(make(bad).apply([1.0, 0.0, 0.0])).all()
        batch = make(np.array([0.1, np.inf])).as_matrix()
        assert np.isnan(batch[1]).all() and np.isfinite(batch[0]).all()
    for bad in (np.inf, np.nan):
        assert np.isnan(SO2(bad).as_matrix()).all()
        assert np.isnan(SE2.from_xytheta(0.0, 0.0, bad).as_matrix()).all()
        assert np.isnan(SE2.from_xytheta(bad, 0.0, 0.3).as_matrix()).all()


@pytest.mark.parametrize("cls", GROUPS, ids=lambda c: c.__name__)
@pytest.mark.parametrize(("sa", "sb"), [((), ()), ((), (4,)), ((2, 1), (1, 3)), ((5,), (5,))])
def test_batch_shapes_broadcast_like_numpy(cls, sa, sb, rng):
    a, b = sample(cls, sa, rng), sample(cls, sb, rng)
    shape = np.broadcast_shapes(sa, sb)
    ab = a @ b
    assert ab.shape == shape and (a.inv() @ b).shape == shape
    np.testing.assert_allclose(ab.as_matrix(), a.as_matrix() @ b.as_matrix(), atol=1e-15)
    assert a.angle_to(b).shape == shape
    assert a.interpolate(b, 0.25).shape == shape
    t = rng.uniform(0, 1, shape)
    mid = a.interpolate(b, t)
    assert mid.shape == shape
    for idx in np.ndindex(*shape):  # one element = the matching batch row
        ia = tuple(i if n > 1 else 0 for i, n in zip(idx[len(idx) - len(sa) :], sa, strict=True))
        ib = tuple(i if n > 1 else 0 for i, n in zip(idx[len(idx) - len(sb) :], sb, strict=True))
        ea = a[ia] if sa else a
        eb = b[ib] if sb else b
        assert (ea @ eb).allclose(ab[idx] if shape else ab, atol=1e-15)
        one = ea.interpolate(eb, float(t[idx]))
        assert one.allclose(mid[idx] if shape else mid, atol=1e-14)


def test_angle_to_does_not_underflow_for_tiny_rotations():
    """Issue #10 §3's scaled norm reaches angle_to: 1e-300 rad is not 0."""
    for angle in (1e-300, 1e-200, 1e-160):
        R = SO3.from_rotvec([angle, 0.0, 0.0])
        assert SO3.identity().angle_to(R) == pytest.approx(angle, rel=1e-15)
