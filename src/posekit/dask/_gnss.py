"""GNSS on row-partitioned arrays: :func:`solve_position` over epochs, each block
``posekit.gnss.solve_position`` of its epochs. Public through :mod:`posekit.dask`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit.dask._partition import map
from posekit.dask._refusals import rows_of
from posekit.errors import InputError
from posekit.gnss import solve_position as _solve_position

__all__ = ["solve_position"]


def _solve(
    S: np.ndarray, rho: np.ndarray, *rest: np.ndarray, given: tuple[str, ...], **kw: Any
) -> Any:
    """``solve_position`` of one block of epochs; ``rest``: the blocks of the ``given``
    per-epoch options (``weights``, ``x0``)."""
    per_epoch: dict[str, Any] = dict(zip(given, rest, strict=True))
    return _solve_position(S, rho, **per_epoch, **kw)


def solve_position(
    sat_ecef: Any, pseudorange: Any, *, weights: Any = None, x0: Any = None, **opts: Any
) -> dict[str, Any]:
    """Fixes of epochs ``(n, m, 3)`` satellites and ``(n, m)`` pseudoranges, a dict of lazy
    arrays: the fields of ``posekit.gnss.PositionFix`` (``position (n, 3)``, ``clock_bias``,
    ``residuals (n, m)``, ``iterations``, ``success``, ``reason`` as ``object`` str) and
    ``dop``, a dict of ``gdop``, ``pdop``, ``hdop``, ``vdop``, ``tdop``. ``weights (n, m)`` and
    ``x0 (n, 3)`` are per epoch, partitioned as the epochs (``(m,)`` and ``(3,)``: one for
    all epochs); ``opts``: ``chunk_rows`` and
    ``solve_position``'s settings (``max_iter``, ``tol``, ``max_gdop``, ``max_residual``,
    ``ellipsoid``)."""
    S = rows_of(sat_ecef, (3,), "satellite positions sat_ecef")
    m = np.shape(S)[-2] if len(np.shape(S)) >= 3 else None
    if m is None:
        raise InputError(
            f"expected satellite positions sat_ecef of shape (n, m, 3), got {np.shape(S)}"
        )
    rho = rows_of(pseudorange, (m,), "pseudoranges")
    options = {"weights": weights, "x0": x0}
    for k, v in list(options.items()):  # one (m,) or (3,) for all epochs: a constant
        if v is not None and np.ndim(v) == 1:
            opts[k] = options.pop(k)
    given = tuple(k for k, v in options.items() if v is not None)
    rest = [rows_of(options[k], (m,) if k == "weights" else (3,), k) for k in given]
    fixes: dict[str, Any] = map(_solve, S, rho, *rest, given=given, **opts)
    return fixes
