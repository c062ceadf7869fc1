"""The streaming engine behind ``--input/--output``: chunked, atomic, and precise about bad rows."""

import io
import re
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from posekit import InputError
from posekit.cli import batch
from posekit.cli.batch import DataError, UsageError, convert

IN, OUT = ("a", "b", "c"), ("sum", "prod")


def kernel(x):
    if np.any(x[:, 0] < 0):
        raise InputError("a must be >= 0")  # a refusal, as the library raises them
    return np.stack([x.sum(axis=1), x.prod(axis=1)], axis=1)


def write_csv(path, rows, header="a,b,c"):
    lines = ([header] if header else []) + [",".join(map(str, r)) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def read_csv(path):
    lines = path.read_text().splitlines()
    return lines[0], np.array([[float(v) for v in line.split(",")] for line in lines[1:]])


@pytest.mark.parametrize("header", ["a,b,c", None])
def test_csv_to_csv_matches_the_kernel(tmp_path, header):
    x = np.random.default_rng(0).uniform(0, 10, (1000, 3))
    src = write_csv(tmp_path / "in.csv", x.tolist(), header)
    assert convert(src, tmp_path / "out.csv", kernel, IN, OUT, chunk_rows=64) == 1000
    head, y = read_csv(tmp_path / "out.csv")
    assert head == "sum,prod"
    np.testing.assert_array_equal(y, kernel(x))  # shortest repr round-trips float64 exactly


def test_header_columns_in_any_order_and_extra_columns_ignored(tmp_path):
    src = tmp_path / "in.csv"
    src.write_text("id,c,a,name,b\n7,3,1,x,2\n8,6,4,y,5\n")
    convert(src, tmp_path / "out.csv", kernel, IN, OUT)
    np.testing.assert_array_equal(read_csv(tmp_path / "out.csv")[1], [[6, 6], [15, 120]])


def test_comments_and_blank_lines_are_skipped_and_counted(tmp_path):
    src = tmp_path / "in.csv"
    src.write_text("# data\na,b,c\n\n1,2,3\n# more\n4,5,6\n")
    convert(src, tmp_path / "out.csv", kernel, IN, OUT, chunk_rows=2)
    np.testing.assert_array_equal(read_csv(tmp_path / "out.csv")[1], [[6, 6], [15, 120]])


@pytest.mark.parametrize("chunk_rows", [1, 3, 1000])
def test_npy_in_and_out_any_chunking(tmp_path, chunk_rows):
    x = np.random.default_rng(1).uniform(0, 1, (50, 3))
    np.save(tmp_path / "in.npy", x)
    n = convert(tmp_path / "in.npy", tmp_path / "out.npy", kernel, IN, OUT, chunk_rows=chunk_rows)
    assert n == 50
    y = np.load(tmp_path / "out.npy")
    assert y.dtype == np.float64 and y.shape == (50, 2)
    np.testing.assert_array_equal(y, kernel(x))


def test_csv_to_npy_header_is_rewritten_with_the_row_count(tmp_path):
    src = write_csv(tmp_path / "in.csv", [[1, 2, 3]] * 7)
    convert(src, tmp_path / "out.npy", kernel, IN, OUT, chunk_rows=3)
    np.testing.assert_array_equal(np.load(tmp_path / "out.npy"), [[6, 6]] * 7)


def test_empty_inputs(tmp_path):
    src = write_csv(tmp_path / "in.csv", [])
    assert convert(src, tmp_path / "out.csv", kernel, IN, OUT) == 0
    assert (tmp_path / "out.csv").read_text() == "sum,prod\n"
    assert convert(src, tmp_path / "out.npy", kernel, IN, OUT) == 0
    assert np.load(tmp_path / "out.npy").shape == (0, 2)


def test_stdin_and_stdout(monkeypatch, capsys):
    monkeypatch.setattr(sys, "stdin", io.StringIO("1,2,3\n0.1,0.2,0.3\n"))
    assert convert("-", None, kernel, IN, OUT) == 2
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "sum,prod"
    assert [float(v) for v in out[2].split(",")] == kernel(np.array([[0.1, 0.2, 0.3]]))[0].tolist()


def test_bounded_memory_the_kernel_never_sees_more_than_a_chunk(tmp_path):
    sizes = []

    def spy(x):
        sizes.append(len(x))
        return kernel(x)

    src = write_csv(tmp_path / "in.csv", [[1, 2, 3]] * 1000)
    convert(src, tmp_path / "out.csv", spy, IN, OUT, chunk_rows=128)
    assert max(sizes) <= 128 and sum(sizes) == 1000


# ---------------------------------------------------------------------------- bad data


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("a,b,c\n1,2,3\n4,x,6\n", "line 3, column 2 (b): expected a number, found 'x'"),
        ("a,b,c\n1,2,3\n\n4,5\n", "line 4: expected 3 comma-separated values (a,b,c), found 2"),
        ("1,2,3\n4,5,6,7\n", "line 2: expected 3 comma-separated values (a,b,c), found 4"),
        ("x,b,c\n1,2,3\n", "line 1: header 'x,b,c' lacks the column(s) 'a'"),
        ("a,b,c,a\n1,2,3,4\n", "line 1: header names 'a' more than once"),
        ("a,b,c\n1,,3\n", "line 2, column 2 (b): expected a number, found ''"),
        ("id,a,b,c\n1,2,3,4\n2,3,4\n", "line 3: expected 4 comma-separated values (id,a,b,c)"),
    ],
)
def test_a_malformed_row_names_file_line_and_column(tmp_path, text, message):
    src = tmp_path / "in.csv"
    src.write_text(text)
    with pytest.raises(DataError, match="in.csv, " + re.escape(message)):
        convert(src, tmp_path / "out.csv", kernel, IN, OUT, chunk_rows=2)
    assert not (tmp_path / "out.csv").exists()
    assert list(tmp_path.iterdir()) == [src]  # no temporary file left behind


