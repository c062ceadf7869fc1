"""The posekit command as a whole: help with examples, exit codes in a real process."""

import json
import os
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import posekit
from posekit.cli.main import COMMANDS, INTERNAL_ERROR, build, main

SUBCOMMANDS = ("rot", "fk", "ik", "geo")


def test_top_level_help_lists_the_subcommands(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for name in COMMANDS:
        assert name in out
    assert "examples:" in out


def _examples(name):
    sub = build()[1][name]
    lines = sub.epilog.split("examples:")[1].splitlines()
    return [shlex.split(line) for line in lines if line.strip().startswith("posekit ")]


@pytest.mark.parametrize("name", SUBCOMMANDS)
def test_every_subcommand_help_has_examples_that_run(capsys, name, tmp_path, monkeypatch):
    with pytest.raises(SystemExit) as exc:
        main([name, "--help"])
    assert exc.value.code == 0 and "examples:" in capsys.readouterr().out
    examples = _examples(name)
    assert len(examples) >= 3
    monkeypatch.chdir(tmp_path)
    for argv in examples:
        if "--input" in argv:
            continue  # needs a file; the batch tests cover it
        assert main(argv[1:]) == 0, argv
        assert capsys.readouterr().out


def _posekit(*argv):
    env = dict(os.environ, PYTHONPATH=str(Path(posekit.__file__).resolve().parents[1]))
    return subprocess.run(
        [sys.executable, "-m", "posekit.cli.main", *argv],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )


def test_exit_codes_in_a_real_process():
    ok = _posekit("rot", "quat", "1", "0", "0", "0", "--to", "ypr")
    assert ok.returncode == 0 and "yaw" in ok.stdout
    data = _posekit("rot", "quat", "0", "0", "0", "0")
    assert data.returncode == 1 and data.stdout == ""
    assert data.stderr.startswith("posekit: error: expected non-zero quaternions")
    assert "Traceback" not in data.stderr
    usage = _posekit("rot", "quat", "1", "0", "0")
    assert usage.returncode == 2 and "usage: posekit rot" in usage.stderr
    assert _posekit("frobnicate").returncode == 2


def test_top_level_examples_run(capsys):
    from posekit.cli.main import EPILOG

    lines = [shlex.split(x) for x in EPILOG.splitlines() if x.strip().startswith("posekit ")]
    assert {argv[1] for argv in lines} >= set(SUBCOMMANDS)
    for argv in lines:
        if argv[1] == "tour":
            continue  # tests/cli/test_tour.py runs it
        assert main(argv[1:]) == 0, argv
        assert capsys.readouterr().out


def _interrupting_kernel(*args, **kwargs):
    def kernel(a):
        raise KeyboardInterrupt

    return kernel


def test_ctrl_c_in_a_batch_job_exits_130_quietly_and_leaves_no_file(capsys, tmp_path, monkeypatch):
    import posekit.cli.rot

    src = tmp_path / "ypr.csv"
    src.write_text("yaw,pitch,roll\n1,2,3\n")
    monkeypatch.setattr(posekit.cli.rot, "make_kernel", _interrupting_kernel)
    rc = main(["rot", "ypr", "--input", str(src), "--output", str(tmp_path / "q.npy")])
    out, err = capsys.readouterr()
    assert rc == 130 and out == "" and "Traceback" not in err and "KeyboardInterrupt" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ypr.csv"]  # no part file
    with pytest.raises(KeyboardInterrupt):  # --traceback shows it
        main(["--traceback", "rot", "ypr", "--input", str(src)])


def test_an_internal_valueerror_is_not_passed_off_as_a_data_error(capsys, monkeypatch):
    import posekit.cli.rot

    monkeypatch.setattr(posekit.SO3, "as_quat", _raise_from_numpy)
    assert main(["rot", "ypr", "1", "2", "3", "--to", "quat"]) == INTERNAL_ERROR == 70
    out, err = capsys.readouterr()
    assert out == "" and "Traceback" in err and "all the input array dimensions" in err
    assert err.rstrip().endswith("please report it with the traceback above")
    assert "posekit: internal error: ValueError:" in err and "posekit: error:" not in err
    # --json: the error object on stdout as well; --traceback: the exception itself
    assert main(["rot", "ypr", "1", "2", "3", "--to", "quat", "--json"]) == INTERNAL_ERROR
    out, err = capsys.readouterr()
    answer = json.loads(out)
    assert answer["command"] == "rot" and answer["error"].startswith("internal error: ValueError")
    with pytest.raises(ValueError, match="all the input array dimensions"):
        main(["--traceback", "rot", "ypr", "1", "2", "3", "--to", "quat"])


def _raise_from_numpy(*args, **kwargs):
    return np.concatenate([np.ones((1, 3)), np.ones((2, 1))], axis=-1)


def test_a_plain_valueerror_raised_inside_the_package_is_still_a_bug(monkeypatch):
    # numpy's C functions add no frame, so a bug in posekit's own code surfaces as a ValueError
    # "from posekit": only posekit.InputError counts as a refusal of the data
    import posekit.cli.rotreps

    namespace: dict = {}
    code = (
        "def buggy(*args, **kwargs):\n    raise ValueError('shapes (1,3) and (2,1) do not match')\n"
    )
    exec(compile(code, posekit.cli.rotreps.__file__, "exec"), namespace)
    monkeypatch.setattr(posekit.SO3, "as_quat", namespace["buggy"])
    assert main(["rot", "ypr", "1", "2", "3", "--to", "quat"]) == INTERNAL_ERROR


def test_traceback_flag_and_environment_reraise_data_errors(capsys, monkeypatch):
    argv = ["rot", "quat", "0", "0", "0", "0"]
    assert main(argv) == 1
    assert capsys.readouterr().err.startswith("posekit: error: expected non-zero quaternions")
    with pytest.raises(ValueError, match="non-zero quaternions"):
        main(["--traceback", *argv])
    monkeypatch.setenv("POSEKIT_TRACEBACK", "1")
    with pytest.raises(ValueError, match="non-zero quaternions"):
        main(argv)
    monkeypatch.setenv("POSEKIT_TRACEBACK", "0")
    assert main(argv) == 1


@pytest.mark.parametrize("value", ["no", "0", "false", "off", ""])
def test_posekit_traceback_other_than_1_true_yes_is_off(capsys, monkeypatch, value):
    monkeypatch.setenv("POSEKIT_TRACEBACK", value)
    assert main(["rot", "quat", "0", "0", "0", "0"]) == 1
    assert capsys.readouterr().err.startswith("posekit: error:")


@pytest.mark.parametrize("value", ["1", "true", "YES"])
def test_posekit_traceback_on(monkeypatch, value):
    monkeypatch.setenv("POSEKIT_TRACEBACK", value)
    with pytest.raises(ValueError, match="non-zero quaternions"):
        main(["rot", "quat", "0", "0", "0", "0"])


def test_traceback_after_the_command_is_the_global_option():
    with pytest.raises(ValueError, match="non-zero quaternions"):
        main(["rot", "quat", "0", "0", "0", "0", "--traceback"])


def test_traceback_keeps_a_usage_errors_status_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--traceback", "rot", "ypr", "1", "2", "3", "--to", "quat", "quat"])
    err = capsys.readouterr().err
    assert exc.value.code == 2
    assert "Traceback (most recent call last)" in err and "more than once" in err


def test_the_command_line_loads_no_batch_module_for_a_single_conversion():
    code = (
        "import sys; from posekit.cli.main import main; main(['rot', 'quat', '1', '0', '0', '0']);"
        "sys.stdout.flush(); print('posekit.cli.batch' in sys.modules, file=sys.stderr)"
    )
    env = dict(os.environ, PYTHONPATH=str(Path(posekit.__file__).resolve().parents[1]))
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60
    )
    assert done.returncode == 0 and done.stderr.strip() == "False"


