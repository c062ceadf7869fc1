"""docs/cli.md cannot rot: every ```sh example runs through main() and prints what the page shows.

The page is read in order: a ```text block starting ``# file: NAME`` writes that file (in a
temporary folder, the examples' working directory); a ```sh block holds one ``posekit ...``
command, and the ```text block after it its output (stdout, then stderr). Numbers compare to
1e-9 relative (the last digits of a full-precision float may differ between platforms' libm),
everything else exactly.
"""

import contextlib
import io
import math
import re
import shlex
from pathlib import Path

from posekit.cli.main import main

PAGE = Path(__file__).resolve().parents[2] / "docs" / "cli.md"
FENCE = re.compile(r"```(sh|text)\n(.*?)```", re.S)
NUMBER = re.compile(r"-?\d+\.?\d*(?:e[-+]?\d+)?")


def same_text(printed, shown):
    """``printed`` reads as ``shown``: the same words, numbers within 1e-9 relative."""
    words_p, words_s = NUMBER.split(printed.rstrip()), NUMBER.split(shown.rstrip())
    nums_p, nums_s = NUMBER.findall(printed), NUMBER.findall(shown)
    if words_p != words_s or len(nums_p) != len(nums_s):
        return False
    return all(math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
               for a, b in zip(nums_p, nums_s, strict=True))  # fmt: skip


def steps(text):
    """``("file", name, body)``, ``("run", argv, expected)`` in page order."""
    blocks = FENCE.findall(text)
    i = 0
    while i < len(blocks):
        kind, body = blocks[i]
        if kind == "text" and body.startswith("# file: "):
            name, _, rest = body.partition("\n")
            yield "file", name.removeprefix("# file: ").strip(), rest
        elif kind == "sh":
            (line,) = [x for x in body.splitlines() if x.strip()]
            assert line.startswith("posekit "), line
            assert i + 1 < len(blocks) and blocks[i + 1][0] == "text", f"no output after {line}"
            yield "run", shlex.split(line)[1:], blocks[i + 1][1]
            i += 1
        i += 1


def run(argv):
    """``(status, stdout + stderr)`` of ``posekit argv``."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(argv)
        except SystemExit as exc:
            status = int(exc.code or 0)
    return status, out.getvalue() + err.getvalue()


def test_every_documented_example_prints_what_the_page_shows(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ran = 0
    for kind, first, second in steps(PAGE.read_text()):
        if kind == "file":
            Path(first).write_text(second)
            continue
        status, printed = run(first)
        assert same_text(printed, second), f"posekit {shlex.join(first)}:\n{printed}"
        assert status in (0, 1), first
        ran += 1
    assert ran >= 15


def test_the_comparison_is_strict_about_words_and_loose_only_in_the_last_digits():
    assert same_text("x: 0.1 -2e-17\n", "x: 0.10000000000000001 -2.0000000001e-17")
    assert not same_text("x: 0.1", "y: 0.1")
    assert not same_text("x: 0.1", "x: 0.1001")
    assert not same_text("x: 0.1 2", "x: 0.1")