def test_a_row_the_kernel_rejects_is_named_by_its_line(tmp_path):
    rows = [[1, 2, 3]] * 300
    rows[250] = [-1, 2, 3]
    rows[280] = [-2, 2, 3]
    src = tmp_path / "in.csv"
    src.write_text("# comment\na,b,c\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    with pytest.raises(DataError, match=r"in.csv, line 253: a must be >= 0"):
        convert(src, tmp_path / "out.csv", kernel, IN, OUT, chunk_rows=100)
    assert list(tmp_path.iterdir()) == [src]


def test_a_row_the_kernel_rejects_in_npy_is_named_by_its_index(tmp_path):
    x = np.ones((40, 3))
    x[17, 0] = -1
    np.save(tmp_path / "in.npy", x)
    with pytest.raises(DataError, match=r"in.npy, row 17: a must be >= 0"):
        convert(tmp_path / "in.npy", tmp_path / "out.npy", kernel, IN, OUT, chunk_rows=16)


@given(st.integers(0, 99), st.integers(1, 120))
@settings(max_examples=40, deadline=None)
def test_bisection_finds_the_first_bad_row(bad, chunk_rows):
    x = np.ones((100, 3))
    x[bad:, 0] = -1  # every row from `bad` on fails; the first must be named
    block = batch._Block(x, lambda i: f"row {i}", (1, 2, 3))
    with pytest.raises(DataError, match=f"row {bad}:"):
        batch._apply(kernel, block, 2, "f")


def test_a_failed_job_keeps_the_existing_output_file(tmp_path):
    dest = tmp_path / "out.csv"
    dest.write_text("precious\n")
    src = write_csv(tmp_path / "in.csv", [[1, 2, 3], [-1, 0, 0]])
    with pytest.raises(DataError):
        convert(src, dest, kernel, IN, OUT, chunk_rows=1)
    assert dest.read_text() == "precious\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.csv", "out.csv"]


def test_an_interrupted_job_leaves_no_file(tmp_path):
    def interrupted(x):
        raise KeyboardInterrupt

    src = write_csv(tmp_path / "in.csv", [[1, 2, 3]])
    with pytest.raises(KeyboardInterrupt):
        convert(src, tmp_path / "out.npy", interrupted, IN, OUT)
    assert list(tmp_path.iterdir()) == [src]


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda p: np.save(p, np.ones((4, 2))), r"expected an array of shape \(n, 3\).*got shape"),
        (lambda p: np.save(p, np.array([["a", "b", "c"]])), "expected a numeric array"),
        (lambda p: p.write_bytes(b"not numpy"), "not a readable .npy file"),
    ],
)
def test_bad_npy_inputs(tmp_path, make, message):
    make(tmp_path / "in.npy")
    with pytest.raises(DataError, match=message):
        convert(tmp_path / "in.npy", tmp_path / "out.csv", kernel, IN, OUT)


def test_file_problems(tmp_path):
    with pytest.raises(DataError, match="cannot read input file"):
        convert(tmp_path / "missing.csv", None, kernel, IN, OUT)
    with pytest.raises(
        UsageError, match=r"expected .csv or .txt \(comma-separated text\) or .npy; got '.xlsx'"
    ):
        convert(tmp_path / "in.xlsx", None, kernel, IN, OUT)
    src = write_csv(tmp_path / "in.csv", [[1, 2, 3]])
    with pytest.raises(DataError, match="does not exist"):
        convert(src, tmp_path / "no" / "out.csv", kernel, IN, OUT)


