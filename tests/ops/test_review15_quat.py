"""Review 15, quaternion kernels (``posekit.ops.quat``): each test failed before its fix.

(1) ``rotvec_from_quat`` ("a quaternion of any sign and norm") squared ``|v|`` unscaled: a
    quaternion of norm 1e200 gave the zero rotation vector (``θ/|v| = π/inf = 0``), an inf
    ``w`` gave 0 (a finite rotation out of an inf), a subnormal quaternion inf; a ``(3,)``
    array was a Python unpacking error. Now both paths scale such rows by a power of two.
(2) ``slerp`` took ``Ω`` from the raw 4-vectors: endpoints of unequal norm (``q`` and ``3q'``)
    gave a point off the arc between the two rotations; lists raised ``AttributeError``, a
    ``(3,)`` array interpolated 3-vectors, batch shapes that do not broadcast were numpy's
    error. Now it normalises first (``slerp_unit`` serves the unit quaternions of ``SO3``).
(3) ``angle_between`` of ``2q`` and ``q`` (one rotation) gave 1.29 rad, not 0; lists raised
    ``TypeError``.
(4) ``quat_from_rotvec`` of an inf vector warned (``invalid value in cos``), of a ``(4,)``
    array gave a 5-vector; ``quat_from_axis_angle`` of a batch of axes with one angle raised
    numpy's ``concatenate`` error, of a ``(4,)`` axis gave a 5-vector; ``normalize`` of a
    ``(3,)`` array gave a unit 3-vector.
"""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

from posekit import SO3
from posekit.errors import InputError
from posekit.ops import quat


def _scipy_rotvec(q: np.ndarray) -> np.ndarray:
    return Rotation.from_quat(np.asarray(q)[..., [1, 2, 3, 0]]).as_rotvec()


# --- (1) rotvec_from_quat of huge, tiny, inf quaternions ---------------------------------


@pytest.mark.parametrize("scale", [1e-310, 1e-300, 1e-200, 1e-150, 1e150, 1e200, 1e300, 1e307])
def test_rotvec_from_quat_of_any_norm(rng, scale):
    q = rng.standard_normal((200, 4)) * scale  # (subnormal below ~2e-308: fewer bits)
    e = np.frexp(np.abs(q).max(axis=-1, keepdims=True))[1]
    ref = _scipy_rotvec(np.ldexp(q, -e))  # the same quaternions, exactly scaled to ~1
    batch = quat.rotvec_from_quat(q)
    np.testing.assert_allclose(batch, ref, rtol=0, atol=4e-15)
    for k in range(10):
        one = quat.rotvec_from_quat(q[k])
        np.testing.assert_allclose(one, batch[k], rtol=0, atol=2e-15)


def test_rotvec_from_quat_huge_half_turn_and_quarter_turn():
    np.testing.assert_allclose(quat.rotvec_from_quat([1e200, 1e200, 0, 0]), [np.pi / 2, 0, 0])
    np.testing.assert_allclose(quat.rotvec_from_quat([[0, 0, -1e300, 0]]), [[0, np.pi, 0]])


@pytest.mark.parametrize(
    "q",
    [
        [np.inf, 0, 0, 0],
        [-np.inf, 1, 0, 0],
        [1, 0, np.inf, 0],
        [np.inf, np.inf, 0, 0],
        [np.nan, 0, 0, 0],
        [0, 0, 0, 0],
    ],
)
def test_rotvec_from_quat_non_finite_or_zero_is_nan(q):
    assert np.isnan(quat.rotvec_from_quat(q)).all()
    out = quat.rotvec_from_quat([q, [1.0, 0.0, 0.0, 0.0]])
    assert np.isnan(out[0]).all()
    assert (out[1] == 0).all()  # the rest of the batch is unaffected


