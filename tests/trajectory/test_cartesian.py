"""ctraj: endpoints, screw vs decoupled, time scalings, labels; roboticstoolbox's ctraj."""

import numpy as np
import pytest
import spatialmath as sm

from posekit.errors import FrameError, InputError
from posekit.groups import SE3, SO3
from posekit.ops import se3_lie
from posekit.trajectory import ctraj, time_scaling


def poses(rng):
    X0 = SE3(SO3.from_rotvec(rng.normal(size=3)), rng.normal(size=3), frames=("W", "T"))
    X1 = SE3(SO3.from_rotvec(rng.normal(size=3)), rng.normal(size=3), frames=("W", "T"))
    return X0, X1


@pytest.mark.parametrize("method", ["screw", "decoupled"])
@pytest.mark.parametrize("scaling", ["quintic", "trapezoidal"])
def test_endpoints_and_labels(rng, method, scaling):
    X0, X1 = poses(rng)
    X = ctraj(X0, X1, np.linspace(0, 2, 50), method=method, scaling=scaling)
    assert X.shape == (50,) and X.frames == ("W", "T")
    np.testing.assert_array_equal(X.as_matrix()[0], X0.as_matrix())
    np.testing.assert_allclose(X.as_matrix()[-1], X1.as_matrix(), atol=1e-14)


def test_screw_is_a_constant_body_twist_and_decoupled_a_straight_line(rng):
    X0, X1 = poses(rng)
    s, _, _ = time_scaling(41)
    screw = ctraj(X0, X1, 41).as_matrix()
    xi = se3_lie.log(np.linalg.inv(X0.as_matrix()) @ X1.as_matrix())
    np.testing.assert_allclose(screw, X0.as_matrix() @ se3_lie.exp(s[:, None] * xi), atol=1e-14)
    line = ctraj(X0, X1, 41, method="decoupled").as_matrix()[:, :3, 3]
    p0, p1 = X0.as_matrix()[:3, 3], X1.as_matrix()[:3, 3]
    np.testing.assert_allclose(line, p0 + s[:, None] * (p1 - p0), atol=1e-15)


def test_decoupled_matches_roboticstoolbox_ctraj(rng):
    X0, X1 = poses(rng)
    ours = ctraj(X0, X1, 30, method="decoupled").as_matrix()
    T = sm.SE3(X0.as_matrix(), check=False).interp(sm.SE3(X1.as_matrix(), check=False), 30)
    # spatialmath interpolates with a linear s; ctraj's default is the quintic: compare at the
    # same path parameter
    s, _, _ = time_scaling(30)
    theirs = sm.SE3(X0.as_matrix(), check=False).interp(sm.SE3(X1.as_matrix(), check=False), s)
    np.testing.assert_allclose(ours, np.array(theirs.A), atol=1e-12)
    assert len(T) == 30


def test_time_scalings_rest_to_rest():
    for scaling in ("quintic", "trapezoidal"):
        s, sd, sdd = time_scaling(np.linspace(0, 3, 301), scaling)
        np.testing.assert_allclose([s[0], s[-1], sd[0], sd[-1]], [0, 1, 0, 0], atol=1e-15)
        assert np.all(np.diff(s) >= 0)
    s, sd, sdd = time_scaling(np.linspace(0, 3, 301))
    np.testing.assert_allclose([sdd[0], sdd[-1]], 0, atol=1e-14)


def test_refusals(rng):
    X0, X1 = poses(rng)
    with pytest.raises(FrameError, match="one pair"):
        ctraj(X0, X1.with_frames("W", "U"), 5)
    with pytest.raises(InputError, match="method="):
        ctraj(X0, X1, 5, method="lerp")
    with pytest.raises(InputError, match="scaling="):
        ctraj(X0, X1, 5, scaling="cubic")
    with pytest.raises(InputError, match="one pose"):
        ctraj(SE3.identity(3), X1, 5)
