"""Shared by the tests of ``R.apply(points)``: the formula written out in numpy with its error
scale, the comparison within the bound, and the sample rotations, points and transforms.

Bound: a three-term dot product in float64 is within ``γ₃ Σ|rᵢ pᵢ|`` (γ₃ = 3u/(1 − 3u), u =
eps/2; Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed., eq. 3.5) of the exact
value whatever the summation order or FMA use, so two correct evaluations differ by at most
``2 γ₃ Σ|rᵢ pᵢ| < 4 eps Σ|rᵢ pᵢ|`` (plus ``|t|`` with a translation: γ₄).
"""

import numpy as np

from posekit.ops import quat

EPS = np.finfo(np.float64).eps


def reference(M, p, translate=False):
    """``R p (+ t)`` written out entry by entry in numpy, and the error scale ``Σ|rᵢ pᵢ| + |t|``."""
    R, P = M[..., :3, :3], p[..., None, :]
    with np.errstate(invalid="ignore", over="ignore"):
        out = R[..., 0] * P[..., 0] + R[..., 1] * P[..., 1] + R[..., 2] * P[..., 2]
        scale = np.abs(R[..., 0] * P[..., 0]) + np.abs(R[..., 1] * P[..., 1])
        scale = scale + np.abs(R[..., 2] * P[..., 2])
        if translate:
            out, scale = out + M[..., :3, 3], scale + np.abs(M[..., :3, 3])
    return out, scale


def assert_close(got, ref, scale):
    """Same shape, same NaN and infinity pattern, finite entries within ``4 eps · scale``."""
    got, ref = np.asarray(got), np.asarray(ref)
    assert got.shape == ref.shape
    assert np.array_equal(np.isnan(got), np.isnan(ref))
    assert np.array_equal(np.isposinf(got), np.isposinf(ref))
    assert np.array_equal(np.isneginf(got), np.isneginf(ref))
    fin = np.isfinite(ref)
    assert np.all(np.abs(got[fin] - ref[fin]) <= 4 * EPS * np.broadcast_to(scale, ref.shape)[fin])


def rotations(rng, n=200):
    R = quat.matrix_from_quat(quat.normalize(rng.standard_normal((n, 4))))
    half = np.array([np.diag(d) for d in ([1, -1, -1], [-1, 1, -1], [-1, -1, 1])], dtype=float)
    return np.concatenate([R, half, np.eye(3)[None]])


def points(rng, n=5000):
    """Points over the float range (1e-300 … 1e300), zeros, NaN and infinities."""
    p = rng.standard_normal((n, 3)) * 10.0 ** rng.integers(-300, 300, (n, 1))
    p[:6] = [[0, 0, 0], [np.nan, 1, 2], [np.inf, 0, 0], [1, -np.inf, 3], [1e-300, 0, 1], [5, 6, 7]]
    return p


def transform(R, t):
    X = np.zeros(R.shape[:-2] + (4, 4))
    X[..., :3, :3], X[..., :3, 3], X[..., 3, 3] = R, t, 1.0
    return X
