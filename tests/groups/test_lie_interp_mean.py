"""Screw interpolation (batched over poses and t, the t rules of `interpolate`) and the
geodesic (Karcher) mean of SO3 / SE3 (convergence reported, weights and axes as in mean())."""

import numpy as np
import pytest

from lie_groups import BY_NAME
from posekit import SE2, SE3, SO2, SO3, FrameError, InputError
from posekit.groups import GeodesicMean

CLASSES = [SO2, SE2, SO3, SE3]
IDS = [c.__name__ for c in CLASSES]


def elements(cls, rng, shape, max_angle=0.999 * np.pi):
    return cls.exp(BY_NAME[cls.__name__].sample(rng, shape, max_angle))


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_screw_is_the_geodesic_formula_batched_over_poses_and_t(cls, rng):
    X0, X1 = elements(cls, rng, (3,)), elements(cls, rng, (3,))
    t = np.linspace(0.0, 1.0, 5)[:, None]  # every t on every pose
    S = X0.interpolate(X1, t, method="screw")
    assert S.shape == (5, 3)
    D = (X0.inv() @ X1).log()
    want = X0.as_matrix() @ cls.exp(t[..., None] * D).as_matrix()
    np.testing.assert_allclose(S.as_matrix(), want, atol=1e-14)
    row = X0[1].interpolate(X1[1], 0.75, method="screw")  # one element = the batch row
    np.testing.assert_allclose(row.as_matrix(), S[3, 1].as_matrix(), atol=1e-14)
    assert S[0].allclose(X0, atol=1e-15) and S[-1].allclose(X1, atol=1e-14)
    if cls in (SO2, SO3):  # rotations: screw = slerp
        np.testing.assert_allclose(S.as_matrix(), X0.slerp(X1, t).as_matrix(), atol=1e-14)


@pytest.mark.parametrize("cls", [SE2, SE3], ids=["SE2", "SE3"])
def test_screw_t_rules_nan_and_labels(cls, rng):
    X0 = elements(cls, rng, ()).with_frames("W", "A")
    X1 = elements(cls, rng, ()).with_frames("W", "A")
    with pytest.raises(InputError, match="extrapolate"):
        X0.interpolate(X1, 1.5, method="screw")
    E = X0.interpolate(X1, 2.0, method="screw", extrapolate=True)
    assert E.allclose(X1 @ X0.inv() @ X1, atol=1e-12)  # two steps of the same screw
    assert np.isnan(X0.interpolate(X1, np.nan, method="screw").as_matrix()).all()
    assert X0.interpolate(X1, 0.5, method="screw").frames == ("W", "A")
    with pytest.raises(FrameError):
        X0.interpolate(X1.with_frames("V", "A"), 0.5, method="screw")
    with pytest.raises(InputError, match="'screw'"):
        X0.interpolate(X1, 0.5, method="sclerp")


def test_screw_moves_the_origin_on_a_helix_decoupled_on_a_line():
    X0 = SE3.identity()
    X1 = SE3.exp([0.0, 0.0, np.pi / 2, 1.0, 0.0, 0.5])  # a quarter turn about z, rising 0.5
    t = np.linspace(0, 1, 9)
    p = X0.interpolate(X1, t, method="screw").translation
    q = X0.interpolate(X1, t, method="decoupled").translation
    # screw: constant height rate and constant distance from the screw axis (a helix); the
    # axis passes through ω × v / |ω|² = (0, 1/θ, 0) (Modern Robotics §3.3.2), θ = π/2
    np.testing.assert_allclose(np.diff(p[:, 2]), 0.5 / 8, atol=1e-15)
    dist = np.linalg.norm(p[:, :2] - [0.0, 2 / np.pi], axis=-1)
    np.testing.assert_allclose(dist, dist[0], atol=1e-14)
    # decoupled: the straight chord between the end points
    np.testing.assert_allclose(q, t[:, None] * X1.translation, atol=1e-15)


