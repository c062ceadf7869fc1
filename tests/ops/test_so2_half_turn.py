"""An exact half turn in the plane has one angle, +π, whatever the signs of its zeros
(docs/conventions.md: SO2/SE2 angles in (−π, π]; "conventions never depend on a zero's sign").
Before, ``[[-1, 0], [-0, -1]]`` gave −π and ``[[-1, -0], [0, -1]]`` +π: atan2 of the signed
zero ``r10 − r01``."""

from __future__ import annotations

import itertools

import numpy as np

import posekit as pk
from posekit.ops import so2


def _half_turns() -> np.ndarray:
    """The four spellings of R(π) with signed zeros off the diagonal, ``(4, 2, 2)``."""
    return np.array([[[-1.0, a], [b, -1.0]] for a, b in itertools.product([0.0, -0.0], repeat=2)])


def test_angle_of_an_exact_half_turn_is_plus_pi_for_every_zero_sign():
    angles = so2.angle_from_matrix(_half_turns())
    assert np.all(angles == np.pi), angles


def test_so2_and_se2_log_of_an_exact_half_turn():
    R = _half_turns()
    assert np.all(pk.SO2.from_matrix(R).log() == np.pi)
    X = np.tile(np.eye(3), (4, 1, 1))
    X[:, :2, :2] = R
    X[:, :2, 2] = [1.0, 2.0]
    xi = pk.SE2.from_matrix(X).log()
    assert np.all(xi[:, 0] == np.pi)
    np.testing.assert_allclose(pk.SE2.exp(xi).as_matrix(), X, atol=1e-15)


def test_the_zero_rotation_angle_is_plus_zero_and_nan_stays_nan():
    eye = np.array([[[1.0, a], [b, 1.0]] for a, b in itertools.product([0.0, -0.0], repeat=2)])
    angles = so2.angle_from_matrix(eye)
    assert np.all(angles == 0.0) and not np.any(np.signbit(angles))
    assert np.isnan(so2.angle_from_matrix(np.full((2, 2), np.nan)))


def test_other_angles_unchanged():
    theta = np.random.default_rng(7).uniform(-np.pi, np.pi, 1000)
    R = so2.matrix_from_angle(theta)
    want = np.arctan2(R[..., 1, 0] - R[..., 0, 1], R[..., 0, 0] + R[..., 1, 1])
    np.testing.assert_array_equal(so2.angle_from_matrix(R), want)
