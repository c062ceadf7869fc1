"""``SE3``: a batch of rigid transforms, stored packed as homogeneous ``(..., 4, 4)`` matrices.

A labelled ``SE3`` with frames ``("A", "B")`` is ``X_AB`` = the lecture's ``T_B^A``:
``p_A = X_AB p_B``. One packed 4×4 is stored (not rotation + translation) because a single
stacked matmul composes it fastest and every extra small-array call costs ~1 µs (measured).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from posekit._array import as_array, check_atol, generator, real_array
from posekit._options import flag
from posekit.errors import InputError
from posekit.groups._base import (
    FRESH_DRIFT,
    Frames,
    MatrixGroup,
    batch_mismatch,
    check_bottom_row,
    check_frames,
    check_same_group,
    frames_from_parts,
)
from posekit.groups._checks import PROJECT_ABOVE, validated_copy
from posekit.groups._derived import RigidGroup
from posekit.groups.so3 import SO3, _aligned, _not_a_rotation, checked_drift, projected
from posekit.ops import se3, se3_lie, so3

if TYPE_CHECKING:  # loaded on first use: alignment, means, uncertainty
    from posekit.groups._mean import GeodesicMean

__all__ = ["SE3"]


_ROTATIONS = "rotation matrices"


def _rotation_matrix(rotation: Any) -> np.ndarray:
    if isinstance(rotation, SO3):
        return rotation._m
    if isinstance(rotation, MatrixGroup):
        also = " (SE3(X) alone copies an SE3; with a translation, give X.rotation)"
        raise TypeError(
            f"expected an SO3 or (..., 3, 3) rotation matrices, got {type(rotation).__name__}"
            + (also if isinstance(rotation, SE3) else "")
        )
    R = rotation if type(rotation) is np.ndarray else real_array(rotation, _ROTATIONS, (3, 3))
    if R.dtype.kind in "fiub" and R.shape[-2:] == (4, 4):  # (ragged lists: InputError above)
        raise InputError(
            "SE3(rotation, translation) takes a (..., 3, 3) rotation; "
            "for a (..., 4, 4) homogeneous matrix use SE3.from_matrix(M)"
        )
    return SO3.from_matrix(R)._m


def _renormalize(X: np.ndarray) -> np.ndarray:
    """Re-orthonormalise the rotation blocks of a fresh ``(..., 4, 4)`` product in place."""
    X[..., :3, :3] = so3.polar_step(X[..., :3, :3])
    return X


def _cov_batches(what: str, names: tuple[str, ...], *parts: Any) -> None:
    """InputError unless the batch shapes of poses and covariances ``(..., 6, 6)`` broadcast;
    it names each part (``names``, one per part) with its batch shape."""
    shapes = [p if isinstance(p, tuple) else p.shape[:-2] for p in parts]
    try:
        np.broadcast_shapes(*shapes)
    except ValueError:
        listed = ", ".join(f"{n} {s}" for n, s in zip(names, shapes, strict=True))
        raise InputError(
            f"cannot {what}: the batch shapes of poses and covariances ({listed}) do not broadcast"
        ) from None


class SE3(RigidGroup):
    """Rigid transforms ``X_AB = [[R_AB, p_AB], [0, 1]]``, batched; ``a @ b`` composes (frames
    checked), ``X @ points`` / ``apply`` maps points (rotated and translated), ``apply_vectors``
    maps free vectors (rotated only)."""

    __slots__ = ()
    _n = 4
    _rot_n = 3
    _dof = 6
    _point_name = "points"
    _rotation_cls = SO3
    # the group's minimum (kernels; the derived API is in groups/_derived.py)
    _compose = staticmethod(se3.compose)  # the compiled compose on batches (2.5-3.5x matmul)
    _inverse = staticmethod(se3.inverse)
    _act = staticmethod(se3.apply)
    _act_vectors = staticmethod(se3.apply_vectors)
    _from_rt = staticmethod(se3.from_rt)  # [[R, t], [0, 1]] (interpolate builds with it)
    _renormalize = staticmethod(_renormalize)
    _slerp = staticmethod(SO3._slerp)
    _angle = staticmethod(SO3._angle)
    # Lie hooks (the methods on them: groups/_lie.py)
    _exp = staticmethod(se3_lie.exp)
    _log = staticmethod(se3_lie.log)
    _hat = staticmethod(se3_lie.hat)
    _vee = staticmethod(se3_lie.vee)
    _adjoint = staticmethod(se3_lie.adjoint)
    _jac_left = staticmethod(se3_lie.jac_left)
    _jac_right = staticmethod(se3_lie.jac_right)
    _jac_left_inv = staticmethod(se3_lie.jac_left_inv)
    _jac_right_inv = staticmethod(se3_lie.jac_right_inv)

    def __init__(
        self, rotation: Any = None, translation: Any = None, *, frames: Frames | None = None
    ):
        if isinstance(rotation, SE3) and translation is None:  # SE3(X): the same transforms
            self._copy_of(rotation, frames)
            return
        R = np.eye(3) if rotation is None else _rotation_matrix(rotation)
        t = np.zeros(3) if translation is None else as_array(translation, (3,), "translations")
        try:
            self._m = se3.from_rt(R, t, checked=True)
        except ValueError:
            raise batch_mismatch(
                "build SE3(rotation, translation)", R.shape[:-2], t.shape[:-1]
            ) from None
        part = rotation._frames if isinstance(rotation, SO3) else None
        self._frames = frames_from_parts(part, frames, "rotation")
        self._drift = rotation._drift if isinstance(rotation, SO3) else FRESH_DRIFT

    @classmethod
    def from_matrix(
        cls, matrix: Any, *, frames: Frames | None = None, atol: float = so3.DEFAULT_ATOL
    ) -> SE3:
        """From homogeneous ``(..., 4, 4)``: bottom row ``(0, 0, 0, 1)`` within ``atol`` per
        entry (stored exactly), rotation block checked (and projected) as in
        :meth:`SO3.from_matrix`."""
        X = as_array(matrix, (4, 4), "homogeneous transforms")
        if X.ndim != 2:  # a batch: one elementwise pass (posekit.ops.checks)
            M = validated_copy(X, 4, 3, atol, "homogeneous transforms", _not_a_rotation)
            return cls._unchecked(M, check_frames(frames))
        frames = check_frames(frames)
        if not check_bottom_row(X, atol):  # NaN/inf anywhere (the bottom row too): a NaN
            return cls._unchecked(np.full((4, 4), np.nan), frames)  # transform, as in a batch
        M = X.copy()  # one matrix: its rotation checked in Python floats, as SO3.from_matrix
        M[3] = (0.0, 0.0, 0.0, 1.0)  # stored exactly
        err = checked_drift(M[:3, :3].tolist(), check_atol(atol))
        if err > PROJECT_ABOVE:
            M[:3, :3] = projected(M[:3, :3], err)
        return cls._unchecked(M, frames)

    @classmethod
    def from_translation(cls, translation: Any, *, frames: Frames | None = None) -> SE3:
        """The lecture's ``Tl(t)``: a pure translation ``(..., 3)``."""
        return cls._unchecked(
            se3.translation(as_array(translation, (3,), "translations")), check_frames(frames)
        )

    @classmethod
    def from_rotation(cls, rotation: Any, *, frames: Frames | None = None) -> SE3:
        """The lecture's homogeneous rotation ``R̃``; an ``SO3``'s labels are kept unless given."""
        S = rotation if isinstance(rotation, SO3) else None  # its labels and drift bound kept
        frames = frames_from_parts(None if S is None else S._frames, frames, "rotation")
        X = se3.homogeneous_rotation(_rotation_matrix(rotation))
        return cls._unchecked(X, check_frames(frames), FRESH_DRIFT if S is None else S._drift)

    @classmethod
    def _elementary(cls, axis: int, angle: Any, degrees: bool, frames: Frames | None) -> SE3:
        R = SO3._elementary(axis, angle, degrees, None)._m  # finite, or NaN throughout: an
        X = se3.from_rt(R, np.zeros(3), checked=True)  # inf/NaN angle, the transform NaN
        return cls._unchecked(X, check_frames(frames))

    @classmethod
    def rx(cls, angle: Any, *, degrees: bool = False, frames: Frames | None = None) -> SE3:
        """The homogeneous ``R̃(x, θ)`` (a pure rotation)."""
        return cls._elementary(0, angle, degrees, frames)

    @classmethod
    def ry(cls, angle: Any, *, degrees: bool = False, frames: Frames | None = None) -> SE3:
        """The homogeneous ``R̃(y, θ)``."""
        return cls._elementary(1, angle, degrees, frames)

    @classmethod
    def rz(cls, angle: Any, *, degrees: bool = False, frames: Frames | None = None) -> SE3:
        """The homogeneous ``R̃(z, θ)``."""
        return cls._elementary(2, angle, degrees, frames)

    @classmethod
    def from_euler(
        cls,
        angles: Any,
        seq: str,
        translation: Any = None,
        *,
        convention: str | None = None,
        degrees: bool = False,
        frames: Frames | None = None,
    ) -> SE3:
        """The lecture's ``T(zy'x'', ψ, θ, φ, t) = [[R(zy'x'', ψ, θ, φ), t], [0, 1]]`` for any of
        the 24 Euler conventions (see :meth:`SO3.from_euler`); ``translation (..., 3)``."""
        R = SO3.from_euler(angles, seq, convention=convention, degrees=degrees)
        return cls(R, translation, frames=frames)

    @classmethod
    def random(
        cls,
        shape: int | tuple[int, ...] = (),
        *,
        rng: Any = None,
        scale: float = 1.0,
        frames: Frames | None = None,
    ) -> SE3:
        """Uniform random rotations with standard-normal translations times ``scale``; ``shape``
        and ``rng`` as :meth:`SO3.random`'s (one generator draws both); ``scale`` a finite
        length >= 0 (m)."""
        number = isinstance(scale, int | float | np.integer | np.floating)
        if isinstance(scale, bool) or not number or not 0.0 <= float(scale) < math.inf:
            raise InputError(f"expected scale as a finite number >= 0, got {scale!r}")
        gen = generator(rng)
        R = SO3.random(shape, rng=gen)._m
        return cls._unchecked(
            se3.from_rt(R, scale * gen.standard_normal(R.shape[:-2] + (3,))), check_frames(frames)
        )

    # --- parts (typed views of RigidGroup's) ------------------------------------------
    @property
    def rotation(self) -> SO3:
        """``R_AB`` as an ``SO3`` with the same labels."""
        return SO3._unchecked(self._m[..., :3, :3].copy(), self._frames, self._drift)

    @property
    def translation(self) -> np.ndarray:
        """``p_AB (..., 3)``: B's origin expressed in A."""
        return self._m[..., :3, 3].copy()

    # --- alignment (kernels in posekit.ops.align) --------------------------------------
    @classmethod
    def align_points(cls, a: Any, b: Any, weights: Any = None, with_scale: bool = False) -> Any:
        """``X_AB`` minimising ``Σ wᵢ |aᵢ − X bᵢ|²`` (Kabsch), or with a scale (Umeyama 1991).

        ``a``, ``b``: ``(N, 3)`` arrays or :class:`Points` (labelled A and B: the result is
        labelled ``(A, B)``, so ``a ≈ X.apply(b)``). ``with_scale=True`` returns ``(X, s)``
        with ``a ≈ X.apply(s * b)`` = ``s R b + t``. Weights finite, non-negative. Fewer than
        two distinct points: rotation identity (with a scale: ``InputError``, there is no
        spread to scale); collinear points: the shortest rotation between the lines. Not
        batched.
        """
        from posekit.ops import align

        (a, b), frames = _aligned(a, b)
        R, t, s = align.align_points(a, b, weights, with_scale)
        X = cls._unchecked(se3.from_rt(R, t), frames)
        return (X, s) if with_scale else X

    def geodesic_mean(
        self, weights: Any = None, axis: Any = None, *, max_iterations: int = 50, tol: float = 1e-12
    ) -> GeodesicMean[SE3]:
        """Geodesic (Karcher) mean ``argmin Σ wᵢ |Xᵢ ⊖ M|²`` by Gauss–Newton from the chordal
        mean; ``axis``/``weights`` as in :meth:`SO3.mean`. Returns a :class:`GeodesicMean` (``mean``,
        ``iterations``, ``converged``, ``step``); unique within a ball of rotation radius π/2."""
        from posekit.groups._mean import geodesic_mean

        return geodesic_mean(self, weights, axis, max_iterations, tol)

    # --- uncertain poses (kernels in posekit.ops.uncertainty) ---------------------------
    def compose_uncertain(
        self, cov: Any, other: SE3, cov_other: Any, *, second_order: bool = True
    ) -> tuple[SE3, np.ndarray]:
        """``X_AC = X_AB @ X_BC`` and its covariance ``(..., 6, 6)`` for independent poses
        ``X = exp(ε) X̄``, ``ε ~ N(0, Σ)`` (left perturbations, (ω, v), in the reference frame).

        ``second_order=True``: Barfoot & Furgale 2014's fourth-order compound (as pytransform3d's
        ``concat_globally_uncertain_transforms``); ``False``: ``Σ_AB + Ad Σ_BC Adᵀ``. The four
        batch shapes broadcast; the pose and the covariance returned both have the result's.
        """
        check_same_group(self, other, "compose_uncertain()")
        second_order = flag(second_order, "second_order")
        S1 = as_array(cov, (6, 6), "covariances cov")
        S2 = as_array(cov_other, (6, 6), "covariances cov_other")
        from posekit.ops import uncertainty

        X_AC = self @ other  # labels checked, batch shapes too
        _cov_batches(
            "compose uncertain poses",
            ("self", "cov", "other", "cov_other"),
            self.shape,
            S1,
            other.shape,
            S2,
        )
        _, S = uncertainty.compose(self._m, S1, other._m, S2, second_order)
        M, S = uncertainty.paired(X_AC._m, S)  # one pose per covariance, and back
        return SE3._unchecked(M, X_AC._frames, X_AC._drift), S

    def inv_uncertain(self, cov: Any) -> tuple[SE3, np.ndarray]:
        """``X_BA`` and its covariance ``Ad(X_BA) Σ Ad(X_BA)ᵀ`` (exact for left perturbations);
        both of the batch shape of ``self`` and ``cov`` broadcast together."""
        S = as_array(cov, (6, 6), "covariances cov")
        from posekit.ops import uncertainty

        X_BA = self.inv()
        _cov_batches("invert an uncertain pose", ("self", "cov"), self.shape, S)
        _, S_BA = uncertainty.inverse(self._m, S)
        M, S_BA = uncertainty.paired(X_BA._m, S_BA)  # one pose per covariance, and back
        return SE3._unchecked(M, X_BA._frames, X_BA._drift), S_BA
