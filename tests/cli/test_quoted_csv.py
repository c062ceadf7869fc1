"""CSV with numbers in double quotes (a spreadsheet's export, Python's ``csv.QUOTE_ALL`` or
``QUOTE_NONNUMERIC``, R's ``write.csv``): read as the same numbers unquoted, on the fast parse
and on the hand scan that names a bad row; a quoted field holding a comma (a decimal comma)
is refused with the reason."""

import csv

import numpy as np
import pytest

from cli_helpers import run
from posekit.cli.batch import DataError, convert

IN, OUT = ("a", "b", "c"), ("a2", "b2", "c2")


def kernel(x):
    return 2.0 * x


def written(path, rows, quoting, header=True):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, quoting=quoting)
        if header:
            w.writerow(IN)
        w.writerows(rows)
    return path


@pytest.mark.parametrize("quoting", [csv.QUOTE_ALL, csv.QUOTE_NONNUMERIC, csv.QUOTE_MINIMAL])
@pytest.mark.parametrize("chunk_rows", [1, 7, 4096])
@pytest.mark.parametrize("header", [True, False])
def test_quoted_numbers_read_as_the_numbers(tmp_path, rng, quoting, chunk_rows, header):
    x = rng.standard_normal((23, 3)) * 10.0 ** rng.integers(-5, 5, (23, 3))
    rows = [[repr(float(v)) for v in r] for r in x]  # strings: QUOTE_NONNUMERIC quotes them
    src = written(tmp_path / "in.csv", rows, quoting, header)
    n = convert(src, tmp_path / "out.npy", kernel, IN, OUT, chunk_rows=chunk_rows)
    assert n == 23
    assert np.array_equal(np.load(tmp_path / "out.npy"), 2.0 * x)


def test_mixed_quoting_spaces_and_comments(tmp_path):
    src = tmp_path / "in.csv"
    src.write_text('"a", "b" ,c\n"1", 2 ," 3 "  # a comment\n\n4,"5",6\n')
    convert(src, tmp_path / "out.npy", kernel, IN, OUT)
    assert np.array_equal(np.load(tmp_path / "out.npy"), [[2, 4, 6], [8, 10, 12]])


def test_a_quoted_decimal_comma_is_refused_with_the_reason(tmp_path):
    src = tmp_path / "in.csv"
    src.write_text('a,b,c\n1,2,3\n"1,5",2,3\n')
    with pytest.raises(DataError, match=r"line 3: expected 3 .* found 4 \(a field in double "):
        convert(src, tmp_path / "out.npy", kernel, IN, OUT)
    assert not (tmp_path / "out.npy").exists()


@pytest.mark.parametrize(
    ("cell", "found"), [('""', "''"), ('"x"', "'x'"), ('"1"2', "'\"1\"2'"), ('"nan', "'\"nan'")]
)
def test_a_bad_quoted_cell_is_named(tmp_path, cell, found):
    src = tmp_path / "in.csv"
    src.write_text(f'a,b,c\n"1","2","3"\n4,{cell},6\n')
    with pytest.raises(
        DataError, match=rf"line 3, column 2 \(b\): expected a number, found {found}"
    ):
        convert(src, tmp_path / "out.npy", kernel, IN, OUT)


def test_the_command_line_reads_a_spreadsheet_export(tmp_path, capsys):
    src = tmp_path / "ypr.csv"
    src.write_text('"yaw","pitch","roll"\r\n"10","20","30"\r\n')
    plain = tmp_path / "plain.csv"
    plain.write_text("yaw,pitch,roll\n10,20,30\n")
    rc, quoted_out, err = run(capsys, "rot", "ypr", "--input", src, "--to", "quat")
    assert rc == 0, err
    rc, plain_out, err = run(capsys, "rot", "ypr", "--input", plain, "--to", "quat")
    assert rc == 0 and quoted_out == plain_out
