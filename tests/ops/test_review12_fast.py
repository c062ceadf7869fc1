"""Review 12 (revfast): the compiled extra never changes an answer of the ops kernels.

Each check runs the numpy path (``posekit._fast.disable()``) and the compiled path in one
process (tests/fast_helpers.py) and asks for the same outcome: the same exception type and
message, or the same dtype, shape and values.
"""

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from fast_helpers import both, compiled_kernels, on_path
from posekit.errors import InputError
from posekit.ops import quat, se3, so3, vec

compiled = compiled_kernels("compose", "unit", "orthonormality")

#: Calls with a trailing shape the compiled loops do not take. Before review 12 the wrappers
#: reshaped them to rows of the expected length and looped over those: garbage finite numbers
#: where numpy raises, or writes past the output (glibc aborted the process: "double free or
#: corruption", "corrupted size vs. prev_size"). So they run in a child process.
WRONG_SHAPES = [
    "quat.canonical(rng.normal(size=(700, 3)))",
    "quat.canonical(rng.normal(size=(704, 5)))",
    "quat.matrix_from_quat(rng.normal(size=(704, 3)))",
    "quat.matrix_from_quat(rng.normal(size=(700, 5)))",
    "quat.matrix_from_any_quat(rng.normal(size=(704, 3)))",
    "quat.matrix_from_any_quat(rng.normal(size=(700, 5)))",
    "quat.quat_from_matrix(np.tile(np.eye(4), (306, 1, 1)))",
    "quat.quat_from_matrix(rng.normal(size=(306, 3, 4)))",
    "quat.canonical_quat_from_matrix(np.tile(np.eye(4), (306, 1, 1)))",
    "so3.exp(rng.normal(size=(700, 2)))",
    "so3.log(np.tile(np.eye(4), (306, 1, 1)))",
    "so3.log(rng.normal(size=(306, 3, 4)))",
    "so3.orthonormality_error(np.tile(np.eye(4), (306, 1, 1)))",
    "so3.is_rotation(np.tile(np.eye(4), (306, 1, 1)))",
    "so3.is_rotation(np.tile(np.eye(2), (1000, 1, 1)))",
    "so3.compose(rng.normal(size=(256, 3, 4)), rng.normal(size=(256, 3, 4)))",
    "so3.compose(rng.normal(size=(256, 4, 3)), rng.normal(size=(256, 4, 3)))",
    "so3.apply(so3.exp(rng.normal(size=(300, 3))), rng.normal(size=(300, 4)))",
    "so3.apply(so3.exp(rng.normal(size=(300, 3))), rng.normal(size=(300, 2)))",
    "so3.apply(np.eye(3), rng.normal(size=(702, 4)))",
    "so3.apply(rng.normal(size=(300, 3, 4)), rng.normal(size=(300, 4)))",
    "se3.apply(np.eye(4), rng.normal(size=(702, 4)))",
    "se3.apply(np.eye(3), rng.normal(size=(700, 3)))",
    "se3.apply(np.tile(np.eye(4), (300, 1, 1)), rng.normal(size=(300, 4)))",
    "se3.apply(np.tile(np.eye(3), (300, 1, 1)), rng.normal(size=(300, 3)))",
    "se3.apply_vectors(np.eye(4), rng.normal(size=(700, 4)))",
    "se3.apply_vectors(np.tile(np.eye(4), (300, 1, 1)), rng.normal(size=(300, 2)))",
    "se3.inverse(np.tile(np.eye(3), (320, 1, 1)))",
    "se3.inverse(rng.normal(size=(320, 3, 4)))",
    "se3_lie.exp(rng.normal(size=(700, 5)))",
    "se3_lie.log(np.tile(np.eye(3), (320, 1, 1)))",
    "se3_lie.log(np.tile(np.eye(5), (320, 1, 1)))",
]