def test_tour_help_has_examples(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["tour", "--help"])
    out = capsys.readouterr().out
    assert exc.value.code == 0 and "examples:" in out and "posekit tour --out" in out


@pytest.mark.parametrize(
    "argv",
    [
        ["rot", "quat", "0", "0", "0", "0"],
        ["rot", "matrix", "1", "0", "0", "0", "1", "0", "0", "0", "-1"],
        ["geo", "llh", "91", "0", "0"],
        ["fk", "puma560", "0", "0", "0", "0", "0", "nan"],
        ["ik", "puma560", "--matrix", *["0"] * 16],
        ["ik", "puma560", "--xyz", "2", "0", "0", "--ypr", "0", "0", "0"],
    ],
)
def test_json_failure_is_an_error_object_on_stdout_and_exit_1(capsys, argv):
    assert main([*argv, "--json"]) == 1
    out, err = capsys.readouterr()
    doc = json.loads(out)
    assert doc["command"] == argv[0] and err == f"posekit: error: {doc['error']}\n"


@pytest.mark.parametrize("command", [["rot", "ypr", "1", "2", "3"], ["fk", "puma560", *"000000"]])
def test_json_with_precision_is_a_usage_error(capsys, command):
    with pytest.raises(SystemExit) as exc:
        main([*command, "--json", "--precision", "2"])
    assert exc.value.code == 2
    assert "--json holds every float64 digit" in capsys.readouterr().err


def test_a_reader_that_goes_away_ends_the_job_quietly_with_the_sigpipe_status(tmp_path):
    # `posekit ... | head -1`: 141 (128 + SIGPIPE) like `yes | head`, and no traceback
    np.save(tmp_path / "ypr.npy", np.zeros((200_000, 3)))
    proc = subprocess.Popen(
        [sys.executable, "-m", "posekit.cli.main", "rot", "ypr", "--input", "ypr.npy", "--to", "quat"],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        env={**os.environ, "PYTHONPATH": str(Path(posekit.__file__).parents[1])},
    )  # fmt: skip
    assert proc.stdout.readline() == b"w,x,y,z\n"
    proc.stdout.close()  # the reader goes away with megabytes still to come
    err = proc.stderr.read()
    assert proc.wait(timeout=60) == 141
    assert b"Traceback" not in err and b"BrokenPipe" not in err
