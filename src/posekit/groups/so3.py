"""``SO3``: a batch of 3D rotations, stored as rotation matrices ``(..., 3, 3)``.

Invariant: every stored matrix is orthonormal with det +1 to ~2e-15 (inputs within the stated
tolerance are projected onto the nearest rotation). Matrices, not quaternions, are stored
because numpy's stacked matmul composes and applies them faster than elementwise quaternion
formulas (measured in ``benchmarks/``); quaternions are computed on request.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from posekit._array import EPS, as_array, check_atol
from posekit.errors import InputError, NotARotationError
from posekit.groups._base import (
    Frames,
    MatrixGroup,
    batch_mismatch,
    batch_shape,
    check_frames,
    check_same_group,
    compose_frames,
    is_point_operand,
    map_frame,
    same_frames,
)
from posekit.groups.points import _Located
from posekit.ops import euler, quat, so3, vec

__all__ = ["SO3"]


def _angle(angle: Any, degrees: bool, name: str = "angle") -> np.ndarray:
    a = as_array(angle, (), name)
    return np.deg2rad(a) if degrees else a


#: Matrices farther than this from orthonormal (max |RᵀR − I|) are projected on input, so every
#: stored matrix is orthonormal to ~2e-15.
PROJECT_ABOVE = 8 * EPS


def _not_a_rotation(
    err: float, det: float, atol: float, index: tuple[int, ...] | None
) -> NotARotationError:
    return NotARotationError(err, det, atol, index)


class SO3(MatrixGroup):
    """Rotations ``R_AB`` (frame B's axes expressed in A; ``p_A = R_AB p_B``), batched.

    Build with ``from_matrix``, ``from_quat`` (wxyz), ``from_xyzw``, ``from_euler``,
    ``from_rotvec``, ``from_axis_angle``, ``rx/ry/rz``, ``identity``, ``random``. ``a @ b``
    composes (frames checked), ``R @ points`` rotates ``(..., 3)`` arrays.
    """

    __slots__ = ()
    _n = 3
    _rot_n = 3

    def __init__(
        self, matrix: Any = None, *, frames: Frames | None = None, atol: float = so3.DEFAULT_ATOL
    ):
        other = SO3.from_matrix(np.eye(3) if matrix is None else matrix, frames=frames, atol=atol)
        self._m = other._m
        self._frames = other._frames

    # --- constructors ------------------------------------------------------------------
    @classmethod
    def from_matrix(
        cls, matrix: Any, *, frames: Frames | None = None, atol: float = so3.DEFAULT_ATOL
    ) -> SO3:
        """From ``(..., 3, 3)`` rotation matrices, checked to ``|RᵀR − I| ≤ atol`` and ``det > 0``.

        Matrices within ``atol`` are projected onto the nearest rotation; larger deviations
        raise ``ValueError`` (use :meth:`nearest` to project any matrix deliberately). NaN
        entries propagate as NaN rotations.
        """
        atol = check_atol(atol)
        R = np.array(as_array(matrix, (3, 3), "rotation matrices"), dtype=np.float64, copy=True)
        frames = check_frames(frames)
        if R.ndim == 2:  # one matrix: the same checks in Python floats (5x faster)
            m = R.tolist()
            if not all(math.isfinite(c) for row in m for c in row):  # a NaN rotation, never finite
                return cls._unchecked(np.full((3, 3), np.nan), frames)
            e, d = so3.orthonormality_error_and_det_one(m)
            if e > atol or d <= 0:
                raise _not_a_rotation(e, d, atol, None)
            if e > PROJECT_ABOVE:
                R = so3.polar_step(R) if e <= so3.POLAR_STEP_BELOW else so3.project(R)
            return cls._unchecked(R, frames)
        finite = np.isfinite(R).all(axis=(-2, -1))
        R[~finite] = np.nan
        err = so3.orthonormality_error(R)
        with np.errstate(invalid="ignore", over="ignore"):
            det = np.linalg.det(R)
            bad = (err > atol) | (det <= 0)
            drifted = err > PROJECT_ABOVE
        if np.any(bad):
            i = np.unravel_index(np.argmax(bad), bad.shape)
            raise _not_a_rotation(float(err[i]), float(det[i]), atol, tuple(int(k) for k in i))
        if np.any(drifted):  # rounding drift: one Newton step; anything larger: the SVD projection
            step = drifted & (err <= so3.POLAR_STEP_BELOW)
            R[step] = so3.polar_step(R[step])
            R[drifted & ~step] = so3.project(R[drifted & ~step])
        return cls._unchecked(R, frames)

    @classmethod
    def nearest(cls, matrix: Any, *, frames: Frames | None = None) -> SO3:
        """The rotation closest to ``matrix (..., 3, 3)`` in the Frobenius norm (SVD polar factor)."""
        return cls._unchecked(
            so3.project(as_array(matrix, (3, 3), "matrices")), check_frames(frames)
        )

    @classmethod
    def from_quat(cls, q: Any, *, frames: Frames | None = None) -> SO3:
        """From quaternions ``(..., 4)`` scalar first ``(w, x, y, z)``; normalised; zero refused."""
        a = as_array(q, (4,), "quaternions (w, x, y, z)")
        if a.ndim == 1:  # one quaternion in Python floats (math.hypot cannot overflow)
            c = a.tolist()
            n1 = math.hypot(*c)
            if n1 == 0:
                raise InputError(
                    "expected non-zero quaternions (w, x, y, z), got a zero quaternion"
                )
            if 0 < n1 < math.inf:
                w, x, y, z = (v / n1 for v in c)
                return cls._unchecked(
                    np.array(quat.matrix_from_quat_one(w, x, y, z)), check_frames(frames)
                )
        q, n = vec.unit(a)
        if np.any(n == 0):
            raise InputError("expected non-zero quaternions (w, x, y, z), got a zero quaternion")
        return cls._unchecked(quat.matrix_from_quat(q), check_frames(frames))

    @classmethod
    def from_xyzw(cls, q: Any, *, frames: Frames | None = None) -> SO3:
        """From scalar-last quaternions ``(x, y, z, w)`` (ROS, scipy, Eigen's coeffs order)."""
        q = as_array(q, (4,), "quaternions (x, y, z, w)")
        return cls.from_quat(q[..., (3, 0, 1, 2)], frames=frames)

    @classmethod
    def from_rotvec(
        cls, rotvec: Any, *, degrees: bool = False, frames: Frames | None = None
    ) -> SO3:
        """From rotation vectors ``(..., 3)`` = unit axis × angle (Rodrigues)."""
        v = as_array(rotvec, (3,), "rotation vectors")
        return cls._unchecked(
            so3.matrix_from_rotvec(np.deg2rad(v) if degrees else v), check_frames(frames)
        )

    @classmethod
    def from_axis_angle(
        cls, axis: Any, angle: Any, *, degrees: bool = False, frames: Frames | None = None
    ) -> SO3:
        """From an axis ``(..., 3)`` (normalised; zero refused) and an angle ``(...)``."""
        n, norm = vec.unit(as_array(axis, (3,), "rotation axes"))
        if (norm == 0).any():
            raise InputError("expected a non-zero rotation axis, got (0, 0, 0)")
        theta = _angle(angle, degrees)
        if n.ndim == 1 and theta.ndim == 0 and np.isfinite(theta):  # one rotation, fast path
            return cls._unchecked(so3.matrix_from_rotvec(n * float(theta)), check_frames(frames))
        with np.errstate(invalid="ignore"):  # inf angle: NaN rotation, no warning
            v = n * theta[..., None]
        return cls._unchecked(so3.matrix_from_rotvec(v), check_frames(frames))

    @classmethod
    def from_euler(
        cls,
        angles: Any,
        seq: str,
        *,
        convention: str | None = None,
        degrees: bool = False,
        frames: Frames | None = None,
    ) -> SO3:
        """From Euler angles ``(..., 3)`` in one of the 24 conventions.

        ``seq`` as the lecture writes it (``"zy'x''"``, ``"zx'z''"``: primes = rotated axes =
        intrinsic) or unprimed (``"xyz"``) with ``convention="intrinsic"|"extrinsic"`` (no
        default; letter case is refused — scipy and MuJoCo read it in opposite ways).
        Angles belong to the letters in the order written. See ``docs/conventions.md``.
        """
        R = euler.matrix_from_euler(angles, seq, convention=convention, degrees=degrees)
        return cls._unchecked(R, check_frames(frames))

    def as_euler(
        self,
        seq: str,
        *,
        convention: str | None = None,
        degrees: bool = False,
        previous: Any = None,
    ) -> np.ndarray:
        """Euler angles ``(..., 3)``; they reproduce the matrix to ~1e-15, at gimbal lock too.

        At lock (:meth:`gimbal_lock` true) the third angle is 0 and the first carries the
        rotation about the locked axis. ``previous (..., 3)`` keeps a trajectory continuous:
        nearest branch, free angle from ``previous``, unwrapped (may leave ``[-π, π]``).
        """
        return euler.euler_from_matrix(
            self._m, seq, convention=convention, degrees=degrees, previous=previous
        )

    def gimbal_lock(
        self, seq: str, *, convention: str | None = None, tol: float | None = None
    ) -> np.ndarray:
        """``(...)`` bool: where ``seq`` is at gimbal lock (``|cos β|`` or ``|sin β|`` ≤ ``tol``).

        The default ``tol`` marks exactly where :meth:`as_euler` applies its free-angle rule;
        pass a larger one (e.g. ``1e-6``) to flag rotations merely near lock.
        """
        t = euler.GIMBAL_LOCK_TOL if tol is None else tol
        return euler.gimbal_lock_mask(self._m, seq, convention=convention, tol=t)[()]

    @classmethod
    def from_ypr(
        cls,
        yaw: Any,
        pitch: Any = None,
        roll: Any = None,
        *,
        degrees: bool = False,
        frames: Frames | None = None,
    ) -> SO3:
        """Yaw-pitch-roll = the lecture's ``zy'x''``: ``R(z, ψ) R(y, θ) R(x, φ)``.

        Either three angles (each broadcasting) or one ``(..., 3)`` array of (yaw, pitch, roll),
        as :meth:`as_ypr` returns it: ``SO3.from_ypr(R.as_ypr())`` reproduces ``R``.
        """
        if pitch is None and roll is None:
            return cls.from_euler(yaw, "zy'x''", degrees=degrees, frames=frames)
        if pitch is None or roll is None:
            raise TypeError(
                "from_ypr takes yaw, pitch and roll, or one (..., 3) array of all three"
            )
        if all(isinstance(a, float | int) for a in (yaw, pitch, roll)):  # three numbers: fast
            return cls.from_euler([yaw, pitch, roll], "zy'x''", degrees=degrees, frames=frames)
        angles = np.stack(
            np.broadcast_arrays(
                *(as_array(a, (), n) for a, n in ((yaw, "yaw"), (pitch, "pitch"), (roll, "roll")))
            ),
            axis=-1,
        )
        return cls.from_euler(angles, "zy'x''", degrees=degrees, frames=frames)

    def as_ypr(self, *, degrees: bool = False, previous: Any = None) -> np.ndarray:
        """``(..., 3)`` yaw, pitch, roll (``zy'x''``), pitch in ``[-π/2, π/2]``."""
        return self.as_euler("zy'x''", degrees=degrees, previous=previous)

    @classmethod
    def _elementary(cls, axis: int, angle: Any, degrees: bool, frames: Frames | None) -> SO3:
        return cls._unchecked(so3.elementary(axis, _angle(angle, degrees)), check_frames(frames))

    @classmethod
    def rx(cls, angle: Any, *, degrees: bool = False, frames: Frames | None = None) -> SO3:
        """``R(x, θ)`` (lecture), for an angle or an array of angles."""
        return cls._elementary(0, angle, degrees, frames)

    @classmethod
    def ry(cls, angle: Any, *, degrees: bool = False, frames: Frames | None = None) -> SO3:
        """``R(y, θ)`` (lecture)."""
        return cls._elementary(1, angle, degrees, frames)

    @classmethod
    def rz(cls, angle: Any, *, degrees: bool = False, frames: Frames | None = None) -> SO3:
        """``R(z, θ)`` (lecture)."""
        return cls._elementary(2, angle, degrees, frames)

    @classmethod
    def random(
        cls, shape: int | tuple[int, ...] = (), *, rng: Any = None, frames: Frames | None = None
    ) -> SO3:
        """Uniform (Haar) random rotations: normalised 4D Gaussians (Shoemake 1992)."""
        shape = batch_shape(shape)
        q = np.random.default_rng(rng).standard_normal(shape + (4,))
        return cls._unchecked(quat.matrix_from_quat(quat.normalize(q)), check_frames(frames))

    # --- conversions -------------------------------------------------------------------
    def as_quat(self) -> np.ndarray:
        """Quaternions ``(..., 4)`` ``(w, x, y, z)`` with the canonical sign: ``w > 0``; where
        ``w = 0``, the first non-zero of x, y, z is positive (``q`` and ``−q`` are one rotation)."""
        return quat.canonical(quat.quat_from_matrix(self._m))

    def as_xyzw(self) -> np.ndarray:
        """Scalar-last quaternions ``(..., 4)`` ``(x, y, z, w)`` (ROS, scipy), canonical sign."""
        return self.as_quat()[..., (1, 2, 3, 0)]

    def as_rotvec(self, *, degrees: bool = False) -> np.ndarray:
        """Rotation vectors ``(..., 3)``, angle in ``[0, π]`` (accurate at 0 and π)."""
        v = so3.rotvec_from_matrix(self._m)
        return np.rad2deg(v) if degrees else v

    def as_axis_angle(
        self, *, degrees: bool = False, method: str = "log"
    ) -> tuple[np.ndarray, np.ndarray]:
        """Unit axis ``(..., 3)`` and angle ``(...)`` in ``[0, π]``; axis ``(1, 0, 0)`` at angle 0.

        ``method="eig"`` uses the lecture's eigenvector method (eigenvalue 1 -> axis,
        ``cos θ ± i sin θ`` -> angle); the default is the accurate logarithm.
        """
        if method not in ("log", "eig"):
            raise InputError(f"expected method 'log' or 'eig', got {method!r}")
        fn = so3.axis_angle_from_matrix if method == "log" else so3.axis_angle_from_matrix_eig
        axis, angle = fn(self._m)
        return axis, (np.rad2deg(angle) if degrees else angle)

    @classmethod
    def from_scipy(cls, rotation: Any, *, frames: Frames | None = None) -> SO3:
        """From a ``scipy.spatial.transform.Rotation`` (single or stacked)."""
        return cls.from_xyzw(rotation.as_quat(), frames=frames)

    def as_scipy(self) -> Any:
        """A ``scipy.spatial.transform.Rotation`` (scipy imported here, on demand)."""
        try:
            from scipy.spatial.transform import Rotation
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("SO3.as_scipy() needs scipy: pip install scipy") from exc
        return Rotation.from_quat(self.as_xyzw())

    # --- group operations --------------------------------------------------------------
    def inv(self) -> SO3:
        """``R_BA = R_ABᵀ``; labels swap."""
        f = self._frames
        return SO3._unchecked(
            np.swapaxes(self._m, -1, -2).copy(), None if f is None else (f[1], f[0])
        )

    def __matmul__(self, other: Any) -> Any:
        if type(other) is SO3:
            f_AB, f_BC = self._frames, other._frames
            if f_AB is None or f_BC is None:
                frames = None  # an unlabelled operand: labels dropped, never invented
            elif f_AB[1] == f_BC[0]:
                frames = (f_AB[0], f_BC[1])
            else:
                frames = compose_frames(f_AB, f_BC)  # raises FrameError with the fix
            try:
                R_AC = np.matmul(self._m, other._m)
            except ValueError:
                raise batch_mismatch("compose", self.shape, other.shape) from None
            return SO3._unchecked(R_AC, frames)
        if not is_point_operand(other):
            return NotImplemented  # a scalar, another group, ...: `@` only composes or applies
        return self.apply(other)

    def apply(self, points: Any) -> Any:
        """Rotate ``(..., 3)`` points or vectors: ``p_A = R_AB p_B`` (broadcasting).

        :class:`Points` / :class:`Vectors` are checked to be expressed in B and come back in A.
        """
        if isinstance(points, _Located):
            frame = map_frame(self._frames, points)
            return type(points)._wrap(so3.apply(self._m, points.coords(3)), frame)
        p = as_array(points, (3,), "points")
        try:
            return so3.apply(self._m, p)
        except ValueError:
            raise batch_mismatch("apply", self.shape, p.shape[:-1]) from None

    def angle_to(self, other: SO3) -> np.ndarray:
        """Angle ``(...)`` of the relative rotation ``self⁻¹ other``, in ``[0, π]``."""
        check_same_group(self, other, "angle_to()")
        same_frames(self._frames, other._frames, "measure the angle between")
        return np.linalg.norm(
            so3.rotvec_from_matrix(np.matmul(np.swapaxes(self._m, -1, -2), other._m)), axis=-1
        )

    def slerp(self, other: SO3, t: Any) -> SO3:
        """Geodesic interpolation ``self → other`` on the shortest arc; ``t`` broadcasts."""
        check_same_group(self, other, "slerp()")
        q0, q1 = quat.quat_from_matrix(self._m), quat.quat_from_matrix(other._m)
        tt = as_array(t, (), "t")
        q = quat.slerp(q0, q1, tt)
        return SO3._unchecked(
            quat.matrix_from_quat(q), same_frames(self._frames, other._frames, "slerp")
        )
