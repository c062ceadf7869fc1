"""The two-core kernels (``posekit._fast._parallel``: numba ``prange`` over row blocks, each
block the serial kernel) give the serial kernels' bits — at sizes around the dispatch threshold
and the block boundaries, with NaN, inf and far (θ² > 22) rows, broadcasting a single
quaternion or matrix — and are used only where safe: at least ``PARALLEL_AT`` rows, from the
main thread of the process that loaded the kernels, on cores the load average leaves idle
(unless ``POSEKIT_THREADS`` says a count), never with ``POSEKIT_THREADS=1``; thread pools
calling at 10^6 concurrently (under numba's ``workqueue`` layer too) neither crash nor change a
bit; a forked child keeps the serial kernels; small batches never import the module.

numba is installed by ``make test`` (requirements/test.txt): these tests run, never skip.
"""

import os
import subprocess
import sys
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fast_helpers import compiled_kernels
from posekit import _cores
from posekit._fast import _apply, _quat, _rotvec, _shared
from posekit.ops import quat, se3, se3_lie, so3

compiled = compiled_kernels("rotate", "matrix_from_rotvec", "quat_multiply")

AT = _shared.PARALLEL_AT
X_AB = se3.from_rt(so3.exp(np.array([1.0, -0.5, 0.2])), np.array([4.0, 5.0, -6.0]))


@pytest.fixture(scope="module")
def par():
    from posekit._fast import _parallel

    return _parallel


@pytest.fixture(autouse=True)
def idle_machine(monkeypatch):
    """Every call sees idle cores, whatever the load of the machine running the tests (the
    load gate has its own test below)."""
    monkeypatch.setattr(_cores, "_IDLE", {"at": float("inf"), "cores": float(max(2, _cores.CORES))})


def bits(x):
    """The raw IEEE bits: equal arrays have equal NaN payloads and signs of zero too."""
    return np.ascontiguousarray(x).view(np.int64)


def same(a, b):
    assert a.shape == b.shape
    np.testing.assert_array_equal(bits(a), bits(b))


def rows(n, k, seed, scale=1.0, special=True):
    """``n`` seeded random rows of ``k``, with NaN, inf, 0 and huge rows spread over them."""
    x = np.random.default_rng(seed).normal(size=(n, k)) * scale
    if special and n > 8:
        idx = np.random.default_rng(seed + 1).choice(n, size=min(n, 40), replace=False)
        for i, j in enumerate(idx):
            x[j] = [np.nan, np.inf, -np.inf, 0.0, 1e300, 1e-300, 40.0, np.pi][i % 8]
            x[j, : i % k] = 0.5
    return x


def serial(fn, *args):
    """``fn(*args)`` with the parallel kernels switched off (as ``POSEKIT_THREADS=1``)."""
    on = _shared.THREADS["on"]
    _shared.THREADS["on"] = False
    try:
        return fn(*args)
    finally:
        _shared.THREADS["on"] = on


# --- the kernels themselves: any size, every block boundary --------------------------------


def _sizes(par):
    B = par.BLOCK
    return [1, 2, 7, B - 1, B, B + 1, 2 * B + 255, 3 * B - 1]


def test_rotate_one_blocks_equal_serial_bits(par):
    for n in _sizes(par):
        p = rows(n, 3, n, scale=10.0)
        for m, add in ((so3.exp(np.array([0.3, -1.2, 2.0])), False), (X_AB, True)):
            ref, got = np.empty(3 * n), np.empty(3 * n)
            _apply._rotate_one(m, p.reshape(-1), add, ref)
            par.rotate_one(m, p.reshape(-1), add, got)
            same(ref, got)


def test_matrix_from_rotvec_blocks_equal_serial_bits(par):
    for n in _sizes(par):
        v = rows(n, 3, n, scale=3.0)  # θ² > 22 (the libm redo) in about 1 row in 10
        ref, got = np.empty((n, 9)), np.empty(9 * n)
        _rotvec._matrix_from_rotvec(v, ref)
        par.matrix_from_rotvec(v.reshape(-1), got)
        same(ref.reshape(-1), got)


def test_quat_multiply_blocks_equal_serial_bits(par):
    for n in _sizes(par):
        a, b = rows(n, 4, n), rows(n, 4, n + 7)
        for x, y in ((a, b), (a[:1], b), (a, b[:1])):
            ref, got = np.empty((n, 4)), np.empty((n, 4))
            _quat._quat_multiply(x, y, ref)
            par.quat_multiply(x, y, got)
            same(ref, got)


def test_compose_blocks_equal_serial_bits(par):
    for n in _sizes(par):
        for k in (3, 4):
            A, B = rows(n, k * k, n).reshape(n, k, k), rows(n, k * k, n + 3).reshape(n, k, k)
            for x, y in ((A, B), (A[:1], B), (A, B[:1])):
                ref, got = np.empty((n, k, k)), np.empty((n, k, k))
                _apply._compose(x, y, ref)
                par.compose(x, y, got)
                same(ref, got)


