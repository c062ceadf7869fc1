"""Numbers on the command line: the batch files' grammar, and inf / NaN refused as data."""

import pytest

from cli_helpers import run
from posekit.cli.grammar import is_number


def failing(capsys, *argv, code):
    try:
        rc, _, err = run(capsys, *argv)
    except SystemExit as exc:
        rc, err = exc.code, capsys.readouterr().err
    assert rc == code, err
    return err


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["rot", "matrix", "inf", 0, 0, 0, 1, 0, 0, 0, 1, "--to", "quat"], "number 1 is 'inf'"),
        (["rot", "quat", "inf", 0, 0, 0], "quat: number 1 is 'inf'"),
        (["rot", "axis-angle", 1, 0, 0, "inf"], "axis-angle: number 4 is 'inf'"),
        (["rot", "ypr", "-.5", "-1e-3", "-inf"], "ypr: number 3 is '-inf'"),
        (["rot", "quat", 1, 0, 0, 0, 1, "nan", 0, 0], "number 6 is 'nan'"),
        (["geo", "llh", 0, 0, 0, "--to", "enu", "--origin", "inf", 0, 0], "--origin: number 1"),
        (["geo", "ecef", 1, "NaN", 1], "ecef: number 2 is 'NaN'"),
        (["fk", "puma560", 0, 0, 0, 0, 0, "inf"], "joint angles: number 6 is 'inf'"),
        (["ik", "puma560", "--xyz", "nan", 0, 0, "--ypr", 0, 0, 0], "--xyz: number 1 is 'nan'"),
    ],
)
def test_a_non_finite_number_is_a_data_error_naming_value_and_position(capsys, argv, named):
    err = failing(capsys, *argv, code=1)
    assert err.startswith("posekit: error: ") and named in err and "expected a finite" in err


@pytest.mark.parametrize("token", ["1_0", "١", "1e", "0x10", " 1", "1.0.0"])
def test_the_command_line_reads_the_batch_grammar_only(capsys, token):
    assert not is_number(token)
    err = failing(capsys, "rot", "ypr", token, 0, 0, code=2)
    assert f"expected numbers for ypr, got {token!r}" in err


@pytest.mark.parametrize("token", ["1", "-1", "+.5", "1.", "1e3", "-1E-3", "inf", "-Infinity"])
def test_the_grammar_takes_what_numpy_loadtxt_reads(token):
    assert is_number(token)
