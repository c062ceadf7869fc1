"""The numpy path applies one rotation to many points as one unblocked BLAS product (OpenBLAS
then uses its threads, as scipy does) only when ``posekit._cores.all_idle`` says every core is
free: more than one core, not ``POSEKIT_THREADS=1``, the main thread, no other load (or
``POSEKIT_THREADS=2``). Both ways give the same rotations to 2 ulp of the point's size (the
last bit of a BLAS product is not compared), NaN and inf rows as the blocked path's."""

import threading

import numpy as np
import pytest

from posekit import _cores
from posekit.ops import so3


@pytest.fixture()
def cores(monkeypatch):
    monkeypatch.setattr(_cores, "CORES", 2)
    monkeypatch.setattr(_cores, "_IDLE", {"at": float("inf"), "cores": 2.0})
    monkeypatch.setitem(_cores.THREADS, "on", True)
    monkeypatch.setitem(_cores.THREADS, "force", False)
    return monkeypatch


def test_all_idle_rules(cores):
    assert _cores.all_idle()
    cores.setattr(_cores, "_IDLE", {"at": float("inf"), "cores": 1.0})  # another busy process
    assert not _cores.all_idle()
    cores.setitem(_cores.THREADS, "force", True)  # POSEKIT_THREADS=2: whatever the load
    assert _cores.all_idle()
    out = []
    t = threading.Thread(target=lambda: out.append(_cores.all_idle()))
    t.start()
    t.join()
    assert out == [False]  # Dask's and pools' threads: their own parallelism
    cores.setitem(_cores.THREADS, "on", False)  # POSEKIT_THREADS=1
    assert not _cores.all_idle()
    cores.setitem(_cores.THREADS, "on", True)
    cores.setattr(_cores, "CORES", 1)
    assert not _cores.all_idle()


@pytest.mark.parametrize("n", [so3.BLAS_THREADS_AT - 1, so3.BLAS_THREADS_AT, 100_003])
def test_unblocked_product_equals_blocked(cores, n):
    rng = np.random.default_rng(n)
    R = so3.exp(np.array([0.3, -1.2, 2.0]))
    p = rng.normal(size=(n, 3)) * 10.0 ** rng.uniform(-5, 5, size=(n, 1))
    p[7], p[8], p[9] = [np.nan, 0.0, 1.0], [np.inf, 1.0, 0.0], [0.0, 0.0, 0.0]
    p0 = p.copy()
    cores.setattr(so3, "all_idle", lambda: True)
    a = so3.rotate_rows(R, p)
    cores.setattr(so3, "all_idle", lambda: False)
    b = so3.rotate_rows(R, p)
    np.testing.assert_array_equal(p, p0)
    assert a.shape == b.shape == (n, 3) and a.flags.c_contiguous
    ok = np.isfinite(p).all(axis=1)
    bound = 2 * np.finfo(float).eps * np.linalg.norm(p[ok], axis=1, keepdims=True)
    assert np.all(np.abs(a[ok] - b[ok]) <= bound)
    np.testing.assert_array_equal(np.isnan(a[~ok]), np.isnan(b[~ok]))
    np.testing.assert_array_equal(a[9], [0.0, 0.0, 0.0])