@settings(max_examples=25, deadline=None)
@given(n=st.integers(1, 70_000), seed=st.integers(0, 2**32 - 1))
def test_random_sizes_equal_serial_bits(par, n, seed):
    v = rows(n, 3, seed, scale=4.0)
    ref, got = np.empty((n, 9)), np.empty(9 * n)
    _rotvec._matrix_from_rotvec(v, ref)
    par.matrix_from_rotvec(v.reshape(-1), got)
    same(ref.reshape(-1), got)


# --- through the ops, around the threshold -----------------------------------------------


@pytest.mark.parametrize("n", [AT - 1, AT, AT + 1, 4 * AT + 3])
def test_ops_around_threshold_equal_serial_bits(n):
    p, w = rows(n, 3, 1, scale=5.0), rows(n, 3, 2, scale=3.0)
    q1, q2 = rows(n, 4, 3), rows(n, 4, 4)
    Rs, Xs = so3.exp(rows(n, 3, 5, special=False)), se3_lie.exp(rows(n, 6, 6, special=False))
    R = so3.exp(np.array([0.1, 0.2, -0.3]))
    cases = [
        (so3.apply, R, p),
        (se3.apply, X_AB, p),
        (so3.exp, w),
        (quat.multiply, q1, q2),
        (quat.multiply, q1[:1], q2),
        (quat.multiply, q1, q2[3]),
        (quat.multiply, q1[::2], q2[::2]),  # not contiguous: the general wrapper
        (so3.compose, Rs, Rs[::-1]),
        (so3.compose, R, Rs),
        (se3.compose, Xs, X_AB),
    ]
    for fn, *args in cases:
        same(serial(fn, *args), fn(*args))


def test_dispatch_threshold_switch_and_threads(monkeypatch, par):
    assert _shared.parallel(AT - 1) is None
    assert _shared.parallel(AT) is par
    monkeypatch.setitem(_shared.THREADS, "on", False)
    assert _shared.parallel(10 * AT) is None
    monkeypatch.setitem(_shared.THREADS, "on", True)
    monkeypatch.setitem(_shared.THREADS, "pid", -1)  # as in a forked child
    assert _shared.parallel(10 * AT) is None
    monkeypatch.setitem(_shared.THREADS, "pid", os.getpid())
    seen = []
    t = threading.Thread(target=lambda: seen.append(_shared.parallel(10 * AT)))
    t.start()
    t.join()
    assert seen == [None]


def test_a_busy_machine_keeps_the_serial_kernels(monkeypatch, par):
    """The 1-minute load average (this process counts as one) decides: cores busy with other
    work keep the serial kernels (OpenMP's spinning threads would wait for them), unless
    ``POSEKIT_THREADS`` names a thread count; the bits are the serial kernel's either way."""
    cores = max(2, _cores.CORES)
    monkeypatch.setattr(_cores, "CORES", cores)
    p, R = rows(4 * AT, 3, 9), so3.exp(np.array([0.2, -0.1, 0.4]))
    ref = serial(so3.apply, R, p)
    for load, idle in [(0.0, cores), (1.0, cores), (cores - 0.5, 2), (cores - 0.4, 1), (50.0, 1)]:
        monkeypatch.setattr(_cores, "_IDLE", {"at": -1.0, "cores": 0.0})
        monkeypatch.setattr(_shared.os, "getloadavg", lambda load=load: (load, load, load))
        assert _shared.idle_cores() == idle
        assert (_shared.parallel(10 * AT) is par) == (idle >= 2)
        same(ref, so3.apply(R, p))
    monkeypatch.setitem(_shared.THREADS, "force", True)  # POSEKIT_THREADS=2
    assert _shared.parallel(10 * AT) is par


def test_only_the_idle_cores_threads(monkeypatch, par):
    """On a machine with more cores than idle ones, a call uses as many of numba's threads as
    there are idle cores and restores numba's own count (it is per thread); forced, all."""
    calls = []
    monkeypatch.setattr(par.numba, "get_num_threads", lambda: 8)
    monkeypatch.setattr(par.numba, "set_num_threads", calls.append)
    monkeypatch.setattr(_cores, "CORES", 8)
    q1, q2 = rows(AT, 4, 1), rows(AT, 4, 2)
    ref = serial(quat.multiply, q1, q2)
    for load, expect in [(0.5, []), (6.0, [3, 8]), (7.5, [2, 8])]:
        monkeypatch.setattr(_cores, "_IDLE", {"at": -1.0, "cores": 0.0})
        monkeypatch.setattr(_shared.os, "getloadavg", lambda load=load: (load, load, load))
        calls.clear()
        out = np.empty((AT, 4))
        par.quat_multiply(q1, q2, out)
        same(ref, out)
        assert calls == expect
    monkeypatch.setitem(_shared.THREADS, "force", True)
    calls.clear()
    par.quat_multiply(q1, q2, np.empty((AT, 4)))
    assert calls == []


