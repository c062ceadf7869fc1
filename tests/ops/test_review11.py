"""Review 11 (ops): defects found by the adversarial review of session 11, one test each.

(1) ``ops.quat.inverse`` ("for any non-zero quaternion", docs/rotations.md) divided by
``Σ qᵢ²``, which overflows beyond |q| ~ 1e154 and underflows below ~1e-154: the inverse of
(1e200, 0, 0, 0) was 0 (a wrong finite number) and of (1e-200, 0, 0, 0) inf; so
``rotate_sandwich`` with such a q gave (0, 0, 0). Now ``conj(q) / |q| / |q|`` on the scaled norm.
(2) ``ops.quat.multiply``, ``rotate`` and ``rotate_sandwich`` with batch shapes that do not
broadcast raised numpy's bare ValueError; now an InputError naming both shapes.
(3) SE(2) exp and Jacobians of a twist with ``|ω| > ~1.3e154`` squared ω to inf: a RuntimeWarning
("overflow encountered in multiply") and a NaN translation under a finite rotation (a
half-NaN element) where the exact values are finite. The coefficients are now written on ω
itself there (SO2 and SO3 give the finite rotation already).
(4) SE(3) Jacobians of a twist whose ``|ω|²`` overflows were half NaN (a NaN rotation block beside
exact zeros), where ``SE3.exp`` of the same twist and the SO(3) Jacobians give whole-NaN elements
(docs/lie.md: "overflowing twists give whole-NaN elements"); now whole NaN too.
(5) ``align.shortest_rotation`` (``SO3.align_vectors`` of one pair, and of collinear sets) formed
the quaternion's scalar as ``û·(û + v̂)``, which cancels to ~1e-16 absolute near a half turn:
for directions 1e-12 rad from opposite the rotation missed ``v̂`` by 2.6e-5 (scipy: 1e-16).
Now ``|û + v̂|²/2`` (equal for unit vectors, no cancellation).
(6) ``ops.quat.quat_from_rotvec`` took ``|v|`` with ``np.linalg.norm``: a rotation vector of
length 1e200 gave a NaN quaternion (and overflow warnings) where ``SO3.from_rotvec`` gives the
rotation; now the scaled norm.
(7) Lie coefficients of a batch mixing a small angle with one above ~1e77 rad evaluated the unused
Taylor series at the large ``θ²`` and warned "overflow encountered in multiply" (SE(2) exp and
Jacobians); the unused branch is now quiet.
"""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest

from posekit import SE2, SO3, InputError
from posekit.ops import quat, se2_lie, se3_lie


@pytest.mark.parametrize("scale", [1e200, 1e-200, 1e300, 1e-300, 1.0, 3.0])
@pytest.mark.parametrize("batch", [(), (5,)])
def test_quat_inverse_of_huge_and_tiny_quaternions(scale, batch):
    rng = np.random.default_rng(17)
    u = rng.normal(size=batch + (4,))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    q = u * scale
    inv = quat.inverse(q)
    # reference: q⁻¹ = conj(u) / scale for q = scale · u with |u| = 1
    ref = u * np.array([1.0, -1.0, -1.0, -1.0]) / scale
    np.testing.assert_allclose(inv, ref, rtol=1e-14, atol=0.0)
    np.testing.assert_allclose(
        quat.multiply(u, inv * scale), np.broadcast_to([1.0, 0, 0, 0], u.shape), atol=1e-15
    )


@pytest.mark.parametrize("scale", [1e200, 1e-200, 2.0])
def test_rotate_sandwich_with_a_huge_or_tiny_quaternion_is_the_rotation(scale):
    """The literal q (0 + p) q⁻¹ is a rotation for any non-zero q: 90° about z maps x to y."""
    q = np.array([1.0, 0.0, 0.0, 1.0]) * scale
    np.testing.assert_allclose(
        quat.rotate_sandwich(q, np.array([1.0, 0, 0])), [0, 1, 0], atol=1e-15
    )


def test_quat_inverse_keeps_nan_and_zero_rules():
    assert np.isnan(quat.inverse(np.zeros(4))).all()
    assert np.isnan(quat.inverse(np.array([np.nan, 0, 0, 0]))).any()


@pytest.mark.parametrize(
    ("call", "shapes"),
    [
        (
            lambda: quat.multiply(np.ones((2, 4)), np.ones((3, 4))),
            r"\(2, 4\) and quaternions of shape \(3, 4\)",
        ),
        (lambda: quat.multiply(np.ones((2, 3, 4)), np.ones((3, 2, 4))), r"\(2, 3\) and \(3, 2\)"),
        (
            lambda: quat.rotate(np.ones((2, 4)), np.ones((3, 3))),
            r"\(2, 4\) and points of shape \(3, 3\)",
        ),
        (
            lambda: quat.rotate_sandwich(np.ones((2, 4)), np.ones((3, 3))),
            r"points of shape \(3, 3\)",
        ),
    ],
)
def test_quaternion_batches_that_do_not_broadcast_are_an_input_error(call, shapes):
    with pytest.raises(InputError, match=shapes):
        call()


