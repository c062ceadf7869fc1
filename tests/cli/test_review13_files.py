"""Review 13 (the command line and its files): defects found by the hunt, regression tests."""

from __future__ import annotations

import errno
import io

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


# ------------------------------------------------------------------------------ CSV input text

YPR = np.array([[10.0, 20.0, 30.0], [-40.0, 5.0, 60.0]])  # yaw, pitch, roll


def quats(capsys, path, *extra):
    """``rot ypr --input path --to quat`` as an (n, 4) array."""
    rc, out, err = run(capsys, "rot", "ypr", "--input", path, "--to", "quat", *extra)
    assert rc == 0, err
    return np.array([r.split(",") for r in out.splitlines()[1:]], dtype=float)


def reference(ypr):
    from posekit import SO3

    return SO3.from_ypr(ypr, degrees=True).as_quat()


def test_a_commented_header_as_np_savetxt_writes_it_names_the_columns(capsys, tmp_path):
    # np.savetxt(..., header="roll,pitch,yaw") writes "# roll,pitch,yaw": the header was
    # skipped as a comment and the columns read as yaw,pitch,roll, roll and yaw swapped,
    # silently (np.genfromtxt(names=True) reads that line as the header)
    src = tmp_path / "angles.csv"
    np.savetxt(src, YPR[:, ::-1], delimiter=",", header="roll,pitch,yaw")
    assert src.read_text().startswith("# roll,pitch,yaw\n")
    names = np.genfromtxt(src, delimiter=",", names=True).dtype.names
    assert names == ("roll", "pitch", "yaw")  # the peer reads it as the header
    got = quats(capsys, src)
    q = reference(YPR)
    np.testing.assert_allclose(np.abs(np.sum(got * q, axis=1)), 1.0, atol=1e-12)


def test_a_commented_header_with_extra_columns_is_read_by_name(capsys, tmp_path):
    src = tmp_path / "log.csv"
    rows = np.column_stack([[0.0, 0.1], YPR[:, 2], YPR[:, 0], YPR[:, 1]])
    np.savetxt(src, rows, delimiter=",", header="a header line\nt,roll,yaw,pitch")
    q = reference(YPR)
    np.testing.assert_allclose(np.abs(np.sum(quats(capsys, src) * q, axis=1)), 1.0, atol=1e-12)


@pytest.mark.parametrize(
    "comment",
    ["# yaw,pitch,roll,extra", "# some text", "# roll, pitch and yaw", "# yaw,pitch,roll,1"],
)
def test_other_comments_are_still_comments(capsys, tmp_path, comment):
    # a comment that does not name the columns (or not as many as a row has) changes nothing
    src = tmp_path / "angles.csv"
    src.write_text(comment + "\n" + "\n".join(",".join(map(repr, r)) for r in YPR.tolist()) + "\n")
    q = reference(YPR)
    np.testing.assert_allclose(np.abs(np.sum(quats(capsys, src) * q, axis=1)), 1.0, atol=1e-12)


def test_a_plain_header_wins_over_a_commented_one(capsys, tmp_path):
    src = tmp_path / "angles.csv"
    body = "\n".join(",".join(map(repr, r)) for r in YPR.tolist())
    src.write_text("# roll,pitch,yaw\nyaw,pitch,roll\n" + body + "\n")
    q = reference(YPR)
    np.testing.assert_allclose(np.abs(np.sum(quats(capsys, src) * q, axis=1)), 1.0, atol=1e-12)


def test_a_commented_header_keeps_the_line_numbers(capsys, tmp_path):
    src = tmp_path / "angles.csv"
    src.write_text("# roll,pitch,yaw\n1,2,3\n\n4,x,6\n")
    rc, _, err = run(capsys, "rot", "ypr", "--input", src, "--to", "quat")
    assert rc == 1 and "angles.csv, line 4, column 2 (pitch)" in err


