"""Options anywhere on the command line; ``--to`` stops at the first non-representation."""

from pathlib import Path

import numpy as np
import pytest

import posekit as pk
from cli_helpers import run
from cli_helpers import run_json as doc
from posekit.cli import _common
from posekit.cli.errors import UsageError
from posekit.cli.main import main
from posekit.cli.parsing import split_names
from posekit.cli.rotreps import ROTATIONS


@pytest.mark.parametrize(
    ("mixed", "plain"),
    [
        (["rot", "quat", "--xyzw", "0", "0", "0", "1", "--to", "ypr"],
         ["rot", "quat", "0", "0", "0", "1", "--to", "ypr", "--xyzw"]),
        (["fk", "puma560", "--links", "0", "0", "90", "0", "0", "0"],
         ["fk", "puma560", "0", "0", "90", "0", "0", "0", "--links"]),
        (["rot", "ypr", "--radians", "1", "2", "3"], ["rot", "ypr", "1", "2", "3", "--radians"]),
        (["geo", "llh", "--ellipsoid", "grs80", "0", "0", "0"],
         ["geo", "llh", "0", "0", "0", "--ellipsoid", "grs80"]),
        (["rot", "--to", "quat", "ypr", "30", "20", "10"],
         ["rot", "ypr", "30", "20", "10", "--to", "quat"]),
        (["geo", "--to", "ecef", "llh", "48", "11", "500"],
         ["geo", "llh", "48", "11", "500", "--to", "ecef"]),
        (["rot", "ypr", "--to", "quat", "1", "2", "3"], ["rot", "ypr", "1", "2", "3", "--to", "quat"]),
        (["rot", "euler", "zyx", "--extrinsic", "1", "2", "3", "--to", "euler", "zyx", "quat"],
         ["rot", "euler:zyx:extrinsic", "1", "2", "3", "--to", "euler:zyx:extrinsic", "quat"]),
    ],
)  # fmt: skip
def test_options_between_a_representation_and_its_numbers(capsys, mixed, plain):
    assert doc(capsys, *mixed) == doc(capsys, *plain)


def test_to_keeps_the_numbers_after_it_and_the_answer_is_the_librarys(capsys):
    d = doc(capsys, "rot", "--to", "quat", "matrix", "ypr", "30", "20", "10")
    assert list(d["to"]) == ["quat", "matrix"] and d["from"]["repr"] == "ypr"
    expected = pk.SO3.from_ypr([30.0, 20.0, 10.0], degrees=True).as_quat()
    np.testing.assert_allclose(d["to"]["quat"]["values"][0], expected, atol=1e-15)


def test_to_before_the_numbers_in_batch_mode_writes_the_named_outputs(tmp_path, capsys):
    src, out = tmp_path / "a.csv", tmp_path / "o.csv"
    src.write_text("yaw,pitch,roll\n30,20,10\n")
    rc, _, err = run(capsys, "rot", "ypr", "--input", src, "--output", out, "--to", "quat")
    assert rc == 0, err
    header, row = out.read_text().splitlines()
    assert header == "w,x,y,z"
    expected = pk.SO3.from_ypr([30.0, 20.0, 10.0], degrees=True).as_quat()
    np.testing.assert_allclose([float(v) for v in row.split(",")], expected, atol=1e-15)


def test_output_without_input_is_named_as_the_problem(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["rot", "ypr", "--output", "o.csv", "--to", "quat", "1", "2", "3"])
    assert exc.value.code == 2
    assert "--output needs --input" in capsys.readouterr().err


def test_split_names_reads_the_to_list_up_to_the_first_number():
    def split(*tokens):
        return split_names(tokens, ROTATIONS.width, ROTATIONS.unknown)

    assert split("quat", "euler", "zyx", "2") == ([["quat"], ["euler", "zyx"]], ["2"])
    assert split("quat", "ypr", "-1", "x") == ([["quat"], ["ypr"]], ["-1", "x"])
    assert split("euler", "-1", "2") == ([["euler"]], ["-1", "2"])  # no sequence: a number
    with pytest.raises(UsageError, match=r"unknown representation 'rotvek'; did you mean 'rotvec'"):
        split("quat", "rotvek", "1")


def test_the_argument_list_is_parsed_without_private_argparse_hooks():
    # regression: argparse's private _negative_number_matcher was patched, and argv rewritten
    # up to four times; now negative numbers are marked once (protect) and nothing else changes
    import argparse

    from posekit.cli import parsing

    for path in Path(_common.__file__).parent.rglob("*.py"):
        source = path.read_text()
        for private in ("_negative_number_matcher", "argparse._", "._actions", "_option_string"):
            assert private not in source, (path.name, private)
    assert parsing.protect(["-1e-3", "--to", "-inf", "x-1"])[1:] == ["--to", "\0-inf", "x-1"]
    assert parsing.restore(argparse.Namespace(v=["\0-1", "2"], s="\0-.5")) == argparse.Namespace(
        v=["-1", "2"], s="-.5"
    )


