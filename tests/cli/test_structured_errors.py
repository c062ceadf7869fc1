"""The library's refusals carry their facts as fields (posekit.errors), and the command line
reads the fields, not the English: rewording a library message keeps every CLI hint."""

import copy
import pickle

import numpy as np
import pytest

import posekit as pk
from cli_helpers import run
from posekit.errors import EulerSequenceError, InputError, LatitudeError, NotARotationError

ROUNDED = [0.0, -0.7071, 0.7071, 1, 0, 0, 0, 0.7071, 0.7071]  # 4 printed decimals


def test_not_a_rotation_carries_err_det_atol_and_index():
    M = np.array([np.eye(3), np.reshape(ROUNDED, (3, 3))])
    with pytest.raises(NotARotationError) as info:
        pk.SO3.from_matrix(M)
    e = info.value
    R = M[1]
    assert e.index == (1,) and e.atol == 1e-6
    assert e.err == pytest.approx(np.max(np.abs(R.T @ R - np.eye(3))), rel=1e-12)
    assert e.det == pytest.approx(np.linalg.det(R), rel=1e-12)
    assert isinstance(e, InputError) and isinstance(e, ValueError)
    with pytest.raises(NotARotationError) as one:
        pk.SO3.from_matrix(np.diag([1.0, 1.0, -1.0]))
    assert one.value.index is None and one.value.det == -1.0


@pytest.mark.parametrize(
    ("seq", "convention", "problem"),
    [
        ("ZYX", "intrinsic", "upper_case"),
        ("zyy", "intrinsic", "unknown"),
        ("zyx", None, "no_convention"),
        ("zy'x''", "extrinsic", "primed_extrinsic"),
        ("z'yx", None, "bad_primes"),
        ("zyx", "sideways", "bad_convention"),
    ],
)
def test_euler_refusals_name_their_problem(seq, convention, problem):
    with pytest.raises(EulerSequenceError) as info:
        pk.SO3.from_euler([0.1, 0.2, 0.3], seq, convention=convention)
    e = info.value
    assert (e.seq, e.convention, e.problem) == (seq, convention, problem)


def test_a_latitude_refusal_carries_the_value_and_unit():
    with pytest.raises(LatitudeError) as info:
        pk.geodesy.ecef_from_geodetic([[0.0, 0, 0], [2.0, 0, 0]])
    assert info.value.value == 2.0 and info.value.degrees is False


@pytest.mark.parametrize(
    "exc",
    [
        NotARotationError(0.5, 1.0, 1e-6, (3,)),
        EulerSequenceError("m", seq="zyx", problem="no_convention", convention=None),
        LatitudeError("m", value=91.0, degrees=True),
    ],
)
def test_structured_errors_copy_and_pickle_with_their_fields(exc):
    for again in (copy.copy(exc), pickle.loads(pickle.dumps(exc))):
        assert type(again) is type(exc) and str(again) == str(exc)
        assert again.__dict__ == exc.__dict__


def _reworded(cls):
    """``cls`` with every message replaced by English the CLI has never seen."""

    class Reworded(cls):
        def __str__(self):
            return "Sorry, no."

    return Reworded


def test_rewording_the_library_keeps_the_cli_hints(capsys, monkeypatch):
    # regression: cli/messages.py regex-parsed groups/so3.py's English; a rewording there
    # silently dropped the --atol hint. The fields carry it now.
    import posekit.groups.so3 as so3_module
    import posekit.ops._euler_sequence as euler_module  # where the sequences are parsed

    rot = _reworded(NotARotationError)
    monkeypatch.setattr(so3_module, "NotARotationError", rot)
    rc, _, err = run(capsys, "rot", "matrix", *ROUNDED, "--to", "quat")
    assert rc == 1 and "Sorry" not in err
    assert "--atol 2e-05 (at most 0.1) accepts it if the matrix is only rounded" in err

    monkeypatch.setattr(euler_module, "EulerSequenceError", _reworded(EulerSequenceError))
    euler_module._parse.cache_clear()
    try:
        with pytest.raises(EulerSequenceError, match="Sorry"):  # the rewording is in effect
            pk.SO3.from_euler([1, 2, 3], "zyx")
        with pytest.raises(SystemExit):
            run(capsys, "rot", "euler", "zyx", 1, 2, 3, "--to", "quat")
    finally:
        euler_module._parse.cache_clear()
    err = capsys.readouterr().err
    assert "Sorry" not in err and "SEQ:intrinsic (rotated axes) or SEQ:extrinsic" in err


def test_the_latitude_hint_is_read_by_field(capsys, monkeypatch):
    import posekit.geodesy.ecef as ecef_module

    monkeypatch.setattr(ecef_module, "LatitudeError", _reworded(LatitudeError))
    rc, _, err = run(capsys, "geo", "llh", 2, 0, 0, "--radians")
    assert rc == 1 and "Sorry" not in err
    assert "got 2.0 (radians); if 2.0 is in degrees, drop --radians" in err


def test_the_cli_messages_module_parses_no_library_english():
    import ast
    from pathlib import Path

    import posekit.cli.messages as messages

    tree = ast.parse(Path(messages.__file__).read_text())
    docstrings = {id(ast.get_docstring(n, clean=False)) for n in ast.walk(tree)
                  if isinstance(n, ast.Module | ast.FunctionDef)}  # fmt: skip
    strings = [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
               and isinstance(n.value, str) and id(n.value) not in docstrings]  # fmt: skip
    for phrase in ("pass atol=", "degrees=True", "convention='", "RᵀR − I| = ("):
        assert not any(phrase in text for text in strings), phrase


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["geo", "aer", "10", "95", "5", "--to", "enu", "--origin", "48", "11", "500"],
            "expected elevations in [-90°, 90°], got 95.0 (degrees)",
        ),
        (
            [
                "geo",
                "aer",
                "0.1",
                "1.2",
                "-5",
                "--radians",
                "--to",
                "enu",
                "--origin",
                "0.8",
                "0",
                "0",
            ],
            "expected slant ranges ≥ 0, got -5.0 (metres)",
        ),
        (
            [
                "geo",
                "aer",
                "10",
                "20",
                "5",
                "10",
                "20",
                "-5",
                "--to",
                "enu",
                "--origin",
                "48",
                "11",
                "0",
            ],
            "expected slant ranges ≥ 0 (item 2), got -5.0 (metres)",
        ),
        (
            [
                "geo",
                "aer",
                "0.1",
                "2",
                "5",
                "--radians",
                "--to",
                "enu",
                "--origin",
                "0.8",
                "0",
                "0",
            ],
            "got 2.0 (radians); if 2.0 is in degrees, drop --radians",
        ),
    ],
)
def test_aer_refusals_in_command_line_terms(capsys, argv, message):
    """Elevation and slant range are read by field like latitudes: no Python advice, no index
    for one point, the item counted from 1 for several."""
    rc, out, err = run(capsys, *argv)
    assert rc == 1 and out == ""
    assert message in err and "degrees=True" not in err and "non-finite" not in err
