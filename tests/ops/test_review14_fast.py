"""Review 14 (fast): the compiled extra's disk cache, its NaN and overflow policy against the
numpy path, and the inputs the loops take.

Each fix here had a test that failed before it (see the docstrings).
"""

import json
import os
import pathlib
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

import posekit as pk
from fast_helpers import both, compiled_kernels
from posekit.errors import NotARotationError
from posekit.ops import se3, so3

compiled = compiled_kernels("quat_multiply_rows", "orthonormality")

#: A child process with its own numba cache directory: one kernel (the quaternion product of
#: (n, 4) rows) called, its result and where it came from (numba's cache hits and misses).
_CHILD = textwrap.dedent(
    """
    import json, sys, warnings
    import numpy as np
    from numba.core import caching
    from posekit import _fast
    from posekit._fast import _quat
    from posekit.ops import quat

    if sys.argv[1] == "full":  # a disk that takes no more bytes
        def full(self, name, data):
            raise OSError(28, "No space left on device")
        caching.IndexDataCacheFile._save_data = full
    q = np.random.default_rng(3).standard_normal((3000, 4))
    with warnings.catch_warnings(record=True) as seen:  # (the load resolves the product's loop)
        warnings.simplefilter("always")
        assert _fast.load()
        r = quat.multiply(q, q[::-1].copy())
    ref = _quat._scalar.quat_multiply
    want = [ref(*a, *b) for a, b in zip(q.tolist(), q[::-1].tolist())]
    d = _quat._quat_multiply
    print(json.dumps({
        "equal": bool(np.array_equal(r, np.array(want))),
        "hits": sum(d.stats.cache_hits.values()),
        "misses": sum(d.stats.cache_misses.values()),
        "warnings": [str(w.message) for w in seen],
    }))
    """
)


def _child(cache, mode="plain"):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "POSEKIT_THREADS": "1"}
    env.pop("POSEKIT_NO_COMPILE", None)
    run = subprocess.run(
        [sys.executable, "-c", _CHILD, mode], env=env, capture_output=True, text=True, timeout=300
    )
    assert run.returncode == 0, run.stderr[-2000:]
    return json.loads(run.stdout.strip().splitlines()[-1])


def _files(cache, suffix):
    return [os.path.join(d, f) for d, _, fs in os.walk(cache) for f in fs if f.endswith(suffix)]


