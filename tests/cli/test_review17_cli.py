"""``posekit ik`` numeric (the Panda): a row's answer depends on its pose, ``--nearest`` and
the seed only, whatever its place in the file, the file's length, its chunks, its order, CSV
or ``.npy``, stdin or a file, threads or not, and equals the single command's answer.

Before: the batch kernel called ``ik_numeric(..., rng=0)`` per 4,096-row chunk without
``first_index``, so a row's restarts were those of its index in its chunk: the hard target
below (12 restarts from zeros) at row 0 and at row 4097 came out with other joint angles
(-20.5 / 93.4 / ... deg against -5.0 / 84.7 / ... deg); and a fresh process solved a file of
fewer than 128 rows on numpy, a longer one compiled (numba loaded at 128 targets), which
round differently (no row bit-equal, ~2e-9 rad apart), as the single command (numpy's one
target loop) did against a file's row.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import posekit
from cli_helpers import run, run_json
from posekit.cli import ik, ik_numeric
from posekit.groups import SE3

ENV = {**os.environ, "PYTHONPATH": str(Path(posekit.__file__).parents[1])}
POSEKIT = [sys.executable, "-m", "posekit.cli.main"]

#: Panda configurations (degrees) near the limit box's corners: from zeros, HARD needs 12
#: restarts, the others between 2 and 43 (the solver at the time of writing)
HARD = [149, 91, 149, -167, 149, 10, -149]
OTHERS = [
    [-149, -91, -149, -167, 149, 204, -149],
    [-149, 91, 149, -13, 149, 204, 149],
    [149, -91, 149, -13, -149, 10, -149],
    [149, 91, -149, -13, -149, 10, -149],
    [-149, 91, -149, -167, -149, 204, 149],
]
EASY = [10, -20, 30, -90, 0, 90, 45]
HEAD = "x,y,z,qw,qx,qy,qz"


def _r(v):
    return repr(float(v))


def _write(path, rows):
    if str(path).endswith(".npy"):
        np.save(path, rows)
    else:
        lines = [HEAD, *(",".join(_r(v) for v in row) for row in rows)]
        Path(path).write_text("\n".join(lines) + "\n")  # every digit
    return path


def _ik(capsys, tmp_path, rows, name="in.csv", *extra):
    """``posekit ik panda --input`` of ``rows``: the output rows ``(n, 8)`` (.npy output)."""
    src, out = _write(tmp_path / name, rows), tmp_path / f"out-{name}.npy"
    rc, _, err = run(capsys, "ik", "panda", "--input", src, "--output", out, *extra)
    assert rc == 0, err
    return np.load(out)


@pytest.fixture(scope="module")
def poses():
    """HARD, OTHERS and EASY as pose rows ``x,y,z,qw,qx,qy,qz`` (what ``posekit fk`` writes)."""
    panda = posekit.robots.panda()
    X = SE3.from_matrix(panda.fk_matrix(np.radians([HARD, *OTHERS, EASY])))
    return np.concatenate([X.translation, X.rotation.as_quat()], axis=-1)


def test_the_hard_target_needs_restarts_and_its_rows_are_alike(capsys, poses):
    """The hard target alone, in a short block (numpy before) and a long one (compiled): one
    answer, bit for bit; the single command draws the same restarts (to rounding: it does
    not load numba, ~0.7 s, where a fresh process has not)."""
    x, q = poses[0, :3], poses[0, 3:]
    doc = run_json(capsys, "ik", "panda", "--xyz", *map(_r, x), "--quat", *map(_r, q))
    assert doc["success"] is True and doc["restarts"] >= 1, doc  # a hard target: restarts ran
    single = np.array(doc["to"]["solution"]["values"][0])
    kernel = ik_numeric.make_kernel(posekit.robots.panda(), None, degrees=True, xyzw=False)
    got = []
    for n in (1, 2, 200):
        rows = np.tile(poses[-1], (n, 1))
        rows[n // 2] = poses[0]
        got.append(kernel(rows)[n // 2])
    assert got[0].tobytes() == got[1].tobytes() == got[2].tobytes()
    np.testing.assert_allclose(got[0][:-1], single, rtol=0, atol=1e-6)  # degrees
    assert got[0][-1] == 1.0


def test_the_same_hard_target_at_row_0_and_row_4097_gives_the_same_answer(capsys, tmp_path, poses):
    rows = np.tile(poses[-1], (4100, 1))  # the easy target, then the hard ones at two places
    rows[[0, 4097]], rows[[1, 4098]], rows[[2, 4099]] = poses[0], poses[1], poses[2]
    out = _ik(capsys, tmp_path, rows)
    assert out[0, -1] == 1.0 and np.isfinite(out[0]).all()
    for a, b in ((0, 4097), (1, 4098), (2, 4099)):
        assert out[a].tobytes() == out[b].tobytes(), (a, out[a], out[b])
    assert (out[3:4097] == out[3]).all()  # the easy rows alike


def test_a_file_equals_its_two_halves_its_reversal_and_smaller_chunks(
    capsys, tmp_path, poses, monkeypatch
):
    rng = np.random.default_rng(17)
    rows = poses[rng.integers(0, len(poses), 300)]
    rows[:, :3] += rng.uniform(-0.01, 0.01, (300, 3))  # 300 targets, many hard
    whole = _ik(capsys, tmp_path, rows, "whole.csv")
    assert whole[:, -1].sum() >= 150  # most found (NaN and found = 0 elsewhere: also equal)
    head, tail = _ik(capsys, tmp_path, rows[:37], "head.npy"), _ik(capsys, tmp_path, rows[37:])
    assert np.concatenate([head, tail]).tobytes() == whole.tobytes()
    back = _ik(capsys, tmp_path, rows[::-1], "back.npy")
    assert back[::-1].tobytes() == whole.tobytes()
    monkeypatch.setattr(ik, "IK_CHUNK_ROWS", 7)
    assert _ik(capsys, tmp_path, rows, "chunks.csv").tobytes() == whole.tobytes()


def _process(*argv, env=None, stdin=None):
    proc = subprocess.run(
        [*POSEKIT, *map(str, argv)], input=stdin, capture_output=True, text=True,
        env={**ENV, **(env or {})}, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_fresh_processes_short_long_stdin_threads_alike(tmp_path, poses):
    """In fresh processes (numba not yet loaded): a 20-row file, the same rows heading a
    300-row file, the 20 rows on stdin, and the long file on one thread and on two."""
    rng = np.random.default_rng(3)
    rows = poses[rng.integers(0, len(poses), 300)]
    rows[:, :3] += rng.uniform(-0.01, 0.01, (300, 3))
    _write(tmp_path / "long.csv", rows)
    _write(tmp_path / "short.csv", rows[:20])
    long1 = _process("ik", "panda", "--input", tmp_path / "long.csv", env={"POSEKIT_THREADS": "1"})
    long2 = _process("ik", "panda", "--input", tmp_path / "long.csv", env={"POSEKIT_THREADS": "2"})
    assert long1 == long2
    short = _process("ik", "panda", "--input", tmp_path / "short.csv")
    lines = long1.splitlines()
    assert short.splitlines() == lines[:21]
    piped = _process("ik", "panda", "--input", "-", stdin=(tmp_path / "short.csv").read_text())
    assert piped == short


def test_without_numba_the_numpy_path_serves_every_length_alike(tmp_path, poses):
    """POSEKIT_NO_COMPILE=1: a lone row is solved as a batch row (beside a copy of itself),
    not by the one-target loop, which rounds otherwise."""
    off = {"POSEKIT_NO_COMPILE": "1"}
    rows = poses[[0, 1, 3, 5]]
    _write(tmp_path / "four.csv", rows)
    four = _process("ik", "panda", "--input", tmp_path / "four.csv", env=off).splitlines()
    for k in range(len(rows)):
        _write(tmp_path / "one.csv", rows[k : k + 1])
        one = _process("ik", "panda", "--input", tmp_path / "one.csv", env=off).splitlines()
        assert one == [four[0], four[1 + k]]
    x, q = rows[0, :3], rows[0, 3:]  # the single command: the one-target loop, its rounding
    doc = json.loads(
        _process("ik", "panda", "--xyz", *map(_r, x), "--quat", *map(_r, q), "--json", env=off)
    )
    assert doc["restarts"] >= 1
    got = np.array([*doc["to"]["solution"]["values"][0], 1.0])
    np.testing.assert_allclose(got, np.array(four[1].split(","), float), rtol=0, atol=1e-6)


def test_pose_index_is_the_poses_own():
    T = posekit.robots.panda().fk_matrix(np.radians([HARD, EASY, HARD]))
    index = ik_numeric.pose_index(T)
    assert index.dtype == np.int64 and index.shape == (3,)
    assert index[0] == index[2] != index[1] and (index >= 0).all() and (index < 2**62).all()
    flipped = T.copy()
    flipped[1, 2, 3] = np.nextafter(T[1, 2, 3], 1.0)  # one ulp: another pose, another index
    assert ik_numeric.pose_index(flipped)[1] != index[1]
    zero = np.eye(4)[None].repeat(2, 0)
    zero[1, 0, 1] = -0.0  # -0.0 and 0.0: one pose
    assert ik_numeric.pose_index(zero)[0] == ik_numeric.pose_index(zero)[1]


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_with_nearest_rows_are_alike_in_any_order_and_block(poses, path):
    """--nearest (started there, moved toward it in the null space): a row alone, in halves,
    reversed, the same bits, on either solver path."""
    from posekit import _fast

    rng = np.random.default_rng(8)
    rows = poses[rng.integers(0, len(poses), 80)]
    rows[:, :3] += rng.uniform(-0.01, 0.01, (80, 3))
    near = np.array([0.0, -10, 20, -80, 0, 80, 40])
    kernel = ik_numeric.make_kernel(posekit.robots.panda(), near, degrees=True, xyzw=False)
    if path == "numpy":
        _fast.disable()
    try:
        whole = kernel(rows)
        assert whole[:, -1].sum() >= 40
        assert np.concatenate([kernel(rows[:37]), kernel(rows[37:])]).tobytes() == whole.tobytes()
        assert kernel(rows[::-1])[::-1].tobytes() == whole.tobytes()
        for k in (0, 41, 79):
            assert kernel(rows[k : k + 1]).tobytes() == whole[k : k + 1].tobytes()
    finally:
        _fast.enable()


def test_a_dask_job_writes_the_in_process_bytes(capsys, tmp_path, poses):
    pytest.importorskip("dask.distributed")
    rng = np.random.default_rng(9)
    rows = poses[rng.integers(0, len(poses), 150)]
    rows[:, :3] += rng.uniform(-0.01, 0.01, (150, 3))
    src = _write(tmp_path / "rows.npy", rows)
    here = _ik(capsys, tmp_path, rows, "here.npy")
    out = tmp_path / "dask.npy"
    rc, _, err = run(capsys, "ik", "panda", "--input", src, "--output", out, "--dask", "local:1")
    assert rc == 0, err
    assert np.load(out).tobytes() == here.tobytes()


@pytest.fixture()
def compiled_loaded():
    from posekit import _fast

    assert _fast.load(), "numba is part of the test environment"
    _fast.enable()
    yield


@pytest.mark.parametrize("robot", ["puma560", "panda"])
def test_fk_a_lone_row_in_its_block_equals_its_batch_row(capsys, tmp_path, robot, monkeypatch,
                                                         compiled_loaded):  # fmt: skip
    """A file of 400 rows in blocks of 3 ends on a block of one row, blocks of 1 are all
    alone: the compiled FK of a batch of one took libm's sines (one configuration's loop),
    not the SIMD polynomial of the batch, and ~30 % of such rows differed in the last bit."""
    from posekit.cli import batch

    r = posekit.robots.panda() if robot == "panda" else posekit.puma560()
    q = np.degrees(r.random_q(4, 400))
    src = tmp_path / "joints.csv"
    head = ",".join(f"q{j}" for j in range(1, r.n + 1))
    src.write_text(head + "\n" + "".join(",".join(map(_r, row)) + "\n" for row in q))
    outs = []
    for chunk in (batch.CHUNK_ROWS, 3, 1):
        monkeypatch.setattr(batch, "CHUNK_ROWS", chunk)
        rc, out, err = run(capsys, "fk", robot, "--input", src)
        assert rc == 0, err
        outs.append(out)
    assert outs[1] == outs[0] and outs[2] == outs[0]


def test_library_fk_of_a_batch_of_one_is_the_single_configuration(compiled_loaded):
    """By design (_fast/_chain.py's docstring): one configuration, alone or as a batch of one,
    keeps libm's sines (the numpy path's bits, bit for bit); a batch of more takes the SIMD
    polynomial, within a few ulp of it. Hence the CLI's lone row beside a copy of itself."""
    r = posekit.puma560()
    q = r.random_q(2, 400)
    whole = r.fk_matrix(q)
    alone = np.concatenate([r.fk_matrix(q[i : i + 1]) for i in range(400)])
    single = np.stack([r.fk_matrix(q[i]) for i in range(400)])
    assert alone.tobytes() == single.tobytes()
    np.testing.assert_allclose(alone, whole, rtol=0, atol=8 * np.finfo(float).eps)