def test_rotvec_from_quat_unit_rows_unchanged_by_the_slow_branch(rng):
    """A batch with one huge row takes the scaled branch; the other rows keep their bits
    (scaling by a power of two is exact), equal to the same rows alone."""
    q = rng.standard_normal((300, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    q[::7, 1:] *= 1e-160  # tiny |v| with w ~ 1: the hypot norm, as before
    alone = quat.rotvec_from_quat(q)
    mixed = quat.rotvec_from_quat(np.concatenate([q, [[1e300, 1e300, 0, 0]]]))
    np.testing.assert_array_equal(mixed[:-1], alone)


@pytest.mark.parametrize("bad", [np.ones(3), np.ones((2, 3)), np.ones((2, 5))])
def test_rotvec_from_quat_refuses_other_shapes(bad):
    with pytest.raises(InputError, match=r"quaternions of shape \(\.\.\., 4\), got shape"):
        quat.rotvec_from_quat(bad)


@given(
    st.lists(st.floats(-1e3, 1e3), min_size=4, max_size=4).filter(
        lambda v: math.hypot(*v) > 1e-3 and all(c == 0 or abs(c) > 1e-6 for c in v)
    ),
    st.sampled_from([-1000, -530, 0, 530, 1000]),
)
def test_rotvec_from_quat_is_scale_invariant(v, power):
    q, scale = np.array(v), 2.0**power  # exact scaling: the same quaternion
    assert (q * scale / scale == q).all()
    ref = quat.rotvec_from_quat(q)
    np.testing.assert_allclose(quat.rotvec_from_quat(q * scale), ref, rtol=0, atol=4e-15)
    np.testing.assert_allclose(quat.rotvec_from_quat((q * scale)[None])[0], ref, atol=4e-15)


# --- (2) slerp ---------------------------------------------------------------------------


def test_slerp_of_unnormalised_endpoints_is_the_rotations_slerp(rng):
    q0 = quat.normalize(rng.standard_normal((50, 4)))
    q1 = quat.normalize(rng.standard_normal((50, 4)))
    t = rng.uniform(0, 1, 50)
    unit = quat.slerp(q0, q1, t)
    scales = rng.uniform(0.1, 10, (50, 1))
    for a, b in ((q0 * scales, q1), (q0, 3.0 * q1), (1e200 * q0, 1e-200 * q1)):
        got = quat.slerp(a, b, t)
        np.testing.assert_allclose(got, unit, atol=2e-15)
        for k in range(5):
            np.testing.assert_allclose(quat.slerp(a[k], b[k], t[k]), got[k], atol=2e-15)
    # against scipy, one pair: 30° about x and 3 x 90° about z
    a, b = (
        np.array([np.cos(np.pi / 12), np.sin(np.pi / 12), 0, 0]),
        3.0 * np.array([np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)]),
    )
    s = Slerp([0, 1], Rotation.from_quat(np.array([a, b])[:, [1, 2, 3, 0]]))(0.5)
    np.testing.assert_allclose(
        SO3.from_quat(quat.slerp(a, b, 0.5)).as_matrix(), s.as_matrix(), atol=1e-15
    )


def test_slerp_takes_lists_and_refuses_bad_shapes():
    np.testing.assert_allclose(
        quat.slerp([1, 0, 0, 0], [0, 1, 0, 0], 0.5), [math.sqrt(0.5), math.sqrt(0.5), 0, 0]
    )
    with pytest.raises(InputError, match=r"quaternions of shape \(\.\.\., 4\), got shape \(3,\)"):
        quat.slerp(np.ones(3), np.ones(3), 0.5)
    with pytest.raises(InputError, match=r"\(2,\) and \(3,\) do not broadcast"):
        quat.slerp(np.ones((2, 4)), np.ones((3, 4)), 0.5)
    with pytest.raises(InputError, match="at t of shape"):
        quat.slerp(np.ones((2, 4)), np.ones(4), np.ones(3))
    with pytest.raises(InputError, match="expected t as real numbers"):
        quat.slerp(np.ones(4), np.ones(4), "a")


def test_slerp_zero_quaternion_is_nan_and_inputs_unchanged():
    assert np.isnan(quat.slerp([0, 0, 0, 0], [1, 0, 0, 0], 0.5)).all()
    assert np.isnan(quat.slerp([[0, 0, 0, 0]], [1, 0, 0, 0], 0.5)).all()
    q0, q1 = np.array([[2.0, 0, 0, 0]]), np.array([[0, 0, 3.0, 0]])
    quat.slerp(q0, q1, [0.3])
    assert q0.tolist() == [[2.0, 0, 0, 0]] and q1.tolist() == [[0, 0, 3.0, 0]]


def test_slerp_edge_cases_on_unit_quaternions(rng):
    q0 = quat.normalize(rng.standard_normal(4))
    q1 = quat.normalize(rng.standard_normal(4))
    np.testing.assert_allclose(quat.slerp(q0, q1, 0.0), q0, atol=1e-15)
    np.testing.assert_allclose(quat.slerp(q0, q1, 1.0), q1 * np.sign(q0 @ q1), atol=1e-15)
    np.testing.assert_allclose(quat.slerp(q0, -q1, 0.4), quat.slerp(q0, q1, 0.4), atol=1e-15)
    near = quat.normalize(q0 + 1e-9 * rng.standard_normal(4))
    mid = quat.slerp(q0, near, 0.5)
    assert quat.angle_between(q0, mid) == pytest.approx(quat.angle_between(q0, near) / 2, abs=1e-15)


# --- (3) angle_between -------------------------------------------------------------------


def test_angle_between_ignores_the_norms(rng):
    q = quat.normalize(rng.standard_normal((40, 4)))
    p = quat.normalize(rng.standard_normal((40, 4)))
    ref = quat.angle_between(q, p)
    np.testing.assert_allclose(quat.angle_between(2.0 * q, -p * 1e-200), ref, atol=4e-15)
    assert quat.angle_between([2, 0, 0, 0], [1, 0, 0, 0]) == 0.0
    r = Rotation.from_quat(q[:, [1, 2, 3, 0]]).inv() * Rotation.from_quat(p[:, [1, 2, 3, 0]])
    np.testing.assert_allclose(ref, r.magnitude(), atol=4e-15)


def test_angle_between_checks_shapes():
    with pytest.raises(InputError, match=r"\(2,\) and \(3,\) do not broadcast"):
        quat.angle_between(np.ones((2, 4)), np.ones((3, 4)))
    with pytest.raises(InputError, match=r"got shape \(3,\)"):
        quat.angle_between(np.ones(3), np.ones(4))


# --- (4) constructors and normalize ------------------------------------------------------


def test_quat_from_rotvec_inf_is_nan_without_warning():
    assert np.isnan(quat.quat_from_rotvec([np.inf, 0, 0])).all()
    assert np.isnan(quat.quat_from_rotvec([[0, -np.inf, 0]])).all()
    assert np.isnan(quat.quat_from_axis_angle([0, 0, 1], np.inf)).all()


def test_quat_from_axis_angle_broadcasts_like_the_rotations(rng):
    axes = rng.standard_normal((5, 3))
    q = quat.quat_from_axis_angle(axes, 0.7)
    assert q.shape == (5, 4)
    ref = SO3.from_axis_angle(axes, 0.7).as_quat()
    np.testing.assert_allclose(q, ref, atol=1e-15)
    assert quat.quat_from_axis_angle([0, 0, 1], [0.1, 0.2]).shape == (2, 4)
    with pytest.raises(InputError, match="do not broadcast"):
        quat.quat_from_axis_angle(axes, [1.0, 2.0])


@pytest.mark.parametrize(
    "call",
    [
        lambda: quat.quat_from_rotvec(np.ones(4)),
        lambda: quat.quat_from_axis_angle(np.ones(4), 1.0),
        lambda: quat.normalize(np.ones(3)),
        lambda: quat.normalize(np.ones((2, 5))),
    ],
)
def test_wrong_shapes_are_refused(call):
    with pytest.raises(InputError, match=r"of shape \(\.\.\., [34]\), got shape"):
        call()


def test_slerp_of_unit_quaternions_skips_the_normalisation(rng):
    """Unit rows (to 1e-15 in |q|²) take slerp_unit's arithmetic unchanged; rows 1e-12 off
    are normalised (so the path is the rotations' own, to round-off)."""
    q0 = quat.normalize(rng.standard_normal((30, 4)))
    q1 = quat.normalize(rng.standard_normal((30, 4)))
    t = rng.uniform(-0.5, 1.5, 30)
    np.testing.assert_array_equal(quat.slerp(q0, q1, t), quat.slerp_unit(q0, q1, t))
    np.testing.assert_array_equal(
        quat.slerp(q0[3], q1[3], 0.25), quat.slerp_unit(q0[3], q1[3], 0.25)
    )
    off = quat.slerp(q0 * (1 + 1e-12), q1, t)
    np.testing.assert_allclose(off, quat.slerp_unit(q0, q1, t), rtol=0, atol=1e-15)
    assert np.isnan(quat.slerp(np.array([[np.nan, 0, 0, 1.0]]), q1[:1], 0.5)).all()


def test_angle_between_one_pair_is_its_batch_row(rng):
    q = rng.standard_normal((200, 4)) * 10.0 ** rng.uniform(-3, 3, (200, 1))
    p = rng.standard_normal((200, 4))
    p[::4] = q[::4] * 1e-3 + 1e-9 * p[::4]  # nearly one rotation
    batch = quat.angle_between(q, p)
    one = np.array([quat.angle_between(a, b) for a, b in zip(q, p, strict=True)])
    np.testing.assert_allclose(one, batch, rtol=0, atol=1e-15)
    assert np.isnan(quat.angle_between([0.0, 0, 0, 0], [1.0, 0, 0, 0]))
