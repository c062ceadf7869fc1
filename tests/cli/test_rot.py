"""posekit rot: every representation, the 24 Euler conventions, units, orders, errors, batch."""

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import posekit as pk
from cli_helpers import run, run_json
from posekit.cli.main import main
from posekit.ops.euler import SEQUENCES


def values(doc, key):
    return np.array(doc["to"][key]["values"])


CONVENTIONS = [(s, c) for s in SEQUENCES for c in ("intrinsic", "extrinsic")]


@pytest.mark.parametrize(("seq", "convention"), CONVENTIONS)
def test_24_conventions_match_the_library_and_round_trip(capsys, seq, convention):
    angles = np.array([35.0, 50.0, -70.0])  # away from gimbal lock for every sequence
    spec = f"euler:{seq}:{convention}"
    doc = run_json(capsys, "rot", spec, *angles, "--to", "matrix", spec)
    key = spec if convention == "extrinsic" else f"euler:{seq[0]}{seq[1]}'{seq[2]}''"
    assert doc["from"]["repr"] == key and list(doc["to"]) == ["matrix", key]
    R = pk.SO3.from_euler(angles, seq, convention=convention, degrees=True)
    np.testing.assert_allclose(values(doc, "matrix").reshape(3, 3), R.as_matrix(), atol=1e-15)
    back = values(doc, key)[0]
    again = pk.SO3.from_euler(back, seq, convention=convention, degrees=True)
    assert again.allclose(R, atol=1e-14)
    assert doc["to"][key]["gimbal_lock"] == [False]
    # and back through the CLI: the matrix printed in full precision gives the angles again
    flat = values(doc, "matrix")[0]
    doc2 = run_json(capsys, "rot", "matrix", *flat.tolist(), "--to", spec)
    np.testing.assert_allclose(values(doc2, key)[0], back, atol=1e-9)


def test_lecture_ypr_matrix_multiplied_out(capsys):
    psi, theta, phi = np.radians([30.0, 20.0, 10.0])
    c, s = np.cos, np.sin
    expected = np.array([  # the lecture's R(z,ψ) R(y,θ) R(x,φ), written out
        [c(psi) * c(theta), c(psi) * s(theta) * s(phi) - s(psi) * c(phi),
         c(psi) * s(theta) * c(phi) + s(psi) * s(phi)],
        [s(psi) * c(theta), s(psi) * s(theta) * s(phi) + c(psi) * c(phi),
         s(psi) * s(theta) * c(phi) - c(psi) * s(phi)],
        [-s(theta), c(theta) * s(phi), c(theta) * c(phi)],
    ])  # fmt: skip
    for argv in (["euler", "zy'x''"], ["euler:zy’x’’"], ["ypr"], ["--from", "euler", "zy'x''"]):
        doc = run_json(capsys, "rot", *argv, 30, 20, 10, "--to", "matrix")
        np.testing.assert_allclose(values(doc, "matrix").reshape(3, 3), expected, atol=1e-15)
    # fixed axes xyz = rotated axes zy'x'' in reverse order (lecture)
    doc = run_json(capsys, "rot", "euler", "xyz", 10, 20, 30, "--extrinsic", "--to", "matrix")
    np.testing.assert_allclose(values(doc, "matrix").reshape(3, 3), expected, atol=1e-15)


def test_text_output_is_labelled_and_aligned(capsys):
    rc, out, _ = run(capsys, "rot", "euler", "zy'x''", 30, 20, 10, "--to", "matrix", "quat")
    assert rc == 0
    lines = out.splitlines()
    assert lines[0] == "matrix:" and lines[4] == "quat:"
    assert lines[5].split() == ["w", "x", "y", "z"]
    q = np.array(lines[6].split(), dtype=float)
    np.testing.assert_allclose(q, pk.SO3.from_ypr(30, 20, 10, degrees=True).as_quat(), atol=1e-6)
    assert len({len(row) for row in lines[1:4]}) == 1  # the matrix rows are aligned
    rc, out, _ = run(capsys, "rot", "ypr", 30, 20, 10, "--to", "quat", "--precision", "full")
    w = float(out.splitlines()[2].split()[0])
    assert w == pk.SO3.from_ypr(30, 20, 10, degrees=True).as_quat()[0]  # round-trips exactly


def test_xyzw_reads_and_writes_scalar_last(capsys):
    q_wxyz = pk.SO3.from_axis_angle([1.0, 2.0, 3.0], 1.0).as_quat()
    q_xyzw = q_wxyz[[1, 2, 3, 0]]
    a = run_json(capsys, "rot", "quat", *q_wxyz, "--to", "matrix", "quat")
    b = run_json(capsys, "rot", "quat", *q_xyzw, "--xyzw", "--to", "matrix", "quat")
    np.testing.assert_allclose(values(a, "matrix"), values(b, "matrix"), atol=1e-15)
    np.testing.assert_allclose(values(b, "quat")[0], q_xyzw, atol=1e-15)
    assert b["to"]["quat"]["columns"] == ["x", "y", "z", "w"]


