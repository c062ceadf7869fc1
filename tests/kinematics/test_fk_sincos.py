"""The compiled chain FK's sines and cosines (``posekit.ops._scalar_trig.sincos_poly`` over
blocks of 256 configurations, libm beyond 1e4 rad and for one configuration): frames and
Jacobians within a few ulp of the numpy path on every block boundary, the angles the
polynomial cannot take through libm, NaN rows NaN, and the rows of a batch independent of the
batch they come in."""

from __future__ import annotations

import numpy as np
import pytest

import posekit as pk
from fast_helpers import compiled_kernels, on_path
from posekit._fast import _chain

from .conftest import mixed_chain

EPS = np.finfo(np.float64).eps
compiled = compiled_kernels("chain_fk")  # autouse: the compiled chain kernels loaded


def _numpy(fn):
    return on_path("numpy", fn)


def _close(got, ref):
    assert np.abs(got - ref).max() <= 8 * EPS * max(1.0, np.abs(ref).max())


@pytest.mark.parametrize("robot", [pk.puma560(), pk.robots.panda(), mixed_chain()], ids=str)
@pytest.mark.parametrize("n", [1, 255, 256, 257, 513, 3000])
def test_every_block_boundary_equals_numpy(robot, n):
    q = robot.random_q(np.random.default_rng(n), n)
    _close(robot.fk_matrix(q), _numpy(lambda: robot.fk_matrix(q)))
    _close(robot.jacobian(q, frame="tool"), _numpy(lambda: robot.jacobian(q, frame="tool")))


def test_angles_beyond_the_polynomial_take_libm():
    """|q| > 1e4 rad (and up to 1e300) in the middle of a block: those joints through libm, so
    those rows equal the numpy path's bit for bit; the rows beside them stay within ulps."""
    robot = pk.puma560()
    q = robot.random_q(np.random.default_rng(3), 600)
    q[[5, 300, 301], 0] = [1e4 * (1 + 1e-12), -3e5, 1e300]
    q[7, :] = 2e4
    ref = _numpy(lambda: robot.fk_matrix(q))
    got = robot.fk_matrix(q)
    _close(got, ref)
    assert np.array_equal(got[7], ref[7])  # every joint's angle through libm: the same bits


def test_non_finite_rows_are_nan():
    robot = pk.robots.panda()
    q = robot.random_q(np.random.default_rng(4), 700)
    q[[0, 256, 699], [2, 0, 6]] = [np.nan, np.inf, -np.inf]
    q_in = q.copy()
    got = robot.fk_matrix(q)
    assert np.isnan(got[[0, 256, 699], :3]).any(axis=(1, 2)).all()
    keep = np.ones(700, bool)
    keep[[0, 256, 699]] = False
    _close(got[keep], _numpy(lambda: robot.fk_matrix(q[keep])))
    assert np.array_equal(q, q_in, equal_nan=True)  # never modifies the caller's array


def test_a_row_does_not_depend_on_its_batch():
    """Each configuration's frame is the same bits at any offset of any batch of two or more
    (the polynomial is a per-angle formula; the blocks only group the work). One
    configuration alone takes libm's sines and cosines: the numpy path's bits."""
    robot = pk.robots.panda()
    q = robot.random_q(np.random.default_rng(5), 1000)
    chain = robot._packed()
    whole = _chain.fk(chain, q, -1)[0]
    for lo, hi in ((0, 2), (3, 5), (255, 700), (998, 1000), (17, 1000)):
        part = _chain.fk(chain, np.ascontiguousarray(q[lo:hi]), -1)[0]
        assert part.tobytes() == whole[lo:hi].tobytes()
    for i in (0, 3, 999):
        one = _chain.fk(chain, np.ascontiguousarray(q[i : i + 1]), -1)[0][0]
        assert one.tobytes() == _numpy(lambda i=i: robot.fk_matrix(q[i])).tobytes()
        _close(one, whole[i])
