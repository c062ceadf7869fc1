"""Timing harness: posekit and its peers in one process, medians and ratios.

Each ``benchmarks/bench_*.py`` module defines ``rows(smoke: bool) -> list[Row]``. A row times
posekit and every installed peer on the same inputs; the table prints medians and the ratio
posekit time / peer time (below 1 means posekit is faster). A peer that is not installed is
left out of its row. ``target`` states the ratio an issue asks for, checked in the last column.
"""

from __future__ import annotations

import importlib
import pkgutil
import statistics
import sys
import timeit
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

__all__ = ["Row", "measure", "optional", "run"]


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


def optional(module: str) -> Any:
    """Import a peer library or return None (the row then skips that peer)."""
    try:
        return importlib.import_module(module)
    except Exception:
        return None


def measure(fn: Callable[[], Any], *, smoke: bool, budget_s: float = 0.4) -> float:
    """Median seconds per call over several repeats, the loop count sized to ``budget_s``."""
    if smoke:
        fn()
        return float("nan")
    timer = timeit.Timer(fn)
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
    if row.abs_target_s is not None and not smoke:
        ok = t_pk <= row.abs_target_s
        verdicts.append(f"{'ok' if ok else 'MISS'} <={_fmt(row.abs_target_s, row.unit)}{row.unit}")
    return " | ".join(cells) + ("   [" + "; ".join(verdicts) + "]" if verdicts else "")


def run(argv: list[str]) -> int:
    """Run every ``bench_*`` module (or those named by ``--only``) and print the table."""
    smoke = "--smoke" in argv
    only = [a.split("=", 1)[1] for a in argv if a.startswith("--only=")]
    import benchmarks

    names = sorted(
        m.name for m in pkgutil.iter_modules(benchmarks.__path__) if m.name.startswith("bench_")
    )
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


if __name__ == "__main__":
    sys.exit(run(sys.argv[1:]))