def test_the_input_array_is_not_modified(tmp_path):
    x = np.arange(12.0).reshape(4, 3)
    np.save(tmp_path / "in.npy", x)

    def clobber(block):
        out = kernel(block)
        block[:] = -7  # a careless kernel writes into its block: the file must not change
        return out

    convert(tmp_path / "in.npy", tmp_path / "out.npy", clobber, IN, OUT)
    np.testing.assert_array_equal(np.load(tmp_path / "in.npy"), x)


def test_progress_bar_counts_the_rows(tmp_path, monkeypatch):
    pytest.importorskip("tqdm")
    updates = []

    class Bar:
        def __init__(self, **kwargs):
            updates.append(kwargs["total"])

        def update(self, n):
            updates.append(n)

        def close(self):
            updates.append("closed")

    import tqdm

    monkeypatch.setattr(tqdm, "tqdm", Bar)
    np.save(tmp_path / "in.npy", np.ones((10, 3)))
    convert(tmp_path / "in.npy", tmp_path / "out.npy", kernel, IN, OUT, chunk_rows=4, progress=True)
    assert updates == [10, 4, 4, 2, "closed"]


def test_output_permissions_are_those_of_a_plain_file(tmp_path):
    src = write_csv(tmp_path / "in.csv", [[1, 2, 3]])
    (tmp_path / "plain").write_text("")
    convert(src, tmp_path / "out.csv", kernel, IN, OUT)
    assert (tmp_path / "out.csv").stat().st_mode == (tmp_path / "plain").stat().st_mode
    (tmp_path / "out.csv").chmod(0o640)
    convert(src, tmp_path / "out.csv", kernel, IN, OUT)  # replacing keeps the file's mode
    assert (tmp_path / "out.csv").stat().st_mode & 0o777 == 0o640


def test_stdout_gets_nothing_when_the_first_block_fails(monkeypatch, capsys):
    monkeypatch.setattr(sys, "stdin", io.StringIO("a,b,c\n-1,2,3\n"))
    with pytest.raises(DataError, match="<stdin>, line 2: a must be >= 0"):
        convert("-", None, kernel, IN, OUT)
    assert capsys.readouterr().out == ""


@pytest.mark.parametrize(
    "text",
    [
        "a,b,c\n1,2,3\n   \n4,5,6\n",  # a line of spaces
        "a,b,c\n1,2,3\n  # note\n4,5,6\n",  # an indented comment
        "a,b,c\n1,2,3 # inline\n\n4,5,6\n  ",  # an inline comment, trailing spaces
        "\ufeffa,b,c\r\n1,2,3\r\n4,5,6\r\n",  # Excel: byte-order mark and CRLF
        "\ufeff1,2,3\n4,5,6\n",  # a byte-order mark before data
    ],
)
def test_white_space_comments_bom_and_crlf_are_read_alike_by_both_parsers(tmp_path, text):
    # regression: loadtxt and the hand scan disagreed on these, so valid files failed
    src = tmp_path / "in.csv"
    src.write_text(text, encoding="utf-8")
    for chunk_rows in (1, 2, 100):
        assert convert(src, tmp_path / "out.csv", kernel, IN, OUT, chunk_rows=chunk_rows) == 2
        np.testing.assert_array_equal(read_csv(tmp_path / "out.csv")[1], [[6, 6], [15, 120]])


def test_an_inline_comment_does_not_hide_the_kernel_error(tmp_path):
    src = tmp_path / "in.csv"
    src.write_text("a,b,c\n1,2,3 # ok\n-4,5,6\n")
    with pytest.raises(DataError, match="line 3: a must be >= 0"):
        convert(src, tmp_path / "out.csv", kernel, IN, OUT)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (
            b"a,b,c\n1,2,3\n\xe9,2,3\n",
            "line 3, column 1 (a): expected a number, found bytes that are not UTF-8",
        ),
        (b"1,x,3\n4,5,6\n", "line 1, column 2 (b): expected a number, found 'x'"),
        (b"a,b,c\n1_000,2,3\n", "line 2, column 1 (a): expected a number, found '1_000'"),
    ],
)
def test_bad_bytes_and_numbers_python_reads_but_csv_should_not(tmp_path, data, message):
    src = tmp_path / "in.csv"
    src.write_bytes(data)
    with pytest.raises(DataError, match=re.escape(message)):
        convert(src, tmp_path / "out.csv", kernel, IN, OUT)


