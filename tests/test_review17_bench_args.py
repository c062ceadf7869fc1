"""``python -m benchmarks`` with an argument it does not know (session 17): ``--help`` started
the whole run (many minutes) and ``--only=typo`` ran nothing and exited 0. Both now print the
usage and exit 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("args", [["--help"], ["--smoke", "--only=no_such_module"], ["-x"]])
def test_unknown_arguments_print_the_usage_and_exit_2(args):
    run = subprocess.run(
        [sys.executable, "-m", "benchmarks", *args],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert run.returncode == 2, run.stdout[-500:]
    assert "usage: python -m benchmarks" in run.stderr
    assert "sweep" in run.stderr  # the module names are listed
    assert run.stdout == ""  # nothing ran