def test_degrees_and_radians(capsys):
    deg = run_json(capsys, "rot", "axis-angle", 0, 0, 1, 90, "--to", "matrix", "rotvec", "ypr")
    rad = run_json(
        capsys, "rot", "axis-angle", 0, 0, 1, np.pi / 2, "--radians",
        "--to", "matrix", "rotvec", "ypr",
    )  # fmt: skip
    np.testing.assert_allclose(values(deg, "matrix"), values(rad, "matrix"), atol=1e-15)
    np.testing.assert_allclose(values(deg, "rotvec")[0], [0, 0, 90.0], atol=1e-12)
    np.testing.assert_allclose(values(rad, "ypr")[0], [np.pi / 2, 0, 0], atol=1e-15)
    assert deg["units"]["angles"] == "deg" and rad["units"]["angles"] == "rad"


def test_several_rows_and_gimbal_lock_flag(capsys):
    doc = run_json(capsys, "rot", "ypr", 10, 20, 30, 40, 90, 10, "--to", "ypr", "quat")
    assert doc["to"]["ypr"]["gimbal_lock"] == [False, True]
    R = pk.SO3.from_ypr(np.array([[10, 20, 30], [40, 90, 10.0]]), degrees=True)
    np.testing.assert_allclose(values(doc, "quat"), R.as_quat(), atol=1e-15)
    np.testing.assert_allclose(values(doc, "ypr")[1], [30.0, 90.0, 0.0], atol=1e-9)
    rc, out, _ = run(capsys, "rot", "ypr", 40, 90, 10, "--to", "ypr")
    assert rc == 0 and "gimbal lock in ypr" in out


@given(st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda q: np.linalg.norm(q) > 0.1))
def test_quat_to_every_output_matches_the_library(q):
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["rot", "quat", *map(repr, q), "--to", "rotvec", "axis-angle", "--json"])
    assert rc == 0
    doc = json.loads(buf.getvalue())
    R = pk.SO3.from_quat(q)
    np.testing.assert_allclose(values(doc, "rotvec")[0], R.as_rotvec(degrees=True), atol=1e-9)
    axis, angle = R.as_axis_angle(degrees=True)
    np.testing.assert_allclose(values(doc, "axis-angle")[0], [*axis, angle], atol=1e-9)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["quat", 0, 0, 0, 0], "non-zero quaternions"),
        (["matrix", 1, 0, 0, 0, 1, 0, 0, 0, -1], "expected a rotation matrix"),
        (["matrix", 1, 0, 0, 0, 1, 0, 0, 0, 1.001], "--atol"),
        (["axis-angle", 0, 0, 0, 30], "non-zero rotation axis"),
    ],
)
def test_values_the_library_refuses_exit_1(capsys, argv, message):
    rc, out, err = run(capsys, "rot", *argv)
    assert rc == 1 and out == ""
    assert err.startswith("posekit: error: ") and message in err


def test_matrix_atol_accepts_rounded_input(capsys):
    M = np.round(pk.SO3.from_ypr(30, 20, 10, degrees=True).as_matrix(), 4)
    assert run(capsys, "rot", "matrix", *M.ravel(), "--to", "ypr")[0] == 1
    doc = run_json(capsys, "rot", "matrix", *M.ravel(), "--atol", "1e-3", "--to", "ypr")
    np.testing.assert_allclose(values(doc, "ypr")[0], [30, 20, 10], atol=0.02)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["euler", "zyx", 1, 2, 3], "needs a convention: SEQ:intrinsic"),
        (["euler", "ZYX", 1, 2, 3, "--intrinsic"], "upper-case"),
        (["euler", "zqx", 1, 2, 3], "unknown Euler sequence"),
        (["euler", "zyz'", 1, 2, 3], "must read a b' c''"),
        (["euler", "zyx", 1, 2, 3], "or --intrinsic / --extrinsic"),
        (["euler"], "euler needs a sequence"),
        (["quat", 1, 0, 0], "expected quat as 4 numbers"),
        (["quat", 1, 0, 0, "one"], "expected numbers for quat, got 'one'"),
        (["spin", 1, 2, 3], "unknown representation 'spin'"),
        ([], "expected a representation"),
        (["quat", 1, 0, 0, 0, "--to", "euler:xyz:sideways"], "convention must be"),
        (["quat", 1, 0, 0, 0, "--precision", "many"], "--precision"),
        (["quat", 1, 0, 0, 0, "--input", "x.csv"], "not both"),
    ],
)
def test_usage_errors_exit_2(capsys, argv, message):
    with pytest.raises(SystemExit) as exc:
        main(["rot", *map(str, argv)])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err


