"""``SO3``: a batch of 3D rotations, stored as rotation matrices ``(..., 3, 3)``.

Invariant: every stored matrix is orthonormal with det +1 to ~2e-15 (inputs within the stated
tolerance are projected onto the nearest rotation). Matrices, not quaternions, are stored
because numpy's stacked matmul composes and applies them faster than elementwise quaternion
formulas (measured in ``benchmarks/``); quaternions are computed on request. A large batch made
from quaternions or rotation vectors builds its matrices on first use (``_deferred.py``), so
``SO3.from_quat(q).as_matrix()`` makes one batch of matrices, not two.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit._array import as_array, check_atol, first_index, generator
from posekit._options import choice, flag
from posekit.errors import InputError, NotARotationError, at_index
from posekit.groups._base import FRESH_DRIFT as FRESH
from posekit.groups._base import Frames, batch_shape, check_frames, transpose
from posekit.groups._checks import PROJECT_ABOVE, validated_copy
from posekit.groups._deferred import DEFER_AT, deferred_class, make, owned
from posekit.groups._derived import RotationGroup
from posekit.groups.points import _Located
from posekit.ops import euler, quat, so3, so3_lie, vec

if TYPE_CHECKING:  # loaded on first use: alignment and means are not needed to import posekit
    from posekit.groups._mean import GeodesicMean

__all__ = ["SO3"]


#: Python ints beyond this take the array path (and its error where float() overflows).
_BIG = 1 << 1000


def _matrices_from_quats(q: np.ndarray) -> np.ndarray:
    return quat.matrix_from_any_quat(q)[0]


def _refuse_zero_quats(q: np.ndarray) -> None:
    """The zero-quaternion error of ``from_quat``, naming the first: rows whose sum is 0 (one
    BLAS product; 2.5x faster than ``|q|²`` by ``einsum``) are then tested exactly."""
    flat = q.reshape(-1, 4)
    with np.errstate(over="ignore", invalid="ignore"):
        maybe = np.flatnonzero(flat @ _ONES4 == 0.0)  # zero rows, and rows such as (1, -1, 0, 0)
    if maybe.size and not flat[maybe].any(axis=-1).all():
        raise at_index(
            "expected non-zero quaternions (w, x, y, z), got a zero quaternion",
            first_index(np.asarray(~q.any(axis=-1))),
        )


_ONES4 = np.ones(4)


def _angle(angle: Any, degrees: bool, name: str = "angle") -> np.ndarray:
    if degrees is not True and degrees is not False:
        degrees = flag(degrees, "degrees")
    a = as_array(angle, (), name)
    return np.deg2rad(a) if degrees else a


def _broadcast(what: str, *shapes: tuple[int, ...]) -> None:
    """InputError naming the batch shapes unless they broadcast."""
    try:
        np.broadcast_shapes(*shapes)
    except ValueError:
        listed = " and ".join(map(str, shapes))
        raise InputError(f"cannot {what}: batch shapes {listed} do not broadcast") from None


def _not_a_rotation(
    err: float, det: float, atol: float, index: tuple[int, ...] | None
) -> NotARotationError:
    return NotARotationError(err, det, atol, index)


def checked_drift(m: list[list[float]], atol: float) -> float:
    """``max |RᵀR − I|`` of one finite matrix (its rows), or ``NotARotationError`` where it is
    over ``atol`` or ``det R ≤ 0`` (the checks of :meth:`SO3.from_matrix` for one matrix)."""
    err, det = so3.orthonormality_error_and_det_one(m)
    if err > atol or det <= 0:
        raise _not_a_rotation(err, det, atol, None)
    return err


def projected(R: np.ndarray, err: float) -> np.ndarray:
    """One matrix that drifted by ``err > PROJECT_ABOVE`` from a rotation, put back on it."""
    return so3.polar_step(R) if err <= so3.POLAR_STEP_BELOW else so3.project(R)


class SO3(RotationGroup):
    """Rotations ``R_AB`` (frame B's axes expressed in A; ``p_A = R_AB p_B``), batched.

    Build with ``from_matrix``, ``from_quat`` (wxyz), ``from_xyzw``, ``from_euler``,
    ``from_rotvec``, ``from_axis_angle``, ``rx/ry/rz``, ``identity``, ``random``. ``a @ b``
    composes (frames checked), ``R @ points`` rotates ``(..., 3)`` arrays.
    """

    __slots__ = ()
    _n = 3
    _rot_n = 3
    _dof = 3
    _point_name = "points"

    def __init__(
        self, matrix: Any = None, *, frames: Frames | None = None, atol: float = so3.DEFAULT_ATOL
    ):
        if isinstance(matrix, SO3):  # SO3(S): the same rotations (and S's labels unless given)
            self._copy_of(matrix, frames)
            return
        other = SO3.from_matrix(np.eye(3) if matrix is None else matrix, frames=frames, atol=atol)
        self._m = other._m
        self._frames = other._frames
        self._drift = other._drift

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
        frames = check_frames(frames)
        A = as_array(matrix, (3, 3), "rotation matrices")
        if A.ndim != 2:  # a batch: one elementwise pass (posekit.ops.checks)
            return cls._unchecked(
                validated_copy(A, 3, 3, atol, "rotation matrices", _not_a_rotation), frames
            )
        atol = check_atol(atol)
        m = A.tolist()  # one matrix: the same checks in Python floats (5x faster)
        (a, b, c), (d, e, f), (g, h, i) = m  # finite sum: every entry finite (0.4 µs less
        total = a + b + c + d + e + f + g + h + i  # than isfinite on each); else each checked
        if total - total != 0.0 and not all(math.isfinite(v) for row in m for v in row):
            return cls._unchecked(np.full((3, 3), np.nan), frames)  # a NaN rotation
        err = checked_drift(m, atol)
        R = A.copy()  # (the same numbers as np.array(m), 0.5 µs less)
        return cls._unchecked(R if err <= PROJECT_ABOVE else projected(R, err), frames)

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
        if cls is SO3 and a.size >= 4 * DEFER_AT:  # a large batch: the matrices on first use
            src = owned(a, q)
            _refuse_zero_quats(src)
            return make(_DeferredSO3, _matrices_from_quats, src, check_frames(frames), FRESH)
        R, zeros = quat.matrix_from_any_quat(a)  # one pass: 2/|q|² in place of normalising
        if zeros:
            at = None if a.size <= 4 else first_index(np.asarray(~a.any(axis=-1)))
            raise at_index("expected non-zero quaternions (w, x, y, z), got a zero quaternion", at)
        return cls._unchecked(R, check_frames(frames))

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
        if degrees is not True and degrees is not False:
            degrees = flag(degrees, "degrees")
        v = as_array(rotvec, (3,), "rotation vectors")
        if cls is SO3 and v.size >= 3 * DEFER_AT:  # a large batch: the matrices on first use
            src = np.deg2rad(v) if degrees else owned(v, rotvec)
            return make(_DeferredSO3, so3.matrix_from_rotvec, src, check_frames(frames), FRESH)
        return cls._unchecked(
            so3.matrix_from_rotvec(np.deg2rad(v) if degrees else v), check_frames(frames)
        )

    @classmethod
    def from_axis_angle(
        cls, axis: Any, angle: Any, *, degrees: bool = False, frames: Frames | None = None
    ) -> SO3:
        """From an axis ``(..., 3)`` (normalised; zero refused) and an angle ``(...)``."""
        if degrees is not True and degrees is not False:
            degrees = flag(degrees, "degrees")
        a = as_array(axis, (3,), "rotation axes")
        number = type(angle) is float or (type(angle) is int and -_BIG < angle < _BIG)
        if number and a.shape == (3,):
            d, _ = vec.unit_one(a.tolist())  # one axis and a Python number: floats, the same bits
            th = math.radians(angle) if degrees else float(angle)  # (np.deg2rad's product)
            if d is not None and math.isfinite(th):
                R = so3.matrix_from_rotvec(np.array([d[0] * th, d[1] * th, d[2] * th]))
                return cls._unchecked(R, check_frames(frames))
        n, norm = vec.unit(a)
        if (norm == 0).any():
            at = None if n.size <= 3 else first_index(norm == 0)  # one element: no index
            raise at_index("expected a non-zero rotation axis, got (0, 0, 0)", at)
        theta = _angle(angle, degrees)
        if n.ndim == 1 and theta.ndim == 0 and np.isfinite(theta):  # one rotation, fast path
            return cls._unchecked(so3.matrix_from_rotvec(n * float(theta)), check_frames(frames))
        _broadcast("build rotations from axes and angles", n.shape[:-1], theta.shape)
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
        """From Euler angles ``(..., 3)`` in one of the 24 conventions (or a shorter sequence).

        ``seq`` as the lecture writes it (``"zy'x''"``, ``"zx'z''"``: primes = rotated axes =
        intrinsic) or unprimed (``"xyz"``) with ``convention="intrinsic"|"extrinsic"`` (no
        default; letter case is refused — scipy and MuJoCo read it in opposite ways).
        Angles belong to the letters in the order written. See ``docs/conventions.md``.
        One- and two-axis sequences are accepted as scipy accepts them: ``"z"`` with angles
        ``(...)``, ``"zx"`` (with ``convention=``) or ``"zx'"`` with angles ``(..., 2)``.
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
        if previous is not None:  # checked first (np.shape of a ragged list: numpy's error)
            previous = as_array(previous, (3,), "previous Euler angles")
            _broadcast("continue Euler angles from previous", self.shape, previous.shape[:-1])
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
        if degrees is not True and degrees is not False:
            degrees = flag(degrees, "degrees")
        if pitch is None and roll is None:
            return cls.from_euler(yaw, "zy'x''", degrees=degrees, frames=frames)
        if pitch is None or roll is None:
            raise TypeError(
                "from_ypr takes yaw, pitch and roll, or one (..., 3) array of all three"
            )
        if all(type(a) is float for a in (yaw, pitch, roll)):  # three floats: one matrix
            ypr = euler.parse_sequence("zy'x''")  # (cached)
            R = euler.matrix_from_three(yaw, pitch, roll, ypr, degrees)
            if R is not None:
                return cls._unchecked(R, check_frames(frames))
        if all(type(a) in (float, int) for a in (yaw, pitch, roll)):  # three numbers (no bool)
            return cls.from_euler([yaw, pitch, roll], "zy'x''", degrees=degrees, frames=frames)
        parts = [as_array(a, (), n) for a, n in ((yaw, "yaw"), (pitch, "pitch"), (roll, "roll"))]
        _broadcast("build rotations from yaw, pitch and roll", *(a.shape for a in parts))
        angles = np.stack(np.broadcast_arrays(*parts), axis=-1)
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
        """Uniform (Haar) random rotations of batch ``shape``: normalised 4D Gaussians (Shoemake
        1992). ``rng``: None (fresh entropy), a seed >= 0 or anything else
        ``np.random.default_rng`` takes (a Generator is drawn from); else InputError."""
        shape, gen = batch_shape(shape), generator(rng)
        q = gen.standard_normal(shape + (4,))
        return cls._unchecked(quat.matrix_from_quat(quat.normalize(q)), check_frames(frames))

    # --- conversions -------------------------------------------------------------------
    def as_quat(self) -> np.ndarray:
        """Quaternions ``(..., 4)`` ``(w, x, y, z)`` with the canonical sign: ``w > 0``; where
        ``w = 0``, the first non-zero of x, y, z is positive (``q`` and ``−q`` are one rotation)."""
        return quat.canonical_quat_from_matrix(self._m)

    def as_xyzw(self) -> np.ndarray:
        """Scalar-last quaternions ``(..., 4)`` ``(x, y, z, w)`` (ROS, scipy), canonical sign."""
        return self.as_quat()[..., (1, 2, 3, 0)]

    def as_rotvec(self, *, degrees: bool = False) -> np.ndarray:
        """Rotation vectors ``(..., 3)``, angle in ``[0, π]`` (accurate at 0 and π)."""
        if degrees is not True and degrees is not False:
            degrees = flag(degrees, "degrees")
        v = so3.rotvec_from_matrix(self._m)
        return np.rad2deg(v) if degrees else v

    def as_axis_angle(
        self, *, degrees: bool = False, method: str = "log"
    ) -> tuple[np.ndarray, np.ndarray]:
        """Unit axis ``(..., 3)`` and angle ``(...)`` in ``[0, π]``; axis ``(1, 0, 0)`` at angle 0.

        ``method="eig"`` uses the lecture's eigenvector method (eigenvalue 1 -> axis,
        ``cos θ ± i sin θ`` -> angle); the default is the accurate logarithm.
        """
        degrees, method = flag(degrees, "degrees"), choice(method, "method", ("log", "eig"))
        fn = so3.axis_angle_from_matrix if method == "log" else so3.axis_angle_from_matrix_eig
        axis, angle = fn(self._m)
        return axis, (np.rad2deg(angle) if degrees else angle)

    @classmethod
    def from_scipy(cls, rotation: Any, *, frames: Frames | None = None) -> SO3:
        """From a ``scipy.spatial.transform.Rotation`` (single or stacked)."""
        as_quat = getattr(rotation, "as_quat", None)
        if not callable(as_quat) or isinstance(rotation, SO3):
            raise TypeError(
                "from_scipy() needs a scipy.spatial.transform.Rotation, got "
                f"{type(rotation).__name__} (a matrix: SO3.from_matrix; a quaternion: "
                "SO3.from_quat (w, x, y, z) or SO3.from_xyzw)"
            )
        return cls.from_xyzw(as_quat(), frames=frames)

    def as_scipy(self) -> Any:
        """A ``scipy.spatial.transform.Rotation`` (scipy imported here, on demand); NaN rotations
        stay NaN (scipy's ``from_quat`` refuses a NaN quaternion as zero: they go through the
        rotation vectors, which scipy keeps)."""
        try:
            from scipy.spatial.transform import Rotation
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("SO3.as_scipy() needs scipy: pip install scipy") from exc
        q = self.as_xyzw()
        if np.isnan(q).any():
            return Rotation.from_rotvec(self.as_rotvec())
        return Rotation.from_quat(q)

    # --- the group's minimum (kernels; the derived API is in groups/_derived.py) ---------
    _compose = staticmethod(so3.compose)  # the compiled compose on batches (2.5-3.5x matmul)
    _inverse = staticmethod(transpose)
    _act = staticmethod(so3.apply)
    _renormalize = staticmethod(so3.polar_step)

    @staticmethod
    def _slerp(R0: np.ndarray, R1: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Slerp of the quaternions of ``R0`` and ``R1`` (shortest arc), back to matrices."""
        q = quat.slerp_unit(quat.quat_from_matrix(R0), quat.quat_from_matrix(R1), t)
        return quat.matrix_from_quat(q)

    @staticmethod
    def _angle(R: np.ndarray) -> np.ndarray:
        return vec.norm(so3.rotvec_from_matrix(R))  # scaled: no underflow below 1e-154

    # Lie hooks (the methods on them: groups/_lie.py)
    _exp = staticmethod(so3_lie.exp)
    _log = staticmethod(so3_lie.log)
    _hat = staticmethod(so3_lie.hat)
    _vee = staticmethod(so3_lie.vee)
    _adjoint = staticmethod(so3_lie.adjoint)
    _jac_left = staticmethod(so3_lie.jac_left)
    _jac_right = staticmethod(so3_lie.jac_right)
    _jac_left_inv = staticmethod(so3_lie.jac_left_inv)
    _jac_right_inv = staticmethod(so3_lie.jac_right_inv)

    # --- alignment and averaging (kernels in posekit.ops.align) ------------------------
    @classmethod
    def align_vectors(cls, a: Any, b: Any, weights: Any = None) -> tuple[SO3, float]:
        """``R_AB`` minimising ``½ Σ wᵢ |aᵢ − R bᵢ|²`` (Wahba; Kabsch via SVD), and the RSSD.

        ``a``, ``b``: ``(N, 3)`` or ``(3,)`` arrays or :class:`Vectors`; labelled A and B, the
        result is labelled ``(A, B)``, so ``a ≈ R.apply(b)``. One pair: the shortest rotation;
        one infinite weight: that pair exactly, the others fix the turn about it (scipy's
        special cases); collinear sets: the shortest rotation between the lines. RSSD =
        ``sqrt(Σ wᵢ |aᵢ − R bᵢ|²)`` (the infinite-weight pair adds 0). Not batched.
        """
        from posekit.ops import align

        (a, b), frames = _aligned(a, b)
        R, rssd = align.align_vectors(a, b, weights)
        return cls._unchecked(R, frames), rssd

    def mean(self, weights: Any = None, axis: Any = None) -> SO3:
        """Chordal L2 mean ``argmin_M Σ wᵢ |Rᵢ − M|²_F`` (scipy's ``Rotation.mean``).

        Over the batch axes ``axis`` (``None``: all, giving one rotation); ``weights``
        broadcast to the batch shape, finite and non-negative with a positive sum per mean.
        Exact for one element; labels kept. Not unique where the rotations spread too far
        (e.g. two half turns apart); for the geodesic mean start from this one.
        """
        from posekit.ops import align

        axes = align.mean_axes(self.shape, axis)
        w = None if weights is None else align.mean_weights(weights, self.shape, axes)
        if all(self.shape[k] == 1 for k in axes):  # one element per mean: itself, exactly
            return type(self)._unchecked(
                np.squeeze(self._m, axis=axes).copy(), self._frames, self._drift
            )
        return type(self)._unchecked(align.chordal_mean(self._m, w, axes), self._frames)

    def geodesic_mean(
        self, weights: Any = None, axis: Any = None, *, max_iterations: int = 50, tol: float = 1e-12
    ) -> GeodesicMean[SO3]:
        """Geodesic (Karcher) mean ``argmin Σ wᵢ |Xᵢ ⊖ M|²`` by Gauss–Newton from the chordal
        mean; ``axis``/``weights`` as in :meth:`mean`. Returns a :class:`GeodesicMean` (``mean``,
        ``iterations``, ``converged``, ``step``); unique within a ball of rotation radius π/2."""
        from posekit.groups._mean import geodesic_mean

        return geodesic_mean(self, weights, axis, max_iterations, tol)


def _aligned(a: Any, b: Any) -> tuple[tuple[Any, Any], Frames | None]:
    """Coordinates of ``a`` and ``b`` and the frames ``(A, B)`` of a result ``X_AB`` (None
    unless both are labelled)."""
    fa = a.frame if isinstance(a, _Located) else None
    fb = b.frame if isinstance(b, _Located) else None
    coords = tuple(x.coords(3) if isinstance(x, _Located) else x for x in (a, b))
    return (coords[0], coords[1]), None if fa is None or fb is None else (fa, fb)


#: The class of a large batch from ``from_quat`` / ``from_rotvec`` until its first use.
_DeferredSO3 = deferred_class(SO3, "_DeferredSO3")
