"""Review 13 (the command line and its files): defects found by the hunt, regression tests."""

from __future__ import annotations

import numpy as np
import pytest

from cli_helpers import run
from posekit.cli.main import main

TRAJ = ["traj", "puma560", "--to", "20", "20", "20", "20", "20", "20", "--duration", "1"]


def usage_error(capsys, *argv):
    """stderr of a command line that must be a usage error (exit status 2)."""
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    assert exc.value.code == 2
    return capsys.readouterr().err


# ------------------------------------------------------------- options given twice, empty names


@pytest.mark.parametrize(
    "repeat",
    [
        ["--from", "0", "0", "0", "0", "0", "0", "--from", "10", "10", "10", "10", "10", "10"],
        ["--from", "0", "0", "0", "0", "0", "0", "--to", "5", "5", "5", "5", "5", "5"],
        [
            "--from",
            "0",
            "0",
            "0",
            "0",
            "0",
            "0",
            "--profile",
            "quintic",
            "--profile",
            "trapezoidal",
        ],
        [
            "--from",
            "0",
            "0",
            "0",
            "0",
            "0",
            "0",
            "--cartesian",
            "screw",
            "--cartesian",
            "decoupled",
        ],
    ],
)
def test_traj_refuses_a_repeated_option(capsys, repeat):
    # traj --from A --from B started at B (argparse keeps the last value silently); the other
    # commands' one-value options refuse a repeat (parsing.Once)
    err = usage_error(capsys, *TRAJ, "--rate", "1", *repeat)
    assert "given more than once" in err


def test_traj_once_still_reads_one_from_and_to(capsys):
    rc, out, err = run(capsys, *TRAJ, "--rate", "1", "--from", "0", "0", "0", "0", "0", "0")
    assert rc == 0, err
    rows = np.array([r.split(",") for r in out.splitlines()[1:]], dtype=float)
    np.testing.assert_allclose(rows[:, 1:7], [[0.0] * 6, [20.0] * 6], atol=1e-12)


def test_tour_refuses_a_repeated_out(capsys, tmp_path):
    # tour --out a --out b wrote into b only
    err = usage_error(capsys, "tour", "--out", tmp_path / "a", "--out", tmp_path / "b")
    assert "--out given more than once" in err


@pytest.mark.parametrize("command", [["rot", "quat"], ["fk", "puma560"], ["geo", "llh"]])
def test_an_empty_input_name_is_refused_as_a_file_name(capsys, command):
    # --input '' was taken for no --input: "expected quat as 4 numbers ..., got 0"
    err = usage_error(capsys, *command, "--input", "")
    assert "input file ''" in err


def test_an_empty_output_name_without_input_is_refused(capsys):
    # rot ypr 1 2 3 --output '' printed the answer on stdout, the option silently dropped
    err = usage_error(capsys, "rot", "ypr", "1", "2", "3", "--output", "")
    assert "--output needs --input" in err
