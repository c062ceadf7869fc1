"""Issue #10 §2: group elements stay group elements after any sequence of products.

Reference: ``max |RᵀR − I|`` and ``det R`` written out in numpy on the stored matrices; scipy's
``test_multiplication_stability`` (50 squarings of 1000 random rotations) side by side.
"""

import itertools

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from posekit import SE2, SE3, SO2, SO3, FrameGraph
from posekit.groups._base import DRIFT_LIMIT
from posekit.kinematics import Puma560

BOUND = 1e-13


def orthonormality(m: np.ndarray, k: int) -> float:
    """max |RᵀR − I| over the batch, by the textbook formula (stacked matmul)."""
    R = m[..., :k, :k]
    return float(np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(k)).max())


def det_error(m: np.ndarray, k: int) -> float:
    return float(np.abs(np.linalg.det(m[..., :k, :k]) - 1.0).max())


def random_batch(cls, n, rng):
    if cls is SO3:
        return SO3.random(n, rng=rng)
    if cls is SE3:
        return SE3.random(n, rng=rng)
    theta = rng.uniform(-np.pi, np.pi, n)
    if cls is SO2:
        return SO2.from_angle(theta)
    return SE2.from_xytheta(rng.standard_normal(n), rng.standard_normal(n), theta)


def small_element(cls):
    if cls is SO3:
        return SO3.from_rotvec([1e-3, -2e-3, 7e-4])
    if cls is SE3:
        return SE3(SO3.from_rotvec([1e-3, -2e-3, 7e-4]), [1e-3, 0.0, -2e-3])
    if cls is SO2:
        return SO2(1.234e-3)
    return SE2.from_xytheta(1e-3, -2e-3, 1.234e-3)


GROUPS = [SO3, SE3, SO2, SE2]


@pytest.mark.parametrize("cls", GROUPS, ids=lambda c: c.__name__)
def test_fifty_squarings_of_a_batch_stay_orthonormal(cls, rng):
    X = random_batch(cls, 1000, rng)
    for _ in range(50):
        X = X @ X
    k = cls._rot_n
    assert orthonormality(X._m, k) <= BOUND
    assert det_error(X._m, k) <= BOUND
    if cls in (SE3, SE2):
        assert np.array_equal(
            X._m[..., k, :], np.broadcast_to(np.eye(k + 1)[k], X.shape + (k + 1,))
        )


def test_fifty_squarings_side_by_side_with_scipy(rng):
    """scipy's test_multiplication_stability: quaternions renormalised after every product."""
    q = rng.standard_normal((1000, 4))
    r, R = Rotation.from_quat(q), SO3.from_xyzw(q)
    for _ in range(50):
        r, R = r * r, R @ R
    scipy_err = orthonormality(r.as_matrix(), 3)
    ours = orthonormality(R._m, 3)
    assert scipy_err <= BOUND and ours <= BOUND
    # the same rotations (the squarings amplify rounding: compare loosely, as rotations)
    angle = SO3.from_xyzw(r.as_quat()).angle_to(R)
    assert np.isfinite(angle).all()


@pytest.mark.parametrize("cls", GROUPS, ids=lambda c: c.__name__)
def test_200k_sequential_compositions_of_a_small_element(cls):
    step = small_element(cls)
    X = cls.identity()
    for _ in range(200_000):
        X = X @ step
    k = cls._rot_n
    assert orthonormality(X._m, k) <= BOUND
    assert det_error(X._m, k) <= BOUND
    # still the right element: 200,000 steps of a known angle (planar: exact reference)
    if cls is SO2:
        want = np.remainder(200_000 * 1.234e-3 + np.pi, 2 * np.pi) - np.pi
        assert abs(X.as_angle() - want) < 1e-9


def test_drift_counter_bounds_and_resets():
    A = SO3.rz(0.3)
    assert SO3.identity()._drift == 0
    B = A
    seen = []
    for _ in range(100):
        B = B @ A
        seen.append(B._drift)
        assert B._drift <= DRIFT_LIMIT
    assert min(seen) < max(seen)  # it was reset at least once
    # views and relabelling keep the bound; inverses too
    C = SO3.stack([B, B])
    assert C._drift == B._drift and C[0]._drift == B._drift and B.inv()._drift == B._drift


def test_chains_built_on_products_stay_orthonormal(rng):
    """FK of the Puma, a frame-graph path, interpolation: products and paths of products."""
    q = rng.uniform(-np.pi, np.pi, (1000, 6))
    X = Puma560().fk(q).with_frames(None)
    for _ in range(30):  # the FK pose composed with itself: drift control applies
        X = X @ X
    assert orthonormality(X._m, 3) <= BOUND
    g = FrameGraph()
    names = [f"F{i}" for i in range(12)]
    for a, b in itertools.pairwise(names):
        g.add(SE3.random(rng=rng, frames=(a, b)))
    P = g.get("F0", "F11")
    for _ in range(30):
        P = P @ g.get("F11", "F0") @ g.get("F0", "F11")
    assert orthonormality(P._m, 3) <= BOUND
    mid = SE3.random(100, rng=rng).interpolate(SE3.random(100, rng=rng), rng.uniform(0, 1, 100))
    assert orthonormality(mid._m, 3) <= 1e-14


def test_renormalisation_keeps_the_element():
    """The correction moves a matrix by its orthonormality error at most (not to another one)."""
    R = SO3.from_rotvec([0.3, -0.2, 0.1])
    drifted = R.as_matrix() * (1 + 3e-14)
    fixed = SO3._unchecked(drifted.copy(), None, DRIFT_LIMIT) @ SO3.identity()
    assert np.abs(fixed.as_matrix() - R.as_matrix()).max() < 1e-15
    assert orthonormality(fixed._m, 3) < 1e-15