def test_quaternion_batches_still_broadcast():
    q = np.array([[np.cos(0.25), 0, 0, np.sin(0.25)]])  # (1, 4): 0.5 rad about z
    p = np.eye(3)[:2]  # (2, 3)
    R = np.array([[np.cos(0.5), -np.sin(0.5), 0], [np.sin(0.5), np.cos(0.5), 0], [0, 0, 1]])
    np.testing.assert_allclose(quat.rotate(q, p), p @ R.T, atol=1e-15)
    np.testing.assert_allclose(quat.rotate_sandwich(q, p), p @ R.T, atol=1e-15)
    assert quat.multiply(np.ones((2, 1, 4)), np.ones((3, 4))).shape == (2, 3, 4)


def _se2_reference(w: float, vx: float, vy: float) -> tuple[list[float], list[float], list[float]]:
    """``V(ω) v``, ``q`` of ``J_l`` and ``(A, B)`` of ``V`` (module docstring of se2_lie,
    Solà 2018) in mpmath."""
    with mp.workdps(600):  # sin/cos of 1e300 need ~300 digits of π
        W, X, Y = mp.mpf(w), mp.mpf(vx), mp.mpf(vy)
        A, B = mp.sin(W) / W, (1 - mp.cos(W)) / W
        g1, g2 = (W - mp.sin(W)) / W**2, (1 - mp.cos(W)) / W**2
        t = [float(A * X - B * Y), float(B * X + A * Y)]
        q = [float(g1 * X + g2 * Y), float(g1 * Y - g2 * X)]
    return t, q, [float(A), float(B)]


@pytest.mark.filterwarnings("error")  # no RuntimeWarning either
@pytest.mark.parametrize("w", [1.5e150, 1e200, -3e250, 1e300])
def test_se2_exp_and_jacobians_of_a_huge_rotation_angle_are_finite_and_exact(w):
    xi = np.array([w, 1.5, -2.0])
    t, q, (A, B) = _se2_reference(*xi)
    X = SE2.exp(xi).as_matrix()
    np.testing.assert_allclose(X[:2, 2], t, rtol=1e-14)
    np.testing.assert_allclose(
        X[:2, :2], [[np.cos(w), -np.sin(w)], [np.sin(w), np.cos(w)]], atol=1e-15
    )
    J = se2_lie.jac_left(xi)
    np.testing.assert_allclose(J[1:, 0], q, rtol=1e-14)
    np.testing.assert_allclose(J[1:, 1:], [[A, -B], [B, A]], rtol=1e-14)
    for Jf, Jinv in [
        (se2_lie.jac_left, se2_lie.jac_left_inv),
        (se2_lie.jac_right, se2_lie.jac_right_inv),
    ]:
        P = Jf(xi) @ Jinv(xi)
        assert np.isfinite(P).all()
        np.testing.assert_allclose(P, np.eye(3), atol=1e-12)
    # a batch mixing huge and ordinary angles takes the same values per element
    batch = np.stack([xi, np.array([0.3, 1.5, -2.0]), np.array([0.0, 1.0, 2.0])])
    np.testing.assert_allclose(SE2.exp(batch).as_matrix()[0], X, rtol=1e-15, atol=1e-300)
    np.testing.assert_allclose(
        SE2.exp(batch[1:]).as_matrix(), SE2.exp(batch).as_matrix()[1:], atol=1e-15
    )


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("jac", ["jac_left", "jac_right", "jac_left_inv", "jac_right_inv"])
def test_se3_jacobians_of_an_overflowing_twist_are_whole_nan_like_exp(jac):
    huge = np.array([1e200, 0.0, 0.0, 1.0, 1.0, 1.0])
    ok = np.array([0.1, 0.2, 0.3, 1.0, 2.0, 3.0])
    f = getattr(se3_lie, jac)
    assert np.isnan(f(huge)).all()
    assert np.isnan(se3_lie.exp(huge)).all()  # the rule the Jacobians now follow
    J = f(np.stack([huge, ok]))
    assert np.isnan(J[0]).all()
    np.testing.assert_allclose(J[1], f(ok), rtol=0, atol=1e-14)  # the rest of the batch: unaffected
    # below the overflow the Jacobian and its inverse stay finite and inverse to each other
    inv = {"jac_left": "jac_left_inv", "jac_right": "jac_right_inv"}.get(jac)
    if inv is not None:
        P = f(ok) @ getattr(se3_lie, inv)(ok)
        np.testing.assert_allclose(P, np.eye(6), atol=1e-14)


