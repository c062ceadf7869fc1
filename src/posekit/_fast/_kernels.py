"""The registry of the compiled batch kernels (numba, ``cache=True``): :data:`KERNELS`, name ->
kernel, imported by :func:`posekit._fast.load` on the first batch call that asks for one.

The kernels live by family, each module a set of plain loops over the per-element formulas of
:mod:`posekit.ops._scalar` (which numba compiles from the same source the single-element path
runs as Python) and their Python wrappers:

* :mod:`posekit._fast._quat`: quaternion <-> matrix, product, canonical sign, unit rows;
* :mod:`posekit._fast._rotvec`: rotation vector <-> matrix (SO(3) exp and log);
* :mod:`posekit._fast._apply`: apply, compose, SE(3) inverse, orthonormality check;
* :mod:`posekit._fast._geodesy`, ``_lie`` (SE(3) exp and log), ``_chain`` (FK, Jacobians,
  numeric IK), ``_closed_form`` (closed-form IK) and ``_gnss`` (imported on first use);
* :mod:`posekit._fast._shared`: the formulas' registration with numba, the wrappers' helpers
  and the switch to the two-core kernels of :mod:`posekit._fast._parallel`.

Each wrapper takes float64 arrays already checked by the ops function and returns the result
array, or None for a broadcasting pattern it does not loop over (the numpy path then serves).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from posekit._fast import _apply, _chain, _geodesy, _lie, _quat, _rotvec
from posekit._fast._shared import in_parts

__all__ = ["KERNELS"]

KERNELS: dict[str, Callable[..., Any]] = {
    **_geodesy.KERNELS,
    "matrix_from_quat": _quat.matrix_from_quat,
    "matrix_from_any_quat": _quat.matrix_from_any_quat,
    "quat_from_matrix": _quat.quat_from_matrix,
    "canonical_quat_from_matrix": _quat.canonical_quat_from_matrix,
    "matrix_from_rotvec": _rotvec.matrix_from_rotvec,
    "rotvec_from_matrix": _rotvec.rotvec_from_matrix,
    "quat_multiply": _quat.quat_multiply_,
    "quat_multiply_rows": _quat.quat_multiply_rows,
    "quat_multiply_serial": _quat.serial_loop(),  # (n, 4) C rows, n < PARALLEL_AT: ops.quat
    "rotate": _apply.rotate,
    "rotate_offset": _apply.rotate_offset,
    "compose": _apply.compose,
    "compose_checked": _apply.compose_checked,
    "se3_inverse": _apply.se3_inverse,
    "orthonormality": _apply.orthonormality,
    "canonical": _quat.canonical,
    "unit": _quat.unit,
    "in_parts": in_parts,  # rows of a long nogil loop on idle cores (Python threads)
}


def _closed_form(loop: Callable[..., None], leaves: Any) -> Callable[..., None]:
    """The closed-form IK loops of posekit.kinematics, compiled (posekit._fast._closed_form)."""
    from posekit._fast._closed_form import compiled

    return compiled(loop, leaves)


KERNELS["closed_form"] = _closed_form
KERNELS.update(_lie.KERNELS)  # SE(3) exp and log
KERNELS.update(_chain.KERNELS)  # the serial-chain kernels: FK, Jacobians, numeric IK


def _gnss(name: str) -> Callable[..., Any]:
    """A ``gnss_*`` kernel of :mod:`posekit._fast._gnss`, imported on its first call (so the
    other kernels' load does not pay for it)."""

    def call(*args: Any) -> Any:
        from posekit._fast._gnss import KERNELS as _GNSS

        return _GNSS[name](*args)

    return call


GNSS = ("gnss_satellites", "gnss_model", "gnss_wls_step", "gnss_bancroft_roots", "gnss_dop")
KERNELS.update({k: _gnss(k) for k in GNSS})