@pytest.mark.parametrize("sep", [" ", "\t", ";", "|", "  "])
def test_numbers_separated_otherwise_are_named_as_such_not_as_a_header(capsys, tmp_path, sep):
    # np.savetxt's default delimiter is a space: its .txt files were refused with
    # "header '3.000000000000000000e+01 2.0...' lacks the column(s) 'yaw,pitch,roll'"
    src = tmp_path / "angles.txt"
    np.savetxt(src, YPR, delimiter=sep)
    rc, out, err = run(capsys, "rot", "ypr", "--input", src, "--to", "quat")
    assert rc == 1 and out == ""
    assert "line 1: expected 3 comma-separated values (yaw,pitch,roll)" in err
    assert f"found numbers separated by {sep[0]!r}" in err and "header" not in err


@pytest.mark.parametrize("codec", ["utf-16", "utf-16-be", "utf-32", "utf-8-sig"])
@pytest.mark.parametrize("stdin", [False, True])
def test_utf16_and_utf32_text_with_a_byte_order_mark_is_read(
    capsys, tmp_path, monkeypatch, codec, stdin
):
    # a UTF-16 file (Windows "Unicode text", PowerShell's >) was refused as a header of
    # '\udcff\udcfew\x00,\x00x...' lacking the columns
    text = "yaw,pitch,roll\r\n" + "\r\n".join(",".join(map(repr, r)) for r in YPR.tolist()) + "\r\n"
    data = text.encode(codec)
    if codec == "utf-16-be":
        data = b"\xfe\xff" + data
    src = tmp_path / "angles.csv"
    src.write_bytes(data)
    if stdin:

        class Stdin:
            buffer = open(src, "rb")  # noqa: SIM115 (closed below)

        monkeypatch.setattr("sys.stdin", Stdin())
        got = quats(capsys, "-")
        Stdin.buffer.close()
    else:
        got = quats(capsys, src)
    np.testing.assert_allclose(np.abs(np.sum(got * reference(YPR), axis=1)), 1.0, atol=1e-12)


def test_a_bad_utf16_field_is_named_by_line_and_column(capsys, tmp_path):
    src = tmp_path / "angles.csv"
    src.write_bytes("yaw,pitch,roll\n1,2,3\n4,5,".encode("utf-16") + b"\x00\xd8" + b",\x00")
    rc, _, err = run(capsys, "rot", "ypr", "--input", src, "--to", "quat")
    assert rc == 1 and "angles.csv, line 3" in err


# ------------------------------------------------------------------------------ rounded output


def _printed(x, d):
    """``x`` to ``d`` decimals as the text output prints it (posekit.cli.output.fmt)."""
    from posekit.cli.output import fmt

    return fmt(x, str(d))


@pytest.mark.parametrize("decimals", [0, 1, 2, 3, 6])
def test_batch_csv_precision_rounds_as_the_text_output_does(capsys, tmp_path, decimals):
    # --precision N in batch CSV rounded with np.round first (scale, round half to even,
    # unscale): 0.35 (0.34999...) printed as 0.4, 0.45 (0.45000...01) as 0.4, 2.675 as 2.68,
    # -0.0005 as 0.000; the text output (and printf, and Python's round) print 0.3, 0.5,
    # 2.67, -0.001. Halfway decimals are where the two disagree.
    rng = np.random.default_rng(13)
    k = rng.integers(-(10**6), 10**6, 300)
    x = (k + 0.5) / 10.0**decimals  # the nearest float64 lies above or below the halfway point
    x = np.concatenate([x, [0.35, 0.45, 2.675, -0.0005, 1.005, -1e-17, -0.4, 0.5, 1.5, 2.5]])
    src = tmp_path / "points.csv"
    np.savetxt(src, np.column_stack([x, x[::-1], -x]), delimiter=",", header="x,y,z", comments="")
    rc, out, err = run(
        capsys, "geo", "ecef", "--input", src, "--to", "ecef", "--precision", decimals
    )
    assert rc == 0, err
    got = [line.split(",") for line in out.splitlines()[1:]]
    want = [[_printed(v, decimals) for v in row] for row in np.column_stack([x, x[::-1], -x])]
    assert got == want
    assert not any(f.startswith("-") and float(f) == 0.0 for row in got for f in row)


