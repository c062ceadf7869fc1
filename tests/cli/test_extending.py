"""A new subcommand is an addition (issue 10, section 5): a module with ``register`` and
``run``, its own representation registry, and the shared parser rules work unchanged (negative
numbers as values, ``--to`` names with typos caught, one-value options refused twice, the one
JSON layout, batch files)."""

import sys
import types

import numpy as np
import pytest

import posekit.cli.main as main_module
from cli_helpers import run, run_json
from posekit.cli._common import (
    add_output_options,
    add_to,
    check_batch,
    digits,
    names_and_values,
    numbers,
    rows,
    run_batch,
    subparser,
)
from posekit.cli.output import answer, emit_json, render, rep_block
from posekit.cli.parsing import Once
from posekit.cli.reps import Entry, Registry, Rep


def _pair(_, settings):  # (a, b) <-> the common form, here the pair itself
    return Rep("pair", "pair", ("a", "b"), "pair", lambda a: a, lambda p: p)


def _sum(_, settings):
    return Rep("sum", "sum", ("s",), "sum", lambda a: np.column_stack([a[:, 0], 0 * a[:, 0]]),
               lambda p: p.sum(axis=-1, keepdims=True))  # fmt: skip


TOY = Registry("toy", [Entry("pair", _pair), Entry("sum", _sum, ("total",))])


def _register(sub):
    p = subparser(sub, "toy", "A toy conversion.", "")
    p.add_argument("values", nargs="*")
    p.add_argument("--from", dest="source", action=Once)
    add_to(p, ["sum"])
    add_output_options(p)
    p.set_defaults(run=_run)


def _run(args):
    source, outputs, tokens = names_and_values(args, TOY, None, "pair 1 2", ["sum"])
    if check_batch(args, tokens):
        cols = [c for o in outputs for c in o.columns]
        kernel = lambda a: np.concatenate([o.from_base(source.to_base(a)) for o in outputs], -1)  # noqa: E731
        return run_batch(args, kernel, list(source.columns), cols)
    a = rows(numbers(tokens, source.key), source.size, source.key)
    base = source.to_base(a)
    blocks = [rep_block(o, base) for o in outputs]
    if args.json:
        emit_json(answer(args, "toy", rep_block(source, base, a), blocks))
    else:
        print(render(blocks, digits(args)))
    return 0


@pytest.fixture
def toy(monkeypatch):
    module = types.ModuleType("posekit.cli.toy")
    module.register = _register
    monkeypatch.setitem(sys.modules, "posekit.cli.toy", module)
    monkeypatch.setattr(main_module, "COMMANDS", (*main_module.COMMANDS, "toy"))


def test_the_new_command_reads_like_the_others(capsys, toy):
    doc = run_json(capsys, "toy", "pair", "-1e-3", "-.5", "2", "1", "--to", "sum", "pair")
    assert doc["command"] == "toy" and list(doc["to"]) == ["sum", "pair"]
    np.testing.assert_allclose(doc["to"]["sum"]["values"], [[-0.501], [3.0]], atol=1e-15)
    rc, out, _ = run(capsys, "toy", "--to", "pair", "total", "-1", "-2")  # the last --to: input
    assert rc == 0 and "pair:" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["toy", "pair", 1, 2, "--to", "summ"], "unknown representation 'summ'; did you mean 'sum'?"),
        (["toy", "--from", "pair", "--from", "sum", 1, 2], "--from given more than once"),
        (["toy", 1, 2], "no input representation given: write e.g. posekit toy pair 1 2 --to sum"),
    ],
)  # fmt: skip
def test_the_new_command_gets_the_shared_usage_errors(capsys, toy, argv, message):
    with pytest.raises(SystemExit) as exc:
        run(capsys, *argv)
    assert exc.value.code == 2 and message in capsys.readouterr().err


def test_the_new_command_has_batch_mode(capsys, toy, tmp_path):
    (tmp_path / "p.csv").write_text("b,a\n1,2\n3,4\n")
    rc, out, _ = run(capsys, "toy", "pair", "--input", tmp_path / "p.csv", "--to", "sum")
    assert rc == 0 and out == "s\n3.0\n7.0\n"
