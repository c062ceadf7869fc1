"""posekit's batch kernels on Dask arrays: the same job on a laptop's cores, a ``LocalCluster``
or a remote scheduler (``pip install posekit[dask]``; dask is imported only here).

posekit's array functions are batched over any leading shape and elementwise along it, so a
dask array partitioned by rows (leading axis) converts block by block:
:func:`map` applies any of them, lazily, with the output shape and dtype inferred by calling the
function on the first row only. Every block runs the very numpy code of a single-process call,
so results are bit-for-bit equal to it. A refusal (:class:`posekit.InputError`) in a block
becomes a :class:`RowError` naming the row of the whole array (not of the block).

    >>> import dask.array as da, posekit as pk
    >>> p = da.from_array(points, chunks=(1_000_000, 3))          # (n, 3) ECEF, metres
    >>> enu = pk.dask.enu_from_ecef(p, [48.0, 11.0, 500.0], degrees=True)
    >>> enu.to_zarr("enu.zarr")   # or enu.compute(); runs on the active dask scheduler

Which engine runs it is Dask's choice (threads, ``dask.distributed.Client(...)``), see
``docs/scale.md``.
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib
import os
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np

from posekit.errors import InputError
from posekit.geodesy import WGS84, Ellipsoid
from posekit.geodesy import ecef as _ecef
from posekit.geodesy import local as _local
from posekit.groups import SO3
from posekit.ops import so3 as _so3

__all__ = [
    "DEFAULT_CHUNK_ROWS",
    "RowError",
    "ecef_from_enu",
    "ecef_from_geodetic",
    "ecef_from_ned",
    "enu_from_ecef",
    "euler_from_matrix",
    "fk",
    "geodetic_from_ecef",
    "heap_kept",
    "ik",
    "map",
    "matrix_from_euler",
    "matrix_from_quat",
    "matrix_from_rotvec",
    "ned_from_ecef",
    "quat_from_matrix",
    "rotvec_from_matrix",
]

#: rows per block when a numpy array is handed in (dask arrays keep their own chunks)
DEFAULT_CHUNK_ROWS = 1 << 20


class RowError(InputError):
    """posekit refused row ``row`` (0-based, of the whole leading axis) of a partitioned job.

    ``cause`` is the library's refusal of that row alone (its own type and fields, e.g. a
    :class:`~posekit.errors.NotARotationError`); the message is ``"row N: " + str(cause)``.
    """

    def __init__(self, row: int, cause: BaseException) -> None:
        self.row, self.cause = int(row), cause
        super().__init__(f"row {self.row}: {cause}")

    def __reduce__(self) -> tuple[type, tuple[int, BaseException]]:
        return type(self), (self.row, self.cause)


def _import_dask() -> Any:
    """``dask.array`` (typed Any: dask's own annotations are partial)."""
    try:
        da: Any = importlib.import_module("dask.array")
    except ImportError as exc:  # pragma: no cover - the test environment has dask
        raise ImportError(
            "posekit.dask needs dask: pip install 'posekit[dask]' (or 'dask[array,distributed]')"
        ) from exc
    return da


#: glibc's mallopt parameters (malloc.h)
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
#: while a task runs, allocations up to this size come from the heap (glibc's maximum) ...
TASK_MMAP_THRESHOLD = 32 << 20
#: ... and freed memory at the top of the heap is kept up to this size (returned at the end)
TASK_TRIM_THRESHOLD = 256 << 20
_HEAP_LOCK = threading.Lock()


class _Heap:
    """The process's state of :func:`heap_kept`."""

    users = 0  # contexts open now
    libc: Any = None  # glibc, once looked up
    looked = False


#: the environment variables that fix glibc's malloc thresholds (and end its own adjustment)
_MALLOC_ENV = ("MALLOC_TRIM_THRESHOLD_", "MALLOC_MMAP_THRESHOLD_", "MALLOC_TOP_PAD_")


def _glibc() -> Any:
    """The C library when it is glibc (``mallopt``, ``malloc_trim``), else None."""
    if not _Heap.looked:
        _Heap.looked = True
        if sys.platform.startswith("linux"):
            with contextlib.suppress(OSError, AttributeError):
                libc = ctypes.CDLL(None)
                if hasattr(libc, "mallopt") and hasattr(libc, "malloc_trim"):
                    _Heap.libc = libc
    return _Heap.libc


@contextlib.contextmanager
def heap_kept() -> Iterator[None]:
    """Within: a block's temporaries reuse the process's heap, not fresh pages each.

    Dask's nanny starts workers with ``MALLOC_TRIM_THRESHOLD_=65536`` (to hand freed memory
    back to the OS), which also fixes glibc's mmap threshold at 128 kB: every array of a block
    (1.5 MB at 65,536 points) is then a fresh ``mmap`` whose pages fault in zeroed, unmapped
    at its free, several times per block. Measured on ECEF -> ENU blocks of 65,536 points: 5x
    the CPU of the same loop in a plain process (most of it system time in page faults).
    Where such a variable is set, within this context (nestable, across threads) allocations
    up to :data:`TASK_MMAP_THRESHOLD` come from the heap and stay there from block to block;
    at its end the thresholds are the environment's again and ``malloc_trim(0)`` returns the
    freed memory, as Dask wants it. Without them (glibc adjusts its thresholds itself, as in a
    plain process) or elsewhere than glibc: nothing to do."""
    libc = _glibc() if any(name in os.environ for name in _MALLOC_ENV) else None
    if libc is None:
        yield
        return
    with _HEAP_LOCK:
        _Heap.users += 1
        if _Heap.users == 1:
            libc.mallopt(_M_MMAP_THRESHOLD, TASK_MMAP_THRESHOLD)
            libc.mallopt(_M_TRIM_THRESHOLD, TASK_TRIM_THRESHOLD)
    try:
        yield
    finally:
        with _HEAP_LOCK:
            _Heap.users -= 1
            if _Heap.users == 0:
                libc.mallopt(_M_MMAP_THRESHOLD, _env_bytes("MALLOC_MMAP_THRESHOLD_"))
                libc.mallopt(_M_TRIM_THRESHOLD, _env_bytes("MALLOC_TRIM_THRESHOLD_"))
                libc.malloc_trim(0)


def _env_bytes(name: str) -> int:
    """A glibc malloc threshold from the environment, else glibc's default (128 kB)."""
    text = os.environ.get(name, "").strip()
    return int(text) if text.isdigit() else 128 * 1024


def _first_bad_row(func: Callable[..., Any], blocks: Sequence[np.ndarray], kw: dict) -> int:
    """The first row of ``blocks`` that ``func`` refuses on its own, by bisection (the
    refusal of a block is that of one of its rows: the kernels are elementwise)."""
    lo, hi = 0, len(blocks[0])
    while hi - lo > 1:
        mid = (lo + hi) // 2
        try:
            func(*(b[lo:mid] for b in blocks), **kw)
        except InputError:
            hi = mid
        else:
            lo = mid
    return lo


def _refuses_no_rows(func: Callable[..., Any], blocks: Sequence[np.ndarray], kw: dict) -> bool:
    """Whether ``func`` refuses even the empty block: then no row is to blame."""
    try:
        func(*(b[:0] for b in blocks), **kw)
    except InputError:
        return True
    except Exception:  # an empty block the function cannot take: leave the blame to a row
        return False
    return False


def run_block(func: Callable[..., Any], start: int, kw: dict, *blocks: np.ndarray) -> Any:
    """``func(*blocks, **kw)`` for the block starting at global row ``start``; a refusal
    becomes a :class:`RowError` naming the global row (the task every block runs)."""
    try:
        with heap_kept():
            return func(*blocks, **kw)
    except RowError:
        raise
    except InputError as exc:
        if _refuses_no_rows(func, blocks, kw):
            raise  # the call itself is refused (a constant, a sequence), not one of its rows
        lo = _first_bad_row(func, blocks, kw)
        cause: BaseException = exc
        for one in ([b[lo] for b in blocks], [b[lo : lo + 1] for b in blocks]):
            try:  # the refusal of that row alone, batch shape () first (no batch index)
                func(*one, **kw)
            except InputError as single:
                cause = single
                break
        raise RowError(start + lo, cause) from None


def _leading(arrays: Sequence[Any], chunk_rows: int | None) -> tuple[int, tuple[int, ...]]:
    """The common leading length and its row chunks (the first dask array's, else uniform)."""
    for a in arrays:
        if not np.isfinite(a.shape[0]):
            raise InputError(
                "expected arrays with a known number of rows, got a dask array of unknown number "
                "of rows (e.g. after boolean indexing): call its .compute_chunk_sizes() first"
            )
    n = {int(a.shape[0]) for a in arrays}
    if len(n) != 1:
        shapes = ", ".join(str(tuple(a.shape)) for a in arrays)
        raise InputError(f"expected arrays with the same number of rows (axis 0), got {shapes}")
    rows = n.pop()
    if chunk_rows is None:
        first = next((a for a in arrays if hasattr(a, "chunks")), None)
        if first is not None:
            return rows, tuple(first.chunks[0])
        chunk_rows = DEFAULT_CHUNK_ROWS
    if isinstance(chunk_rows, bool) or not isinstance(chunk_rows, int | np.integer):
        raise InputError(f"expected chunk_rows as an integer >= 1, got {chunk_rows!r}")
    chunk_rows = int(chunk_rows)
    if chunk_rows < 1:
        raise InputError(f"expected chunk_rows as an integer >= 1, got {chunk_rows}")
    full, rest = divmod(rows, chunk_rows)
    return rows, (chunk_rows,) * full + ((rest,) if rest or not rows else ())


def _as_partitioned(da: Any, arrays: Sequence[Any], chunks: tuple[int, ...]) -> list[Any]:
    """Every input as a dask array with row chunks ``chunks`` and whole trailing axes."""
    out = []
    for a in arrays:
        if not hasattr(a, "dask"):
            a = da.from_array(a, chunks=(chunks, *a.shape[1:]))
        out.append(a.rechunk((chunks, *(-1,) * (a.ndim - 1))))
    return out


def map(
    func: Callable[..., Any], *arrays: Any, chunk_rows: int | None = None, **kwargs: Any
) -> Any:
    """Apply ``func`` block by block along the leading axis of ``arrays``; lazy dask arrays.

    Parameters
    ----------
    func : callable
        Any posekit array function (or a function of them) that is elementwise along the
        leading axis: ``func(*blocks, **kwargs)`` with blocks ``(m, ...)`` returns an array
        ``(m, ...)``, or a tuple or dict of such arrays.
    *arrays : dask or numpy arrays, shape (n, ...)
        The same ``n`` rows each; they are rechunked to the first dask array's row chunks
        (numpy arrays: ``chunk_rows``), trailing axes whole.
    chunk_rows : int, optional
        Rows per block instead (bounds the memory of one task).
    **kwargs
        Passed to every call of ``func`` (constants: an origin, a robot, ``degrees=True``).

    Returns
    -------
    dask array (n, ...), or a tuple / dict of them, mirroring ``func``'s result; shape and dtype
    from ``func`` on the first row (computed now: one block of the inputs' graph). Text
    outputs (``reason`` of an IK result) come as ``object`` arrays of str, since their width
    may differ from block to block.

    Raises
    ------
    InputError
        Inputs of different lengths or without a leading axis, a ``func`` that is not elementwise,
        a bad ``chunk_rows``; a refusal of the call itself (``func`` refuses even an empty
        block: a bad constant such as an origin or an Euler sequence), raised as it came.
    RowError
        When computed (or now, for row 0): posekit refused that row of the whole array.
    """
    da = _import_dask()
    if not arrays:
        raise InputError("expected at least one array to partition by rows, got none")
    inputs = [a if hasattr(a, "dask") else np.asarray(a) for a in arrays]
    for i, a in enumerate(inputs):
        if a.ndim < 1:
            raise InputError(
                f"expected array {i} with a leading (row) axis, got shape {a.shape}; "
                "pass constants as keyword arguments"
            )
    n, chunks = _leading(inputs, chunk_rows)
    parts = _as_partitioned(da, inputs, chunks)
    sample = run_block(func, 0, kwargs, *_sample(parts))
    leaves, rebuild = _flatten(sample)
    for leaf in leaves:
        if leaf.ndim < 1 or leaf.shape[0] != min(n, 1):
            raise InputError(
                f"expected func to keep the leading axis (one row in, one row out), got an "
                f"output of shape {leaf.shape} for input rows of shapes "
                f"{[tuple(p.shape[1:]) for p in parts]}"
            )
    if n == 0:
        return rebuild([da.from_array(leaf) for leaf in leaves])
    return rebuild(_blocks(da, func, kwargs, parts, chunks, leaves))


def _sample(parts: Sequence[Any]) -> list[np.ndarray]:
    dask: Any = importlib.import_module("dask")
    return list(dask.compute(*(p[:1] for p in parts)))


def _flatten(result: Any) -> tuple[list[np.ndarray], Callable[[list[Any]], Any]]:
    """The arrays of a result (an array, tuple or dict) and how to put lazy ones back."""
    if isinstance(result, dict):
        keys = list(result)
        return [np.asarray(result[k]) for k in keys], lambda xs: dict(zip(keys, xs, strict=True))
    if isinstance(result, tuple):
        return [np.asarray(r) for r in result], tuple
    return [np.asarray(result)], lambda xs: xs[0]


def _blocks(
    da: Any,
    func: Callable[..., Any],
    kw: dict,
    parts: Sequence[Any],
    chunks: tuple[int, ...],
    leaves: Sequence[np.ndarray],
) -> list[Any]:
    """One delayed task per row block; each output concatenated from its blocks' parts."""
    delayed = importlib.import_module("dask").delayed
    task, leaf_of = delayed(run_block, pure=False), delayed(_leaf, pure=False)
    as_object = delayed(_as_object, pure=False)
    inputs = [p.to_delayed().ravel() for p in parts]
    starts = np.concatenate([[0], np.cumsum(chunks)[:-1]]).tolist()
    single = len(leaves) == 1
    columns: list[list[Any]] = [[] for _ in leaves]
    for i, (start, rows) in enumerate(zip(starts, chunks, strict=True)):
        out = task(func, int(start), kw, *(x[i] for x in inputs))
        pieces = [out] if single else [leaf_of(out, j) for j in range(len(leaves))]
        for column, piece, leaf in zip(columns, pieces, leaves, strict=True):
            shape, dtype = (int(rows), *leaf.shape[1:]), leaf.dtype
            if dtype.kind in "USO":  # text: its width varies by block, one row cannot tell it
                piece, dtype = as_object(piece), np.dtype(object)
            column.append(da.from_delayed(piece, shape=shape, dtype=dtype))
    return [da.concatenate(c, axis=0) if len(c) > 1 else c[0] for c in columns]


def _as_object(a: np.ndarray) -> np.ndarray:
    return np.asarray(a).astype(object)


def _leaf(result: Any, j: int) -> np.ndarray:
    """Output ``j`` of a block task's tuple or dict result."""
    return np.asarray(list(result.values())[j] if isinstance(result, dict) else result[j])


# ------------------------------------------------------------------------- named wrappers


def _rows_of(x: Any, trailing: tuple[int, ...], what: str) -> Any:
    """``x`` unchanged when its shape is ``(n, ..., *trailing)``; else an InputError naming the
    caller's shape (a block's refusal would name the shape of one row or of a sample block)."""
    shape = tuple(x.shape) if hasattr(x, "shape") else np.shape(x)
    k = len(trailing)
    if len(shape) < k + 1 or tuple(shape[len(shape) - k :]) != trailing:
        want = ", ".join(["n", "...", *(str(d) for d in trailing)])
        raise InputError(f"expected {what} of shape ({want}), got {shape}")
    return x


def ecef_from_geodetic(
    llh: Any, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False, **opts: Any
) -> Any:
    """ECEF ``(n, 3)`` of geodetic rows ``(n, 3)``: ``posekit.geodesy.ecef_from_geodetic``."""
    return map(
        _ecef.ecef_from_geodetic,
        _rows_of(llh, (3,), "geodetic rows (lat, lon, h)"),
        ellipsoid=ellipsoid,
        degrees=degrees,
        **opts,
    )


def geodetic_from_ecef(
    xyz: Any, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False, **opts: Any
) -> Any:
    """Geodetic ``(n, 3)`` of ECEF rows ``(n, 3)``: ``posekit.geodesy.geodetic_from_ecef``."""
    return map(
        _ecef.geodetic_from_ecef,
        _rows_of(xyz, (3,), "ECEF rows"),
        ellipsoid=ellipsoid,
        degrees=degrees,
        **opts,
    )


def _at_origin(kernel: Any, doc: str) -> Any:
    """A wrapper of a local-frame conversion ``kernel(points, llh0, *, ellipsoid, degrees)``:
    the origin travels to every block as a small array, the points are partitioned."""

    def wrapper(
        points: Any, llh0: Any, *, ellipsoid: Ellipsoid = WGS84, degrees: bool = False, **opts: Any
    ) -> Any:
        origin = np.asarray(llh0, dtype=np.float64)
        return map(
            kernel,
            _rows_of(points, (3,), "points"),
            llh0=origin,
            ellipsoid=ellipsoid,
            degrees=degrees,
            **opts,
        )

    wrapper.__name__ = wrapper.__qualname__ = kernel.__name__
    wrapper.__doc__ = f"{doc}: ``posekit.geodesy.{kernel.__name__}``."
    return wrapper


enu_from_ecef = _at_origin(_local.enu_from_ecef, "ENU ``(n, 3)`` at origin ``llh0`` of ECEF rows")
ecef_from_enu = _at_origin(_local.ecef_from_enu, "ECEF ``(n, 3)`` of ENU rows at origin ``llh0``")
ned_from_ecef = _at_origin(_local.ned_from_ecef, "NED ``(n, 3)`` at origin ``llh0`` of ECEF rows")
ecef_from_ned = _at_origin(_local.ecef_from_ned, "ECEF ``(n, 3)`` of NED rows at origin ``llh0``")


def _quat_from_matrix(R: np.ndarray, atol: float) -> np.ndarray:
    return SO3.from_matrix(R, atol=atol).as_quat()


def _matrix_from_quat(q: np.ndarray) -> np.ndarray:
    return SO3.from_quat(q).as_matrix()


def _rotvec_from_matrix(R: np.ndarray, atol: float, degrees: bool) -> np.ndarray:
    return SO3.from_matrix(R, atol=atol).as_rotvec(degrees=degrees)


def _matrix_from_rotvec(v: np.ndarray, degrees: bool) -> np.ndarray:
    return SO3.from_rotvec(v, degrees=degrees).as_matrix()


def _euler_from_matrix(R: np.ndarray, seq: str, **kw: Any) -> np.ndarray:
    atol = kw.pop("atol")
    return SO3.from_matrix(R, atol=atol).as_euler(seq, **kw)


def _matrix_from_euler(angles: np.ndarray, seq: str, **kw: Any) -> np.ndarray:
    return SO3.from_euler(angles, seq, **kw).as_matrix()


def quat_from_matrix(R: Any, *, atol: float = _so3.DEFAULT_ATOL, **opts: Any) -> Any:
    """Quaternions ``(n, 4)`` wxyz of rotation matrices ``(n, 3, 3)``, checked (SO3.from_matrix)."""
    return map(_quat_from_matrix, _rows_of(R, (3, 3), "rotation matrices"), atol=atol, **opts)


def matrix_from_quat(q: Any, **opts: Any) -> Any:
    """Rotation matrices ``(n, 3, 3)`` of quaternions ``(n, 4)`` wxyz (SO3.from_quat)."""
    return map(_matrix_from_quat, _rows_of(q, (4,), "quaternions (w, x, y, z)"), **opts)


def rotvec_from_matrix(
    R: Any, *, atol: float = _so3.DEFAULT_ATOL, degrees: bool = False, **opts: Any
) -> Any:
    """Rotation vectors ``(n, 3)`` of rotation matrices ``(n, 3, 3)`` (SO3.as_rotvec)."""
    return map(
        _rotvec_from_matrix,
        _rows_of(R, (3, 3), "rotation matrices"),
        atol=atol,
        degrees=degrees,
        **opts,
    )


def matrix_from_rotvec(v: Any, *, degrees: bool = False, **opts: Any) -> Any:
    """Rotation matrices ``(n, 3, 3)`` of rotation vectors ``(n, 3)`` (SO3.from_rotvec)."""
    return map(_matrix_from_rotvec, _rows_of(v, (3,), "rotation vectors"), degrees=degrees, **opts)


def euler_from_matrix(
    R: Any,
    seq: str,
    *,
    convention: str | None = None,
    degrees: bool = False,
    atol: float = _so3.DEFAULT_ATOL,
    **opts: Any,
) -> Any:
    """Euler angles ``(n, 3)`` of rotation matrices ``(n, 3, 3)`` (SO3.as_euler)."""
    kw: dict[str, Any] = {"seq": seq, "convention": convention, "degrees": degrees, "atol": atol}
    return map(_euler_from_matrix, _rows_of(R, (3, 3), "rotation matrices"), **kw, **opts)


def matrix_from_euler(
    angles: Any, seq: str, *, convention: str | None = None, degrees: bool = False, **opts: Any
) -> Any:
    """Rotation matrices ``(n, 3, 3)`` of Euler angles ``(n, 3)`` (SO3.from_euler)."""
    kw: dict[str, Any] = {"seq": seq, "convention": convention, "degrees": degrees}
    letters = sum(ch in "xyz" for ch in seq) if isinstance(seq, str) else 3
    trailing = (letters,) if letters in (2, 3) else ()  # "z": one angle per row
    return map(_matrix_from_euler, _rows_of(angles, trailing, "Euler angles"), **kw, **opts)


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
    q = _rows_of(q, (int(robot.n),), "joint rows q") if hasattr(robot, "n") else q
    return map(_fk, q, robot=robot, degrees=degrees, **opts)


def _ik_numeric(X: np.ndarray, row: np.ndarray, robot: Any, **kw: Any) -> dict[str, np.ndarray]:
    """``robot.ik_numeric`` of one block; ``row``: the block's global row numbers, the first of
    them its ``first_index`` (so the restarts are those of one call over all rows)."""
    first = int(row.reshape(-1)[0]) if row.size else 0
    sol = robot.ik_numeric(X, first_index=first, **kw)
    return {name: np.asarray(getattr(sol, name)) for name in _NUMERIC_IK_FIELDS}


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
    for all rows. ``opts``: ``chunk_rows`` (:func:`map`) and, for numeric IK, its settings
    (``q0`` one start ``(dof,)``, ``mask``, ``tol``, ``max_iter``, ``restarts``, ``rng``).
    """
    X = _rows_of(X, (4, 4), "target poses X")
    if numeric or (numeric is None and not hasattr(robot, "ik")):
        n = np.shape(X)[0]
        rows = _import_dask().arange(n, chunks=X.chunks[0]) if hasattr(X, "dask") else np.arange(n)
        kw = {"robot": robot, "q_ref": q_ref, "degrees": degrees}
        return map(_ik_numeric, X, rows, **kw, **opts)
    return map(_ik, X, robot=robot, q_ref=q_ref, degrees=degrees, **opts)