def test_batch_csv_precision_drops_the_sign_of_zero_only(capsys, tmp_path):
    src = tmp_path / "points.csv"
    src.write_text("x,y,z\n-1e-17,-0.0004,-0.0005000001\n-0.0,-12.0001,-0.00049\n")
    rc, out, err = run(capsys, "geo", "ecef", "--input", src, "--to", "ecef", "--precision", 3)
    assert rc == 0, err
    assert out.splitlines()[1:] == ["0.000,0.000,-0.001", "0.000,-12.000,0.000"]


# ---------------------------------------------------------------------------- the tour's files


def test_an_interrupted_tour_out_leaves_no_half_written_picture(tmp_path, monkeypatch):
    # plot.save wrote each figure in place: Ctrl-C while one was written left a truncated
    # PNG under its final name (and an existing picture destroyed)
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    from posekit.cli import figures

    real = Figure.savefig
    calls = []

    def interrupted(self, fname, *args, **kwargs):
        calls.append(fname)
        if len(calls) == 1:
            return real(self, fname, *args, **kwargs)
        with open(fname, "wb") as f:
            f.write(b"\x89PNG half")
        raise KeyboardInterrupt

    monkeypatch.setattr(Figure, "savefig", interrupted)
    monkeypatch.setattr(figures, "FIGURES", {"a.png": figures.frames_figure,
                                             "b.png": figures.frames_figure})  # fmt: skip
    (tmp_path / "b.png").write_bytes(b"the picture of an earlier tour")
    with pytest.raises(KeyboardInterrupt):
        figures.write_tour_figures(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "b.png"]
    assert (tmp_path / "a.png").read_bytes().startswith(b"\x89PNG\r\n")
    assert (tmp_path / "b.png").read_bytes() == b"the picture of an earlier tour"


