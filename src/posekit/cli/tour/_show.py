"""How the tour prints: sections, labelled values, computed checks (✓/✗), tables."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

import posekit as pk
from posekit.cli.grammar import is_number

Section = Callable[[], None]
#: every ``@section`` as (module name, title, function), in definition order
REGISTERED: list[tuple[str, str, Section]] = []
DEG = np.pi / 180
WIDTH = 100  # the tour's line width (tables may be wider)
SITE = np.array([48.137, 11.575, 519.0])  # Munich: latitude, longitude [deg], height [m]


def section(title: str) -> Callable[[Section], Section]:
    """Register a tour section under ``title`` (the tour orders them by chapter module)."""

    def register(fn: Section) -> Section:
        REGISTERED.append((fn.__module__, title, fn))
        return fn

    return register


def show(label: str, value: object) -> None:
    """``label: value``; arrays with 4 digits, matrices indented below the label."""
    text = (
        np.array2string(_unsigned_zeros(value, 4), precision=4, suppress_small=True)
        if isinstance(value, np.ndarray)
        else str(value)
    )
    long = "\n" in text or len(label) + len(text) > WIDTH - 4
    pad = "\n    " if long else " "
    print(f"  {label}:{pad}{text.replace(chr(10), chr(10) + '    ')}")


def check(claim: str, ok: object, detail: str = "") -> None:
    """Print a computed comparison: ✓ where it holds, ✗ where it does not."""
    mark = "✓" if bool(ok) else "✗"
    indent = " " * (len(claim) - len(claim.lstrip()))
    line = f"  {indent}{mark} {claim.lstrip()}"
    if detail:  # the detail on its own line when the claim is long
        tail = f"   ({detail})"
        line += tail if len(line) + len(tail) <= WIDTH else f"\n  {indent}    ({detail})"
    print(line)


def err(a: object, b: object) -> float:
    """Largest absolute entry difference (of the matrices, for group elements)."""
    a, b = (x.as_matrix() if hasattr(x, "as_matrix") else x for x in (a, b))
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))))


def close(claim: str, a: object, b: object, tol: float = 1e-14) -> None:
    """Check ``a == b`` entrywise to ``tol`` and print the largest difference."""
    e = err(a, b)
    check(claim, e <= tol, "exact" if e == 0 else f"max difference {e:.1e}")


def table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> None:
    """An aligned text table, indented under the section: numbers right, text left."""
    cells = [list(headers), *[[str(c) for c in r] for r in rows]]
    widths = [max(len(r[k]) for r in cells) for k in range(len(headers))]
    numeric = [all(is_number(r[k]) for r in cells[1:]) for k in range(len(headers))]
    for i, r in enumerate(cells):
        line = (
            c.rjust(w) if num else c.ljust(w) for c, w, num in zip(r, widths, numeric, strict=True)
        )
        print("    " + "  ".join(line).rstrip())
        if i == 0:
            print("    " + "  ".join("-" * w for w in widths))


def _unsigned_zeros(values: np.ndarray, digits: int) -> np.ndarray:
    """``values`` with everything that prints as zero at ``digits`` decimals set to +0.0: the
    sign of a round-off zero differs between machines (LAPACK, CPU) and is not printed."""
    if values.dtype.kind == "c":
        out = np.empty_like(values)
        out.real = _unsigned_zeros(values.real, digits)
        out.imag = _unsigned_zeros(values.imag, digits)
        return out
    if values.dtype.kind != "f":
        return values
    return np.where(np.abs(values) < 0.5 * 10.0**-digits, 0.0, values)


def fmt(values: object, digits: int = 1) -> str:
    """Numbers as a compact tuple, e.g. ``(20.0, -40.0)``; never ``-0.0``."""
    v = _unsigned_zeros(np.ravel(np.asarray(values, dtype=float)), digits)
    return "(" + ", ".join(f"{x:.{digits}f}" for x in v) + ")"


def R_axis(axis: str, a: float) -> np.ndarray:
    """The lecture's elementary rotation R(x|y|z, a), written out."""
    c, s = np.cos(a), np.sin(a)
    return np.array(
        {
            "x": [[1, 0, 0], [0, c, -s], [0, s, c]],
            "y": [[c, 0, s], [0, 1, 0], [-s, 0, c]],
            "z": [[c, -s, 0], [s, c, 0], [0, 0, 1]],
        }[axis],
        dtype=float,
    )


def hom(R: ArrayLike | None = None, t: ArrayLike = (0.0, 0.0, 0.0)) -> np.ndarray:
    """[[R, t], [0, 1]]: the lecture's Tl(t) = hom(t=t) and R̃ = hom(R), written out."""
    T = np.eye(4)
    T[:3, :3] = np.eye(3) if R is None else R
    T[:3, 3] = t
    return T


def robot_scene() -> tuple[pk.SE3, pk.SE3, pk.SE3]:
    """The tour's robot scene (and its figure's): X_world_base, X_base_gripper, X_world_camera."""
    return (
        pk.SE3.from_translation([1.0, 0.0, 0.0], frames=("world", "base")),
        pk.SE3.from_translation([0.0, 0.0, 0.5], frames=("base", "gripper")),
        pk.SE3.from_translation([0.0, 2.0, 1.0], frames=("world", "camera")),
    )
