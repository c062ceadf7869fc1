"""Review 15, the quaternion and Euler accessors of ``SO3``.

(1) ``as_euler(previous=...)`` took ``np.shape(previous)`` before any check: a ragged list was
    numpy's bare ``ValueError`` ("inhomogeneous shape"), not the ``InputError`` naming
    ``previous`` that every other bad ``previous`` gets. (Failed before the fix.)
(2) Guards: ``SO3.slerp`` (now on ``quat.slerp_unit``) against scipy's ``Slerp``, at the
    endpoints, between ``q`` and ``−q``, at half turns; ``as_quat`` at the branch switches of
    Shepperd's method (trace −1, half turns about x, y, z and (1, 1, 1)/√3) against scipy's
    canonical quaternion, on the one-element and the batch path.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from posekit import SO3
from posekit.errors import InputError


@pytest.mark.parametrize("call", ["as_euler", "as_ypr"])
def test_ragged_previous_is_an_input_error(call):
    S = SO3.rx(0.2)
    kw = {"seq": "zyx", "convention": "intrinsic"} if call == "as_euler" else {}
    with pytest.raises(InputError, match="previous Euler angles"):
        getattr(S, call)(previous=[[0.0, 0.0, 0.0], [1.0, 2.0]], **kw)
    out = getattr(S, call)(previous=[0.0, 0.0, 0.0], **kw)
    np.testing.assert_allclose(out, getattr(S, call)(**kw), atol=1e-15)


def test_slerp_against_scipy(rng):
    A, B = SO3.random(40, rng=rng), SO3.random(40, rng=rng)
    t = rng.uniform(0, 1, 40)
    got = A.slerp(B, t).as_matrix()
    for k in range(40):
        key = Rotation.from_matrix(np.stack([A[k].as_matrix(), B[k].as_matrix()]))
        np.testing.assert_allclose(got[k], Slerp([0, 1], key)(t[k]).as_matrix(), atol=2e-15)
        one = A[k].slerp(B[k], float(t[k])).as_matrix()
        np.testing.assert_allclose(one, got[k], atol=1e-15)
    np.testing.assert_allclose(A.slerp(B, 0.0).as_matrix(), A.as_matrix(), atol=1e-15)
    np.testing.assert_allclose(A.slerp(B, 1.0).as_matrix(), B.as_matrix(), atol=1e-15)
    half = SO3.rx(np.pi).slerp(SO3.identity(), 0.5)  # a half turn away: rx(π/2)
    np.testing.assert_allclose(half.as_matrix(), SO3.rx(np.pi / 2).as_matrix(), atol=1e-15)


def _half_turn(axis) -> np.ndarray:
    n = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return 2.0 * np.outer(n, n) - np.eye(3)  # trace −1 exactly up to rounding of n


@pytest.mark.parametrize(
    "R",
    [
        np.diag([1.0, -1.0, -1.0]),
        np.diag([-1.0, 1.0, -1.0]),
        np.diag([-1.0, -1.0, 1.0]),
        _half_turn([1, 1, 1]),
        _half_turn([1, -2, 0.5]),
        _half_turn([0, 1, 1]),
        Rotation.from_rotvec(np.array([1.0, 1.0, 1.0]) / np.sqrt(3) * 2 * np.pi / 3).as_matrix(),
        np.eye(3),
    ],
)
def test_as_quat_at_the_branch_switches(R):
    S = SO3.from_matrix(R)
    q = S.as_quat()
    batch = SO3.from_matrix(np.stack([R, R])).as_quat()
    np.testing.assert_array_equal(batch[0], q)
    assert q[0] >= 0
    if q[0] == 0:  # the tie: the first non-zero of x, y, z positive (whatever a zero's sign)
        assert next(c for c in q[1:] if c != 0) > 0
    ref = Rotation.from_matrix(R).as_quat(canonical=True)[[3, 0, 1, 2]]
    if abs(ref[0]) < 1e-12:  # scipy picks the sign of a half turn by its own rule
        ref *= np.sign(next(c for c in ref[1:] if abs(c) > 1e-12))
    np.testing.assert_allclose(q, ref, atol=1e-15)
    np.testing.assert_allclose(SO3.from_quat(q).as_matrix(), S.as_matrix(), atol=1e-15)
    np.testing.assert_allclose(SO3.from_quat(-q).as_quat(), q, atol=1e-15)