def test_plot_save_leaves_no_half_written_file(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    from posekit import plot

    def interrupted(self, fname, *args, **kwargs):
        with open(fname, "wb") as f:
            f.write(b"\x89PNG half")
        raise KeyboardInterrupt

    fig = Figure()
    monkeypatch.setattr(Figure, "savefig", interrupted)
    with pytest.raises(KeyboardInterrupt):
        plot.save(fig, tmp_path / "x.png")
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------------ bounded CSV writing


class _Spy:
    """A text stream that keeps what is written and the largest single write."""

    def __init__(self):
        self.parts = []

    def write(self, text):
        self.parts.append(text)
        return len(text)

    def flush(self):
        return None


@pytest.mark.parametrize("decimals", [None, 4])
def test_csv_writer_formats_a_large_block_a_slice_at_a_time(decimals):
    # traj wrote its whole trajectory as one string (and one tolist() of it): 1e6 samples of
    # the Puma took 1.6 GB to write as CSV against 0.5 GB as .npy (1e7, the bound, ~16 GB)
    from posekit.cli.writers import CsvWriter

    rng = np.random.default_rng(13)
    data = rng.normal(size=(20_017, 5)) * 10.0 ** rng.integers(-20, 20, (1, 5))
    spy = _Spy()
    w = CsvWriter(spy, ["a", "b", "c", "d", "e"], decimals)
    w.write(data)
    w.close()
    assert max(p.count("\n") for p in spy.parts) <= 8_192  # a slice of rows, not all 20,017
    text = "".join(spy.parts)
    assert text.startswith("a,b,c,d,e\n") and text.count("\n") == len(data) + 1
    back = np.loadtxt(text.splitlines()[1:], delimiter=",")
    if decimals is None:
        np.testing.assert_array_equal(back, data)  # every digit: the same float64
    else:  # printf's digits of every number

        def printf(v):
            text = f"{v:.{decimals}f}"
            return text[1:] if text.startswith("-") and float(text) == 0.0 else text

        want = [",".join(printf(v) for v in row) for row in data.tolist()]
        assert text.splitlines()[1:] == want


def test_csv_writer_an_empty_block_writes_the_header_once(capsys):
    from posekit.cli.writers import CsvWriter

    spy = _Spy()
    w = CsvWriter(spy, ["a"], None)
    w.write(np.zeros((0, 1)))
    w.write(np.ones((2, 1)))
    w.close()
    assert "".join(spy.parts) == "a\n1.0\n1.0\n"


@pytest.mark.parametrize(("command", "name"), [("rot", "ypr"), ("geo", "llh")])
def test_batch_without_an_input_representation_asks_for_it_not_for_numbers(
    capsys, tmp_path, command, name
):
    # rot --input q.csv --to ypr answered "expected a representation and its numbers, e.g.
    # rot ypr 30 20 10": numbers are what --input replaces
    src = tmp_path / "rows.csv"
    src.write_text("1,2,3\n")
    err = usage_error(
        capsys, command, "--input", src, "--to", "ecef" if command == "geo" else "quat"
    )
    assert "the representation of the rows of --input" in err
    assert f"posekit {command} {name} --input {src}" in err


# ------------------------------------------------------------------ read errors name the input


class _FailingRaw(io.RawIOBase):
    """Bytes of ``data``, then an I/O error (a failing disk, a dropped network mount)."""

    def __init__(self, data):
        self.data, self.pos = data, 0

    def readable(self):
        return True

    def readinto(self, b):
        if self.pos >= len(self.data):
            raise OSError(errno.EIO, "Input/output error")
        n = min(len(b), len(self.data) - self.pos)
        b[:n] = self.data[self.pos : self.pos + n]
        self.pos += n
        return n


@pytest.mark.parametrize("output", ["out.csv", "out.npy", None])
def test_a_read_error_inside_the_job_names_the_input_not_the_output(
    capsys, tmp_path, monkeypatch, output
):
    # a read error after the first block was reported as "cannot write output file
    # 'out.csv': Input/output error" (output_file took every OSError of the job for its own),
    # and on stdout as a bare "[Errno 5] Input/output error"
    rows = "".join(f"{i},0,0\n" for i in range(20_000)).encode()

    class Stdin:
        buffer = io.BufferedReader(_FailingRaw(b"yaw,pitch,roll\n" + rows))

    monkeypatch.setattr("sys.stdin", Stdin())
    argv = ["rot", "ypr", "--input", "-", "--to", "quat"]
    if output is not None:
        argv += ["--output", tmp_path / output]
    rc, _, err = run(capsys, *argv)
    assert rc == 1
    assert "posekit: error: cannot read input file '<stdin>': Input/output error" in err
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------- traj checks its output before the work


def _no_work(monkeypatch):
    import posekit.trajectory

    def computed(*args, **kwargs):
        raise AssertionError("the trajectory was computed before the output was checked")

    for name in ("jtraj", "trapezoidal", "ctraj"):
        monkeypatch.setattr(posekit.trajectory, name, computed)


@pytest.mark.parametrize("cartesian", [[], ["--cartesian", "screw"]])
def test_traj_checks_the_output_folder_before_computing(capsys, tmp_path, monkeypatch, cartesian):
    # traj computed the whole trajectory (1e6 Cartesian samples: ~90 s of IK) and only then
    # found that --output's folder does not exist
    _no_work(monkeypatch)
    argv = [*TRAJ, "--from", "0", "0", "0", "0", "0", "0", *cartesian]
    rc, out, err = run(capsys, *argv, "--output", tmp_path / "missing" / "q.csv")
    assert rc == 1 and out == ""
    assert "the folder" in err and "does not exist" in err
    (tmp_path / "q.csv").mkdir()
    rc, out, err = run(capsys, *argv, "--output", tmp_path / "q.csv")
    assert rc == 1 and "is a folder" in err


def test_traj_refuses_precision_for_npy_before_computing(capsys, tmp_path, monkeypatch):
    _no_work(monkeypatch)
    argv = [*TRAJ, "--from", "0", "0", "0", "0", "0", "0", "--precision", "3"]
    err = usage_error(capsys, *argv, "--output", tmp_path / "q.npy")
    assert "--precision rounds CSV output" in err
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------- the reader went away


class _GoneReader(io.StringIO):
    """stdout whose reader has gone away (``posekit ... --json | true``)."""

    def write(self, text):
        raise BrokenPipeError(errno.EPIPE, "Broken pipe")


@pytest.mark.parametrize(
    "argv",
    [
        ["rot", "quat", "0", "0", "0", "0", "--json"],  # a refusal of the library
        ["geo", "llh", "100", "0", "0", "--to", "ecef", "--json"],
        ["ik", "puma560", "--xyz", "1.5", "0", "0", "--ypr", "0", "0", "0", "--json"],
    ],
)
def test_a_json_error_answer_to_a_gone_reader_is_141_quietly(capsys, monkeypatch, argv):
    # the JSON error object of a data error was written outside the broken-pipe guard:
    # a traceback ("During handling of the above exception ... BrokenPipeError") and status 1
    monkeypatch.setattr("sys.stdout", _GoneReader())
    assert main(argv) == 141
    assert "Traceback" not in capsys.readouterr().err


@pytest.mark.parametrize("stdin", [False, True])
def test_npy_bytes_where_csv_is_read_are_named_as_such(capsys, tmp_path, monkeypatch, stdin):
    # `cat q.npy | posekit fk puma560 --input -` was refused as a header "\udc93NUMPY\x01..."
    # lacking the columns q1..q6
    array = tmp_path / "q.npy"
    np.save(array, np.zeros((3, 6)))
    if stdin:

        class Stdin:
            buffer = io.BytesIO(array.read_bytes())

        monkeypatch.setattr("sys.stdin", Stdin())
        src, want = "-", "<stdin> holds a .npy array (binary), not CSV text: give the file as"
    else:
        src = tmp_path / "q.csv"
        src.write_bytes(array.read_bytes())
        want = "q.csv holds a .npy array (binary), not CSV text: name it .npy"
    rc, out, err = run(capsys, "fk", "puma560", "--input", src)
    assert rc == 1 and out == "" and want in err


# ------------------------------------------------------------------------ durable renames


def test_a_batch_output_syncs_its_folder_after_the_rename(capsys, tmp_path, monkeypatch):
    # the file was fsynced but not the rename: a power cut just after "posekit: 2 rows ->
    # out.csv" could bring back the old file (the Zarr output synced its folder, files did not)
    import os
    import stat

    synced = []
    real = os.fsync

    def spy(fd):
        st = os.fstat(fd)
        synced.append((stat.S_ISDIR(st.st_mode), st.st_ino, (tmp_path / "out.csv").exists()))
        return real(fd)

    monkeypatch.setattr(os, "fsync", spy)
    src = tmp_path / "in.csv"
    src.write_text("yaw,pitch,roll\n1,2,3\n4,5,6\n")
    rc, _, err = run(capsys, "rot", "ypr", "--input", src, "--to", "quat", "--output",
                     tmp_path / "out.csv")  # fmt: skip
    assert rc == 0, err
    folder = os.stat(tmp_path).st_ino
    assert (True, folder, True) in synced  # the folder, once the file is in it


# ------------------------------------------------------------- Zarr stores name their columns

JOINTS = np.random.default_rng(13).uniform(-150.0, 150.0, (40, 6))


def _table(out):
    return np.array([r.split(",") for r in out.splitlines()[1:]], dtype=float)


def test_a_zarr_pose_store_of_fk_xyzw_feeds_ik_without_xyzw(capsys, tmp_path):
    # fk --xyzw --output poses.zarr wrote x,y,z,qx,qy,qz,qw with no names; ik --input
    # poses.zarr (no --xyzw) read its columns as x,y,z,qw,qx,qy,qz: another rotation, and
    # "found" answers for the wrong poses, silently. The store now names its columns
    # (attribute "columns") and is read by name, as a CSV header.
    pytest.importorskip("zarr")
    src = tmp_path / "joints.csv"
    np.savetxt(src, JOINTS, delimiter=",", header="q1,q2,q3,q4,q5,q6", comments="")
    store = tmp_path / "poses.zarr"
    assert run(capsys, "fk", "puma560", "--input", src, "--output", store, "--xyzw")[0] == 0
    import zarr

    assert zarr.open_array(store=str(store), mode="r").attrs["columns"] == [
        "x", "y", "z", "qx", "qy", "qz", "qw"
    ]  # fmt: skip
    rc, by_name, err = run(capsys, "ik", "puma560", "--input", store)
    assert rc == 0, err
    rc, with_flag, err = run(capsys, "ik", "puma560", "--input", store, "--xyzw")
    assert rc == 0, err
    assert by_name == with_flag  # the quaternion's order comes from the store's names
    found = _table(by_name)
    ok = found[:, 6] == 1.0
    assert ok.sum() >= 10
    from posekit.kinematics.robots import NAMED

    puma = NAMED["puma560"]()
    X = puma.fk(found[ok, :6], degrees=True).as_matrix()
    np.testing.assert_allclose(X, puma.fk(JOINTS[ok], degrees=True).as_matrix(), atol=1e-9)


def test_a_zarr_store_is_read_by_its_names_extras_and_aliases_too(capsys, tmp_path):
    pytest.importorskip("zarr")
    src = tmp_path / "joints.csv"
    np.savetxt(src, JOINTS, delimiter=",", header="q1,q2,q3,q4,q5,q6", comments="")
    store = tmp_path / "poses.zarr"
    assert run(capsys, "fk", "puma560", "--input", src, "--output", store)[0] == 0
    rc, out, err = run(capsys, "rot", "quat", "--input", store, "--to", "quat")  # qw.. alias
    assert rc == 0, err
    rc, ref, err = run(capsys, "fk", "puma560", "--input", src)
    dots = np.abs(np.sum(_table(out) * _table(ref)[:, 3:], axis=1))
    np.testing.assert_allclose(dots, 1.0, atol=1e-12)  # the same rotations, q or -q
    rc, _, err = run(capsys, "rot", "ypr", "--input", store, "--to", "quat")
    assert rc == 1 and "its columns (attribute 'columns') are x,y,z,qw,qx,qy,qz" in err
    assert "expected yaw,pitch,roll" in err


def test_a_zarr_store_without_names_is_read_by_position_as_before(capsys, tmp_path):
    zarr = pytest.importorskip("zarr")
    store = tmp_path / "angles.zarr"
    a = zarr.create_array(store=str(store), shape=(2, 3), chunks=(2, 3), dtype="f8")
    a[:] = [[10.0, 20.0, 30.0], [0.0, 0.0, 0.0]]
    rc, out, err = run(capsys, "rot", "ypr", "--input", store, "--to", "ypr")
    assert rc == 0, err
    np.testing.assert_allclose(_table(out), [[10.0, 20.0, 30.0], [0.0, 0.0, 0.0]], atol=1e-12)


def test_the_dask_job_reads_a_zarr_store_by_its_names_as_in_process(capsys, tmp_path):
    pytest.importorskip("zarr")
    pytest.importorskip("dask.distributed")
    src = tmp_path / "joints.csv"
    np.savetxt(src, JOINTS, delimiter=",", header="q1,q2,q3,q4,q5,q6", comments="")
    store = tmp_path / "poses.zarr"
    assert run(capsys, "fk", "puma560", "--input", src, "--output", store, "--xyzw")[0] == 0
    alone, spread = tmp_path / "alone.npy", tmp_path / "spread.npy"
    assert run(capsys, "ik", "puma560", "--input", store, "--output", alone)[0] == 0
    rc, _, err = run(capsys, "rot", "quat", "--input", store, "--to", "ypr", "--output",
                     tmp_path / "ypr.zarr", "--dask", "local:1")  # fmt: skip
    assert rc == 0, err
    rc, _, err = run(capsys, "ik", "puma560", "--input", store, "--output", spread,
                     "--dask", "local:1")  # fmt: skip
    assert rc == 0, err
    a, b = np.load(alone), np.load(spread)  # the same rows (workers may differ by an ulp)
    np.testing.assert_array_equal(a[:, 6], b[:, 6])
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-9, equal_nan=True)
    import zarr

    assert zarr.open_array(store=str(tmp_path / "ypr.zarr")).attrs["columns"] == [
        "yaw", "pitch", "roll"
    ]  # fmt: skip


