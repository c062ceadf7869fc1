"""Timing harness: posekit and its peers in one process, medians and ratios.

Each ``benchmarks/bench_*.py`` module defines ``rows(smoke: bool) -> list[Row]``. A row times
posekit and every installed peer on the same inputs; the table prints medians and the ratio
posekit time / peer time (below 1 means posekit is faster). A peer that is not installed is
left out of its row. ``target`` states the ratio an issue asks for, checked in the last column.
"""

from __future__ import annotations

import importlib
import math
import os
import pkgutil
import statistics
import sys
import time
import timeit
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

__all__ = ["SIZES", "Row", "SweepCase", "measure", "memcpy", "optional", "run", "sweep"]


@dataclass
class Row:
    """One operation: posekit's callable and each peer's, with optional ratio targets."""

    group: str
    name: str
    posekit: Callable[[], Any]
    peers: dict[str, Callable[[], Any]] = field(default_factory=dict)
    targets: dict[str, float] = field(default_factory=dict)  # peer -> max ratio
    abs_target_s: float | None = None  # an absolute ceiling for posekit, seconds
    unit: str = "us"  # "us" or "ms"
    floor: Callable[[], Any] | None = None  # a memcpy of input + output (see memcpy): ratio shown


def optional(module: str) -> Any:
    """Import a peer library or return None (the row then skips that peer)."""
    try:
        return importlib.import_module(module)
    except Exception:
        return None


#: ``POSEKIT_BENCH_CPU=1``: time by the process's CPU clock instead of the wall clock, for a
#: machine shared with other work (load above its cores): a single-threaded call's CPU time
#: does not count the time it waited for a core. Each table says which clock it used.
CPU_CLOCK = os.environ.get("POSEKIT_BENCH_CPU", "") not in ("", "0")


def measure(fn: Callable[[], Any], *, smoke: bool, budget_s: float = 0.4) -> float:
    """Median seconds per call over several repeats, the loop count sized to ``budget_s``
    (wall clock, or CPU time with :data:`CPU_CLOCK`)."""
    if smoke:
        fn()
        return float("nan")
    timer = timeit.Timer(fn, timer=time.process_time if CPU_CLOCK else time.perf_counter)
    number, elapsed = timer.autorange()
    repeats = max(3, min(15, int(budget_s / max(elapsed, 1e-9))))
    per_call = [t / number for t in timer.repeat(repeat=repeats, number=number)]
    return statistics.median(per_call)


def _fmt(seconds: float, unit: str) -> str:
    if seconds != seconds:  # NaN in smoke mode
        return "-"
    return f"{seconds * 1e6:.2f}" if unit == "us" else f"{seconds * 1e3:.1f}"


def _run_row(row: Row, smoke: bool) -> str:
    t_pk = measure(row.posekit, smoke=smoke)
    cells = [row.name, "ran" if smoke else f"{_fmt(t_pk, row.unit)} {row.unit}"]
    verdicts = []
    for peer, fn in row.peers.items():
        try:
            t_peer = measure(fn, smoke=smoke)
        except Exception as exc:
            cells.append(f"{peer}: failed ({type(exc).__name__})")
            continue
        if smoke:
            cells.append(f"{peer}: ran")
            continue
        ratio = t_pk / t_peer
        cells.append(f"{peer} {_fmt(t_peer, row.unit)} -> {ratio:.2f}x")
        if peer in row.targets:
            ok = ratio <= row.targets[peer]
            verdicts.append(f"{'ok' if ok else 'MISS'} <={row.targets[peer]:.3g}x {peer}")
    if row.floor is not None and not smoke:
        t_floor = measure(row.floor, smoke=smoke)
        cells.append(f"memcpy floor {_fmt(t_floor, row.unit)} -> {t_pk / t_floor:.2f}x")
    if row.abs_target_s is not None and not smoke:
        ok = t_pk <= row.abs_target_s
        verdicts.append(f"{'ok' if ok else 'MISS'} <={_fmt(row.abs_target_s, row.unit)}{row.unit}")
    return " | ".join(cells) + ("   [" + "; ".join(verdicts) + "]" if verdicts else "")


