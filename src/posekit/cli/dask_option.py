"""The ``--dask`` option of the batch subcommands (parsed without loading the batch modules;
the job itself is :mod:`posekit.cli.dask_batch`)."""

from __future__ import annotations

import argparse

from posekit.cli.parsing import Once

__all__ = ["add_dask", "dask_address"]


def add_dask(p: argparse.ArgumentParser) -> None:
    """``--dask ADDRESS|local[:N]``: run the batch job partitioned on Dask workers."""
    p.add_argument(
        "--dask",
        type=dask_address,
        action=Once,
        metavar="ADDRESS|local[:N]",
        help="batch mode on Dask (.npy or Zarr in and out): a scheduler address, or local[:N] for a "
        "LocalCluster of N worker processes (default one per core); see docs/scale.md",
    )


def dask_address(text: str) -> str:
    """A ``--dask`` value: ``local``, ``local:N`` (N >= 1 worker processes) or a scheduler
    address (``tcp://host:8786``, ``localhost:8786``); else exit status 2."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected local, local:N or a scheduler address, got ''")
    if text == "local" or not text.startswith("local:"):
        return text
    count = text.removeprefix("local:")
    if not (count.isdigit() and int(count) >= 1):
        raise argparse.ArgumentTypeError(
            f"expected local, local:N (N >= 1 worker processes) or a scheduler address, "
            f"got {text!r}"
        )
    return text