def test_a_posekit_zarr_store_missing_a_chunk_is_refused_not_read_as_zeros(capsys, tmp_path):
    # Zarr reads a missing chunk as the fill value: a partial copy of a posekit store (which
    # writes every chunk) gave rows of yaw = pitch = roll = 0, silently
    pytest.importorskip("zarr")
    from posekit.cli import zarr_files

    store = tmp_path / "angles.zarr"
    a = zarr_files.create(store, 6, 3, 2, ("yaw", "pitch", "roll"))
    a[:] = np.arange(1.0, 19.0).reshape(6, 3)
    rc, out, err = run(capsys, "rot", "ypr", "--input", store, "--to", "ypr")
    assert rc == 0, err
    np.testing.assert_allclose(_table(out), np.arange(1.0, 19.0).reshape(6, 3), atol=1e-12)
    chunks = sorted(p for p in (store / "c").rglob("*") if p.is_file())
    assert len(chunks) == 3
    chunks[1].unlink()
    rc, out, err = run(capsys, "rot", "ypr", "--input", store, "--to", "ypr")
    assert rc == 1 and out == ""
    assert "1 of 3 chunks are missing" in err


# ------------------------------------------------------------------- quoted header names


LLH = [[48.1, 11.5, 500.0], [52.5, 13.4, 34.0]]


