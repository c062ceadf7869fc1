"""Errors in command-line terms: --atol checked, library advice translated, no Python API."""

import numpy as np
import pytest

from posekit.cli.main import main
from posekit.cli.messages import cli_message
from posekit.errors import InputError

PYTHON_ADVICE = ("pass atol=", "SO3.nearest", "degrees=True", "allow_pickle", "convention=")


def failing(capsys, *argv, code=1):
    """stderr of ``posekit argv``, which must end with exit status ``code``."""
    try:
        rc = main([str(a) for a in argv])
    except SystemExit as exc:
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == code, err
    assert not any(p in err for p in PYTHON_ADVICE), err
    return err


@pytest.mark.parametrize(
    "command", [["rot", "quat", 1, 0, 0, 0], ["ik", "puma560", "--fk", 0, 0, 0, 0, 0, 0]]
)
@pytest.mark.parametrize("atol", ["nan", "-1e-3", "inf", "-inf", "tight"])
def test_atol_must_be_a_finite_number_at_least_zero(capsys, command, atol):
    err = failing(capsys, *command, "--atol", atol, code=2)
    assert "argument --atol: expected a" in err and repr(atol) in err


def test_atol_zero_and_positive_are_accepted(capsys):
    assert main(["rot", "matrix", "1", "0", "0", "0", "1", "0", "0", "0", "1", "--atol", "0"]) == 0
    capsys.readouterr()


ROUNDED = [0.0, -0.7071, 0.7071, 1, 0, 0, 0, 0.7071, 0.7071]  # 4 printed decimals


def test_a_rounded_matrix_is_told_about_atol_and_atol_accepts_it(capsys):
    err = failing(capsys, "rot", "matrix", *ROUNDED, "--to", "quat")
    assert "--atol 2e-05 (at most 0.1) accepts it if the matrix is only rounded" in err
    assert main(["rot", "matrix", *map(str, ROUNDED), "--to", "quat", "--atol", "1e-3"]) == 0
    capsys.readouterr()


def test_ik_matrix_gets_the_same_atol_hint(capsys):
    m = [*ROUNDED[:3], 0.4, *ROUNDED[3:6], 0.1, *ROUNDED[6:], 0.4, 0, 0, 0, 1]
    err = failing(capsys, "ik", "puma560", "--matrix", *m)
    assert "--atol 2e-05 (at most 0.1) accepts it if the matrix is only rounded" in err


def test_a_reflection_is_not_told_to_loosen_atol(capsys):
    err = failing(capsys, "rot", "matrix", 1, 0, 0, 0, 1, 0, 0, 0, -1)
    assert "det = -1" in err and "reflection" in err and "--atol" not in err


def test_radians_advice_names_the_option(capsys):
    err = failing(capsys, "geo", "llh", 2, 0, 0, "--radians")
    assert "drop --radians" in err


def test_a_pickled_npy_file_is_refused_without_numpy_advice(capsys, tmp_path):
    path = tmp_path / "objects.npy"
    np.save(path, np.array([{"a": 1}, None], dtype=object), allow_pickle=True)
    err = failing(capsys, "rot", "quat", "--input", path, "--to", "ypr")
    assert "array of Python objects" in err


def test_extrinsic_on_a_primed_sequence_names_the_options(capsys):
    err = failing(capsys, "rot", "euler:zy'x'':extrinsic", 1, 2, 3, code=2)
    assert "primed" in err and "--extrinsic / :extrinsic" in err


def test_unknown_messages_pass_through_unchanged():
    text = "expected non-zero quaternions (w, x, y, z), got a zero quaternion"
    assert cli_message(InputError(text)) == text


def test_a_file_that_is_no_npy_is_named_so_without_numpy_advice(capsys, tmp_path):
    path = tmp_path / "table.npy"
    path.write_text("w,x,y,z\n1,0,0,0\n")
    err = failing(capsys, "rot", "quat", "--input", path, "--to", "ypr")
    assert "not a readable .npy file (no .npy header)" in err


def test_batch_indices_become_item_numbers_counted_from_one(capsys):
    # regression: one refused matrix read "at index (0,)", the second of two "at index (1,)"
    good, bad = (
        ["1", "0", "0", "0", "1", "0", "0", "0", "1"],
        ["1", "0", "0", "0", "1", "0", "0", "0.01", "1"],
    )
    from posekit.cli.main import main

    assert main(["rot", "matrix", *good, *bad, "--to", "quat"]) == 1
    err = capsys.readouterr().err
    assert "(item 2)" in err and "index" not in err


