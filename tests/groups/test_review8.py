"""Regressions found by the session-8 review of groups (each failed before its fix)."""

import numpy as np
import pytest

from posekit import SE2, SE3, SO2, SO3, Points, Vectors
from posekit.errors import InputError


@pytest.mark.parametrize(
    "build",
    [
        lambda: SE3(SO3.random(3, rng=0), np.zeros((2, 3))),
        lambda: SE3(np.broadcast_to(np.eye(3), (3, 3, 3)), np.zeros((2, 3))),
        lambda: SE2(SO2.from_angle(np.zeros(3)), np.zeros((2, 2))),
    ],
)
def test_rotation_and_translation_batches_that_do_not_broadcast_name_both_shapes(build):
    with pytest.raises(InputError, match=r"batch shapes \(3,\) and \(2,\) do not broadcast"):
        build()


def test_rotation_and_translation_batches_broadcast():
    X = SE3(SO3.random(3, rng=0), np.zeros((2, 1, 3)))
    assert X.shape == (2, 3)
    assert SE2(SO2.from_angle(np.zeros(3)), np.zeros((2, 1, 2))).shape == (2, 3)


@pytest.mark.parametrize("index", [(0, 1), (slice(None), 0), 5])
def test_an_index_beyond_the_batch_names_the_batch_shape_not_the_matrix_axes(index):
    R = SO3.random(3, rng=0)
    with pytest.raises(IndexError, match=r"SO3 batch of shape \(3,\)") as info:
        R[index]
    assert "3-dimensional" not in str(info.value)


def test_indexing_the_batch_still_works_with_ellipsis_none_and_masks():
    R = SO3.random((2, 3), rng=0)
    assert R[..., 0].shape == (2,) and R[None].shape == (1, 2, 3)
    assert R[np.array([True, False])].shape == (1, 3)
    assert np.array_equal(R[1, 2].as_matrix(), R.as_matrix()[1, 2])


@pytest.mark.parametrize(
    "op",
    [
        lambda: Points(np.zeros((2, 3)), "B") - Points(np.zeros((3, 3)), "B"),
        lambda: Points(np.zeros((2, 3))) + Vectors(np.zeros((3, 3))),
        lambda: Vectors(np.zeros((2, 3))) + Points(np.zeros((3, 3))),
        lambda: Vectors(np.zeros((2, 3))) - Vectors(np.zeros((3, 3))),
        lambda: Points(np.zeros(2)) - Points(np.zeros(3)),  # 2D and 3D
    ],
)
def test_point_and_vector_arithmetic_refuses_mismatched_shapes_clearly(op):
    with pytest.raises(InputError, match=r"cannot (add|subtract) .* of shape"):
        op()


def test_point_and_vector_arithmetic_broadcasts_and_keeps_frames():
    p = Points(np.arange(6.0).reshape(2, 3), "B")
    v = Vectors([1.0, 0.0, 0.0], "B")
    assert np.array_equal((p + v).xyz, p.xyz + [1.0, 0.0, 0.0]) and (p + v).frame == "B"
    d = p - Points(np.zeros((3, 1, 3)), "B")
    assert isinstance(d, Vectors) and d.shape == (3, 2) and d.frame == "B"


def test_twists_of_batch_shapes_that_do_not_broadcast_are_refused_by_eq():
    from posekit import Twist

    with pytest.raises(InputError, match=r"\(2,\) and \(3,\)"):
        Twist(np.zeros((2, 6))) == Twist(np.zeros((3, 6)))  # noqa: B015
    assert Twist(np.zeros((2, 6)), "A") == Twist(np.zeros(6), "A")


def test_an_index_beyond_a_points_batch_names_its_batch_shape():
    p = Points(np.zeros((2, 3)), "B")
    with pytest.raises(IndexError, match=r"Points of batch shape \(2,\)"):
        p[0, 1]
    assert p[1].shape == () and p[None].shape == (1, 2)