def _ecef(capsys, path):
    rc, out, err = run(capsys, "geo", "llh", "--input", path, "--to", "ecef")
    assert rc == 0, err
    return _table(out)


def test_quoted_header_names_are_read_as_names(capsys, tmp_path):
    # R's write.csv and Python's csv.QUOTE_NONNUMERIC quote the header names
    # ("","lat","lon","h"): refused as a header lacking the columns lat,lon,h
    import csv

    from posekit import geodesy

    want = geodesy.ecef_from_geodetic(np.array(LLH), degrees=True)
    r_style = tmp_path / "r.csv"
    r_style.write_text('"","lat","lon","h"\n' + "".join(
        f'"{i}",{a!r},{b!r},{c!r}\n' for i, (a, b, c) in enumerate(LLH, 1)))  # fmt: skip
    np.testing.assert_allclose(_ecef(capsys, r_style), want, rtol=0, atol=1e-6)
    py_style = tmp_path / "py.csv"
    with open(py_style, "w", newline="") as f:
        w = csv.writer(f, quoting=csv.QUOTE_NONNUMERIC)
        w.writerow(["h", "lon", "lat"])
        w.writerows([[c, b, a] for a, b, c in LLH])
    np.testing.assert_allclose(_ecef(capsys, py_style), want, rtol=0, atol=1e-6)