@pytest.mark.parametrize("zero", ["0", "-0"])
def test_a_singular_matrix_is_singular_not_told_about_atol(capsys, zero):
    err = failing(capsys, "rot", "matrix", *[zero] * 9, "--to", "quat", "--atol", "0.1")
    assert "singular, not a rotation" in err and "--atol" not in err.split("det = 0")[1]


def test_a_given_atol_is_not_advised_again_when_the_error_is_far_beyond_it(capsys):
    skewed = [1, 0.5, 0, 0, 1, 0, 0, 0, 1]  # |RᵀR − I| = 0.5
    err = failing(capsys, "rot", "matrix", *skewed, "--atol", "0.1")
    assert "not a rounded rotation matrix" in err and "--atol TOL" not in err


def test_a_too_small_atol_is_told_the_one_that_would_do(capsys):
    err = failing(capsys, "rot", "matrix", *ROUNDED, "--atol", "1e-6")
    assert "--atol 2e-05 (at most 0.1) accepts it" in err and "--atol 1e-06 is too small" in err


@pytest.mark.parametrize("atol", ["0.11", "3", "1e6"])
def test_atol_is_capped_so_a_scaled_matrix_is_never_projected(capsys, atol):
    err = failing(capsys, "rot", "matrix", 2, 0, 0, 0, 2, 0, 0, 0, 2, "--atol", atol, code=2)
    assert "argument --atol: expected at most 0.1" in err


@pytest.mark.parametrize(
    ("err", "det", "atol", "advice"),
    [
        (1.0, 0.0, None, "singular"),
        (1.0, -0.0, 1e-3, "singular"),
        (0.0, -1.0, None, "reflection"),
        (float("nan"), float("nan"), None, "NaN or inf"),
        (1e-4, 1.0, None, "--atol 0.00011 (at most 0.1) accepts it"),
        (1e-4, 1.0, 1e-6, "--atol 0.00011 (at most 0.1)"),
        (0.5, 1.0, None, "no tolerance accepts it"),
    ],
)
def test_matrix_advice_only_suggests_a_tolerance_that_could_help(err, det, atol, advice):
    from posekit.cli.messages import matrix_advice

    assert advice in matrix_advice(err, det, atol)


def test_a_batch_message_names_the_line_not_an_item_within_a_block(capsys, tmp_path):
    src = tmp_path / "m.csv"
    good, bad = "1,0,0,0,1,0,0,0,1", "1,0,0,0,1,0,0,0.01,1"
    src.write_text(f"# matrices\n{good}\n{good}\n{bad}\n{good}\n")
    err = failing(capsys, "rot", "matrix", "--input", src, "--to", "quat")
    assert "m.csv, line 4: expected a rotation matrix" in err
    assert "item" not in err and "index" not in err


@pytest.mark.parametrize(
    "argv",
    [
        ["rot", "quat", "1", "0", "0", "0", "0", "0", "0", "0"],
        ["rot", "axis-angle", "1", "0", "0", "10", "0", "0", "0", "10", "--to", "quat"],
    ],
)
def test_a_zero_quaternion_or_axis_is_item_2_counted_from_1(capsys, argv):
    # the library's 0-based "at index 1" was shown as it was, beside the 1-based "(item 2)"
    # of refused matrices and latitudes: the second item read as the first
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert err.rstrip().endswith("(item 2)") and "index" not in err


def test_the_index_of_a_refused_element_is_a_field_that_survives_pickling():
    import pickle

    import posekit as pk

    with pytest.raises(pk.InputError) as info:
        pk.SO3.from_quat([[1.0, 0, 0, 0], [1.0, 0, 0, 0], [0.0, 0, 0, 0]])
    exc = info.value
    assert (
        str(exc) == "expected non-zero quaternions (w, x, y, z), got a zero quaternion at index 2"
    )
    assert exc.index == (2,) and exc.what == str(exc).removesuffix(" at index 2")
    again = pickle.loads(pickle.dumps(exc))  # Dask carries errors between processes
    assert (again.index, again.what, str(again)) == (exc.index, exc.what, str(exc))
    with pytest.raises(pk.InputError) as info:
        pk.SO3.from_axis_angle([0.0, 0.0, 0.0], 1.0)  # one element: no index
    assert info.value.index is None and str(info.value).endswith("got (0, 0, 0)")
