"""ENU / NED / AER: frames are labelled SE3s, conversions are their compositions."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from posekit.errors import FrameError, InputError
from posekit.geodesy import (
    WGS84,
    aer_from_enu,
    aer_from_ned,
    ecef_from_enu,
    ecef_from_enu_vector,
    ecef_from_geodetic,
    ecef_from_ned,
    ecef_from_ned_vector,
    enu_frame,
    enu_from_aer,
    enu_from_ecef,
    enu_from_ecef_vector,
    enu_from_geodetic,
    geodetic_from_enu,
    geodetic_from_ned,
    ned_frame,
    ned_from_aer,
    ned_from_ecef,
    ned_from_ecef_vector,
    ned_from_geodetic,
    rotation_ecef_enu,
    rotation_ecef_ned,
)
from posekit.groups import SE3

RNG = np.random.default_rng(42)


def _origins(n):
    return np.stack(
        [
            np.arcsin(RNG.uniform(-1, 1, n)),
            RNG.uniform(-np.pi, np.pi, n),
            RNG.uniform(-1e3, 1e4, n),
        ],
        -1,
    )


def _points_near(llh0, spread=1e5):
    return ecef_from_geodetic(llh0) + RNG.uniform(-spread, spread, llh0.shape)


def test_enu_frame_is_a_labelled_se3_at_the_origin():
    llh0 = _origins(6)
    X_ECEF_ENU = enu_frame(llh0)
    assert isinstance(X_ECEF_ENU, SE3) and X_ECEF_ENU.frames == ("ECEF", "ENU")
    assert X_ECEF_ENU.shape == (6,)
    np.testing.assert_array_equal(X_ECEF_ENU.translation, ecef_from_geodetic(llh0))  # h0 in
    R = X_ECEF_ENU.rotation.as_matrix()
    np.testing.assert_allclose(
        R.swapaxes(-1, -2) @ R, np.broadcast_to(np.eye(3), R.shape), atol=1e-15
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-15)
    assert ned_frame(llh0).frames == ("ECEF", "NED")


def test_up_is_the_ellipsoid_normal_at_the_geodetic_latitude():
    """Pitfall 1 (geocentric latitude for up) and 2 (forgetting h0)."""
    llh0 = _origins(50)
    foot = ecef_from_geodetic(llh0 * [1, 1, 0])
    normal = foot / np.array([WGS84.a**2, WGS84.a**2, WGS84.b**2])
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    np.testing.assert_allclose(rotation_ecef_enu(llh0)[..., :, 2], normal, atol=4e-16)
    above = llh0 + [0, 0, 100.0]
    np.testing.assert_allclose(enu_from_geodetic(above, llh0), [[0, 0, 100.0]] * 50, atol=1e-8)


def test_conversions_are_the_frame_compositions():
    llh0 = _origins(20)
    p = _points_near(llh0)
    X_ECEF_ENU, X_ECEF_NED = enu_frame(llh0), ned_frame(llh0)
    np.testing.assert_allclose(enu_from_ecef(p, llh0), X_ECEF_ENU.inv().apply(p), atol=1e-8)
    np.testing.assert_allclose(ned_from_ecef(p, llh0), X_ECEF_NED.inv().apply(p), atol=1e-8)
    q = RNG.uniform(-1e5, 1e5, (20, 3))
    np.testing.assert_allclose(ecef_from_enu(q, llh0), X_ECEF_ENU.apply(q), atol=1e-8)
    np.testing.assert_allclose(ecef_from_ned(q, llh0), X_ECEF_NED.apply(q), atol=1e-8)
    X_ENU_NED = X_ECEF_ENU.inv() @ X_ECEF_NED  # labels cancel: ("ENU", "NED")
    assert X_ENU_NED.frames == ("ENU", "NED")
    np.testing.assert_allclose(X_ENU_NED.translation, 0.0, atol=1e-8)
    np.testing.assert_allclose(
        X_ENU_NED.rotation.as_matrix(),
        np.broadcast_to([[0, 1, 0], [1, 0, 0], [0, 0, -1]], (20, 3, 3)),
        atol=1e-15,
    )


def test_frames_compose_with_a_vehicle_and_refuse_mismatched_labels():
    X_ECEF_ENU = enu_frame([0.8, 0.1, 50.0])
    X_ENU_body = SE3(np.eye(3), [10.0, 20.0, 1.0], frames=("ENU", "body"))
    X_ECEF_body = X_ECEF_ENU @ X_ENU_body
    assert X_ECEF_body.frames == ("ECEF", "body")
    np.testing.assert_allclose(
        X_ECEF_body.translation, ecef_from_enu([10.0, 20.0, 1.0], [0.8, 0.1, 50.0]), atol=1e-8
    )
    with pytest.raises(FrameError):
        _ = X_ECEF_ENU @ SE3(np.eye(3), [0, 0, 0], frames=("NED", "body"))


def test_ned_is_enu_reordered():
    llh0 = _origins(10)
    p = _points_near(llh0)
    e, n, u = np.moveaxis(enu_from_ecef(p, llh0), -1, 0)
    np.testing.assert_allclose(ned_from_ecef(p, llh0), np.stack([n, e, -u], -1), atol=1e-9)
    R_enu, R_ned = rotation_ecef_enu(llh0), rotation_ecef_ned(llh0)
    np.testing.assert_array_equal(R_ned[..., 0], R_enu[..., 1])
    np.testing.assert_array_equal(R_ned[..., 2], -R_enu[..., 2])


def test_round_trips_and_geodetic_variants():
    llh0 = _origins(30)
    llh = llh0 + RNG.uniform(-0.01, 0.01, (30, 3)) * [1, 1, 1e5]
    enu = enu_from_geodetic(llh, llh0)
    np.testing.assert_allclose(geodetic_from_enu(enu, llh0), llh, rtol=0, atol=1e-8)
    ned = ned_from_geodetic(llh, llh0)
    np.testing.assert_allclose(geodetic_from_ned(ned, llh0), llh, rtol=0, atol=1e-8)
    p = _points_near(llh0)
    np.testing.assert_allclose(ecef_from_enu(enu_from_ecef(p, llh0), llh0), p, rtol=0, atol=1e-8)


def test_vectors_rotate_only():
    llh0 = _origins(10)
    v = RNG.normal(size=(10, 3))
    p0 = ecef_from_geodetic(llh0)
    want = enu_from_ecef(p0 + v, llh0)
    np.testing.assert_allclose(enu_from_ecef_vector(v, llh0), want, atol=1e-8)
    np.testing.assert_allclose(
        ecef_from_enu_vector(enu_from_ecef_vector(v, llh0), llh0), v, atol=1e-15
    )
    np.testing.assert_allclose(
        ecef_from_ned_vector(ned_from_ecef_vector(v, llh0), llh0), v, atol=1e-15
    )
    np.testing.assert_allclose(
        enu_frame(llh0).inv().apply_vectors(v), enu_from_ecef_vector(v, llh0), atol=1e-15
    )


def test_batched_origins_broadcast_and_match_single_calls():
    llh0 = _origins(4)
    p = _points_near(np.broadcast_to(llh0, (3, 4, 3)))
    got = enu_from_ecef(p, llh0)
    assert got.shape == (3, 4, 3)
    for i in range(3):
        for j in range(4):
            np.testing.assert_allclose(got[i, j], enu_from_ecef(p[i, j], llh0[j]), atol=1e-9)
    with pytest.raises(ValueError, match="do not broadcast"):
        enu_from_ecef(np.zeros((5, 3)), llh0)
    with pytest.raises(ValueError, match=r"\(\.\.\., 3\)"):
        enu_from_ecef(np.zeros((5, 2)), llh0)
    for fn in (
        enu_from_ecef_vector,
        ecef_from_enu_vector,
        ned_from_ecef_vector,
        ecef_from_ned_vector,
    ):
        assert fn(np.ones((3, 4, 3)), llh0).shape == (3, 4, 3)
        with pytest.raises(InputError, match=r"vectors of shape \(5, 3\) and origins .* \(4, 3\)"):
            fn(np.zeros((5, 3)), llh0)  # before: numpy's bare ValueError (the review's find)


def test_degree_origins_at_cardinal_points_are_exact():
    R = rotation_ecef_enu([90.0, 0.0, 0.0], degrees=True)
    np.testing.assert_array_equal(R, [[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    R = rotation_ecef_enu([0.0, 90.0, 0.0], degrees=True)
    np.testing.assert_array_equal(R, [[-1, 0, 0], [0, 0, 1], [0, 1, 0]])


def test_aer_conventions():
    enu = np.array(
        [[0, 1, 0], [1, 0, 0], [0, -1, 0], [-1, 0, 0], [0, 0, 5], [1e-9, 1, 0], [-1e-300, 1, 0]]
    )
    before = enu.copy()
    aer = aer_from_enu(enu, degrees=True)
    np.testing.assert_array_equal(enu, before)  # never trimmed or modified in place
    np.testing.assert_allclose(aer[:5, 0], [0, 90, 180, 270, 0])
    np.testing.assert_array_equal(aer[4], [0, 90, 5])  # zenith: azimuth 0 by convention
    assert 0 < aer[5, 0] < 1e-6  # a nanometre east is not trimmed
    assert aer[6, 0] == 0.0 and not np.signbit(aer[6, 0])  # [0, 360): no 360, no -0
    assert np.all((aer[:, 0] >= 0) & (aer[:, 0] < 360))
    rng_aer = np.stack(
        [RNG.uniform(0, 360, 100), RNG.uniform(-90, 90, 100), RNG.uniform(0, 1e7, 100)], -1
    )
    np.testing.assert_allclose(
        aer_from_enu(enu_from_aer(rng_aer, degrees=True), degrees=True), rng_aer, atol=1e-8
    )
    ned = ned_from_aer(rng_aer, degrees=True)
    np.testing.assert_allclose(aer_from_ned(ned, degrees=True), rng_aer, atol=1e-8)
    np.testing.assert_allclose(
        np.degrees(np.arctan2(-ned[:, 2], np.hypot(ned[:, 0], ned[:, 1]))),
        rng_aer[:, 1],
        atol=1e-10,
    )
    np.testing.assert_array_equal(enu_from_aer([90.0, 0.0, 10.0], degrees=True), [10.0, 0.0, 0.0])


def test_nan_propagates_per_point():
    llh0 = _origins(3)
    p = _points_near(llh0)
    p[1, 0] = np.nan
    got = enu_from_ecef(p, llh0)
    assert np.all(np.isnan(got[1])) and np.all(np.isfinite(got[[0, 2]]))


def test_enu_frames_drop_into_a_frame_graph():
    """Two ENU sites and a vehicle: the graph composes ENU_a -> ECEF -> ENU_b -> vehicle."""
    from posekit.frames import FrameGraph

    site_a, site_b = np.array([0.85, 0.2, 100.0]), np.array([0.851, 0.201, 50.0])
    graph = FrameGraph()
    graph.add(enu_frame(site_a).with_frames("ECEF", "ENU_a"))
    graph.add(enu_frame(site_b).with_frames("ECEF", "ENU_b"))
    graph.add(SE3(np.eye(3), [5.0, -3.0, 2.0], frames=("ENU_b", "vehicle")))
    X_a_vehicle = graph.get("ENU_a", "vehicle")
    assert X_a_vehicle.frames == ("ENU_a", "vehicle")
    p_ECEF = ecef_from_enu([5.0, -3.0, 2.0], site_b)
    np.testing.assert_allclose(X_a_vehicle.translation, enu_from_ecef(p_ECEF, site_a), atol=1e-8)


def test_fused_geodetic_to_local_equals_the_two_steps():
    llh0 = _origins(1)[0]
    llh = _origins(40000)  # more than one block
    for fused, local in [(enu_from_geodetic, enu_from_ecef), (ned_from_geodetic, ned_from_ecef)]:
        want = local(ecef_from_geodetic(llh), llh0)
        np.testing.assert_allclose(fused(llh, llh0), want, rtol=0, atol=1e-8)
        np.testing.assert_allclose(fused(llh[7], llh0), want[7], rtol=0, atol=1e-8)
        np.testing.assert_allclose(fused(llh[:5], llh0[None]), want[:5], rtol=0, atol=1e-8)


def _no_warnings(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return fn(*args, **kwargs)


@pytest.mark.parametrize("degrees", [False, True])
def test_non_finite_angles_give_nan_without_warnings(degrees):
    """inf in an origin or an AER angle: NaN out, no RuntimeWarning (sin(inf), fmod(inf))."""
    for bad in ([0.1, np.inf, 0.0], [np.inf, 0.1, 0.0], [0.1, -np.inf, 0.0], [np.nan, 0.1, 0.0]):
        R = _no_warnings(rotation_ecef_enu, bad, degrees=degrees)
        assert R.shape == (3, 3) and np.isnan(R).any()
        assert np.isnan(
            _no_warnings(rotation_ecef_ned, [bad, [0.1, 0.2, 0.0]], degrees=degrees)[0]
        ).any()
        p = _no_warnings(enu_from_ecef, [1e6, 0.0, 0.0], bad, degrees=degrees)
        assert np.isnan(p).all()
        q = _no_warnings(ecef_from_enu, [1.0, 2.0, 3.0], bad, degrees=degrees)
        assert np.isnan(q[:2]).all()  # Z does not depend on the longitude
        assert np.isnan(
            _no_warnings(enu_from_geodetic, [[0.1, 0.2, 0.0]], bad, degrees=degrees)
        ).all()
    for aer in ([np.inf, 0.0, 1.0], [0.0, np.inf, 1.0], [-np.inf, 0.0, 1.0]):
        got = _no_warnings(enu_from_aer, aer, degrees=degrees)
        assert np.isnan(got[:2]).all()
        assert np.isnan(
            _no_warnings(ned_from_aer, [aer, [0.0, 0.0, 1.0]], degrees=degrees)[0, :2]
        ).all()
    big = _no_warnings(enu_from_aer, [[1e20, 0.0, 1.0], [30.0, 0.0, 1.0]], degrees=degrees)
    assert np.isfinite(big).all()  # huge finite angles still reduce (fmod / np.sin)
