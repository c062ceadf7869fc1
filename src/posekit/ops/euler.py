"""Euler angles <-> rotation matrices in all 24 conventions (array kernels).

Conventions (lecture *Position und Orientierung*, "12 Euler-Drehsysteme" and "Drehung um
raumfeste Achsen"): 6 Tait–Bryan sequences (``xyz xzy yxz yzx zxy zyx``) and 6 proper Euler
sequences (``xyx xzx yxy yzy zxz zyz``), each **intrinsic** (rotated axes) or **extrinsic**
(fixed axes). Angles ``(α, β, γ)`` belong to the letters in the order written:

- intrinsic ``abc``: ``R = R_a(α) R_b(β) R_c(γ)``; the lecture's primes mean rotated axes, so
  ``"zy'x''"`` (yaw ψ, pitch θ, roll φ) and ``"zx'z''"`` are intrinsic;
- extrinsic ``abc``: ``R = R_c(γ) R_b(β) R_a(α)`` — fixed axes equal rotated axes in reverse
  order, so extrinsic ``xyz`` with ``(φ, θ, ψ)`` is intrinsic ``zy'x''`` with ``(ψ, θ, φ)``.

Unprimed sequences need ``convention="intrinsic"`` or ``"extrinsic"``; letter case carries no
meaning (scipy reads upper case as intrinsic, MuJoCo as fixed axes), so upper case is refused.

Ranges returned without ``previous``: α, γ in (-π, π]; β in [-π/2, π/2] (Tait–Bryan) or
[0, π] (proper). **Gimbal lock** (β = ±π/2 Tait–Bryan, 0 or π proper) is data, never a
warning: when ``|cos β|`` (Tait–Bryan) or ``|sin β|`` (proper), read from the matrix, is at
most :data:`GIMBAL_LOCK_TOL`, the third angle γ is set to 0 and α carries the whole rotation
about the locked axis (the rule scipy uses): e.g. ``zy'x''`` at θ = +π/2 returns
``(ψ - φ, π/2, 0)``, ``zx'z''`` at β = 0 returns ``(α + γ, 0, 0)``. :func:`gimbal_lock_mask`
reports where. Along a trajectory, pass ``previous=`` to :func:`euler_from_matrix` to stay
on the closest branch, keep γ from the previous sample at lock, and unwrap.

Accuracy: β comes from a well-conditioned ``atan2``, γ straight from the matrix entries, and
α from the residual ``R_a(α) = R R_c(γ)ᵀ R_b(β)ᵀ``, so the ill-conditioned pair absorbs
rounding consistently: the angles reproduce ``R`` to a few ulp everywhere, including at and
near gimbal lock. Axis permutations follow Shoemake, "Euler angle conversion", Graphics
Gems IV (1994): a sequence is the ``xyz`` (or ``xyx``) template conjugated by a permutation,
with the angles negated for odd permutations.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any, NamedTuple

import numpy as np

from posekit._array import EPS, as_array, blocked, check_atol
from posekit.errors import EulerSequenceError, InputError

__all__ = [
    "GIMBAL_LOCK_TOL",
    "SEQUENCES",
    "EulerSequence",
    "euler_from_matrix",
    "gimbal_lock_mask",
    "matrix_from_euler",
    "parse_sequence",
]

#: Gimbal lock threshold on ``|cos β|`` (Tait–Bryan) or ``|sin β|`` (proper), as read from
#: the matrix. At most this close, γ is set to 0; the reproduction error this costs is
#: ``≤ 2·GIMBAL_LOCK_TOL``, so the returned angles still reproduce ``R`` to ~1e-15.
GIMBAL_LOCK_TOL: float = 4 * EPS

#: The 12 axis sequences: 6 Tait–Bryan, then 6 proper Euler.
SEQUENCES: tuple[str, ...] = (
    *("xyz", "xzy", "yxz", "yzx", "zxy", "zyx"),
    *("xyx", "xzx", "yxy", "yzy", "zxz", "zyz"),
)
_PRIMES = str.maketrans({"’": "'", "′": "'", "ʹ": "'", "´": "'", "‘": "'", "″": "''", '"': "''"})
_CONVENTIONS = ("intrinsic", "extrinsic")


class EulerSequence(NamedTuple):
    """A parsed Euler convention (what :func:`parse_sequence` returns).

    ``axes`` are the letters as written (``"zyx"``); ``slots[k]`` is the flat index into
    ``R.reshape(9)`` of entry ``k = 3r + c`` of the ``xyz``/``xyx`` template; ``sign`` (±1)
    multiplies the angles in that template; ``order`` is the inverse of ``slots``.
    """

    axes: str
    extrinsic: bool
    proper: bool
    slots: tuple[int, ...]
    order: tuple[int, ...]
    sign: float

    @property
    def label(self) -> str:
        """``"zy'x''"`` for intrinsic, ``"xyz (extrinsic)"`` for extrinsic."""
        a = self.axes
        return f"{a} (extrinsic)" if self.extrinsic else f"{a[0]}{a[1]}'{a[2]}''"


@lru_cache(maxsize=64)
def _build(axes: str, extrinsic: bool) -> EulerSequence:
    ax = ["xyz".index(ch) for ch in axes]
    proper = ax[0] == ax[2]
    p = (ax[0], ax[1], 3 - ax[0] - ax[1] if proper else ax[2])
    s = 1.0 if p[1] == (p[0] + 1) % 3 else -1.0  # parity of the permutation
    if extrinsic:  # R.T = R_a(-α) R_b(-β) R_c(-γ): transposed intrinsic, angles negated
        index = tuple(3 * p[k % 3] + p[k // 3] for k in range(9))
    else:
        index = tuple(3 * p[k // 3] + p[k % 3] for k in range(9))
    inverse = tuple(index.index(n) for n in range(9))
    return EulerSequence(axes, extrinsic, proper, index, inverse, -s if extrinsic else s)


def parse_sequence(seq: str | EulerSequence, convention: str | None = None) -> EulerSequence:
    """Parse ``parse_sequence("zy'x''")`` or ``parse_sequence("xyz", "extrinsic")``.

    Primes (``'``, ``''``; also ``’ ′ ″``) mean rotated axes, i.e. intrinsic, and may come
    with ``convention=None`` or ``"intrinsic"``. Unprimed letters need ``convention``. The
    kernels accept the returned :class:`EulerSequence` in place of ``seq`` (parse once,
    validate early); an :class:`EulerSequence` passed here comes back as is.

    Raises
    ------
    TypeError
        ``seq`` is not a string.
    ValueError
        Upper-case letters, an unknown sequence (the message lists the valid ones), a
        missing or contradictory ``convention``.
    """
    if isinstance(seq, EulerSequence):
        return seq
    if not isinstance(seq, str):
        raise TypeError(f"expected an Euler sequence as a string like \"zy'x''\", got {seq!r}")
    if convention is not None and not isinstance(convention, str):
        raise TypeError(f"convention must be 'intrinsic' or 'extrinsic', got {convention!r}")
    return _parse(seq, convention)


@lru_cache(maxsize=256)
def _parse(seq: str, convention: str | None) -> EulerSequence:
    if any(ch in "XYZ" for ch in seq):
        raise EulerSequenceError(
            f"Euler sequence {seq!r} has upper-case letters; posekit gives letter case no "
            "meaning because libraries disagree (scipy reads upper case as intrinsic, MuJoCo "
            "as fixed axes, i.e. extrinsic): write lower case with convention='intrinsic' "
            "or 'extrinsic', or use primes (\"zy'x''\") for rotated axes",
            **_fields(seq, convention, "upper_case"),
        )
    text = seq.translate(_PRIMES).replace(" ", "")
    axes = text.replace("'", "")
    primes = [len(part) for part in _split_primes(text)]
    if axes not in SEQUENCES or len(primes) != 3:
        raise EulerSequenceError(
            f"unknown Euler sequence {seq!r}; valid: {', '.join(SEQUENCES)} (with "
            "convention='intrinsic'|'extrinsic'), or primed like \"zy'x''\", \"zx'z''\"",
            **_fields(seq, convention, "unknown"),
        )
    if convention not in (None, *_CONVENTIONS):
        raise EulerSequenceError(
            f"convention must be 'intrinsic' or 'extrinsic', got {convention!r}",
            **_fields(seq, convention, "bad_convention"),
        )
    if any(primes):
        if primes != [0, 1, 2]:
            raise EulerSequenceError(
                f"primes in {seq!r} must read a b' c'' (e.g. \"zy'x''\")",
                **_fields(seq, convention, "bad_primes"),
            )
        if convention == "extrinsic":
            raise EulerSequenceError(
                f"{seq!r} is primed (rotated axes = intrinsic) but convention='extrinsic'",
                **_fields(seq, convention, "primed_extrinsic"),
            )
        return _build(axes, False)
    if convention is None:
        raise EulerSequenceError(
            f"Euler sequence {seq!r} needs convention='intrinsic' (rotated axes) or "
            "'extrinsic' (fixed axes); posekit has no default",
            **_fields(seq, convention, "no_convention"),
        )
    return _build(axes, convention == "extrinsic")


def _fields(seq: str, convention: str | None, problem: str) -> dict[str, Any]:
    """The facts of an Euler refusal (:class:`~posekit.errors.EulerSequenceError`)."""
    return {"seq": seq, "convention": convention, "problem": problem}


def _short_sequence(seq: Any, convention: str | None) -> tuple[EulerSequence, int] | None:
    """A one- or two-axis sequence as ``(three-axis sequence, k)``; None for anything else."""
    if not isinstance(seq, str) or any(ch in "XYZ" for ch in seq):
        return None  # EulerSequence objects, upper case: parse_sequence says what is wrong
    text = seq.translate(_PRIMES).replace(" ", "")
    axes = text.replace("'", "")
    primes = [len(part) for part in _split_primes(text)]
    if len(axes) not in (1, 2) or len(primes) != len(axes) or set(axes) - set("xyz"):
        return None
    if len(axes) == 2 and axes[0] == axes[1]:
        raise EulerSequenceError(
            f"Euler sequence {seq!r} repeats an axis; consecutive axes must differ",
            **_fields(seq, convention, "unknown"),
        )
    if convention not in (None, *_CONVENTIONS):
        raise EulerSequenceError(
            f"convention must be 'intrinsic' or 'extrinsic', got {convention!r}",
            **_fields(seq, convention, "bad_convention"),
        )
    if len(axes) == 1:  # one axis: intrinsic and extrinsic coincide
        other = "xyz"[("xyz".index(axes) + 1) % 3]
        return _build(axes + other + axes, False), 1
    if any(primes):
        if primes != [0, 1]:
            raise EulerSequenceError(
                f"primes in {seq!r} must read a b' (e.g. \"zx'\")",
                **_fields(seq, convention, "bad_primes"),
            )
        if convention == "extrinsic":
            raise EulerSequenceError(
                f"{seq!r} is primed (rotated axes = intrinsic) but convention='extrinsic'",
                **_fields(seq, convention, "primed_extrinsic"),
            )
        return _build(axes + axes[0], False), 2
    if convention is None:
        raise EulerSequenceError(
            f"Euler sequence {seq!r} needs convention='intrinsic' (rotated axes) or "
            "'extrinsic' (fixed axes); posekit has no default",
            **_fields(seq, convention, "no_convention"),
        )
    return _build(axes + axes[0], convention == "extrinsic"), 2


def _split_primes(text: str) -> list[str]:
    """``"zy'x''"`` -> ``["", "'", "''"]``: the primes after each letter."""
    parts: list[str] = []
    for ch in text:
        if ch == "'" and parts:
            parts[-1] += ch
        elif ch == "'" or ch not in "xyz":
            return []
        else:
            parts.append("")
    return parts


def matrix_from_euler(
    angles: Any,
    seq: str | EulerSequence,
    *,
    convention: str | None = None,
    degrees: bool = False,
) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` from Euler angles ``(..., 3)``.

    Intrinsic ``abc``: ``R = R_a(α) R_b(β) R_c(γ)``; extrinsic: ``R = R_c(γ) R_b(β) R_a(α)``
    (lecture, "12 Euler-Drehsysteme", "Drehung um raumfeste Achsen"). See :func:`parse_sequence`
    for ``seq`` and ``convention``. NaN or inf angles give NaN matrices.

    One- and two-axis sequences (as scipy accepts them) build rotations too: ``"z"`` with
    angles ``(...)`` (one angle per element; any or no ``convention``), ``"zx"`` with
    ``convention=`` or primed ``"zx'"``, angles ``(..., 2)``; consecutive axes must differ.
    :func:`euler_from_matrix` stays three-axis.
    """
    short = _short_sequence(seq, convention)
    if short is not None:  # "z", "zx", "zy'": padded to a three-axis sequence, zero angles
        sq, k = short
        a = as_array(angles, (k,) if k == 2 else (), "Euler angles")
        a = a[..., None] if k == 1 else a
        a = np.concatenate([a, np.zeros(a.shape[:-1] + (3 - k,))], axis=-1)
    else:
        sq = parse_sequence(seq, convention)
        a = as_array(angles, (3,), "Euler angles")
    if a.ndim == 1:
        x, y, z = a.tolist()
        if math.isfinite(x + y + z):
            if degrees:
                x, y, z = math.radians(x), math.radians(y), math.radians(z)
            return _matrix_one(x, y, z, sq)
    # Blocks of BLOCK elements keep the work arrays in cache (see posekit._array.blocked).
    return blocked(lambda ab, out: _fill_block(ab, sq, degrees, out), a, 1, (3, 3))


def _fill_block(a: np.ndarray, sq: EulerSequence, degrees: bool, out: np.ndarray) -> None:
    """Kernel of :func:`matrix_from_euler` for one block; NaN/inf warnings are off (blocked)."""
    if degrees:
        a = np.radians(a)
    # Contiguous (3, ...) and (9, ...) work arrays: elementwise passes over strided
    # (..., 9) columns cost ~8x more; one transposing copy at the end is cheaper.
    aT = np.moveaxis(a, -1, 0)
    sn, cs = np.sin(aT, order="C"), np.cos(aT, order="C")
    if sq.sign < 0:
        np.negative(sn, out=sn)
    buf = np.empty((9, *a.shape[:-1]))
    (_fill_proper if sq.proper else _fill_tait_bryan)([buf[n, ...] for n in sq.slots], sn, cs)
    bad = ~np.isfinite(aT).all(axis=0)  # a NaN or inf angle spoils the whole matrix
    if bad.any():
        buf[:, bad] = np.nan
    out[...] = np.moveaxis(buf, 0, -1).reshape((*a.shape[:-1], 3, 3))


def _matrix_one(x: float, y: float, z: float, sq: EulerSequence) -> np.ndarray:
    """One matrix with ``math`` (same formulas and rounding as the batch path)."""
    g = sq.sign
    sa, sb, sc = g * math.sin(x), g * math.sin(y), g * math.sin(z)
    ca, cb, cc = math.cos(x), math.cos(y), math.cos(z)
    if sq.proper:
        cbsc, cbcc = cb * sc, cb * cc
        v = (cb, sb * sc, sb * cc, sa * sb, ca * cc - sa * cbsc, -(ca * sc + sa * cbcc),
             -(ca * sb), sa * cc + ca * cbsc, ca * cbcc - sa * sc)  # fmt: skip
    else:
        sasb, casb = sa * sb, ca * sb
        v = (cb * cc, -(cb * sc), sb, ca * sc + sasb * cc, ca * cc - sasb * sc, -(sa * cb),
             sa * sc - casb * cc, sa * cc + casb * sc, ca * cb)  # fmt: skip
    return np.array([v[k] for k in sq.order]).reshape(3, 3)


def _fill_tait_bryan(o: list[np.ndarray], sn: np.ndarray, cs: np.ndarray) -> None:
    """Write ``Rx(a) Ry(b) Rz(c)`` entry by entry into the views ``o`` (template order)."""
    sa, sb, sc = sn
    ca, cb, cc = cs
    mul, add, sub, neg = np.multiply, np.add, np.subtract, np.negative
    sasb, casb = mul(sa, sb), mul(ca, sb)
    tmp = np.empty_like(sa)
    mul(cb, cc, out=o[0])
    neg(mul(cb, sc, out=o[1]), out=o[1])
    o[2][...] = sb
    add(mul(ca, sc, out=o[3]), mul(sasb, cc, out=tmp), out=o[3])
    sub(mul(ca, cc, out=o[4]), mul(sasb, sc, out=tmp), out=o[4])
    neg(mul(sa, cb, out=o[5]), out=o[5])
    sub(mul(sa, sc, out=o[6]), mul(casb, cc, out=tmp), out=o[6])
    add(mul(sa, cc, out=o[7]), mul(casb, sc, out=tmp), out=o[7])
    mul(ca, cb, out=o[8])


def _fill_proper(o: list[np.ndarray], sn: np.ndarray, cs: np.ndarray) -> None:
    """Write ``Rx(a) Ry(b) Rx(c)`` entry by entry into the views ``o`` (template order)."""
    sa, sb, sc = sn
    ca, cb, cc = cs
    mul, add, sub, neg = np.multiply, np.add, np.subtract, np.negative
    cbsc, cbcc = mul(cb, sc), mul(cb, cc)
    tmp = np.empty_like(sa)
    o[0][...] = cb
    mul(sb, sc, out=o[1])
    mul(sb, cc, out=o[2])
    mul(sa, sb, out=o[3])
    sub(mul(ca, cc, out=o[4]), mul(sa, cbsc, out=tmp), out=o[4])
    neg(add(mul(ca, sc, out=o[5]), mul(sa, cbcc, out=tmp), out=o[5]), out=o[5])
    neg(mul(ca, sb, out=o[6]), out=o[6])
    add(mul(sa, cc, out=o[7]), mul(ca, cbsc, out=tmp), out=o[7])
    sub(mul(ca, cbcc, out=o[8]), mul(sa, sc, out=tmp), out=o[8])


def _beta_gamma(m: list[Any], sq: EulerSequence, ops: Any) -> tuple[Any, Any, Any]:
    """β, γ (principal branch) and the lock measure ``h = |cos β|`` or ``|sin β|``.

    ``m`` holds the template entries ``M[r, c]`` in row-major order; works on floats
    (``math``) and on arrays (``numpy``) through ``ops``.
    """
    g = sq.sign
    # Template angles are sign * (α, β, γ). Proper with sign -1: conjugating by Rx(π) turns
    # (-α, -β, -γ) into (-α, β, -γ), so β stays in [0, π]; net effect: g on M02 in γ.
    if sq.proper:  # M = Rx(a) Ry(b) Rx(c): M00 = cb, M01 = sb sc, M02 = sb cc
        h = ops.hypot(m[1], m[2])
        return ops.atan2(h, m[0]), ops.half_open(ops.atan2(m[1], g * m[2])), h
    h = ops.hypot(m[0], m[1])  # M = Rx(a) Ry(b) Rz(c): M00 = cb cc, M01 = -cb sc, M02 = sb
    return ops.atan2(g * m[2], h), ops.half_open(ops.atan2(-g * m[1], m[0])), h


def _alpha(m: list[Any], sq: EulerSequence, gamma: Any, ops: Any) -> Any:
    """α from the residual ``Rx(a) = M Rz(c)ᵀ Ry(b)ᵀ`` (or ``M Rx(c)ᵀ Ry(b)ᵀ``), column 1.

    Consistent with the γ given, however ill-conditioned γ is near lock; β drops out.
    """
    g = sq.sign
    sc, cc = g * ops.sin(gamma), ops.cos(gamma)
    if sq.proper:
        y, x = m[7] * cc - m[8] * sc, m[4] * cc - m[5] * sc
    else:
        y, x = m[6] * sc + m[7] * cc, m[3] * sc + m[4] * cc
    return ops.half_open(ops.atan2(g * y, x))


class _NumpyOps:
    sin, cos, atan2, hypot = np.sin, np.cos, np.arctan2, np.hypot  # ufuncs do not bind

    @staticmethod
    def half_open(x: np.ndarray) -> np.ndarray:
        """Map -π (``atan2`` of -0.0 or of -1e-17) to π: angles in (-π, π]."""
        return np.where(x == -np.pi, np.pi, x)


class _MathOps:
    sin, cos = staticmethod(math.sin), staticmethod(math.cos)
    atan2, hypot = staticmethod(math.atan2), staticmethod(math.hypot)

    @staticmethod
    def half_open(x: float) -> float:
        return math.pi if x == -math.pi else x


def euler_from_matrix(
    R: Any,
    seq: str | EulerSequence,
    *,
    convention: str | None = None,
    degrees: bool = False,
    previous: Any = None,
) -> np.ndarray:
    """Euler angles ``(..., 3)`` from rotation matrices ``R (..., 3, 3)``.

    ``R`` must be a rotation (the object layer checks); NaN or inf entries give NaN angles,
    NaN in ``previous`` gives NaN in the angles chosen from it.
    Ranges and the gimbal-lock rule: see the module docstring. With ``previous`` (angles
    ``(..., 3)`` broadcasting with ``R``'s batch shape, in the same unit), the branch
    ``(α, β, γ)`` or ``(α+π, π-β, γ+π)`` (proper: ``(α+π, -β, γ+π)``) closest to ``previous``
    is chosen, at lock γ is taken from ``previous``, and each angle is unwrapped to within π
    of ``previous`` — results may then leave [-π, π].
    """
    sq = parse_sequence(seq, convention)
    M = as_array(R, (3, 3), "rotation matrices")
    if previous is None and M.ndim == 2:
        return _euler_one(M, sq, degrees)
    with np.errstate(invalid="ignore", over="ignore"):
        m = [M[..., n // 3, n % 3] for n in sq.slots]
        beta, gamma, h = _beta_gamma(m, sq, _NumpyOps)
        lock = h <= GIMBAL_LOCK_TOL
        if previous is None:
            gamma = np.where(lock, 0.0, gamma)
            alpha = _alpha(m, sq, gamma, _NumpyOps)
        else:
            prev = as_array(previous, (3,), "previous Euler angles")
            try:
                np.broadcast_shapes(M.shape[:-2], prev.shape[:-1])
            except ValueError:
                raise InputError(
                    f"previous Euler angles of shape {prev.shape} do not broadcast with "
                    f"rotation matrices of shape {M.shape} (batch shapes "
                    f"{prev.shape[:-1]} and {M.shape[:-2]})"
                ) from None
            prev = np.radians(prev) if degrees else prev
            alpha, beta, gamma = _follow(m, sq, beta, gamma, lock, prev)
        out = np.stack(np.broadcast_arrays(alpha, beta, gamma), axis=-1)
        finite = np.isfinite(M).all(axis=(-2, -1))
        if not finite.all():
            out = np.where(finite[..., None], out, np.nan)
    if degrees:
        out = np.degrees(out)
    out += 0.0  # -0.0 -> 0.0: atan2(-0, +) angles print as 0, not -0
    return out


def _euler_one(M: np.ndarray, sq: EulerSequence, degrees: bool) -> np.ndarray:
    """One matrix with ``math`` (same formulas as the batch path)."""
    v = M.ravel().tolist()
    if not math.isfinite(sum(v)):
        return np.full(3, np.nan)
    m = [v[n] for n in sq.slots]
    beta, gamma, h = _beta_gamma(m, sq, _MathOps)
    if h <= GIMBAL_LOCK_TOL:
        gamma = 0.0
    alpha = _alpha(m, sq, gamma, _MathOps)
    if degrees:
        alpha, beta, gamma = math.degrees(alpha), math.degrees(beta), math.degrees(gamma)
    return np.array([alpha + 0.0, beta + 0.0, gamma + 0.0])  # -0.0 -> 0.0


def _follow(
    m: list[np.ndarray], sq: EulerSequence, beta: Any, gamma: Any, lock: Any, prev: np.ndarray
) -> tuple[Any, Any, Any]:
    """Branch closest to ``prev``, free angle from ``prev`` at lock, unwrapped to ``prev``."""
    pa, pb, pc = prev[..., 0], prev[..., 1], prev[..., 2]
    alpha = _alpha(m, sq, gamma, _NumpyOps)
    beta2 = -beta if sq.proper else np.pi - beta
    d1 = _wrapped(alpha - pa) + _wrapped(beta - pb) + _wrapped(gamma - pc)
    d2 = _wrapped(alpha + np.pi - pa) + _wrapped(beta2 - pb) + _wrapped(gamma + np.pi - pc)
    other = (d2 < d1) & ~lock
    beta = _unwrap(np.where(other, beta2, beta), pb)
    gamma = _unwrap(np.where(lock, pc, np.where(other, gamma + np.pi, gamma)), pc)
    alpha = _unwrap(_alpha(m, sq, gamma, _NumpyOps), pa)
    return alpha, beta, gamma


def _wrapped(d: Any) -> Any:
    """``|d|`` wrapped to [0, π]."""
    return np.abs(np.remainder(d + np.pi, 2 * np.pi) - np.pi)


def _unwrap(x: Any, ref: Any) -> Any:
    """``x + 2πk`` within π of ``ref``."""
    return x + 2 * np.pi * np.round((ref - x) / (2 * np.pi))


def gimbal_lock_mask(
    R: Any,
    seq: str | EulerSequence,
    *,
    convention: str | None = None,
    tol: float = GIMBAL_LOCK_TOL,
) -> np.ndarray:
    """Boolean ``(...)``: where ``R (..., 3, 3)`` is at gimbal lock for ``seq``.

    True where ``|cos β|`` (Tait–Bryan) or ``|sin β|`` (proper), read from the same matrix
    entries :func:`euler_from_matrix` uses, is ``<= tol``. With the default ``tol`` the mask
    marks exactly where the free-angle rule (γ = 0) was applied; pass a larger ``tol`` to
    flag near-singular samples. NaN entries give False. ``tol`` must be a finite number
    ``>= 0`` (a NaN one would silently mark nothing): else ``InputError`` (``TypeError`` for
    a non-number).
    """
    sq = parse_sequence(seq, convention)
    tol = check_atol(tol, "tol")
    M = as_array(R, (3, 3), "rotation matrices")
    i, j = (sq.slots[1], sq.slots[2]) if sq.proper else (sq.slots[0], sq.slots[1])
    with np.errstate(invalid="ignore"):
        h = np.hypot(M[..., i // 3, i % 3], M[..., j // 3, j % 3])
        return np.asarray(h <= tol)
