"""Forward kinematics of a chain: the kernel over the joints (on arrays for a batch, on Python
floats for one configuration: the same code, see ``joints.py``), packing its frames into 4x4
matrices, and the compiled path (the chain as the compiled kernels' arrays, and its dispatch)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit._fast import kernel
from posekit.kinematics import joints as jt
from posekit.kinematics.joints import Frame, Joint

if TYPE_CHECKING:
    from posekit.kinematics.chain import Robot

__all__ = ["compiled_fk", "forward", "pack", "packed_arrays"]


def forward(
    joints: Sequence[Joint], base: Frame, tool_terms: Any, q: Any, keep: bool = False
) -> tuple[list[Frame], list[tuple[Any, Any]], Frame]:
    """Link frames (if ``keep``), joint ``(axis, point)`` pairs and the tool frame.

    ``base``: the base frame's components; ``tool_terms``: :func:`joints.constant_terms` of
    the tool, or None. ``q``: a list of ``n`` floats or an array ``(..., n)``; components
    follow.
    """
    cos: Any
    sin: Any
    if isinstance(q, np.ndarray):
        qs: list[Any] = [q[..., i] for i in range(len(joints))]
        cos, sin = np.cos, np.sin
    else:
        qs, cos, sin = q, math.cos, math.sin
    F = base
    links: list[Frame] = []
    axes: list[tuple[Any, Any]] = []
    for joint, qi in zip(joints, qs, strict=True):
        pre, post = joint.terms
        F = jt.apply_constant(F, pre)
        o = F[3]
        F, w = jt.apply_motion(F, joint, qi, cos, sin)
        axes.append((w, o))
        F = jt.apply_constant(F, post)
        if keep:
            links.append(F)
    T = F if tool_terms is None else jt.apply_constant(F, tool_terms)
    return links, axes, T


def pack(F: Frame, shape: tuple[int, ...], one: bool = False) -> np.ndarray:
    """Component columns -> ``(*shape, 4, 4)`` homogeneous matrices (``one``: the
    components are plain floats, ``shape == ()``)."""
    if one:
        (x0, x1, x2), (y0, y1, y2), (z0, z1, z2), (p0, p1, p2) = F
        return np.array(
            [[x0, y0, z0, p0], [x1, y1, z1, p1], [x2, y2, z2, p2], [0.0, 0.0, 0.0, 1.0]]
        )
    m = np.zeros((*shape, 4, 4))
    for j, col in enumerate(F):
        for k in range(3):
            m[..., k, j] = col[k]
    m[..., 3, 3] = 1.0
    return m


def packed_arrays(
    joints: Sequence[Joint], base: np.ndarray | None, tool: np.ndarray | None,
    qlim: np.ndarray, revolute: np.ndarray,
) -> tuple[np.ndarray, ...]:  # fmt: skip
    """The chain as the compiled kernels' three arrays (see :mod:`posekit._fast._chain`):
    ``mats (2 n + 2, 4, 4)`` base, ``pre_i``, ``post_i``, tool (row 3: the kind); ``jp (n, 7)``;
    ``lim (3, n)``."""
    n = len(joints)
    mats = [np.eye(4) if base is None else base]
    jp = np.zeros((n, 7))
    for i, j in enumerate(joints):
        mats += [j.pre, j.post]
        _, coord, sign, u, _, prismatic = j.motion
        jp[i] = (*u, j.offset, float(prismatic), float(coord), sign)
    lim = np.vstack([qlim, revolute.astype(np.float64)])
    M = np.zeros((2 * n + 2, 4, 4))
    for k, m in enumerate([*mats, np.eye(4) if tool is None else tool]):
        M[k, :3] = m[:3]
        eye = np.array_equal(m[:3, :3], np.eye(3))
        M[k, 3, 0] = (1.0 if not m[:3, 3].any() else 2.0) if eye else 0.0
    return tuple(np.ascontiguousarray(a) for a in (M, jp, lim))


def compiled_fk(robot: Robot, q: np.ndarray, frame: int, one: bool) -> Any:
    """``(X, J)`` from the compiled kernel (``J`` None for ``frame = -1``), or None where
    the numpy path serves: not loaded (a batch of at least :data:`posekit._fast.LOAD_AT`
    floats loads it), not yet run by a batch (one configuration), switched off, or a
    non-finite ``q``."""
    fast = kernel("chain_fk", 0 if one else q.size)
    if fast is None or not (one or np.isfinite(q).all()) or (one and not _ready("chain_fk")):
        return None
    rows = q.reshape(-1, robot.n)
    if not rows.flags.c_contiguous:  # numba would compile (17-50 s) a kernel for the layout
        rows = np.ascontiguousarray(rows)
    X, J = fast(robot._packed(), rows, frame)
    shape = q.shape[:-1]
    return X.reshape((*shape, 4, 4)), None if J is None else J.reshape((*shape, 6, robot.n))


def _ready(name: str) -> bool:
    """The compiled kernel ``name`` has already run in this process (a batch compiled or
    loaded it): only then does one element use it (see :func:`posekit._fast._chain.ready`)."""
    ready = kernel("chain_ready", 0)
    return ready is not None and bool(ready(name))