def _c_only(a):
    """A kernel that refuses a block that is not C-ordered (the compiled kernels' layout)."""
    assert a.flags.c_contiguous and a.dtype == np.float64, a.flags
    return a * 2.0


@pytest.mark.parametrize("dtype", [np.float64, np.float32, np.int32])
def test_blocks_of_a_fortran_ordered_npy_are_c_ordered(tmp_path, dtype):
    """``np.save(f, a.T)`` writes a Fortran-ordered .npy: its blocks were handed on in that
    layout, and ``posekit fk`` compiled a numba kernel for it (55 s against 1.4 s here, the
    first time; then cached). The in-process job and a --dask task read C-ordered blocks."""
    from posekit.cli import batch, dask_batch

    data = np.asfortranarray(np.arange(600, dtype=dtype).reshape(200, 3))
    src, out = tmp_path / "f.npy", tmp_path / "out.npy"
    np.save(src, data)
    assert np.load(src, mmap_mode="r").flags.f_contiguous
    n = batch.convert(src, out, _c_only, ["a", "b", "c"], ["a", "b", "c"], chunk_rows=64)
    assert n == 200 and np.array_equal(np.load(out), 2.0 * data)
    with dask_batch._output(out, "npy", 200, ["a", "b", "c"], 64) as tmp:
        job = dask_batch._Job(str(src), "npy", tmp, "npy", _c_only, ("a", "b", "c"), (), 3,
                              200, 64)  # fmt: skip
        assert dask_batch._run_task(job, 0, 200) == 200
    assert np.array_equal(np.load(out), 2.0 * data)