def test_uncertain_poses_with_covariance_batches_that_do_not_broadcast_are_refused():
    X = SE3.random(3, rng=0)
    S = 0.01 * np.eye(6)
    S2 = np.broadcast_to(S, (2, 6, 6))
    with pytest.raises(InputError, match=r"self \(3,\), cov \(\), other \(3,\), cov_other \(2,\)"):
        X.compose_uncertain(S, X, S2)
    with pytest.raises(InputError, match=r"self \(3,\), cov \(2,\)"):
        X.inv_uncertain(S2)
    Y, C = X.compose_uncertain(S, X, np.broadcast_to(S, (3, 6, 6)))
    assert Y.shape == (3,) and C.shape == (3, 6, 6)


def test_se2_given_a_homogeneous_matrix_as_its_rotation_is_refused_not_read_as_angles():
    with pytest.raises(InputError, match=r"SE2.from_matrix"):
        SE2(np.eye(3))
    with pytest.raises(InputError, match=r"SE2.from_matrix"):
        SE2(np.broadcast_to(np.eye(3), (5, 3, 3)), [1.0, 2.0])
    a = np.zeros((3, 3))  # angles of that batch shape: the documented route
    assert SE2(SO2.from_angle(a), [1.0, 2.0]).shape == (3, 3)
    assert SE2(0.5, [1.0, 2.0]).allclose(SE2.from_xytheta(1.0, 2.0, 0.5))
    assert SE2(np.eye(2)).allclose(SE2())


@pytest.mark.parametrize(
    "build",
    [
        lambda: SO3.from_ypr([0.0, 1.0], [0.0, 1.0, 2.0], 0.0),
        lambda: SO3.from_axis_angle(np.ones((2, 3)), np.ones(3)),
        lambda: SO3.random(3, rng=0).as_euler(
            "xyz", convention="intrinsic", previous=np.zeros((2, 3))
        ),
    ],
)
def test_so3_builders_with_batches_that_do_not_broadcast_name_the_shapes(build):
    with pytest.raises(InputError, match=r"\(2,\) and \(3,\)|\(3,\) and \(2,\)"):
        build()


def test_so3_builders_still_broadcast():
    assert SO3.from_ypr([0.0, 1.0], [[0.0], [1.0], [2.0]], 0.0).shape == (3, 2)
    assert SO3.from_axis_angle(np.ones((2, 1, 3)), np.ones(3)).shape == (2, 3)
    R = SO3.random(3, rng=0)
    prev = R.as_euler("xyz", convention="intrinsic")[0]  # one previous for every element
    got = R.as_euler("xyz", convention="intrinsic", previous=prev)
    assert got.shape == (3, 3)
    assert SO3.from_euler(got, "xyz", convention="intrinsic").allclose(R, atol=1e-12)


@pytest.mark.parametrize("batch", [False, True])
@pytest.mark.parametrize("G, n", [(SE3, 4), (SE2, 3)])
def test_a_bottom_row_accepted_within_atol_is_stored_exactly(G, n, batch):
    M = np.eye(n)
    M[0, n - 1] = 1.0
    M[n - 1, 0], M[n - 1, n - 1] = 5e-7, 1.0 + 5e-7  # within the default atol 1e-6
    X = G.from_matrix(np.stack([M, M]) if batch else M)
    m = X.as_matrix()
    assert np.array_equal(m[..., n - 1, :], np.broadcast_to(np.eye(n)[-1], m.shape[:-1]))
    assert np.array_equal(
        m[..., : n - 1, :], np.broadcast_to(M[: n - 1], m.shape[:-2] + (n - 1, n))
    )
    assert np.allclose((X.inv() @ X).as_matrix(), np.eye(n), atol=1e-15)
    bad = M.copy()
    bad[0, 0] = np.nan
    assert np.isnan(G.from_matrix(np.stack([bad, M])).as_matrix()[0]).all()
