"""The 24 Euler conventions by name: the 12 axis sequences and their parsing (array-free).

A name (``"zy'x''"``, or ``"xyz"`` with ``convention="intrinsic"|"extrinsic"``) becomes an
:class:`EulerSequence`: the ``xyz`` (Tait–Bryan) or ``xyx`` (proper) template conjugated by an
axis permutation, angles negated for odd permutations (Shoemake, "Euler angle conversion",
Graphics Gems IV, 1994); extrinsic is the transposed intrinsic with the angles negated. The
refusals (upper case, unknown, missing or contradictory convention, misplaced primes) are
:class:`~posekit.errors.EulerSequenceError` with their facts as fields. Public through
:mod:`posekit.ops.euler`.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any, NamedTuple

from posekit.errors import EulerSequenceError

__all__ = [
    "SEQUENCES",
    "EulerSequence",
    "build",
    "parse_second",
    "parse_sequence",
    "short_sequence",
]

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
def build(axes: str, extrinsic: bool) -> EulerSequence:
    """The :class:`EulerSequence` of three valid letters ``axes`` (Shoemake's permutation)."""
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
    validate early); an :class:`EulerSequence` passed here comes back as is, with
    ``convention`` None or its own (another one is refused, not ignored).

    Raises
    ------
    TypeError
        ``seq`` is not a string.
    ValueError
        Upper-case letters, an unknown sequence (the message lists the valid ones), a
        missing or contradictory ``convention``.
    """
    if convention is not None and not isinstance(convention, str):
        raise TypeError(f"convention must be 'intrinsic' or 'extrinsic', got {convention!r}")
    if isinstance(seq, EulerSequence):
        if convention is None or convention == ("extrinsic" if seq.extrinsic else "intrinsic"):
            return seq
        raise EulerSequenceError(  # (it was ignored: an intrinsic sequence read as asked)
            f"convention={convention!r} contradicts the parsed Euler sequence {seq.label!r}; "
            "pass the letters as a string to choose the convention, or convention=None",
            **_fields(seq.label, convention, "bad_convention"),
        )
    if not isinstance(seq, str):
        raise TypeError(f"expected an Euler sequence as a string like \"zy'x''\", got {seq!r}")
    return _parse(seq, convention)


def parse_second(first: Any, seq: Any, convention: str | None, call: str) -> EulerSequence:
    """:func:`parse_sequence` for a function whose sequence comes second (``call`` names its
    order in the error): a sequence passed first, in the order of scipy's
    ``Rotation.from_euler(seq, angles)``, gets a ``TypeError`` that says so, not only that
    the second argument is not a string."""
    try:
        return parse_sequence(seq, convention)
    except TypeError:
        if isinstance(first, str | EulerSequence):
            shape = getattr(seq, "shape", None)
            came = f"an array of shape {shape}" if shape is not None else repr(seq)[:80]
            raise TypeError(
                f"expected {call}, the sequence second, got the sequence {first!r} first "
                f"and {came} second"
            ) from None
        raise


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
        return build(axes, False)
    if convention is None:
        raise EulerSequenceError(
            f"Euler sequence {seq!r} needs convention='intrinsic' (rotated axes) or "
            "'extrinsic' (fixed axes); posekit has no default",
            **_fields(seq, convention, "no_convention"),
        )
    return build(axes, convention == "extrinsic")


def _fields(seq: str, convention: str | None, problem: str) -> dict[str, Any]:
    """The facts of an Euler refusal (:class:`~posekit.errors.EulerSequenceError`)."""
    return {"seq": seq, "convention": convention, "problem": problem}


def short_sequence(seq: Any, convention: Any) -> tuple[EulerSequence, int] | None:
    """A one- or two-axis sequence as ``(three-axis sequence, k)``; None for anything else."""
    if type(seq) is not str or (convention is not None and type(convention) is not str):
        return None if not isinstance(seq, str) else _short(seq, convention)
    return _short_cached(seq, convention)  # (the common call: 0.1 µs, not 1.6)


@lru_cache(maxsize=256)
def _short_cached(seq: str, convention: str | None) -> tuple[EulerSequence, int] | None:
    return _short(seq, convention)  # (a refusal raises each time: lru_cache keeps no errors)


def _short(seq: str, convention: Any) -> tuple[EulerSequence, int] | None:
    if any(ch in "XYZ" for ch in seq):
        return None  # upper case: parse_sequence says what is wrong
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
        return build(axes + other + axes, False), 1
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
        return build(axes + axes[0], False), 2
    if convention is None:
        raise EulerSequenceError(
            f"Euler sequence {seq!r} needs convention='intrinsic' (rotated axes) or "
            "'extrinsic' (fixed axes); posekit has no default",
            **_fields(seq, convention, "no_convention"),
        )
    return build(axes + axes[0], convention == "extrinsic"), 2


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
