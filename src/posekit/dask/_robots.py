"""Robots on row-partitioned arrays: forward kinematics (:func:`fk`) and inverse kinematics
(:func:`ik`, closed form or numeric with the restarts of one call over all rows), each
:func:`~posekit.dask._partition.map` over the robot's own methods. Public through
:mod:`posekit.dask`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit._options import flag, optional_flag
from posekit.dask._partition import import_dask, known_rows, map
from posekit.dask._refusals import rows_of
from posekit.errors import InputError

__all__ = ["IK_CHUNK_ROWS", "fk", "ik"]

#: poses per block of :func:`ik` for numpy input: the closed form's temporaries are ~600 B a
#: pose (its 8 branches), so DEFAULT_CHUNK_ROWS (2**20) made ~0.8 GB tasks, past the 1 GB
#: worker limit docs/scale.md calls ample once two run at a time; 2**16: ~40 MB
IK_CHUNK_ROWS = 1 << 16


def _fk(q: np.ndarray, robot: Any, degrees: bool) -> np.ndarray:
    return robot.fk_matrix(q, degrees=degrees)


def _ik(X: np.ndarray, robot: Any, q_ref: Any, degrees: bool) -> dict[str, np.ndarray]:
    sol = robot.ik(X, q_ref=q_ref, degrees=degrees)
    return {name: np.asarray(getattr(sol, name)) for name in _IK_FIELDS}


_IK_FIELDS = (
    "q", "valid", "within_limits", "reachable", "reason", "distance", "singular_shoulder",
    "singular_elbow", "singular_wrist", "cond_shoulder", "cond_elbow", "cond_wrist",
)  # fmt: skip


def fk(robot: Any, q: Any, *, degrees: bool = False, **opts: Any) -> Any:
    """Tool poses ``(n, 4, 4)`` of joint rows ``(n, dof)``: ``robot.fk_matrix(q)``."""
    q = rows_of(q, (int(robot.n),), "joint rows q") if hasattr(robot, "n") else q
    return map(_fk, q, robot=robot, degrees=flag(degrees, "degrees"), **opts)


def _ik_numeric(
    X: np.ndarray, row: np.ndarray, robot: Any, total_rows: int, **kw: Any
) -> dict[str, np.ndarray]:
    """``robot.ik_numeric`` of one block; ``row``: the block's global row numbers. Its
    ``first_index`` is the flat index of its first target in one call over all rows (row
    times the targets per row), so the restarts are that call's. A block of one target (of
    a call of more) is solved beside a copy of itself, then dropped: ``ik_numeric`` of one
    target takes its own faster loop, which rounds otherwise than the batch path of the one
    call (kinematics/_numeric_lm._solve_one)."""
    per_row = int(np.prod(X.shape[1:-2], dtype=np.int64))
    first = int(row.reshape(-1)[0]) * per_row if row.size else 0
    pad = len(X) == 1 and per_row == 1 and total_rows > 1
    sol = robot.ik_numeric(np.concatenate([X, X]) if pad else X, first_index=first, **kw)
    fields = {name: np.asarray(getattr(sol, name)) for name in _NUMERIC_IK_FIELDS}
    return {name: a[:1] for name, a in fields.items()} if pad else fields


_NUMERIC_IK_FIELDS = ("q", "success", "iterations", "restarts", "pos_error", "rot_error", "reason")


def ik(
    robot: Any, X: Any, *, q_ref: Any = None, degrees: bool = False, numeric: bool | None = None,
    **opts: Any,
) -> Any:  # fmt: skip
    """IK of target poses ``(n, 4, 4)``: a dict of lazy arrays with the fields of the result.

    Closed form (``robot.ik``, e.g. the Puma 560 or a UR: ``q (n, 8, 6)``, ``valid (n, 8)``,
    ``reachable (n,)``, ``reason (n,)``, ...) where the robot has one, else (or with
    ``numeric=True``) numeric IK (``robot.ik_numeric``: ``q (n, dof)``, ``success``,
    ``iterations``, ``restarts``, ``pos_error``, ``rot_error``, ``reason``), each block called
    with its global start row as ``first_index``: with an integer ``rng`` the result equals one
    ``ik_numeric`` call over all rows, restarts included (bit for bit where the blocks take the
    same path as that call: numba loaded in the workers or not; a fresh worker runs blocks
    under 128 rows on numpy, equal to round-off). ``q_ref``: one reference ``(dof,)``
    for all rows. ``opts``: ``chunk_rows`` (:func:`map`; for numpy poses
    :data:`IK_CHUNK_ROWS` by default) and, for numeric IK, its settings (``q0`` one start
    ``(dof,)``, ``mask``, ``tol``, ``max_iter``, ``restarts``, ``rng``; a ``Generator`` is
    drawn once, when the job is built, for an integer seed: the job's restarts then depend
    neither on its blocks nor on the scheduler, and every compute gives the same).
    """
    X = rows_of(X, (4, 4), "target poses X")
    degrees, numeric = flag(degrees, "degrees"), optional_flag(numeric, "numeric")
    if not hasattr(X, "dask"):  # numpy poses: blocks of IK_CHUNK_ROWS (dask's keep theirs)
        opts.setdefault("chunk_rows", IK_CHUNK_ROWS)
    for name, value in (("q_ref", q_ref), ("q0", opts.get("q0"))):
        _one_for_all(robot, name, value)
    if numeric or (numeric is None and not hasattr(robot, "ik")):
        if "first_index" in opts:
            raise InputError(
                "expected no first_index: posekit.dask.ik sets each block's to its global "
                f"row (the restarts of one call over all rows), got first_index="
                f"{opts['first_index']!r}; to shift the draws, pass another rng"
            )
        if isinstance(opts.get("rng"), _RANDOM_STATE):
            opts["rng"] = _seed_of(opts["rng"])
        n = known_rows(X) if hasattr(X, "dask") else np.shape(X)[0]
        rows = import_dask().arange(n, chunks=X.chunks[0]) if hasattr(X, "dask") else np.arange(n)
        kw = {"robot": robot, "q_ref": q_ref, "degrees": degrees, "total_rows": int(n)}
        return map(_ik_numeric, X, rows, **kw, **opts)
    return map(_ik, X, robot=robot, q_ref=q_ref, degrees=degrees, **opts)


_RANDOM_STATE = (np.random.Generator, np.random.BitGenerator, np.random.SeedSequence)


def _seed_of(rng: Any) -> int:
    """An integer seed drawn once from a Generator (or what makes one), now: the blocks
    would share its state (threads: draws in the order the blocks run; processes: each its
    own copy of the same state), so the restarts would depend on the scheduler and change
    from one compute to the next."""
    return int(np.random.default_rng(rng).integers(2**62))


def _one_for_all(robot: Any, name: str, value: Any) -> None:
    """An InputError unless ``value`` is None or one joint row for all rows (``(dof,)`` or
    ``(1, dof)``): a row per target would meet each block's targets with all of its rows."""
    shape = np.shape(value)
    if value is not None and shape[:-1] not in ((), (1,)):
        dof = getattr(robot, "n", "dof")
        raise InputError(
            f"expected one {name} of shape ({dof},) for all rows, got {shape}; for one per "
            f"row, partition both: posekit.dask.map(a function of (X, {name}), X, {name}_rows)"
        )
