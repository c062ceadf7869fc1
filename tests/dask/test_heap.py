"""``posekit.dask.heap_kept``: under Dask's worker setting ``MALLOC_TRIM_THRESHOLD_=65536``
every block-sized numpy temporary is a fresh mmap whose pages fault in; within the context they
reuse the heap (page faults counted by getrusage in a fresh process: they do not depend on the
machine's load), and after it the environment's setting holds again. Without that variable
the context changes nothing (glibc keeps adjusting its thresholds itself)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

SCRIPT = """
import resource, numpy as np
from posekit.dask import heap_kept, _Heap

def faults(kept):
    a = np.ones((65_536, 3))
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    if kept:
        with heap_kept(), heap_kept():  # nested
            for _ in range(50):
                b = a * 2.0 + 1.0  # two temporaries of 1.5 MB per round
    else:
        for _ in range(50):
            b = a * 2.0 + 1.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before

print(faults(False), faults(True), faults(False), _Heap.users, _Heap.libc is not None)
"""


def _run(env: dict[str, str]) -> list[str]:
    full = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_")} | env
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT], env=full, capture_output=True, text=True, check=True
    )
    return out.stdout.split()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's malloc (Linux)")
def test_dask_worker_setting_faults_per_block_but_not_within():
    before, kept, after, users, libc = _run({"MALLOC_TRIM_THRESHOLD_": "65536"})
    assert int(before) > 50 * 300  # ~ 2 x 367 fresh pages a round
    assert int(kept) < int(before) / 20
    assert int(after) > 50 * 300  # the environment's setting again
    assert users == "0" and libc == "True"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's malloc (Linux)")
def test_without_the_setting_nothing_changes():
    before, kept, after, users, libc = _run({})
    assert int(kept) < 50 * 300
    assert int(before) < 50 * 300 and int(after) < 50 * 300  # glibc's own adjustment
    assert users == "0" and libc == "False"  # the C library was not even looked up