def test_concurrent_threads_at_a_million_give_serial_bits():
    """Four pool threads (serial kernels) and the main thread (parallel) at 10^6 at once."""
    n = 10**6
    p, w, q1, q2 = rows(n, 3, 5), rows(n, 3, 6, 3.0), rows(n, 4, 7), rows(n, 4, 8)
    R = so3.exp(np.array([0.7, 0.1, -0.4]))
    Rs = so3.exp(w)
    jobs = [(so3.apply, R, p), (so3.exp, w), (quat.multiply, q1, q2), (so3.compose, Rs, Rs)]
    refs = [serial(fn, *a) for fn, *a in jobs]
    with ThreadPoolExecutor(4) as pool:
        futures = [pool.submit(fn, *a) for _ in range(4) for fn, *a in jobs]
        mine = [fn(*a) for fn, *a in jobs]  # meanwhile the main thread, on two cores
        got = [f.result() for f in futures]
    for i, g in enumerate(got):
        same(refs[i % len(jobs)], g)
    for r, g in zip(refs, mine, strict=True):
        same(r, g)


def _run(code, **env):
    e = {k: v for k, v in os.environ.items() if k not in ("POSEKIT_THREADS", "POSEKIT_NO_COMPILE")}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env={**e, **env}, timeout=600
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.split()


_LAZY = f"""
import sys, numpy as np
from posekit.ops import so3
loaded = lambda: "posekit._fast._parallel" in sys.modules
so3.exp(np.ones(({AT} - 1, 3)))
print(loaded(), "numba" in sys.modules)
so3.exp(np.ones(({AT}, 3)))
print(loaded())
"""


def test_module_loads_lazily_and_switches():
    assert _run(_LAZY, POSEKIT_THREADS="2") == ["False", "True", "True"]  # 2: whatever the load
    assert _run(_LAZY, POSEKIT_THREADS="1") == ["False", "True", "False"]
    assert _run(_LAZY, POSEKIT_NO_COMPILE="1") == ["False", "False", "False"]


_WORKQUEUE = """
import numba, numpy as np
from concurrent.futures import ThreadPoolExecutor
from posekit.ops import quat
q = np.random.default_rng(0).normal(size=(10**6, 4))
ref = quat.multiply(q, q)
with ThreadPoolExecutor(4) as pool:
    fs = [pool.submit(quat.multiply, q, q) for _ in range(8)]
    mine = [quat.multiply(q, q) for _ in range(4)]
    ok = all(np.array_equal(f.result().view(np.int64), ref.view(np.int64)) for f in fs)
print(ok, all(np.array_equal(m.view(np.int64), ref.view(np.int64)) for m in mine))
print(numba.threading_layer())
"""


def test_workqueue_layer_with_a_thread_pool_does_not_abort():
    """numba's ``workqueue`` layer aborts on concurrent parallel launches; only the main
    thread launches, so a pool beside it is safe."""
    got = _run(_WORKQUEUE, NUMBA_THREADING_LAYER="workqueue", POSEKIT_THREADS="2")
    assert got == ["True", "True", "workqueue"]


_FORK = f"""
import os, numpy as np
from posekit.ops import so3
w = np.random.default_rng(1).normal(size=(4 * {AT}, 3))
ref = so3.exp(w)  # the parent launched the parallel kernel (its threading layer is up)
r, wr = os.pipe()
pid = os.fork()
if pid == 0:
    os.close(r)
    ok = np.array_equal(so3.exp(w).view(np.int64), ref.view(np.int64))
    os.write(wr, b"1" if ok else b"0")
    os._exit(0)
os.close(wr)
got = os.read(r, 1)
_, status = os.waitpid(pid, 0)
print(got.decode() or "-", os.waitstatus_to_exitcode(status))
"""


@pytest.mark.skipif(not hasattr(os, "fork"), reason="fork(2) is POSIX only")
def test_forked_child_keeps_serial_kernels():
    assert _run(_FORK, POSEKIT_THREADS="2") == ["1", "0"]


@pytest.mark.parametrize("threads", [1, 2, 3, 8])
@pytest.mark.parametrize("n", [1, 255, 256, 2**14, 2**16 - 1, 2**16, 2**16 + 1, 100_000, 10**6])
def test_blocks_cover_the_rows_evenly_over_the_threads(par, threads, n):
    """Blocks cover the rows once, in multiples of 256 rows of one size (about BLOCK at most),
    and every thread of numba's static schedule gets as many blocks."""
    count, size = par.blocks(n, threads)
    assert size % par.UNIT == 0 and size <= par.BLOCK + par.UNIT
    assert (count - 1) * size < n <= count * size
    assert count >= -(-n // par.BLOCK)
    if n >= 2**16:  # the sizes that run in parallel: as many blocks for every thread
        assert count % threads == 0


def test_blocks_of_1e5_rows_on_two_threads_are_balanced(par):
    count, size = par.blocks(100_000, 2)
    assert (count, size) == (8, 12544)  # 50176 and 49824 rows a thread
