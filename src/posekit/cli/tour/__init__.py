"""The guided tour: the lecture "Position und Orientierung", chapter by chapter, computed live.

Every number printed is computed from built-in data; every line marked ✓ (or ✗) is a computed
comparison, usually against the lecture's formula written out with numpy. The chapters live in
the modules listed in ``CHAPTERS``.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
from pathlib import Path
from typing import Any

from posekit.cli._common import add_traceback
from posekit.cli.errors import UsageError
from posekit.cli.parsing import Once
from posekit.cli.tour import axis_quaternion, geodesy, robot, rotations
from posekit.cli.tour._show import REGISTERED, Section, check, close

#: the chapters in the lecture's order
CHAPTERS = (rotations, robot, axis_quaternion, geodesy)
SECTIONS: list[tuple[str, Section]] = [
    (title, fn) for chapter in CHAPTERS for module, title, fn in REGISTERED
    if module == chapter.__name__
]  # fmt: skip

__all__ = ["SECTIONS", "check", "close", "register", "tour"]


def tour(out: Path | None = None) -> int:
    """Print every section; with ``out``, also write the tour's figures there. Exit status."""
    if out is not None and importlib.util.find_spec("matplotlib") is None:  # before any output
        raise UsageError("--out DIR draws with matplotlib, which is not installed: "
                         "pip install 'posekit[plot]'")  # fmt: skip
    print("posekit — a guided tour of the lecture 'Position und Orientierung'\n")
    for i, (title, fn) in enumerate(SECTIONS, 1):
        print(f"{i}. {title}")
        fn()
        print()
    if out is not None:
        from posekit.cli.figures import write_tour_figures

        for path in write_tour_figures(out):
            print(f"  wrote {path}")
    return 0


def register(sub: Any) -> None:
    p = sub.add_parser(
        "tour",
        help="A guided tour through the lecture, computed live.",
        description="Walk through the lecture chapter by chapter with computed numbers.",
        epilog=(
            "examples:\n"
            "  posekit tour                  every chapter, in the lecture's order\n"
            "  posekit tour --out figures/   also write the tour's figures (needs matplotlib)\n"
            "  posekit tour | less           page through it"
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--out",
        type=out_dir,
        action=Once,
        metavar="DIR",
        help="also write the tour's figures to DIR",
    )
    add_traceback(p)
    p.set_defaults(run=lambda args: tour(args.out))


def out_dir(text: str) -> Path:
    """A ``--out`` folder, checked before the tour prints anything (argparse makes a refusal
    exit status 2): not empty, not a file, writable where it exists (created otherwise)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a folder for the figures, got ''")
    try:
        return _checked_out_dir(text)
    except OSError as exc:  # a name the system refuses (too long, ...): not a traceback
        raise argparse.ArgumentTypeError(
            f"cannot use {text!r} as the figures' folder: {exc.strerror or exc}"
        ) from None


def _checked_out_dir(text: str) -> Path:
    """:func:`out_dir`'s checks on the file system (an OSError where it refuses the name)."""
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is a file; expected a folder for the figures")
    existing = next(p for p in (path, *path.absolute().parents) if p.exists())
    if not existing.is_dir():
        raise argparse.ArgumentTypeError(
            f"{str(existing)!r} is a file, so {text!r} cannot be a folder"
        )
    if not os.access(existing, os.W_OK | os.X_OK):
        raise argparse.ArgumentTypeError(f"cannot write into {str(existing)!r} (no permission)")
    return path