def test_library_fk_hands_the_compiled_kernel_c_arrays_only(compiled_loaded, monkeypatch):
    from posekit import _fast

    real, seen = _fast._KERNELS["chain_fk"], []

    def recorder(chain, q, frame):
        seen.append(q.flags.c_contiguous)
        return real(chain, np.ascontiguousarray(q), frame)  # no compile here

    monkeypatch.setitem(_fast._KERNELS, "chain_fk", recorder)
    r = posekit.puma560()
    q = np.asfortranarray(r.random_q(1, 300))
    assert np.array_equal(r.fk_matrix(q), r.fk_matrix(np.ascontiguousarray(q)))
    assert seen and all(seen), seen


def test_minus_q_and_xyzw_give_the_rows_answer(poses):
    """q and -q, and the quaternion written x y z w (--xyzw), make one pose matrix: the same
    restarts, the same answer, bit for bit."""
    panda = posekit.robots.panda()
    rows = poses[[0, 1, 2, 3]]
    plain = ik_numeric.make_kernel(panda, None, degrees=True, xyzw=False)(rows)
    minus = rows.copy()
    minus[:, 3:] *= -1.0
    assert ik_numeric.make_kernel(panda, None, degrees=True, xyzw=False)(minus).tobytes() == (
        plain.tobytes()
    )
    xyzw = rows[:, [0, 1, 2, 4, 5, 6, 3]]
    assert ik_numeric.make_kernel(panda, None, degrees=True, xyzw=True)(xyzw).tobytes() == (
        plain.tobytes()
    )
    assert plain[:, -1].sum() >= 2