def _angle_between(u: np.ndarray, v: np.ndarray) -> float:
    """``atan2(|u × v|, u · v)`` in 50-digit mpmath (the smallest angle taking u to v)."""
    with mp.workdps(50):
        U, V = [mp.mpf(float(c)) for c in u], [mp.mpf(float(c)) for c in v]
        cross = [U[1] * V[2] - U[2] * V[1], U[2] * V[0] - U[0] * V[2], U[0] * V[1] - U[1] * V[0]]
        dot = sum(a * b for a, b in zip(U, V, strict=True))
        return float(mp.atan2(mp.sqrt(sum(c * c for c in cross)), dot))


@pytest.mark.parametrize("gap", [1e-15, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3, 0.5, 2.0])
def test_align_vectors_of_one_nearly_opposite_pair_is_exact(gap):
    rng = np.random.default_rng(abs(int(np.log10(gap) * 10)) + 1)
    for _ in range(20):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        p = np.cross(u, rng.normal(size=3))
        p /= np.linalg.norm(p)
        v = -u * np.cos(gap) + p * np.sin(gap)  # gap rad short of the half turn from u
        R, _ = SO3.align_vectors(3.0 * v, 0.5 * u)  # a ≈ R b, lengths do not matter
        vh = v / np.linalg.norm(v)
        np.testing.assert_allclose(R.apply(u), vh, rtol=0, atol=2e-15)
        angle = R.as_axis_angle()[1]
        assert abs(angle - _angle_between(u, vh)) <= 4e-15  # the smallest rotation, not any


def test_align_vectors_of_a_nearly_opposite_collinear_set_is_exact():
    u = np.array([0.6, -0.8, 0.0])
    v = -u * np.cos(1e-10) + np.array([0.0, 0.0, 1.0]) * np.sin(1e-10)
    a, b = np.stack([v, 2 * v, -v]), np.stack([u, 2 * u, -u])  # collinear sets, a_i = R b_i
    R, rssd = SO3.align_vectors(a, b)
    np.testing.assert_allclose(R.apply(b), a, rtol=0, atol=1e-15 * 4)
    assert rssd <= 1e-14


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize(
    "v",
    [
        [1e200, 0.0, 0.0],
        [0.0, -1e200, 0.0],
        [0.0, 0.0, 2.5e250],
        [1e-200, 0.0, 0.0],
        [0.3, -0.2, 0.1],
    ],
)
def test_quat_from_rotvec_of_huge_and_tiny_vectors(v):
    """Axis-aligned huge vectors: |v| is exact, so the angle (mod 2π) is well defined."""
    v = np.array(v)
    q = quat.quat_from_rotvec(v)
    R = SO3.from_rotvec(v).as_matrix()  # the object layer's kernel (a separate formula)
    np.testing.assert_allclose(quat.matrix_from_quat(q), R, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(q), 1.0, atol=1e-15)
    batch = quat.quat_from_rotvec(np.stack([v, [0.1, 0.2, 0.3]]))
    np.testing.assert_allclose(batch[0], q, atol=1e-15)


@pytest.mark.parametrize(("k", "angle"), [(0, 1e200), (1, -1e200), (2, 2.5e250)])
def test_quat_from_rotvec_of_a_huge_axis_aligned_vector_is_the_elementary_rotation(k, angle):
    v = np.zeros(3)
    v[k] = angle
    elementary = (SO3.rx, SO3.ry, SO3.rz)[k](angle)  # R(axis, θ) from cos/sin of θ
    got = quat.matrix_from_quat(quat.quat_from_rotvec(v))
    np.testing.assert_allclose(got, elementary.as_matrix(), atol=1e-15)


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("big", [1e80, 1e100, 1e150])
def test_lie_coefficients_of_a_batch_mixing_huge_and_small_angles_do_not_warn(big):
    xi = np.array([[big, 1.0, 2.0], [1e-3, 1.0, 2.0]])  # SE(2): (ω, vx, vy)
    for f in (se2_lie.exp, se2_lie.jac_left, se2_lie.jac_right_inv):
        out = f(xi)
        assert np.isfinite(out).all()
        np.testing.assert_allclose(out[1], f(xi[1:])[0], atol=1e-15)  # the small one as alone
    w6 = np.array([[big, 0.0, 0.0, 1.0, 1.0, 1.0], [1e-3, 0.0, 0.0, 1.0, 1.0, 1.0]])
    assert np.isfinite(se3_lie.jac_left(w6)[1]).all()