def run(argv: list[str]) -> int:
    """Run every ``bench_*`` module (or those named by ``--only``) and print the table.
    Anything else on the command line (``--help``, a typo) prints the usage and exits 2,
    rather than starting the whole run."""
    import benchmarks

    names = sorted(
        m.name for m in pkgutil.iter_modules(benchmarks.__path__) if m.name.startswith("bench_")
    )
    only = [a.split("=", 1)[1] for a in argv if a.startswith("--only=")]
    unknown = [a for a in argv if a != "--smoke" and not a.startswith("--only=")]
    unknown += [f"--only={o}" for o in only if not any(o in n for n in names)]  # (ran nothing)
    if unknown:
        print(
            f"usage: python -m benchmarks [--smoke] [--only=NAME ...]\n"
            f"  NAME: a part of a module's name: {', '.join(n[6:] for n in names)}\n"
            f"  POSEKIT_SWEEP_ONLY=apply,inv: --only=sweep runs the rows whose name has a word\n"
            f"got {' '.join(unknown)!r}",
            file=sys.stderr,
        )
        return 2
    smoke = "--smoke" in argv
    for name in names:
        if only and not any(o in name for o in only):
            continue
        module = importlib.import_module(f"benchmarks.{name}")
        print(f"\n## {name[6:]}" + ("  (smoke)" if smoke else ""), flush=True)
        group = None
        for row in module.rows(smoke):
            if row.group != group:
                group = row.group
                print(f"\n### {group}  (posekit time / peer time; < 1 means posekit is faster)")
            print(_run_row(row, smoke), flush=True)
        for line in getattr(module, "extra", lambda smoke: [])(smoke):
            print(line, flush=True)
    return 0


def numpy_path(fn: Callable[[], Any]) -> Callable[[], Any]:
    """``fn`` with posekit's compiled kernels switched off for the call (the numpy reference
    path, a row's "numpy path" column beside the compiled one)."""
    from posekit import _fast

    def run() -> Any:
        _fast.disable()
        try:
            return fn()
        finally:
            _fast.enable()

    return run


def memcpy(*arrays: Any) -> Callable[[], Any]:
    """A copy of as many bytes as ``arrays`` hold together (an operation's input and output):
    the memory-bandwidth floor of a memory-bound kernel on this machine (it reads and writes
    that many bytes, the kernel reads its input and writes its output once)."""
    import numpy as np

    nbytes = sum(int(np.asarray(a).nbytes) for a in arrays)
    src, dst = np.ones(nbytes // 8 + 1), np.empty(nbytes // 8 + 1)
    return lambda: np.copyto(dst, src)


#: The batch sizes of the sweep (issue #16): a thousand to a million elements.
SIZES = (1_000, 10_000, 100_000, 1_000_000)


@dataclass
class SweepCase:
    """One batch operation across sizes: ``make(n)`` returns ``(callables, floor)``.

    ``callables`` maps a label to a zero-argument callable on inputs of batch size ``n``: the
    first is posekit as a user calls it, ``"numpy path"`` (optional) posekit with the compiled
    extra switched off, the others are peers (``"scipy"`` first when it has the operation).
    ``floor`` is None or a :func:`memcpy` of the input + output (memory-bound operations).
    """

    name: str
    make: Callable[[int], tuple[dict[str, Callable[[], Any]], Callable[[], Any] | None]]


def sweep(cases: list[SweepCase], sizes: tuple[int, ...], smoke: bool) -> Iterator[str]:
    """Markdown lines, case by case: one table each, a row per size, medians (ms) and the ratios
    of the first callable (posekit) to each other one; a column a size lacks shows ``-``."""
    for case in cases:
        lines: list[str] = []
        results: list[tuple[int, dict[str, float]]] = []
        labels: list[str] = []
        for n in sizes:
            fns, floor = case.make(n)
            if floor is not None:
                fns = {**fns, "memcpy": floor}
            times = {k: measure(f, smoke=smoke, budget_s=0.25) for k, f in fns.items()}
            labels += [k for k in times if k not in labels]
            results.append((n, times))
        clock = "CPU time" if CPU_CLOCK else "wall clock"
        lines.append(f"\n#### {case.name}  (ms, {clock}; ratio = posekit / other, < 1: faster)")
        lines.append("| N | " + " | ".join(labels + [f"vs {k}" for k in labels[1:]]) + " |")
        lines.append("|---" * (2 * len(labels)) + "|")
        for n, times in results:
            t0 = times[labels[0]]
            cells = [f"{times[k] * 1e3:.3g}" if times.get(k, math.nan) == times.get(k) else "-"
                     for k in labels]  # fmt: skip
            ratios = [f"{t0 / times[k]:.2f}x" if k in times and not smoke else "-"
                      for k in labels[1:]]  # fmt: skip
            lines.append(
                f"| {'1 (single)' if n == 1 else f'{n:,}'} | " + " | ".join(cells + ratios) + " |"
            )
        yield from lines


if __name__ == "__main__":
    sys.exit(run(sys.argv[1:]))