@pytest.mark.parametrize("damage", ["truncated", "empty", "garbage"])
def test_a_damaged_disk_cache_is_recompiled_not_fatal(tmp_path, damage):
    """Before review 14 numba's ``pickle.UnpicklingError`` ("pickle data was truncated") or
    ``EOFError`` of a damaged ``.nbc`` / ``.nbi`` file escaped from the first batch call of
    that kernel in every new process (``quat.multiply`` of 3000 rows raised). Now the entry
    counts as a miss: compiled again, the right numbers, and the file rewritten (the next
    process loads it from the cache again)."""
    first = _child(tmp_path)
    assert first["equal"] and first["misses"] == 1 and first["hits"] == 0
    files = _files(tmp_path, ".nbc") + _files(tmp_path, ".nbi")
    assert files
    for path in files:
        data = pathlib.Path(path).read_bytes()
        cut = {"truncated": data[: len(data) // 2], "empty": b"", "garbage": b"\x80\x05junk"}
        pathlib.Path(path).write_bytes(cut[damage])
    second = _child(tmp_path)
    assert second["equal"] and second["misses"] == 1 and second["warnings"] == []
    third = _child(tmp_path)
    assert third["equal"] and third["hits"] == 1 and third["misses"] == 0


def test_a_cache_that_cannot_be_written_warns_once_and_computes(tmp_path):
    """Before review 14 an ``OSError`` of numba's cache write (a full disk) escaped from the
    first batch call after the compile; now the kernel's numbers come back with one warning."""
    out = _child(tmp_path, "full")
    assert out["equal"] and out["misses"] == 1
    assert len(out["warnings"]) == 1 and "could not write its disk cache" in out["warnings"][0]


# --- |RᵀR − I| of finite matrices whose products overflow -----------------------------------

_R = np.array(
    [[0.36, 0.48, -0.8], [-0.8, 0.6, 0.0], [0.48, 0.64, 0.6]]
)  # exact in binary to ~1 ulp: a rotation (3-4-5 triangles)


@pytest.mark.parametrize("scale", [1e155, 1e160, 1e300])
def test_orthonormality_error_of_an_overflowing_finite_matrix_is_inf_on_every_path(scale):
    """``scale R`` is finite and its ``|RᵀR − I| ≈ scale²`` overflows: inf. Before review 14 the
    one-matrix path and the compiled loop (both ``_scalar.orthonormality_error9``) said NaN,
    the numpy batch inf; NaN is what a NaN matrix gives, and ``err > atol`` is False for it."""
    M = np.tile(_R * scale, (3000, 1, 1))
    ref, got = both(so3.orthonormality_error, M)
    assert np.all(ref == np.inf) and np.all(got == np.inf)
    assert so3.orthonormality_error(M[0]) == np.inf
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's det overflowed with a RuntimeWarning
        ref, got = both(so3.is_rotation, M)
    assert not ref.any() and not got.any()


def test_orthonormality_error_of_non_finite_entries_stays_nan_on_every_path():
    """NaN anywhere, or an inf that meets ``∞ · 0`` (a zero entry in its row or column): NaN,
    as before, on the numpy batch, the compiled loop and the one-matrix path."""
    bad = np.tile(np.eye(3), (3000, 1, 1))
    bad[0, 0, 0], bad[1, 1, 2], bad[2, 2, 1] = np.nan, np.inf, -np.inf
    bad[3] = _R
    bad[3, 0, 1] = np.nan
    ref, got = both(so3.orthonormality_error, bad)
    assert np.isnan(ref[:4]).all() and np.isnan(got[:4]).all()
    assert np.array_equal(ref[4:], got[4:])
    for k in range(4):
        assert np.isnan(so3.orthonormality_error(bad[k]))


@pytest.mark.parametrize("scale", [1e160, 1e300])
def test_one_huge_finite_matrix_is_not_accepted_as_a_rotation(scale):
    """Before review 14 ``SO3.from_matrix(1e160 R)`` and ``SE3.from_matrix`` of it returned a
    "rotation" with entries 1e160 (the NaN error passed ``e > atol``; the batch path refused
    it); now one matrix is refused as the batch is."""
    X = np.eye(4)
    X[:3, :3] = _R * scale
    for make, M in ((pk.SO3.from_matrix, _R * scale), (pk.SE3.from_matrix, X)):
        with pytest.raises(NotARotationError, match="inf"):
            make(M)
        with pytest.raises(NotARotationError):
            make(np.stack([M, M]))
    with pytest.raises(NotARotationError):
        pk.puma560().ik(X)  # the IK target check (kinematics/targets.py) uses the same error


def test_se3_inverse_of_finite_entries_whose_sum_overflows_is_not_nan():
    """The compiled loop and the one-matrix path tested ``s − s ≠ 0`` on the sum ``s`` of the
    nine rotation entries for "a NaN or inf in R": finite entries of ~1e308 overflow that sum,
    and the inverse came back all NaN where numpy's batch gives the finite transpose (review
    14). NaN and inf entries still make the whole element NaN on all three paths."""
    X = np.tile(np.eye(4), (3000, 1, 1))
    X[:, :3, :3] = _R * 1.5e308  # finite; its column sums overflow
    X[:, :3, 3] = (1e-300, 2e-9, -3e-9)
    X[1, 0, 0], X[2, 2, 1] = np.nan, -np.inf
    ref, got = both(se3.inverse, X)
    assert np.array_equal(ref, got, equal_nan=True)
    assert np.isfinite(ref[0]).all() and np.array_equal(ref[0, :3, :3], X[0, :3, :3].T)
    assert np.isnan(ref[1:3]).all()
    for k in range(3):
        assert np.array_equal(se3.inverse(X[k]), ref[k], equal_nan=True)


_BROKEN = textwrap.dedent(
    """
    import importlib.abc, sys, warnings
    import numpy as np

    class Broken(importlib.abc.MetaPathFinder):  # llvmlite's shared library will not load
        def find_spec(self, name, path, target=None):
            if name.split(".")[0] in ("numba", "llvmlite"):
                raise OSError("Could not find/load shared object file 'libllvmlite.so'")

    sys.meta_path.insert(0, Broken())
    from posekit import _fast
    from posekit.ops import quat, so3

    q = np.random.default_rng(1).standard_normal((3000, 4))
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        r = quat.multiply(q, q)
        so3.matrix_from_rotvec(q[:, :3])  # a second batch call: no second warning
    w1, x1, y1, z1 = q.T
    assert np.array_equal(r[:, 0], w1 * w1 - x1 * x1 - y1 * y1 - z1 * z1)
    assert not _fast.available() and _fast.load() == {}
    assert len(seen) == 1, [str(w.message) for w in seen]
    print(seen[0].message)
    """
)


def test_a_numba_that_cannot_load_leaves_the_numpy_path_with_one_warning():
    """Before review 14 only ``ImportError`` (numba missing) and ``RuntimeError`` (no cache
    directory) were caught: llvmlite's ``OSError`` of a shared library that will not load (a
    broken install) escaped from every batch call of at least ``LOAD_AT`` floats."""
    env = {k: v for k, v in os.environ.items() if k != "POSEKIT_NO_COMPILE"}
    run = subprocess.run(
        [sys.executable, "-c", _BROKEN], env=env, capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0, run.stderr[-2000:]
    assert "OSError" in run.stdout and "POSEKIT_NO_COMPILE=1" in run.stdout


def test_numba_disable_jit_means_the_numpy_path():
    """``NUMBA_DISABLE_JIT=1`` (numba's switch for debugging one's own numba code) turned the
    compiled kernels into Python loops: ``quat.multiply`` of 3000 rows raised
    ``NotImplementedError: <intrinsic _quat_multiply_row> is not usable in pure-python`` and the
    others ran ~100x slower than numpy (review 14). Now it is the numpy path, silently."""
    code = textwrap.dedent(
        """
        import warnings
        warnings.simplefilter("error")
        import numpy as np
        from posekit import _fast
        from posekit.ops import quat, so3
        q = np.random.default_rng(1).standard_normal((3000, 4))
        r = quat.multiply(q, q)
        w, x, y, z = q.T
        assert np.array_equal(r[:, 0], w * w - x * x - y * y - z * z)
        so3.matrix_from_rotvec(q[:, :3])
        assert _fast.load() == {} and not _fast.available()
        print("ok")
        """
    )
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    env.pop("POSEKIT_NO_COMPILE", None)
    run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert run.returncode == 0 and run.stdout.strip() == "ok", run.stderr[-2000:]


@pytest.mark.parametrize("scale", [5e-324, 1e-320, 1e154])
def test_is_rotation_of_tiny_or_huge_entries_warns_on_no_path(scale):
    """numpy's ``det`` warned ("divide by zero" for subnormal entries, "overflow" for huge
    ones) on the one-matrix path and the numpy batch, not on the compiled loop; the suite turns
    a RuntimeWarning into an error (review 14). All three say False, silently."""
    M = np.tile(_R * scale, (3000, 1, 1))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ref, got = both(so3.is_rotation, M)
        one = so3.is_rotation(M[0])
    assert not ref.any() and not got.any() and not one


@pytest.mark.parametrize("dtype", [object, np.longdouble])
def test_apply_takes_object_and_long_double_arrays_on_both_paths(dtype):
    """An object array of floats (a pandas frame of mixed columns gives one) or a long double
    one: the compiled ``so3.apply`` / ``se3.apply`` / ``apply_vectors`` converted it, the
    numpy path raised numpy's "Iterator requested dtype could not be cast from dtype('O')"
    ("float128") (review 14). Both convert now, to the float64 call's numbers."""
    rng = np.random.default_rng(5)
    R = so3.matrix_from_rotvec(rng.uniform(-3, 3, (1000, 3)))
    X = se3.from_rt(R, rng.standard_normal((1000, 3)))
    p = rng.standard_normal((1000, 3))
    for fn, M in ((so3.apply, R), (se3.apply, X), (se3.apply_vectors, X)):
        want = fn(M, p)
        for args in ((M.astype(dtype), p), (M, p.astype(dtype)), (M[0].astype(dtype), p)):
            ref, got = both(fn, *args)
            assert ref.dtype == got.dtype == np.float64
            assert np.array_equal(ref, got) or np.allclose(ref, got, rtol=0, atol=4e-15)
            full = want if args[0].ndim == 3 else fn(M[0], p)
            assert np.allclose(ref, full, rtol=0, atol=4e-15)