def test_batch_csv_header_any_order_and_npy(capsys, tmp_path):
    rng = np.random.default_rng(7)
    ypr = rng.uniform(-80, 80, (50, 3))
    src = tmp_path / "in.csv"
    lines = ["roll,yaw,pitch"] + [f"{r!r},{y!r},{p!r}" for y, p, r in ypr.tolist()]
    src.write_text("\n".join(lines) + "\n")
    dest = tmp_path / "out.npy"
    rc, _, err = run(
        capsys, "rot", "ypr", "--input", src, "--output", dest, "--to", "quat", "matrix"
    )
    assert rc == 0 and "50 rows" in err
    out = np.load(dest)
    R = pk.SO3.from_ypr(ypr, degrees=True)
    np.testing.assert_allclose(out[:, :4], R.as_quat(), atol=1e-15)
    np.testing.assert_allclose(out[:, 4:].reshape(-1, 3, 3), R.as_matrix(), atol=1e-15)
    # .npy in, CSV on stdout with a header of the output columns (clashes prefixed)
    np.save(tmp_path / "q.npy", R.as_quat())
    rc, out_csv, _ = run(
        capsys, "rot", "quat", "--input", tmp_path / "q.npy", "--to", "quat", "euler:xyz:extrinsic"
    )
    head, *rows = out_csv.splitlines()
    assert head.split(",") == ["w", "x", "y", "z", "angle1", "angle2", "angle3"]  # no clash
    table = np.array([r.split(",") for r in rows], dtype=float)
    np.testing.assert_allclose(
        table[:, 4:], R.as_euler("xyz", convention="extrinsic", degrees=True), atol=1e-12
    )


def test_batch_bad_row_names_the_line_and_leaves_no_file(capsys, tmp_path):
    src = tmp_path / "q.csv"
    src.write_text("w,x,y,z\n1,0,0,0\n0,0,0,0\n")
    dest = tmp_path / "out.csv"
    rc, _, err = run(capsys, "rot", "quat", "--input", src, "--output", dest)
    assert rc == 1 and "line 3" in err and "non-zero quaternions" in err
    assert not dest.exists()


def test_batch_from_stdin_without_header(capsys, monkeypatch):
    import io
    import sys

    monkeypatch.setattr(sys, "stdin", io.StringIO("1,0,0,0\n0,0,0,1\n"))
    rc, out, _ = run(capsys, "rot", "quat", "--input", "-", "--to", "ypr")
    assert rc == 0
    assert out.splitlines() == ["yaw,pitch,roll", "0.0,0.0,0.0", "180.0,0.0,0.0"]  # no "-0.0"


@pytest.mark.parametrize("spelling", ["zy′x″", "zy’x’’", "zy'x\"", "z y' x''"])
@pytest.mark.parametrize("flag", ["--extrinsic", "--intrinsic"])
def test_typographic_primes_read_as_the_ascii_spelling_with_a_convention_flag(
    capsys, spelling, flag
):
    # the flag is for the unprimed output; the primed input stays intrinsic
    tail = ["--to", "euler:xyz", "quat", flag]
    plain = run_json(capsys, "rot", "euler", "zy'x''", 30, 20, 10, *tail)
    typo = run_json(capsys, "rot", "euler", spelling, 30, 20, 10, *tail)
    assert typo["to"] == plain["to"]
    assert typo["from"]["repr"] == "euler:zy'x''"
    expected = pk.SO3.from_ypr([30.0, 20.0, 10.0], degrees=True).as_quat()
    np.testing.assert_allclose(typo["to"]["quat"]["values"][0], expected, atol=1e-15)


@pytest.mark.parametrize("spelling", ["zy′x″", "z y' x''", "zy'x''"])
def test_euler_keys_and_columns_have_one_spelling(capsys, spelling):
    doc = run_json(capsys, "rot", "ypr", 30, 20, 10, "--to", "euler", spelling)
    assert list(doc["to"]) == ["euler:zy'x''"]
    assert doc["to"]["euler:zy'x''"]["columns"] == ["z", "y'", "x''"]
    np.testing.assert_allclose(doc["to"]["euler:zy'x''"]["values"], [[30.0, 20.0, 10.0]])


@pytest.mark.parametrize("precision", ["full", "3"])
def test_no_negative_zero_in_text_output(capsys, precision):
    rc, out, _ = run(capsys, "rot", "ypr", 0, "-0", "-0.0", "--to", "ypr", "--precision", precision)
    assert rc == 0 and "-0" not in out
    zero = "0.0" if precision == "full" else "0.000"
    assert out.splitlines()[-1].split() == [zero] * 3


@pytest.mark.parametrize(
    "twice", [["euler:xyz:intrinsic", "euler:xy'z''"], ["euler:zyx:intrinsic", "euler", "z y' x''"]]
)
def test_one_convention_under_two_spellings_is_one_output_named_twice(capsys, twice):
    with pytest.raises(SystemExit) as exc:
        main(["rot", "ypr", "1", "2", "3", "--to", *twice])
    assert exc.value.code == 2 and "more than once" in capsys.readouterr().err
