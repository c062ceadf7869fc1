"""Review 11 (groups): defects found by the adversarial review of session 11, one test each.

(1) Weights for ``SO3.mean`` / ``geodesic_mean`` near the top of float64 (1e308 each) made
``Σ wᵢ`` overflow: the chordal mean was NaN and the geodesic mean a silently wrong finite
"pose" (SE3 with bottom row 0 0 0 0). A mean does not change when every weight is scaled by
one positive number, so the weights are now scaled by each mean's largest first.
(2) ``Vectors.norm`` was ``np.linalg.norm``: (1e200, 1e200, 0) gave inf and (1e-200, 1e-200, 0)
gave 0 (a wrong finite length), where ``ops.vec.norm`` (used by every other norm) is exact.
(3) ``Vectors * k`` with factors whose shape does not broadcast, or with a string, raised
numpy's bare ValueError ("could not convert string to float", "operands could not be
broadcast"); now an InputError naming both shapes / a TypeError naming what came.
(4) ``SO3.from_scipy`` took anything with an ``as_quat``: an SO3 (whose ``as_quat`` is w, x, y, z)
was read as x, y, z, w — a silently wrong rotation — and an array raised AttributeError. Now a
TypeError naming what came and the constructor to use.
(5) ``geodesic_mean(max_iterations=np.int64(5))`` was refused as "expected max_iterations as
an int ≥ 0" (it is one), while ``True`` was taken as 1 iteration and ``tol=True`` as 1.
(6) A ``Twist`` given to ``exp``, ``hat`` or a Jacobian was refused as "got objects that are not
numbers" (it is the tangent-vector type); the TypeError now names the Twist and its ``.xi``.
(7) A zero quaternion or a zero axis inside a batch was refused without saying which element
("got a zero quaternion"); the message now names its batch index, as from_matrix's does.
(8) ``compose_uncertain`` / ``inv_uncertain`` named neither argument: a wrong ``cov_other`` was
"expected covariances of shape ..." (which of the two?) and a batch mismatch listed four bare
shapes ("(3,) and (2,) and (3,) and ()"); now each shape comes with its argument's name.
(9) ``SE2.from_xytheta(x, y, theta)`` with shapes that do not broadcast raised numpy's bare
ValueError ("shape mismatch: objects cannot be broadcast"); now an InputError naming the three.
"""

from __future__ import annotations

import numpy as np
import pytest

from posekit import SE2, SE3, SO2, SO3, InputError, Twist, Vectors