@pytest.mark.parametrize(
    ("mixed", "plain"),
    [
        (["--to", "matrix", "quat", "--xyzw", "0", "0", "0", "1"],
         ["quat", "0", "0", "0", "1", "--xyzw", "--to", "matrix"]),
        (["--to", "quat", "ypr", "--radians", "1", "2", "3"],
         ["ypr", "1", "2", "3", "--radians", "--to", "quat"]),
        (["1", "2", "3", "--to", "quat", "ypr"], ["ypr", "1", "2", "3", "--to", "quat"]),
    ],
)  # fmt: skip
def test_the_last_to_name_is_the_input_with_options_in_between(capsys, mixed, plain):
    assert doc(capsys, "rot", *mixed) == doc(capsys, "rot", *plain)


def test_the_last_to_name_is_the_input_before_a_double_dash(capsys):
    rc, out, err = run(capsys, "rot", "--to", "quat", "ypr", "--", "1", "2", "3")
    assert rc == 0, err
    assert out == run(capsys, "rot", "ypr", "1", "2", "3", "--to", "quat")[1]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["rot", "--to", "ypr", "30", "20", "10"], "posekit rot ypr 30 20 10 --to quat"),
        (["geo", "--to", "ecef", "48", "11", "500"], "posekit geo llh 48 11 500 --to ecef"),
        (["rot", "ypr", "1", "2", "3", "--to", "euler", "--extrinsic"], "euler needs a sequence"),
        (["rot", "--to", "euler", "-1", "2", "3"], "euler needs a sequence"),
        (["rot", "euler", "30", "20", "10"], "euler needs a sequence"),
    ],
)
def test_a_missing_input_or_euler_sequence_is_named(capsys, argv, message):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    err = capsys.readouterr().err
    assert exc.value.code == 2 and message in err, err


def test_negative_numbers_in_every_spelling_are_values_not_options(capsys):
    d = doc(capsys, "rot", "rotvec", "-1e-3", "-.5", "-0", "--to", "rotvec", "--radians")
    np.testing.assert_allclose(d["to"]["rotvec"]["values"][0], [-1e-3, -0.5, 0.0], atol=1e-15)


def test_version_and_unknown_command(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.strip() == f"posekit {pk.__version__}"
    with pytest.raises(SystemExit) as exc:
        main(["frobnicate", "1"])
    assert exc.value.code == 2 and "unknown command 'frobnicate'" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main([])
    assert exc.value.code == 2 and "expected a command" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv",
    [
        ["geo", "llh", "0", "0", "1", "--t", "enu", "ned", "--origin", "0", "0", "0"],
        ["rot", "--fr=ypr", "--to", "quat", "matrix", "1", "2", "3"],
        ["rot", "ypr", "1", "2", "3", "--rad"],
        ["fk", "puma560", "0", "0", "0", "0", "0", "0", "--li"],
        [
            "ik",
            "puma560",
            "--fk",
            "0",
            "0",
            "0",
            "0",
            "0",
            "0",
            "--near",
            "0",
            "0",
            "0",
            "0",
            "0",
            "0",
        ],
        ["tour", "--ou", "x"],
        ["--trace", "rot", "ypr", "1", "2", "3"],
    ],
)
def test_abbreviated_options_are_a_usage_error(capsys, argv):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert "unrecognized arguments" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv",
    [
        ["geo", "llh", "48.1", "11.5", "500", "--to", "enu", "--origin", "48", "11", "500",
         "--origin", "0", "0", "0"],
        ["geo", "llh", "0", "0", "0", "--to", "ecef", "--ellipsoid", "grs80", "--ellipsoid=wgs84"],
        ["rot", "--from", "ypr", "--from", "quat", "1", "0", "0", "0", "--to", "ypr"],
        ["rot", "ypr", "1", "2", "3", "--to", "quat", "--precision", "2", "--precision", "3"],
        ["fk", "puma560", "--input", "a.csv", "--input", "b.csv"],
    ],
)  # fmt: skip
def test_a_repeated_one_value_option_is_refused_not_silently_replaced(capsys, argv):
    # regression: argparse kept the last --origin, --ellipsoid, --from, --precision, --input
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    assert "given more than once; give it once" in capsys.readouterr().err