def test_non_utf8_on_stdin_is_named(monkeypatch):
    class Stdin:
        buffer = io.BytesIO(b"a,b,c\n\xff,2,3\n")

    monkeypatch.setattr(sys, "stdin", Stdin())
    with pytest.raises(DataError, match=r"<stdin>, line 2, column 1 .*not UTF-8"):
        convert("-", None, kernel, IN, OUT)


def test_output_problems_are_data_errors_naming_the_output(tmp_path):
    src = write_csv(tmp_path / "in.csv", [[1, 2, 3]])
    (tmp_path / "folder.csv").mkdir()
    with pytest.raises(DataError, match=r"output file .*folder.csv' is a folder"):
        convert(src, tmp_path / "folder.csv", kernel, IN, OUT)
    locked = tmp_path / "locked.csv"
    locked.write_text("keep\n")
    locked.chmod(0o444)
    import os

    if not os.access(locked, os.W_OK):  # root may write anything
        with pytest.raises(DataError, match="is read-only"):
            convert(src, locked, kernel, IN, OUT)
        assert locked.read_text() == "keep\n"


def test_a_symlinked_output_replaces_its_target(tmp_path):
    src = write_csv(tmp_path / "in.csv", [[1, 2, 3]])
    target = tmp_path / "real.csv"
    target.write_text("old\n")
    (tmp_path / "link.csv").symlink_to(target)
    convert(src, tmp_path / "link.csv", kernel, IN, OUT)
    assert (tmp_path / "link.csv").is_symlink()
    assert target.read_text() == "sum,prod\n6.0,6.0\n"


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda p: p.write_bytes(b""), "not a readable .npy file"),
        (
            lambda p: (
                np.savez(p.with_suffix(".npz"), a=np.ones(3)) or p.with_suffix(".npz").rename(p)
            ),
            "not a .npy file",
        ),
    ],
)
def test_empty_and_npz_files_under_a_npy_name(tmp_path, make, message):
    make(tmp_path / "in.npy")
    with pytest.raises(DataError, match=message):
        convert(tmp_path / "in.npy", tmp_path / "out.csv", kernel, IN, OUT)


def test_a_kernel_returning_non_real_numbers_is_a_programming_error(tmp_path):
    src = write_csv(tmp_path / "in.csv", [[1, 2, 3]])
    with pytest.raises(RuntimeError, match="expected real numbers"):
        convert(src, tmp_path / "o.csv", lambda x: x[:, :2] > 0, IN, OUT)
    assert not (tmp_path / "o.csv").exists()


def test_a_semicolon_separated_file_gets_a_hint(tmp_path):
    src = tmp_path / "in.csv"
    src.write_text("a;b;c\n1;2;3\n")
    with pytest.raises(DataError, match="comma-separated values; this line is separated by ';'"):
        convert(src, tmp_path / "out.csv", kernel, IN, OUT)


@pytest.mark.parametrize("value", ["inf", "-inf", "nan", "NaN", "-Infinity"])
def test_a_non_finite_value_in_a_csv_file_names_file_line_and_column(tmp_path, value):
    src = tmp_path / "in.csv"
    src.write_text(f"c,a,b\n1,2,3\n# note\n4,{value},6\n")
    with pytest.raises(DataError, match=r"in.csv, line 4, column 2 \(a\): expected a finite"):
        convert(src, tmp_path / "out.csv", kernel, IN, OUT)
    assert not (tmp_path / "out.csv").exists()


def test_a_non_finite_value_in_a_npy_file_names_row_and_column(tmp_path):
    x = np.ones((5, 3))
    x[3, 2] = np.nan
    np.save(tmp_path / "in.npy", x)
    with pytest.raises(DataError, match=r"in.npy, row 3, column 3 \(c\): expected a finite"):
        convert(tmp_path / "in.npy", tmp_path / "out.npy", kernel, IN, OUT)


def test_a_kernel_bug_is_not_blamed_on_a_row(tmp_path):
    # a plain ValueError (numpy's shape error, say) is the kernel's bug, not bad data
    def broken(x):
        return np.concatenate([x, np.ones((len(x) + 1, 1))], axis=1)

    src = write_csv(tmp_path / "in.csv", [[1, 2, 3]] * 3)
    with pytest.raises(ValueError, match="dimensions") as info:
        convert(src, tmp_path / "out.csv", broken, IN, OUT)
    assert not isinstance(info.value, DataError)
    assert list(tmp_path.iterdir()) == [src]
