"""Large compiled kinematics batches in parts on idle cores (``posekit._fast._shared.in_parts``:
Python threads, each part the serial ``nogil`` loop) give the serial loop's bits — FK, the
three Jacobian frames and the Puma and UR closed forms, at sizes around the part boundaries,
with unreachable, singular and NaN targets — and split only where they should: never with
``POSEKIT_THREADS=1``, off the main thread, on a busy machine or below two parts; every row is
done exactly once, and an exception in any part is raised after all parts have ended.

numba is installed by ``make test`` (requirements/test.txt): these tests run, never skip.
"""

import threading

import numpy as np
import pytest

import posekit as pk
from fast_helpers import compiled_kernels
from posekit import _cores
from posekit._fast import _chain, _shared
from posekit.kinematics import _closed_dispatch, robots

compiled = compiled_kernels("chain_fk", "closed_form", "in_parts")


@pytest.fixture()
def idle(monkeypatch):
    """Two idle cores, whatever the load of the machine running the tests."""
    monkeypatch.setattr(_cores, "_IDLE", {"at": float("inf"), "cores": 2.0})
    monkeypatch.setitem(_shared.THREADS, "on", True)
    monkeypatch.setitem(_shared.THREADS, "force", False)


def serial(fn, *args, **kwargs):
    on = _shared.THREADS["on"]
    _shared.THREADS["on"] = False
    try:
        return fn(*args, **kwargs)
    finally:
        _shared.THREADS["on"] = on


def bits(x):
    return np.ascontiguousarray(x).view(np.uint8)


def parts_seen(n, part):
    seen = []
    lock = threading.Lock()

    def run(lo, hi):
        with lock:
            seen.append((lo, hi, threading.current_thread() is threading.main_thread()))

    _shared.in_parts(n, run, part)
    return sorted(seen)


@pytest.mark.parametrize("n", [0, 1, 4095, 4096, 4097, 8191, 100_001])
def test_every_row_once_in_contiguous_parts(idle, n):
    seen = parts_seen(n, 2048)
    cover = [i for lo, hi, _ in seen for i in range(lo, hi)]
    assert cover == list(range(n))
    assert len(seen) == (2 if n >= 4096 else 1)
    assert sum(main for *_, main in seen) == 1  # the first part on the calling thread


def test_serial_where_it_should_be(idle, monkeypatch):
    assert len(parts_seen(10**5, 2048)) == 2
    monkeypatch.setattr(_cores, "_IDLE", {"at": float("inf"), "cores": 1.0})  # busy machine
    assert parts_seen(10**5, 2048) == [(0, 10**5, True)]
    monkeypatch.setitem(_shared.THREADS, "force", True)  # POSEKIT_THREADS=2: whatever the load
    assert len(parts_seen(10**5, 2048)) == min(_cores.CORES, 10**5 // 2048)
    monkeypatch.setitem(_shared.THREADS, "on", False)  # POSEKIT_THREADS=1
    assert parts_seen(10**5, 2048) == [(0, 10**5, True)]


def test_off_the_main_thread_serial(idle):
    out = []
    t = threading.Thread(target=lambda: out.append(parts_seen(10**5, 2048)))
    t.start()
    t.join()
    assert out == [[(0, 10**5, False)]]


@pytest.mark.parametrize("first", [True, False])
def test_an_exception_in_a_part_is_raised_after_all_parts(idle, first):
    ended = []

    def run(lo, hi):
        if (lo == 0) == first:
            raise ValueError(f"part {lo}")
        ended.append(lo)

    with pytest.raises(ValueError, match="part"):
        _shared.in_parts(10**5, run, 2048)
    assert len(ended) == 1  # the other part ran to its end before the raise


def q_rows(robot, n, seed):
    q = np.random.default_rng(seed).uniform(-4.0, 4.0, size=(n, robot.n))
    q[:3] = 0.0  # the stretched, singular pose
    return q


@pytest.mark.parametrize("n", [2 * _chain.FK_PART - 1, 2 * _chain.FK_PART + 7])
@pytest.mark.parametrize("name", ["puma", "panda"])
def test_fk_and_jacobians_in_parts_equal_serial_bits(idle, name, n):
    robot = pk.puma560() if name == "puma" else robots.panda()
    q = q_rows(robot, n, 3)
    packed = robot._packed()
    for frame in (-1, 0, 1, 2):
        X, J = _chain.fk(packed, q, frame)
        X1, J1 = serial(_chain.fk, packed, q, frame)
        np.testing.assert_array_equal(bits(X), bits(X1))
        if frame >= 0:
            np.testing.assert_array_equal(bits(J), bits(J1))
    np.testing.assert_array_equal(bits(robot.fk_matrix(q)), bits(serial(robot.fk_matrix, q)))


def targets(robot, n, seed):
    T = robot.fk_matrix(q_rows(robot, n, seed))
    T[5, :3, 3] *= 10.0  # out of reach
    T[6, 0, 3] = np.nan
    return T


@pytest.mark.parametrize("n", [2 * _closed_dispatch.PART + 1, 3 * _closed_dispatch.PART])
@pytest.mark.parametrize("name", ["puma", "ur5"])
def test_closed_form_in_parts_equal_serial_bits(idle, name, n):
    robot = pk.puma560() if name == "puma" else robots.ur5()
    T = targets(robot, n, 4)
    ref = q_rows(robot, n, 5)
    for kwargs in ({}, {"q_ref": ref}, {"q_ref": ref[0]}):
        a, b = robot.ik(T, **kwargs), serial(robot.ik, T, **kwargs)
        for field in ("q", "valid", "within_limits", "reachable", "reason", "distance",
                      "singular_shoulder", "singular_elbow", "singular_wrist", "cond_wrist"):  # fmt: skip
            x, y = np.asarray(getattr(a, field)), np.asarray(getattr(b, field))
            assert x.shape == y.shape, field
            np.testing.assert_array_equal(x, y, err_msg=field)
            if x.dtype == np.float64:
                np.testing.assert_array_equal(bits(x), bits(y), err_msg=field)
        assert not a.reachable[5] and not a.reachable[6]


@pytest.mark.parametrize("name", ["puma", "panda"])
def test_numeric_ik_in_parts_equal_serial_bits(idle, name):
    from posekit.kinematics import _numeric_compiled

    robot = pk.puma560() if name == "puma" else robots.panda()
    n = 2 * _numeric_compiled.PART + 5
    T = robot.fk_matrix(robot.random_q(1, n))
    T[3, :3, 3] *= 10.0  # out of reach: every restart fails
    for kwargs in ({}, {"q_ref": robot.random_q(2, n)}):
        a = robot.ik_numeric(T, rng=7, restarts=5, **kwargs)
        b = serial(robot.ik_numeric, T, rng=7, restarts=5, **kwargs)
        for field in ("q", "success", "iterations", "restarts", "pos_error", "rot_error", "reason"):
            x, y = np.asarray(getattr(a, field)), np.asarray(getattr(b, field))
            np.testing.assert_array_equal(x, y, err_msg=field)
            if x.dtype == np.float64:
                np.testing.assert_array_equal(bits(x), bits(y), err_msg=field)
        assert not a.success[3] and a.success.sum() > n // 2
