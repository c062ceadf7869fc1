"""The compiled geodesy kernels (posekit[fast], numba) against the numpy block kernels: equal to
8 ulp of each point's magnitude on seeded random samples from Earth's centre to beyond
geostationary height, and on the edge cases: poles, λ = ±180°, the equatorial plane, the central
region, the far field, huge angles, NaN/inf, refused latitudes. The points the lean compiled
formula leaves out go to the numpy path: tested through the API.

Why 8 ulp (bit for bit on an AVX2 CPU): a batch under ``HYBRID_AT`` points runs all compiled,
with libm's tan, cbrt and atan2 (as the one-point path); a larger one runs the same compiled
passes with numpy's ufuncs for those calls, as the numpy path does. numpy calls libm too,
except on x86 CPUs with AVX-512, where its float64 tan, cbrt, arctan2 are SVML kernels,
within 1 ulp of the correctly rounded value (2 for cbrt: numpy's umath-validation-set-*.csv),
as glibc's are. Through the half-angle tangent and the
Bowring/atan2 chain that grows to 6 ulp of |p| (3.5 of the angles' 180°) when each numpy
result is moved by 1 ulp (tests/simd_sim.py, seeds 0 and 1).

numba is installed by ``make test`` (requirements/test.txt): these tests run, never skip.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fast_helpers import both, compiled_kernels
from posekit import _fast
from posekit.errors import LatitudeError
from posekit.geodesy import (
    WGS84,
    Ellipsoid,
    aer_from_ecef,
    aer_from_geodetic,
    ecef_from_enu,
    ecef_from_geodetic,
    ecef_from_ned,
    enu_from_ecef,
    enu_from_geodetic,
    geodetic_from_ecef,
    ned_from_ecef,
    ned_from_geodetic,
)
from posekit.geodesy.ellipsoid import SPHERE

PROLATE = Ellipsoid.from_axes(6356752.0, 6378137.0, "prolate test body")


compiled = compiled_kernels(
    "ecef_from_geodetic", "geodetic_from_ecef", "local_from_geodetic", "rotate_offset"
)


def assert_ulp(ref, got, scale, n=8.0):
    """Same NaNs and infinities; elsewhere |got − ref| ≤ n ulp of ``scale`` (per point)."""
    assert ref.shape == got.shape
    assert np.array_equal(np.isnan(ref), np.isnan(got))
    fin = np.isfinite(ref)
    assert np.array_equal(fin, np.isfinite(got))
    unit = np.spacing(np.broadcast_to(np.abs(scale), ref.shape))
    ulps = np.abs(got[fin] - ref[fin]) / unit[fin]
    assert np.all(ulps <= n), f"{ulps.max():.3g} ulp > {n}"
    assert np.array_equal(ref[~fin & ~np.isnan(ref)], got[~fin & ~np.isnan(ref)])


def _norm(xyz):
    """Per-point |xyz| without overflow (inf and NaN count as 0)."""
    finite = np.where(np.isfinite(xyz), xyz, 0.0) / 1e100
    return np.linalg.norm(finite, axis=-1, keepdims=True) * 1e100


def geodetic_points(rng, degrees: bool) -> np.ndarray:
    """Random points from h = -6e6 m (near the centre) to 3.6e7 m (geostationary) and the
    curated ones: poles, the antimeridian, signed zeros, huge angles, NaN, inf."""
    n = 20000
    lat = rng.uniform(-90, 90, n)
    lon = rng.uniform(-540, 540, n)
    h = np.concatenate([rng.uniform(-6e6, 3.6e7, n - 2000), rng.uniform(-100, 1e4, 2000)])
    curated = [[90, 0, 0], [-90, 180, 0], [0, 180, 0], [0, -180, 0], [-0.0, -0.0, 0],
               [45, 90, -6e6], [45, -90, 3.6e7], [90, 1e13, 10], [1e-300, 1e-300, 0],
               [30, 1e15, 0], [30, 1e200, 1], [np.nan, 0, 0], [0, np.inf, 0], [0, 0, np.inf],
               [10, 20, np.nan]]  # fmt: skip
    g = np.concatenate([np.stack([lat, lon, h], -1), np.array(curated, dtype=float)])
    if not degrees:
        g[:, :2] = np.deg2rad(g[:, :2])
    return g


@pytest.mark.parametrize("degrees", [True, False])
def test_ecef_from_geodetic_compiled_equals_numpy(rng, degrees):
    g = geodetic_points(rng, degrees)
    before = g.copy()
    ref, got = both(ecef_from_geodetic, g, degrees=degrees)
    assert np.array_equal(g, before, equal_nan=True)  # inputs untouched
    assert_ulp(ref, got, _norm(ref))
    # the compiled loop serves every point but those with huge (beyond 1e14° or 1e5 rad) or
    # non-finite angles (the numpy path then reduces them with fmod or np.sin / np.cos)
    _, left = _fast.kernel("ecef_from_geodetic")(g, WGS84.a, WGS84.e2, WGS84.e2m, degrees)
    huge = [9, 10, 11, 12] if degrees else [7, 9, 10, 11, 12]
    assert left is not None and np.flatnonzero(left).tolist() == [20000 + i for i in huge]
    # the poles and λ = ±90°, ±180° in degrees: exact zeros stay exact on both paths
    if degrees:
        pole = ecef_from_geodetic(np.tile([90.0, 0.0, 0.0], (3000, 1)), degrees=True)
        assert (pole[:, :2] == 0).all() and pole[0, 2] == pytest.approx(WGS84.b, abs=1e-9)
    ref, got = both(ecef_from_geodetic, g[:4200].reshape(6, 700, 3), degrees=degrees)
    assert got.shape == (6, 700, 3)
    assert_ulp(ref, got, _norm(ref))


def test_ecef_from_geodetic_refuses_a_latitude_beyond_90_on_both_paths(rng):
    g = geodetic_points(rng, True)[:5000]
    g[1234, 0], g[2000, 0] = 90.5, -91.0  # the first one is named
    for enabled in (False, True):
        (_fast.enable if enabled else _fast.disable)()
        with pytest.raises(LatitudeError, match=r"got 90\.5"):
            ecef_from_geodetic(g, degrees=True)
    _fast.enable()


@pytest.mark.parametrize("fn", [enu_from_geodetic, ned_from_geodetic])
def test_local_frames_of_one_origin_in_the_compiled_pass(rng, fn):
    """ENU/NED of one origin run inside the compiled forward loop (``local_from_geodetic``):
    the points it leaves out (NaN, inf, huge angles) on lane and batch edges come back from the
    numpy path; a refused latitude is refused on both paths with the same message."""
    from posekit._fast._geodesy import _LANES

    n = 2 * _LANES + 3
    g = np.stack(
        [rng.uniform(-89, 89, n), rng.uniform(-180, 180, n), rng.uniform(-1e3, 4e7, n)], -1
    )
    edges = [0, _LANES - 1, _LANES, n - 1]
    g[edges, 1] = [np.nan, 1e20, np.inf, 1e15]
    g0 = np.array([-33.9, 151.2, 40.0])
    ref, got = both(fn, g, g0, degrees=True)
    scale = np.linalg.norm(ref, axis=-1, keepdims=True) + np.linalg.norm(
        ecef_from_geodetic(g0, degrees=True)
    )
    assert_ulp(ref, got, scale, n=4)
    assert np.isnan(got[[0, _LANES]]).all() and np.isfinite(np.delete(got, [0, _LANES], 0)).all()
    # the reference: R_ECEF_Lᵀ (p − p0) written out from the ECEF points
    p = ecef_from_geodetic(g, degrees=True) - ecef_from_geodetic(g0, degrees=True)
    lat, lon = np.radians(g0[:2])
    e = [-np.sin(lon), np.cos(lon), 0.0]
    nn = [-np.sin(lat) * np.cos(lon), -np.sin(lat) * np.sin(lon), np.cos(lat)]
    u = [np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)]
    rows = [e, nn, u] if fn is enu_from_geodetic else [nn, e, [-c for c in u]]
    fin = np.isfinite(got).all(-1)
    assert np.allclose(got[fin], p[fin] @ np.array(rows).T, rtol=0, atol=1e-15 * 5e7)
    g[5, 0] = 90.25
    for enabled in (False, True):
        (_fast.enable if enabled else _fast.disable)()
        with pytest.raises(LatitudeError, match=r"got 90\.25"):
            fn(g, g0, degrees=True)
    _fast.enable()


@pytest.mark.parametrize("fn", [enu_from_ecef, ned_from_ecef, aer_from_ecef])
def test_local_frames_of_ecef_points_in_one_compiled_loop(rng, fn):
    """ECEF points to ENU/NED/AER of one origin: ``R_ECEF_Lᵀ (p − p0)`` in one compiled loop
    (``rotate_offset``) against the numpy path (the difference, then BLAS): 4 ulp of
    ``|p| + |p0|``; NaN and inf rows stay NaN; batch shapes kept; the round trip closes."""
    g = geodetic_points(rng, True)[:4000]
    g[:, 2] = rng.uniform(-1e3, 3.6e7, g.shape[0])
    p = ecef_from_geodetic(g, degrees=True).reshape(8, 500, 3)
    p[0, :3] = [[np.nan, 0, 0], [np.inf, 1, 1], [0, 0, 0]]
    g0 = np.array([35.7, 139.8, 30.0])
    ref, got = both(fn, p, g0, degrees=True)
    assert got.shape == (8, 500, 3)
    p0 = np.linalg.norm(ecef_from_geodetic(g0, degrees=True))
    if fn is aer_from_ecef:
        fin = np.isfinite(ref[..., 2])
        assert_ulp(ref[fin][:, :2], got[fin][:, :2], 360.0, n=4)
        assert_ulp(ref[..., 2:], got[..., 2:], ref[..., 2:] + p0, n=4)
        return
    assert_ulp(ref, got, _norm(ref) + p0, n=4)
    assert np.isnan(got[0, 0]).all() and not np.isfinite(got[0, 1]).any()  # NaN; inf · R
    assert np.isfinite(got.reshape(-1, 3)[2:]).all()
    back = (ecef_from_enu if fn is enu_from_ecef else ecef_from_ned)(got, g0, degrees=True)
    fin = np.isfinite(p).all(-1)
    assert np.allclose(back[fin], p[fin], rtol=0, atol=1e-15 * 9e7)


def ecef_points(rng) -> np.ndarray:
    """Surface to geostationary, the central region (|r| < 43 km), the axis, the equatorial plane
    inside the evolute, the centre with ±0, the far field and overflowing squares, NaN/inf."""
    g = geodetic_points(rng, True)[:20000]
    xyz = ecef_from_geodetic(g, degrees=True)
    centre = rng.standard_normal((500, 3)) * 2e4
    curated = [[0, 0, 0], [0, 0, -0.0], [1e3, 0, 0], [0, -0.0, 6356752.314245],
               [0, 0, -6356752.314245], [-6378137.0, -0.0, 0], [6378137.0, 0, 1e-300],
               [1e-300, 0, 0], [3e23, 4e23, 1e23], [1e200, 1e200, 1e200], [np.inf, 0, 0],
               [0, 0, -np.inf], [np.nan, 1, 1], [4.2e7, 0, 0]]  # fmt: skip
    return np.concatenate([xyz, centre, np.array(curated, dtype=float)])


@pytest.mark.parametrize("degrees", [True, False])
def test_geodetic_from_ecef_compiled_equals_numpy(rng, degrees):
    xyz = ecef_points(rng)
    before = xyz.copy()
    ref, got = both(geodetic_from_ecef, xyz, degrees=degrees)
    assert np.array_equal(xyz, before, equal_nan=True)
    ang = 180.0 if degrees else math.pi
    kern = _fast.kernel("geodetic_from_ecef")
    _, left = kern(xyz, WGS84.a, WGS84.e2, WGS84.e2m, 4 * WGS84.e2**2 / WGS84.e2m, 1.0, False)
    assert left is not None and left[:20000].sum() < 10  # all but the central region, the far field
    assert_ulp(ref[:, :2], got[:, :2], ang)  # lat, lon: 8 ulp of 180° (π)
    r = _norm(xyz)[:, 0]
    assert_ulp(ref[:, 2], got[:, 2], np.maximum(r, WGS84.a))  # h: 8 ulp of max(r, a)
    # the centre: φ follows the sign of Z (±0), h = -b, on the compiled call as on numpy's
    assert got[-14 + 0, 0] == ang / 2 and got[-14 + 1, 0] == -ang / 2
    assert got[-14, 2] == pytest.approx(-WGS84.b, abs=1e-6)
    ref, got = both(geodetic_from_ecef, xyz[:9000].reshape(3, 3000, 3), degrees=degrees)
    assert got.shape == (3, 3000, 3)
    assert_ulp(ref[..., :2], got[..., :2], ang)


@pytest.mark.parametrize("ell", [SPHERE, PROLATE], ids=["sphere", "prolate"])
def test_other_ellipsoids_agree_and_round_trip(rng, ell):
    g = geodetic_points(rng, True)[:19985]  # finite points only
    g[:, 2] = rng.uniform(-1e4, 1e5, g.shape[0])
    g[:, 1] = np.clip(g[:, 1], -180, 180)
    ref, got = both(ecef_from_geodetic, g, ellipsoid=ell, degrees=True)
    assert_ulp(ref, got, _norm(ref))
    ref, back = both(geodetic_from_ecef, got, ellipsoid=ell, degrees=True)
    assert_ulp(ref[:, :2], back[:, :2], 180.0)
    ok = np.abs(g[:, 0]) < 89.9  # longitude is free at the poles
    assert np.allclose(back[ok, 1], g[ok, 1], atol=1e-9)
    assert np.allclose(back[:, 0], g[:, 0], atol=1e-9)
    assert np.allclose(back[:, 2], g[:, 2], atol=1e-6)


def test_round_trip_with_the_compiled_kernels_reaches_round_off(rng):
    g = geodetic_points(rng, True)[:18000]
    g[:, 1] = np.clip(g[:, 1], -180, 180)
    g[:, 2] = rng.uniform(-5e3, 3.6e7, g.shape[0])
    back = geodetic_from_ecef(ecef_from_geodetic(g, degrees=True), degrees=True)
    ok = np.abs(g[:, 0]) < 89.99
    assert np.max(np.abs(back[:, 0] - g[:, 0])) < 1e-12
    assert np.max(np.abs(back[ok, 1] - g[ok, 1])) < 1e-11
    assert np.max(np.abs(back[:, 2] - g[:, 2]) / np.maximum(1.0, np.abs(g[:, 2]))) < 1e-8


@pytest.mark.parametrize("fn", [enu_from_geodetic, ned_from_geodetic, aer_from_geodetic])
def test_local_frames_on_the_compiled_forward_equal_numpy(rng, fn):
    g = geodetic_points(rng, True)[:19985]
    g[:, 2] = rng.uniform(-1e3, 3.6e7, g.shape[0])
    g0 = np.array([48.1, 11.6, 520.0])
    ref, got = both(fn, g, g0, degrees=True)
    p0 = np.linalg.norm(ecef_from_geodetic(g0, degrees=True))
    if fn is aer_from_geodetic:
        # angles from nearly equal vectors: 9.5 ulp (26) with numpy's atan2 and tan moved by
        # 1 (2) ulp: the direction of a short ENU difference amplifies its inputs' last bits
        assert_ulp(ref[:, :2], got[:, :2], 360.0, n=32)
        assert_ulp(ref[:, 2:], got[:, 2:], ref[:, 2:] + p0, n=4)  # the range: as ENU below
    else:  # the compiled loop sums R's rows in order, numpy's BLAS product may fuse (fma)
        scale = np.linalg.norm(ref, axis=-1, keepdims=True) + p0
        assert_ulp(ref, got, scale, n=4)  # p − p0 cancels: ulp of |p| + |p0|


@pytest.mark.parametrize("ell", [WGS84, SPHERE, PROLATE], ids=["wgs84", "sphere", "prolate"])
def test_one_point_is_its_compiled_batch_row_bit_for_bit(rng, ell):
    """The single-point path runs the all-compiled loop's formula as Python (libm's cbrt and
    atan2): the same bits as its row of a batch under ``HYBRID_AT`` points. A larger batch
    takes numpy's vectorised library calls between the same passes (SVML on AVX-512): within
    8 ulp, as the numpy path (the module docstring)."""
    from posekit._fast._geodesy import HYBRID_AT

    g = geodetic_points(rng, True)[:3000]
    g[:, 2] = rng.uniform(-1e4, 3.6e7, g.shape[0])
    xyz = ecef_from_geodetic(g, ellipsoid=ell, degrees=True)
    small = geodetic_from_ecef(xyz[: HYBRID_AT - 1], ellipsoid=ell, degrees=True)
    large = geodetic_from_ecef(xyz, ellipsoid=ell, degrees=True)
    for i in range(0, 3000, 97):
        one = geodetic_from_ecef(xyz[i], ellipsoid=ell, degrees=True)
        if i < HYBRID_AT - 1:
            assert np.array_equal(one, small[i])
        assert_ulp(one[:2], large[i, :2], 180.0)
        assert_ulp(one[2:], large[i, 2:], max(np.linalg.norm(xyz[i]), ell.a))


@pytest.mark.parametrize(
    "fn", [enu_from_ecef, ned_from_ecef, aer_from_ecef, ecef_from_enu, ecef_from_ned]
)
def test_one_local_point_is_its_compiled_batch_row_bit_for_bit(rng, fn):
    """One point and one origin (ECEF to local, and back) run in Python floats with the
    batch's entries of R and the compiled loop's sums: the same bits as its row of the batch
    (AER's angles: within 2 ulp, numpy's atan2 may be a SIMD one in a batch); the numpy path
    (BLAS) within 4 ulp of |p| + |p0|. A refused or non-finite origin takes the array path."""
    g = geodetic_points(rng, True)[:600]
    g[:, 2] = rng.uniform(-1e3, 3.6e7, g.shape[0])
    p = ecef_from_geodetic(g, degrees=True)
    if fn in (ecef_from_enu, ecef_from_ned):  # local points: up to 4e7 m from the origin
        p = rng.uniform(-4e7, 4e7, p.shape)
    p[:3] = [[np.nan, 0, 0], [np.inf, 1, 1], [0, 0, 0]]
    for g0 in (np.array([-12.5, -77.0, 150.0]), np.array([90.0, 0.0, 0.0])):
        batch = fn(p, g0, degrees=True)
        one = np.array([fn(x, g0, degrees=True) for x in p])
        if fn is aer_from_ecef:
            assert_ulp(batch[:, :2], one[:, :2], 360.0, n=2)
            assert np.array_equal(one[:, 2], batch[:, 2], equal_nan=True)
        else:
            assert np.array_equal(one, batch, equal_nan=True)
        if fn is not aer_from_ecef:
            _fast.disable()
            try:
                ref = fn(p, g0, degrees=True)
            finally:
                _fast.enable()
            scale = _norm(ref) + np.linalg.norm(ecef_from_geodetic(g0, degrees=True))
            assert_ulp(ref, one, scale, n=4)  # BLAS may fuse (fma): measured 1 ulp here
    assert np.isnan(fn(p[5], [np.nan, 0.0, 0.0])).all()
    with pytest.raises(LatitudeError, match="got 91"):
        fn(p[5], [91.0, 0.0, 0.0], degrees=True)


@pytest.mark.parametrize("degrees", [True, False])
@pytest.mark.parametrize("passes", ["compiled", "hybrid"])
def test_left_out_points_at_the_pass_block_edges(rng, degrees, passes):
    """The compiled loops run in passes over blocks of ``_LANES`` points (a batch under
    ``HYBRID_AT``), and from ``HYBRID_AT`` points over blocks of ``_BLOCK`` points with numpy's
    library calls between them: left-out points (NaN, inf, huge angles, the centre, the far
    field) on the first and last row of blocks and of the batch; every other row equals the
    numpy path to 8 ulp (bit for bit where numpy's tan is libm's: not on AVX-512, see the
    module docstring)."""
    from posekit._fast._geodesy import _BLOCK, _LANES, HYBRID_AT

    b = _LANES if passes == "compiled" else _BLOCK
    n = 3 * b + 5
    assert (n < HYBRID_AT) == (passes == "compiled")
    edges = [0, b - 1, b, 2 * b + 1, n - 1]
    unit = 180.0 if degrees else math.pi
    g = np.stack(
        [rng.uniform(-0.5, 0.5, n) * unit, rng.uniform(-1, 1, n) * unit, rng.uniform(-1e4, 4e7, n)],
        -1,
    )
    g[edges, 1] = [np.nan, np.inf, 1e20, -np.inf, np.nan]
    ref_f, got_f = both(ecef_from_geodetic, g, degrees=degrees)
    assert_ulp(ref_f, got_f, _norm(ref_f))
    nan_rows = [0, b - 1, 2 * b + 1, n - 1]  # 1e20 is reduced on the numpy path
    assert np.isnan(got_f[nan_rows, :2]).all() and np.isfinite(got_f[b]).all()  # Z: lat, h
    assert np.isfinite(np.delete(got_f, edges, 0)).all()
    xyz = ecef_from_geodetic(np.stack([g[:, 0], np.full(n, 0.1), g[:, 2]], -1), degrees=degrees)
    xyz[edges] = [
        [0.0, 0.0, 0.0],
        [np.nan, 1.0, 1.0],
        [1e3, -2e3, 5e2],
        [1e170, 0, 0],
        [np.inf] * 3,
    ]
    ref_i, got_i = both(geodetic_from_ecef, xyz, degrees=degrees)
    assert_ulp(ref_i[:, :2], got_i[:, :2], unit)
    assert_ulp(ref_i[:, 2], got_i[:, 2], np.maximum(_norm(xyz)[:, 0], WGS84.a))
    assert np.isfinite(got_i[[0, b, 2 * b + 1]]).all()  # centre, near centre, far
    assert np.isnan(got_i[b - 1]).all() and np.isinf(got_i[n - 1, 2])
    assert np.isfinite(np.delete(got_i, edges, 0)).all()