@pytest.mark.parametrize("cls", [SO3, SE3], ids=["SO3", "SE3"])
def test_geodesic_mean_is_a_fixed_point_of_minus_and_reports_convergence(cls, rng):
    centre = elements(cls, rng, ())
    k = cls._dof
    X = centre.plus(0.4 * rng.standard_normal((40, k)))
    w = rng.uniform(0.1, 2.0, 40)
    r = X.geodesic_mean(weights=w)
    assert isinstance(r, GeodesicMean) and r.converged and 1 <= r.iterations < 50
    assert r.step <= 1e-12
    np.testing.assert_allclose(np.einsum("i,ik->k", w, X.minus(r.mean)), 0.0, atol=1e-12)
    # one element: itself; equal weights = no weights; invariance under left/right shifts
    assert X[:1].geodesic_mean().mean.allclose(X[0], atol=1e-14)
    G = elements(cls, rng, ())
    shifted = (G @ X @ G.inv()).geodesic_mean(weights=w).mean
    assert shifted.allclose(G @ r.mean @ G.inv(), atol=1e-12)
    np.testing.assert_allclose(X.geodesic_mean(np.ones(40)).mean.as_matrix(),
                               X.geodesic_mean().mean.as_matrix(), atol=1e-14)  # fmt: skip


@pytest.mark.parametrize("cls", [SO3, SE3], ids=["SO3", "SE3"])
def test_geodesic_mean_over_axes_equals_the_rows(cls, rng):
    X = elements(cls, rng, (1,)).plus(0.3 * rng.standard_normal((3, 7, cls._dof)))
    r = X.geodesic_mean(axis=1)
    assert r.mean.shape == (3,)
    for i in range(3):
        assert r.mean[i].allclose(X[i].geodesic_mean().mean, atol=1e-13)
    r0 = X.geodesic_mean(axis=0)
    assert r0.mean.shape == (7,)
    assert r0.mean[2].allclose(X[:, 2].geodesic_mean().mean, atol=1e-13)


def test_geodesic_mean_is_not_the_chordal_mean_when_spread():
    """Rotations about one axis: the geodesic mean is the arithmetic mean of the angles (the
    group is abelian there), the chordal mean is the angle of the mean unit vector."""
    angles = np.array([0.0, 0.0, 2.4])
    R = SO3.rz(angles)
    g = R.geodesic_mean().mean.as_rotvec()
    np.testing.assert_allclose(g, [0, 0, 0.8], atol=1e-13)
    c = R.mean().as_rotvec()  # chordal: atan2(sin 2.4, 2 + cos 2.4)
    np.testing.assert_allclose(c, [0, 0, np.arctan2(np.sin(2.4), 2 + np.cos(2.4))], atol=1e-13)
    assert abs(c[2] - 0.8) > 0.1


def test_geodesic_mean_bad_input_and_bounded_iterations(rng):
    X = SO3.random(10, rng=rng)
    with pytest.raises(InputError, match="non-negative"):
        X.geodesic_mean(weights=-np.ones(10))
    with pytest.raises(InputError, match="broadcast"):
        X.geodesic_mean(weights=np.ones(3))
    with pytest.raises(InputError, match="max_iterations"):
        X.geodesic_mean(max_iterations=-1)
    r = X.geodesic_mean(max_iterations=1, tol=0.0)  # Haar-random: not converged in one step
    assert r.iterations == 1 and not r.converged and r.step > 0
    Y = SE3.random(4, rng=rng).as_matrix()
    Y[2] = np.nan
    m = SE3.from_matrix(Y).geodesic_mean()
    assert np.isnan(m.mean.as_matrix()).all()  # NaN in, NaN out


def test_screw_results_stay_valid_elements_after_long_chains(rng):
    steps = SE3.exp(0.3 * rng.standard_normal((400, 6)))
    X0 = SE3.identity()
    for s in steps:  # a long product: the drift bookkeeping re-orthonormalises on the way
        X0 = X0 @ s
    S = X0.interpolate(X0 @ steps[0], np.linspace(0, 1, 50), method="screw")
    for _ in range(3):
        S = S @ S  # and the results keep being tracked through further products
    R = S.rotation.as_matrix()
    err = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max()
    assert err <= 1e-13, err
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-13)
