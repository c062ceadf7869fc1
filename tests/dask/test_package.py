"""``posekit.dask`` as a package of parts: importing it loads no dask (the parts import dask
inside their functions), and :class:`~posekit.dask.RowError` keeps its public name in
tracebacks and pickles, as when it was defined in one module."""

import pickle
import subprocess
import sys
import traceback

import numpy as np
import pytest

import posekit.dask as pkd
from posekit.errors import NotARotationError


def test_importing_posekit_dask_loads_no_dask():
    code = "import sys, posekit.dask; print(sorted({m.split('.')[0] for m in sys.modules}))"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert "'posekit'" in out and "'numpy'" in out
    assert "'dask'" not in out and "'distributed'" not in out


def test_row_error_is_named_posekit_dask_row_error():
    R = np.broadcast_to(np.eye(3), (6, 3, 3)).copy()
    R[4] *= 2.0  # det 8: refused
    with pytest.raises(pkd.RowError) as info:
        pkd.quat_from_matrix(R, chunk_rows=4).compute(scheduler="sync")
    err = info.value
    assert err.row == 4 and isinstance(err.cause, NotARotationError)
    shown = traceback.format_exception_only(type(err), err)[-1]
    assert shown == f"posekit.dask.RowError: row 4: {err.cause}\n"
    assert (type(err).__module__, type(err).__qualname__) == ("posekit.dask", "RowError")
    # protocol 2 spells the class's global as "module\nname"; the cause may carry tracebacks
    # (distributed installs tblib's pickling), so only the class reference is checked
    assert b"cposekit.dask\nRowError\n" in pickle.dumps(err, protocol=2)
    for protocol in range(2, pickle.HIGHEST_PROTOCOL + 1):
        back = pickle.loads(pickle.dumps(err, protocol=protocol))  # found by that name
        assert type(back) is pkd.RowError and back.row == 4 and str(back) == str(err)
        assert type(back.cause) is NotARotationError and back.cause.det == err.cause.det == 8.0


def test_every_public_name_resolves_to_one_object():
    """The names of ``__all__`` and the helpers others import (the CLI's ``heap_kept``, the
    task ``run_block``, the thresholds) are the package's, not copies."""
    from posekit.dask import _heap, _partition, _refusals

    names = {*pkd.__all__, "run_block", "TASK_MMAP_THRESHOLD", "TASK_TRIM_THRESHOLD"}
    assert all(hasattr(pkd, n) for n in names)
    assert pkd.heap_kept is _heap.heap_kept and pkd.run_block is _refusals.run_block
    assert pkd.map is _partition.map and pkd.DEFAULT_CHUNK_ROWS == 1 << 20
    assert pkd.TASK_MMAP_THRESHOLD == 32 << 20 and pkd.TASK_TRIM_THRESHOLD == 256 << 20
