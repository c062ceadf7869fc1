"""The command line as a process (issue 10, section 4): what it does when stdout is full or
closed, when it is terminated, on a non-UTF-8 stream, and with a typo after ``--to``."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import posekit

ENV = {**os.environ, "PYTHONPATH": str(Path(posekit.__file__).parents[1])}
ENV.pop("POSEKIT_TRACEBACK", None)
POSEKIT = [sys.executable, "-m", "posekit.cli.main"]
full_device = pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")


def posekit_process(*argv, stdout=subprocess.PIPE, env=None, cwd=None, **kw):
    return subprocess.run(
        [*POSEKIT, *map(str, argv)],
        stdout=stdout, stderr=subprocess.PIPE, text=True, env=env or ENV, cwd=cwd,
        timeout=120, **kw,
    )  # fmt: skip


def one_line_error(proc, code=1):
    """The process ended with ``code`` and one ``posekit: error:`` line, no traceback."""
    assert proc.returncode == code, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("posekit: error: "), proc.stderr
    return lines[0]


JSON_COMMANDS = [
    ["rot", "ypr", 1, 2, 3, "--to", "quat", "--json"],
    ["fk", "puma560", 0, 0, 90, 0, 0, 0, "--json"],
    ["ik", "puma560", "--fk", 20, -40, 60, 10, 30, 45, "--json"],
    ["geo", "llh", 48, 11, 500, "--to", "ecef", "--json"],
    ["rot", "quat", 0, 0, 0, 0, "--json"],  # a data error with --json
    ["rot", "ypr", 1, 2, 3, "--to", "quat"],
    ["tour"],
]


@full_device
@pytest.mark.parametrize("argv", JSON_COMMANDS)
def test_a_full_disk_is_one_line_and_exit_1_with_and_without_json(argv):
    # regression: with --json, OSError [Errno 28] printed a double traceback
    with open("/dev/full", "w") as full:
        proc = posekit_process(*argv, stdout=full)
    line = one_line_error(proc)
    if argv[:2] != ["rot", "quat"]:
        assert "cannot write to stdout" in line


@pytest.mark.parametrize(
    "argv", [["rot", "ypr", 1, 2, 3], ["rot", "ypr", "--input", "ok.csv"], ["tour"]]
)
def test_a_closed_stdout_is_an_error_not_a_lost_answer(tmp_path, argv):
    # regression: `>&-` exited 0 with the answer lost, or AttributeError on None.write
    (tmp_path / "ok.csv").write_text("1,2,3\n")
    proc = posekit_process(*argv, stdout=subprocess.DEVNULL, cwd=tmp_path, close_fds=True,
                           preexec_fn=lambda: os.close(1))  # fmt: skip
    assert "stdout is closed" in one_line_error(proc)


def test_a_closed_stdout_is_fine_when_the_output_goes_to_a_file(tmp_path):
    (tmp_path / "ok.csv").write_text("1,2,3\n")
    proc = posekit_process("rot", "ypr", "--input", "ok.csv", "--output", "o.csv", "--to", "quat",
                           stdout=subprocess.DEVNULL, cwd=tmp_path, preexec_fn=lambda: os.close(1))  # fmt: skip
    assert proc.returncode == 0 and (tmp_path / "o.csv").read_text().startswith("w,x,y,z\n")


@pytest.mark.parametrize(("signame", "status"), [("SIGTERM", 143), ("SIGHUP", 129)])
def test_sigterm_and_sighup_leave_no_part_file_and_the_output_untouched(tmp_path, signame, status):
    # regression: SIGTERM / SIGHUP left a hidden .out.csv.*.part file (SIGINT was clean)
    if not hasattr(signal, signame):
        pytest.skip(f"no {signame} here")
    out = tmp_path / "out.csv"
    out.write_text("old\n")
    proc = subprocess.Popen(
        [*POSEKIT, "rot", "ypr", "--input", "-", "--output", "out.csv", "--to", "quat"],
        cwd=tmp_path, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        env=ENV,
    )  # fmt: skip
    proc.stdin.write(b"yaw,pitch,roll\n1,2,3\n")  # stdin stays open: the job waits for more
    proc.stdin.flush()
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(".out.csv.*.part")) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert list(tmp_path.glob(".out.csv.*.part")), "the job never opened its output"
    proc.send_signal(getattr(signal, signame))
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == status, err
    assert b"Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]
    assert out.read_text() == "old\n"


@pytest.mark.parametrize(
    ("argv", "typo", "close"),
    [
        (["rot", "ypr", 1, 2, 3, "--to", "quat", "rotvek"], "rotvek", "rotvec"),
        (["rot", "--to", "quat", "matirx", "ypr", 1, 2, 3], "matirx", "matrix"),
        (["geo", "llh", 1, 2, 3, "--to", "ecef", "enuu", "--origin", 0, 0, 0], "enuu", "enu"),
        (["geo", "llh", 1, 2, 3, "--to", "ecfe"], "ecfe", "ecef"),
    ],
)
def test_a_typo_after_to_is_an_unknown_representation_with_the_close_match(argv, typo, close):
    # regression: "expected numbers for ypr, got 'rotvek'" / "--origin is for enu, ned and aer"
    proc = posekit_process(*argv)
    assert proc.returncode == 2
    assert f"unknown representation {typo!r}; did you mean {close!r}?" in proc.stderr


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda d: "", "expected a folder for the figures, got ''"),
        (lambda d: (d / "f.txt").write_text("x") and "f.txt", "'f.txt' is a file"),
        (lambda d: (d / "f.txt").write_text("x") and "f.txt/sub", "is a file, so"),
    ],
)
def test_tour_out_is_checked_before_any_output(tmp_path, make, message):
    # regression: --out "" wrote into the current folder; --out FILE printed the tour first
    proc = posekit_process("tour", "--out", make(tmp_path), cwd=tmp_path)
    assert proc.returncode == 2 and proc.stdout == "" and message in proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) in ([], ["f.txt"])


@pytest.mark.parametrize("encoding", ["cp1252", "ascii", "latin-1"])
@pytest.mark.parametrize(
    "argv",
    [
        ["tour"],
        ["rot", "matrix", 1, 0, 0, 0, 1, 0, 0, 0, 2],  # "|RᵀR − I|" in the error
        ["rot", "ypr", 30, 20, 10, "--to", "euler", "zyx", "--intrinsic", "--json"],  # z y' x''
        ["geo", "--help"],
        ["rot", "--help"],  # "max |RᵀR − I|" in --atol's help
    ],
)
def test_every_output_survives_a_stream_that_is_not_utf8(argv, encoding):
    # regression: PYTHONIOENCODING=cp1252 posekit tour died on '←' in the SE3 repr
    proc = subprocess.run(
        [*POSEKIT, *map(str, argv)], capture_output=True, timeout=120,
        env={**ENV, "PYTHONIOENCODING": encoding},
    )  # fmt: skip
    assert proc.returncode in (0, 1), proc.stderr.decode("utf-8", "replace")
    for stream in (proc.stdout, proc.stderr):
        stream.decode(encoding)  # strict: every byte is of the stream's encoding
    assert b"UnicodeEncodeError" not in proc.stderr and b"Traceback" not in proc.stderr
    if argv == ["tour"]:
        assert proc.stdout.count(b"\n") > 100 and b"OK " in proc.stdout


def test_ascii_spellings_are_readable():
    from posekit.cli.streams import ascii_spelling

    assert ascii_spelling("R⁻¹ = Rᵀ, θ ≤ 90°, x₁₂ ← ✓") == "R^-1 = R^T, theta <= 90 deg, x_12 <- OK"
    assert ascii_spelling("Φ ö é ⧫") == "Phi oe e ?"


def test_the_real_process_reads_the_numbers_of_every_spelling():
    proc = posekit_process("rot", "rotvec", "-1e-3", "-.5", "-inf", "--radians")
    assert proc.returncode == 1 and "number 3 is '-inf'" in proc.stderr
    ok = posekit_process("rot", "rotvec", "-1e-3", "-.5E+0", "-0", "--to", "rotvec", "--json")
    assert ok.returncode == 0, ok.stderr
    values = json.loads(ok.stdout)["to"]["rotvec"]["values"]
    np.testing.assert_allclose(values, [[-1e-3, -0.5, 0.0]], atol=1e-15)


def test_a_closed_stdin_or_stderr_is_refused_or_quiet_not_a_crash(tmp_path):
    proc = posekit_process("rot", "ypr", "--input", "-", "--to", "quat",
                           preexec_fn=lambda: os.close(0))  # fmt: skip
    assert "stdin is closed" in one_line_error(proc)
    proc = subprocess.run(
        [*POSEKIT, "rot", "quat", "0", "0", "0", "0"], stdout=subprocess.PIPE, env=ENV,
        preexec_fn=lambda: os.close(2), timeout=120,
    )  # fmt: skip
    assert proc.returncode == 1 and proc.stdout == b""  # the message is not put on stdout