_CHILD = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    from posekit import _fast
    from posekit.ops import quat, se3, se3_lie, so3

    assert _fast.load()
    report = []
    for expr in json.loads(sys.argv[1]):
        seen = []
        for off in (True, False):
            (_fast.disable if off else _fast.enable)()
            rng = np.random.default_rng(7)
            try:
                r = eval(expr)
                r = np.asarray(r[0] if isinstance(r, tuple) else r)
                seen.append(["ok", str(r.dtype), list(r.shape), r.tolist()])
            except Exception as exc:
                seen.append([type(exc).__name__, str(exc)])
        report.append([expr, *seen])
        print(expr, file=sys.stderr, flush=True)  # the last call before a crash
    print(json.dumps(report))
    """
)


def _same(ref, got):
    """Equal outcomes: the same error and message, or the same dtype, shape and values (to
    2 ulp of the largest entry: the loops and numpy's products may round differently)."""
    if ref[0] != "ok" or got[0] != "ok":
        return ref == got
    if ref[1:3] != got[1:3]:
        return False
    a, b = np.asarray(ref[3], dtype=float), np.asarray(got[3], dtype=float)
    if a.size == 0:
        return True
    tol = 2 * np.spacing(np.nanmax(np.abs(a)))
    return bool(np.array_equal(np.isnan(a), np.isnan(b)) and np.nanmax(np.abs(a - b)) <= tol)


def test_shapes_the_loops_do_not_take_go_to_numpy_whole():
    """Every wrong trailing shape: the compiled path's outcome is the numpy path's (before:
    heap corruption, or finite garbage where numpy raised)."""
    run = subprocess.run(
        [sys.executable, "-c", _CHILD, json.dumps(WRONG_SHAPES)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    report = json.loads(run.stdout)
    assert [r[0] for r in report] == WRONG_SHAPES
    differ = [(expr, ref[:3], got[:3]) for expr, ref, got in report if not _same(ref, got)]
    assert not differ


def test_compose_gives_one_dtype_on_both_paths():
    """``so3.compose`` / ``se3.compose`` of int or float32 stacks: the same dtype and values
    on both paths (the compiled loop gave float64 where numpy's matmul kept int or float32, so
    a call's dtype hung on whether another call had loaded numba before). Since session 16
    both give float64, as every ops kernel does, and refuse bools by name (a mask was composed
    as logical and/or; tests/ops/test_review16_ops.py)."""
    R = np.tile(np.eye(3, dtype=np.int64), (300, 1, 1))
    X = np.tile(np.eye(4), (300, 1, 1)).astype(np.float32)
    for f, a, b in [
        (so3.compose, R, np.eye(3, dtype=np.int64)),
        (so3.compose, R.astype(np.float32), R.astype(np.float32)),
        (se3.compose, X, np.eye(4, dtype=np.float32)),
        (so3.compose, R.astype(np.float32), np.eye(3)),
        (se3.compose, np.eye(4), X),
    ]:
        ref, got = both(f, a, b)
        assert got.dtype == ref.dtype == np.float64
        assert got.shape == ref.shape
        np.testing.assert_array_equal(got, ref)
    for path in ("numpy", "compiled"):
        with pytest.raises(TypeError, match="R_AB as real numbers"):
            on_path(path, so3.compose, R.astype(bool), R)


def test_unit_keeps_float32_on_the_compiled_path():
    """``vec.unit`` of float32 rows: float32 on both paths (the loop gave float64)."""
    v = np.random.default_rng(3).normal(size=(700, 4)).astype(np.float32)
    (d_ref, n_ref), (d, n) = both(vec.unit, v)
    assert d.dtype == d_ref.dtype == np.float32 and n.dtype == n_ref.dtype == np.float32
    np.testing.assert_array_equal(d, d_ref)
    np.testing.assert_array_equal(n, n_ref)


@pytest.mark.parametrize("k", [1, 2, 3, 4, 7])
def test_unit_rows_of_any_length(k):
    """Rows of any length ``k``: the same shapes and values."""
    v = np.random.default_rng(k).normal(size=(600, k))
    (d_ref, n_ref), (d, n) = both(vec.unit, v)
    assert d.shape == d_ref.shape and n.shape == n_ref.shape
    np.testing.assert_allclose(d, d_ref, rtol=0, atol=4e-16, equal_nan=True)
    np.testing.assert_allclose(n, n_ref, rtol=4e-16, atol=0)


def test_apply_of_one_matrix_with_extra_columns():
    """One ``(3, 4)`` or ``(4, 4)`` matrix for all points: its first three columns (and with
    translation its fourth), on both paths; ``quat`` kernels of the right shape unchanged."""
    rng = np.random.default_rng(5)
    p = rng.normal(size=(800, 3))
    M = rng.normal(size=(3, 4))
    for f in (so3.apply, se3.apply, se3.apply_vectors):
        ref, got = both(f, M, p)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-14)
    ref, got = both(quat.matrix_from_quat, quat.normalize(rng.normal(size=(800, 4))))
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-15)


_NO_CACHE = textwrap.dedent(
    """
    import warnings
    import numpy as np
    import posekit
    from posekit import _fast
    from posekit.ops import so3

    assert posekit.__file__.startswith(__import__("sys").argv[1]), posekit.__file__
    v = np.random.default_rng(1).normal(size=(1000, 3))
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        got = so3.exp(v)
        again = so3.exp(v)
    assert not _fast.available()
    _fast.disable()
    assert np.array_equal(got, so3.exp(v)) and np.array_equal(again, got)
    print(len(seen), seen[0].category.__name__ if seen else "", seen[0].message if seen else "")
    """
)


def test_no_writable_numba_cache_falls_back_to_numpy(tmp_path):
    """numba installed, but neither the package's ``__pycache__`` nor numba's user cache can be
    written (a read-only install in a container; simulated as root by files named
    ``__pycache__`` and a HOME under /dev/null): numba refuses ``cache=True`` functions with
    RuntimeError('cannot cache function ...: no locator available'). Before review 12 every
    batch call of posekit raised that; now the numpy path serves, with one warning that says
    why and how to get the compiled kernels back (NUMBA_CACHE_DIR)."""
    import shutil

    import posekit

    src = tmp_path / "site"
    shutil.copytree(
        posekit.__path__[0], src / "posekit", ignore=shutil.ignore_patterns("__pycache__")
    )
    for d in [src / "posekit", *(p for p in (src / "posekit").rglob("*") if p.is_dir())]:
        (d / "__pycache__").write_text("")  # not a directory: no in-tree cache, no .pyc
    env = {
        "PATH": "/usr/bin:/bin",
        "PYTHONPATH": str(src),
        "HOME": "/dev/null",
        "XDG_CACHE_HOME": "/dev/null/cache",
    }
    run = subprocess.run(
        [sys.executable, "-c", _NO_CACHE, str(src)],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    count, category, message = run.stdout.strip().split(" ", 2)
    assert (count, category) == ("1", "RuntimeWarning")
    assert "cannot cache function" in message and "NUMBA_CACHE_DIR" in message


_REFUSED = [  # (kernel, its argument's shape, what the message says was expected)
    ("so3.exp", (700, 4), "rotation vectors of shape (..., 3)"),
    ("so3.exp", (4,), "rotation vectors of shape (..., 3)"),
    ("so3.matrix_from_rotvec", (700, 5), "rotation vectors of shape (..., 3)"),
    ("quat.matrix_from_quat", (700, 5), "quaternions of shape (..., 4)"),
    ("quat.matrix_from_quat", (5,), "quaternions of shape (..., 4)"),
    ("quat.matrix_from_any_quat", (700, 5), "quaternions of shape (..., 4)"),
    ("quat.matrix_from_any_quat", (5,), "quaternions of shape (..., 4)"),
    ("quat.canonical", (704, 5), "quaternions of shape (..., 4)"),
    ("quat.canonical", (700, 3), "quaternions of shape (..., 4)"),
    ("quat.canonical", (3,), "quaternions of shape (..., 4)"),
    ("se3_lie.exp", (700, 7), "twists of shape (..., 6)"),
    ("se3_lie.exp", (7,), "twists of shape (..., 6)"),
    ("se3_lie.log", (320, 5, 5), "transforms of shape (..., 4, 4)"),
]


@pytest.mark.parametrize("path", ["numpy", "compiled"])
@pytest.mark.parametrize("name, shape, expected", _REFUSED)
def test_wrong_trailing_shapes_are_refused_by_name(path, name, shape, expected):
    """Public ops kernels given the wrong trailing length: an InputError saying what was
    expected and what came, on both paths. Before review 12 the numpy path (and so, since the
    fix above, the compiled one) returned finite numbers from the leading entries: so3.exp of
    (n, 4) rows used the first three, matrix_from_quat of a 5-vector took the fifth as its
    scale, canonical flipped 3- and 5-vectors, se3 log of 5x5 read a 4x4 corner."""
    from posekit.ops import se3_lie

    module, fn = name.split(".")
    f = getattr({"so3": so3, "quat": quat, "se3_lie": se3_lie}[module], fn)
    x = np.random.default_rng(0).normal(size=shape)
    with pytest.raises(InputError) as info:
        on_path(path, f, x)
    assert f"expected {expected}, got shape {shape}" in str(info.value)


_THREADS = """
import warnings
warnings.simplefilter("always")
from posekit import _cores
print(_cores.THREADS["on"], _cores.THREADS["force"])
"""


@pytest.mark.parametrize(
    "value, on, force, warns",
    [
        ("", True, False, False),
        ("1", False, False, False),
        (" 1 ", False, False, False),
        ("2", True, True, False),
        ("16", True, True, False),
        ("0", True, False, True),
        ("-1", True, False, True),
        ("abc", True, False, True),
        ("1.5", True, False, True),
    ],
)
def test_posekit_threads_values(value, on, force, warns):
    """POSEKIT_THREADS: 1 keeps one core, a count of 2 or more uses the cores whatever the
    load, unset the load gate. Before review 12 every other value, 0, -1 or 'abc' included,
    also forced the threads whatever the load (the cliff the gate exists for); now it is
    ignored with a warning naming the value."""
    env = {k: v for k, v in os.environ.items() if k != "POSEKIT_THREADS"}
    env["POSEKIT_THREADS"] = value
    run = subprocess.run(
        [sys.executable, "-c", _THREADS], capture_output=True, text=True, env=env, timeout=120
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == [str(on), str(force)]
    assert ("POSEKIT_THREADS" in run.stderr) == warns
    if warns:
        assert f"POSEKIT_THREADS={value.strip()!r}" in run.stderr and "RuntimeWarning" in run.stderr


@pytest.mark.parametrize(
    "atol", [1e-6, 1, np.float32(1e-6), np.full(3000, 1e-6), np.array([1e-6]), "1e-6", None]
)
def test_is_rotation_takes_atol_as_numpy_does(atol):
    """``so3.is_rotation(R, atol)`` of a batch: the same answer or error on both paths. The
    compiled path took ``float(atol)``: a per-matrix tolerance array (numpy broadcasts it) was
    a TypeError, the string '1e-6' (numpy refuses it) was accepted."""
    R = so3.exp(np.random.default_rng(0).normal(size=(3000, 3)))
    R[7] *= 2.0
    outcomes = []
    for path in ("numpy", "compiled"):
        try:
            outcomes.append(on_path(path, so3.is_rotation, R, atol))
        except Exception as exc:  # the error itself is compared
            outcomes.append((type(exc), str(exc)))
    ref, got = outcomes
    if isinstance(ref, tuple):
        assert got == ref
    else:
        np.testing.assert_array_equal(got, ref)
        assert not ref[7] and ref.sum() == 2999


_NAMED = [  # (kernel, its arguments' shapes, the message) - numpy's reshape/index errors before
    ("quat.quat_from_matrix", [(5, 4, 4)], "rotation matrices of shape (..., 3, 3), got shape"),
    ("quat.quat_from_matrix", [(5, 3, 4)], "rotation matrices of shape (..., 3, 3), got shape"),
    ("quat.canonical_quat_from_matrix", [(5, 4, 4)], "rotation matrices of shape (..., 3, 3)"),
    ("so3.log", [(5, 4, 4)], "rotation matrices of shape (..., 3, 3), got shape (5, 4, 4)"),
    ("se3.inverse", [(5, 3, 3)], "transforms of shape (..., 4, 4), got shape (5, 3, 3)"),
    ("so3.apply", [(5, 3, 3), (5, 4)], "points of shape (..., 3), got shape (5, 4)"),
    ("so3.apply", [(3, 3), (5, 4)], "points of shape (..., 3), got shape (5, 4)"),
    ("so3.apply", [(3, 3), (4,)], "points of shape (..., 3), got shape (4,)"),
    ("se3.apply", [(5, 4, 4), (5, 4)], "points of shape (..., 3), got shape (5, 4)"),
    ("se3.apply", [(4, 4), (2,)], "points of shape (..., 3), got shape (2,)"),
    ("se3.apply", [(5, 3, 3), (5, 3)], "transforms of shape (..., 4, 4), got shape (5, 3, 3)"),
    ("se3.apply_vectors", [(5, 4, 4), (5, 2)], "vectors of shape (..., 3), got shape (5, 2)"),
]


@pytest.mark.parametrize("path", ["numpy", "compiled"])
@pytest.mark.parametrize("name, shapes, expected", _NAMED)
def test_wrong_shapes_are_input_errors_that_say_what_was_expected(path, name, shapes, expected):
    """Matrices or points of the wrong trailing shape: an InputError naming what was expected
    and the shape that came, on both paths (before: numpy's 'cannot reshape array of size 80
    into shape (9)', 'index 3 is out of bounds' or 'too many values to unpack', ValueErrors
    that are no InputError: "a ValueError of another type raised inside posekit is a bug")."""
    module, fn = name.split(".")
    f = getattr({"so3": so3, "quat": quat, "se3": se3}[module], fn)
    rng = np.random.default_rng(1)
    args = [rng.normal(size=s) for s in shapes]
    with pytest.raises(InputError) as info:
        on_path(path, f, *args)
    assert f"expected {expected}" in str(info.value)


def test_the_wrappers_refuse_shapes_they_do_not_loop_over():
    """Each compiled wrapper answers None (the numpy path serves) for a trailing shape its loop
    does not take, whoever calls it: the loops index rows of a fixed length and would write
    past their output (memory corruption) rather than raise."""
    from posekit._fast import load

    k = load()
    rng = np.random.default_rng(2)
    bad = {
        "matrix_from_quat": [rng.normal(size=(64, 3)), rng.normal(size=(64, 5))],
        "matrix_from_any_quat": [rng.normal(size=(64, 3))],
        "canonical": [rng.normal(size=(64, 3))],
        "quat_from_matrix": [np.zeros((64, 4, 4)), np.zeros((64, 3, 4))],
        "canonical_quat_from_matrix": [np.zeros((64, 4, 4))],
        "matrix_from_rotvec": [rng.normal(size=(64, 4)), rng.normal(size=(64, 2))],
        "rotvec_from_matrix": [np.zeros((64, 4, 4))],
        "se3_inverse": [np.zeros((64, 3, 3)), np.zeros((64, 3, 4))],
        "se3_exp": [rng.normal(size=(64, 5))],
        "se3_log": [np.zeros((64, 3, 3)), np.zeros((64, 5, 5))],
        "unit": [rng.normal(size=(64, 4)).astype(np.float32), np.zeros((64, 0))],
    }
    for name, inputs in bad.items():
        for x in inputs:
            assert k[name](x) is None, (name, x.shape, x.dtype)
    assert k["orthonormality"](np.zeros((64, 4, 4)), 1e-6) is None
    eye4, p = np.tile(np.eye(4), (64, 1, 1)), rng.normal(size=(64, 3))
    assert k["rotate"](eye4, rng.normal(size=(64, 4))) is None  # points of 4
    assert k["rotate"](eye4[:, :3, :3], p, True) is None  # no translation column
    assert k["rotate"](eye4[:, :3, :], p) is None  # a batch of non-square matrices
    assert k["rotate"](np.eye(3), p, True) is None
    assert k["compose"](eye4[:, :3, :], eye4[:, :3, :]) is None
    assert k["compose"](eye4.astype(np.float32), eye4.astype(np.float32)) is None
