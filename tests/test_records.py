"""Result records compare by value: == is one bool (NaN equal in the same place), never
numpy's "truth value of an array ... is ambiguous" ValueError."""

from __future__ import annotations

import pickle
from dataclasses import replace

import numpy as np
import pytest

from gnss_helpers import NAV, OBS
from posekit._record import same_value
from posekit.gnss import read_nav, read_obs, spp
from posekit.kinematics import puma560
from posekit.kinematics.path import ik_path
from posekit.trajectory import ctraj


@pytest.fixture(scope="module")
def gnss():
    return read_obs(OBS), read_nav(NAV)


def test_same_value_rules():
    nan = np.array([1.0, np.nan])
    assert same_value(nan, nan.copy()) and not same_value(nan, np.array([1.0, 2.0]))
    assert not same_value(np.zeros(3), np.zeros((1, 3)))  # shapes differ
    assert same_value(np.array(["a", ""]), np.array(["a", ""]))  # strings: no NaN rule
    assert same_value({"C1": nan}, {"C1": nan.copy()}) and not same_value({"C1": nan}, {"P1": nan})
    assert same_value((1, nan), (1, nan.copy())) and not same_value((1,), [1])
    assert same_value(float("nan"), np.float64("nan")) and not same_value(1.0, 2.0)
    assert same_value(-0.0, 0.0) and same_value(np.array([-0.0]), np.array([0.0]))


def test_a_path_result_equals_its_recomputation_and_differs_from_another():
    robot = puma560()
    X = ctraj(robot.fk(np.radians([0, -40, 60, 10, 30, 45])),
              robot.fk(np.radians([20, -60, 100, -30, 60, -45])), 21)  # fmt: skip
    a, b = ik_path(robot, X), ik_path(robot, X)
    assert (~a.success).any()  # NaN rows in q: still equal to itself
    assert a == b
    assert (a != b) is False
    c = replace(a, q=np.where(np.isnan(a.q), a.q, a.q + 1e-12))
    assert a != c
    assert a != "not a result"
    with pytest.raises(TypeError):
        hash(a)
    assert pickle.loads(pickle.dumps(a)) == a


def test_gnss_records_compare_by_value(gnss):
    obs, nav = gnss
    assert read_obs(OBS) == obs and read_nav(NAV) == nav  # nested header, dict of arrays
    first = replace(obs, tow=obs.tow + 1.0)
    assert first != obs
    r1 = spp(obs, nav)
    r2 = spp(obs, nav)
    assert r1 == r2
    assert r1 != spp(obs, nav, elevation_mask=np.radians(15.0))


def test_a_joint_trajectory_compares_by_value():
    from posekit.trajectory import jtraj

    a = jtraj([0.0, 1.0], [1.0, -1.0], 11)
    assert a == jtraj([0.0, 1.0], [1.0, -1.0], 11)
    assert a != jtraj([0.0, 1.0], [1.0, -1.0], 12)  # other shapes: not equal, no error
    assert a != jtraj([0.0, 1.0], [1.0, -0.5], 11)


def test_ik_results_compare_by_value():
    from posekit.kinematics import robots

    puma, ur5 = puma560(), robots.ur5()
    X = puma.fk(np.radians([[20, -40, 60, 10, 30, 45], [0, 0, 90, 0, 0, 0]]))
    assert puma.ik(X) == puma.ik(X) and puma.ik(X) != puma.ik(X[:1])
    Y = ur5.fk(np.radians([10, -80, 70, -60, -90, 20]))
    assert ur5.ik(Y) == ur5.ik(Y) and ur5.ik(Y) != puma.ik(X[0])  # another type: not equal
    a = puma.ik_numeric(X, rng=0)
    assert a == puma.ik_numeric(X, rng=0)
    assert a != puma.ik_numeric(X, rng=0, tol=1e-9)  # tol is a field too


def test_a_refused_matrix_is_named_at_index_3000_not_a_tuple():
    # NotARotationError wrote "at index (3000,)" where every other refusal writes "at index 3000"
    import posekit as pk

    M = np.tile(np.eye(3), (5000, 1, 1))
    M[3000] *= 2.0
    with pytest.raises(pk.errors.NotARotationError, match=r"\) at index 3000, got") as info:
        pk.SO3.from_matrix(M)
    assert info.value.index == (3000,)