def _chordal_reference(R: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``project(Σ wᵢ Rᵢ)`` written out with numpy's SVD (the polar factor, det +1)."""
    U, _, Vt = np.linalg.svd(np.einsum("i,ijk->jk", w, R))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    return U @ D @ Vt


@pytest.mark.parametrize(
    ("w", "ref_w"),
    [
        (np.array([1.0, 1.0, 0.5, 0.25, 1.0]) * 1e308, np.array([1.0, 1.0, 0.5, 0.25, 1.0])),
        (np.array([1.0, 1.0, 0.5, 0.25, 1.0]) * 1e300, np.array([1.0, 1.0, 0.5, 0.25, 1.0])),
        (np.array([1.0, 1.0, 0.5, 0.25, 1.0]) * 1e-300, np.array([1.0, 1.0, 0.5, 0.25, 1.0])),
        (np.full(5, 5e-324), np.ones(5)),  # subnormal: only the ratio 1 : 1 is representable
    ],
    ids=["1e308", "1e300", "1e-300", "5e-324"],
)
def test_mean_weights_near_the_float_limits_give_the_scaled_mean(w, ref_w):
    R = SO3.random(5, rng=11)
    ref = _chordal_reference(R.as_matrix(), ref_w / ref_w.sum())
    np.testing.assert_allclose(R.mean(weights=w).as_matrix(), ref, atol=1e-12)


@pytest.mark.parametrize("G", [SO3, SE3])
def test_geodesic_mean_with_huge_weights_is_the_mean_of_the_scaled_weights(G):
    X = G.random(6, rng=3)
    w = np.array([1.0, 0.5, 1.0, 2.0, 1.0, 0.75])
    ref = X.geodesic_mean(weights=w)
    got = X.geodesic_mean(weights=w * (1e308 / 2.0))
    assert got.converged and ref.converged
    np.testing.assert_allclose(got.mean.as_matrix(), ref.mean.as_matrix(), atol=1e-12)
    # the result is a mean (the weighted tangent sum at it vanishes), not just equal to ref
    D = (got.mean.inv() @ X).log()
    np.testing.assert_allclose(np.einsum("i,ik->k", w / w.sum(), D), 0.0, atol=1e-10)


def test_mean_weights_are_scaled_per_mean_not_by_the_largest_of_all():
    """One mean's weights 1e-300, another's 1e300: both stay positive (no underflow to 'all zero')."""
    R = SO3.random((2, 4), rng=5)
    w = np.array([[1e-300] * 4, [1e300] * 4])
    got = R.mean(weights=w, axis=1)
    for i in range(2):
        ref = _chordal_reference(R.as_matrix()[i], np.full(4, 0.25))
        np.testing.assert_allclose(got.as_matrix()[i], ref, atol=1e-12)


@pytest.mark.parametrize("scale", [1e200, 1e-200, 1e300, 1e-310, 1.0])
@pytest.mark.parametrize("batch", [(), (4,), (2, 3)])
def test_vectors_norm_neither_overflows_nor_underflows(scale, batch):
    rng = np.random.default_rng(7)
    v = rng.normal(size=batch + (3,))
    ref = np.sqrt(np.einsum("...i,...i->...", v, v)) * scale  # the moderate problem, scaled
    got = Vectors(v * scale, "B").norm()
    assert np.shape(got) == batch
    np.testing.assert_allclose(got, ref, rtol=1e-14 if scale > 1e-300 else 1e-9)


def test_vectors_norm_keeps_nan_and_inf():
    got = Vectors([[np.nan, 0, 0], [np.inf, 0, 0], [np.inf, np.nan, 0], [0, 0, 0]]).norm()
    assert np.isnan(got[0]) and got[1] == np.inf and np.isnan(got[2]) and got[3] == 0.0


def test_vectors_scaled_by_factors_of_another_batch_shape_is_an_input_error():
    v = Vectors(np.ones((2, 3)), "B")
    with pytest.raises(InputError, match=r"batch shape \(2,\) by factors of shape \(3,\)"):
        v * np.ones(3)
    with pytest.raises(TypeError, match="expected scale factors as real numbers"):
        v * "a"
    got = np.array([2.0, -1.0]) * v  # one factor per vector, frame kept
    np.testing.assert_array_equal(got.xyz, [[2.0, 2.0, 2.0], [-1.0, -1.0, -1.0]])
    assert got.frame == "B"


@pytest.mark.parametrize("bad", [np.eye(3), SO3.rx(1.0), None, [0.0, 0.0, 0.0, 1.0]], ids=repr)
def test_from_scipy_refuses_what_is_not_a_scipy_rotation(bad):
    with pytest.raises(
        TypeError, match=r"from_scipy\(\) needs a scipy\.spatial\.transform\.Rotation, got"
    ):
        SO3.from_scipy(bad)


def test_from_scipy_still_reads_single_and_stacked_rotations():
    from scipy.spatial.transform import Rotation

    r = Rotation.from_rotvec([[0.3, -0.2, 1.1], [2.0, 0.5, -0.4]])
    np.testing.assert_allclose(SO3.from_scipy(r).as_matrix(), r.as_matrix(), atol=1e-15)
    np.testing.assert_allclose(SO3.from_scipy(r[0]).as_matrix(), r[0].as_matrix(), atol=1e-15)
    assert SO3.from_scipy(r[1], frames=("A", "B")).frames == ("A", "B")


@pytest.mark.parametrize("G", [SO3, SE3])
def test_geodesic_mean_takes_numpy_numbers_and_refuses_bools(G):
    X = G.random(4, rng=9)
    ref = X.geodesic_mean(max_iterations=5, tol=1e-10)
    got = X.geodesic_mean(max_iterations=np.int64(5), tol=np.float64(1e-10))
    assert got.iterations == ref.iterations
    np.testing.assert_array_equal(got.mean.as_matrix(), ref.mean.as_matrix())
    with pytest.raises(InputError, match="expected max_iterations as an int ≥ 0, got True"):
        X.geodesic_mean(max_iterations=True)
    with pytest.raises(InputError, match="expected tol as a number ≥ 0, got True"):
        X.geodesic_mean(tol=True)
    with pytest.raises(
        InputError, match=r"expected max_iterations as an int ≥ 0, got np\.int32\(-1\)"
    ):
        X.geodesic_mean(max_iterations=np.int32(-1))


@pytest.mark.parametrize(
    "call",
    [
        lambda: SE3.exp(Twist(np.zeros(6), "B")),
        lambda: SO3.hat(Twist(np.zeros(3))),
        lambda: SO3.jac_left(Twist(np.zeros(3), "A")),
        lambda: SO2.exp(Twist([0.1])),
    ],
)
def test_a_twist_where_coordinates_are_expected_is_named(call):
    with pytest.raises(TypeError, match=r"got a Twist \(use its \.xi for the coordinates"):
        call()
    # and the coordinates themselves work
    np.testing.assert_allclose(SE3.exp(Twist(np.zeros(6), "B").xi).as_matrix(), np.eye(4))


@pytest.mark.parametrize(
    ("call", "at"),
    [
        (lambda: SO3.from_quat([[1.0, 0, 0, 0], [0.0, -0.0, 0, 0]]), " at index 1"),
        (lambda: SO3.from_xyzw([[0.0, 0, 0, 1], [0, 0, 1, 0], [0, 0, 0, 0]]), " at index 2"),
        (
            lambda: SO3.from_quat(np.array([[[1.0, 0, 0, 0]], [[0.0, 0, 0, 0]]])),
            r" at index \(1, 0\)",
        ),
        (lambda: SO3.from_axis_angle([[1.0, 0, 0], [0, 0, 0]], 0.3), " at index 1"),
        (lambda: SO3.from_quat([0.0, 0, 0, 0]), "quaternion$"),
        (lambda: SO3.from_quat([[0.0, 0, 0, 0]]), "quaternion$"),  # one element: no index
        (lambda: SO3.from_axis_angle([0.0, 0, 0], 0.3), r"got \(0, 0, 0\)$"),
    ],
)
def test_a_zero_quaternion_or_axis_in_a_batch_is_named_by_index(call, at):
    with pytest.raises(InputError, match="non-zero " + ".*" + at):
        call()


def test_uncertain_pose_errors_name_the_argument():
    X = SE3.random(3, rng=4)
    with pytest.raises(
        InputError, match=r"expected covariances cov_other of shape \(\.\.\., 6, 6\), got \(3, 3\)"
    ):
        X.compose_uncertain(np.eye(6), X, np.eye(3))
    with pytest.raises(
        InputError, match=r"expected covariances cov of shape \(\.\.\., 6, 6\), got \(5, 5\)"
    ):
        X.inv_uncertain(np.eye(5))
    with pytest.raises(
        InputError, match=r"\(self \(3,\), cov \(2,\), other \(3,\), cov_other \(\)\)"
    ):
        X.compose_uncertain(np.ones((2, 6, 6)), X, np.eye(6))
    with pytest.raises(
        InputError, match=r"invert an uncertain pose: .*\(self \(3,\), cov \(2,\)\)"
    ):
        X.inv_uncertain(np.ones((2, 6, 6)))
    # and good input still goes through: Σ' = Ad(X⁻¹) Σ Ad(X⁻¹)ᵀ
    S = np.diag([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]) * 1e-3
    Xi, Si = X[0].inv_uncertain(S)
    assert Xi.allclose(X[0].inv(), atol=1e-15)
    Ad = X[0].inv().adjoint()
    np.testing.assert_allclose(Si, Ad @ S @ Ad.T, atol=1e-15)


def test_se2_from_xytheta_with_shapes_that_do_not_broadcast_names_them():
    with pytest.raises(InputError, match=r"x, y and theta: shapes \(2,\), \(3,\) and \(\) do not"):
        SE2.from_xytheta([1.0, 2.0], [1.0, 2.0, 3.0], 0.1)
    with pytest.raises(InputError, match=r"shapes \(2,\), \(2,\) and \(3,\) do not broadcast"):
        SE2.from_xytheta([1.0, 2.0], [1.0, 2.0], [0.1, 0.2, 0.3])
    X = SE2.from_xytheta(1.0, [2.0, -1.0], 90.0, degrees=True)  # broadcasting still works
    np.testing.assert_allclose(X.as_xytheta(), [[1.0, 2.0, np.pi / 2], [1.0, -1.0, np.pi / 2]])


def test_a_refused_matrix_just_over_the_tolerance_shows_it_over():
    """NotARotationError printed the error in 3 digits: 1.0004e-06 came out as '1e-06',
    beside the limit '≤ 1e-06', so the message did not say why the matrix was refused."""
    M = np.eye(3)
    M[0, 1] = 1.0004e-6
    with pytest.raises(InputError) as e:
        SO3.from_matrix(M)
    got = float(str(e.value).split("got |RᵀR − I| = ")[1].split(",")[0])
    assert got > 1e-6 and got == e.value.err  # every digit: it reads back
    M[0, 1] = 0.5
    with pytest.raises(InputError, match=r"got \|RᵀR − I\| = 0\.5[0-9]*, det"):
        SO3.from_matrix(M)
