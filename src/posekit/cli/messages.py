"""Library refusals in command-line terms: the Python advice (``pass atol=``, ``degrees=True``,
``convention='extrinsic'``, ``SO3.nearest(M)``) becomes the option that does it on the command
line. The structured errors of :mod:`posekit.errors` are read by field
(:class:`~posekit.errors.NotARotationError`, :class:`~posekit.errors.EulerSequenceError`,
:class:`~posekit.errors.OutOfRangeError`), so rewording the library's English changes nothing
here (a batch index becomes an item counted from 1); any other refusal is shown as the
library wrote it.
"""

from __future__ import annotations

import math

from posekit.errors import EulerSequenceError, InputError, NotARotationError, OutOfRangeError

#: the largest --atol the command line takes: beyond it a scaled or skewed matrix would pass
MAX_ATOL = 0.1


def matrix_advice(err: float, det: float, atol: float | None) -> str:
    """What to do about a refused rotation matrix with ``|RᵀR − I| = err`` and ``det``, given
    the ``--atol`` on the command line (None: not given): a tolerance only where one helps."""
    if not (math.isfinite(err) and math.isfinite(det)):
        return "; the matrix has NaN or inf entries, not a rotation"
    if det == 0.0:
        return "; det = 0: singular, not a rotation"
    if det < 0:
        return "; det < 0 is a reflection, not a rotation, and no tolerance accepts it"
    if err > MAX_ATOL:
        return f"; |RᵀR − I| > {MAX_ATOL:g}: not a rounded rotation matrix, no tolerance accepts it"
    given = "" if atol is None else f" (--atol {atol:g} is too small)"
    return (
        f"; --atol {_round_up(err):g} (at most {MAX_ATOL:g}) accepts it if the matrix is only "
        f"rounded{given}"
    )


def _round_up(x: float) -> float:
    """``x`` rounded up to 2 significant digits, with a margin (read to 3 digits first, as
    the message prints it, so the advice matches the number shown)."""
    x = float(f"{x:.3g}")
    if x <= 0.0:
        return 1e-12
    scale = 10.0 ** (math.floor(math.log10(x)) - 1)
    return math.ceil(x * 1.01 / scale) * scale


def _item(index: tuple[int, ...] | None, with_index: bool) -> str:
    if not with_index or index is None or len(index) != 1:
        return "" if not with_index or index is None else f" (item {index})"
    return f" (item {index[0] + 1})"


def _not_a_rotation(exc: NotARotationError, atol: float | None, with_index: bool) -> str:
    return (
        f"expected a rotation matrix (orthonormal, det +1, |RᵀR − I| ≤ {exc.atol:g})"
        f"{_item(exc.index, with_index)}, got |RᵀR − I| = {exc.err:.3g}, det = {exc.det:.6g}"
        + matrix_advice(exc.err, exc.det, atol)
    )


_PRIMED = "primed like \"zy'x''\" for rotated axes"
_CONVENTION = (
    "SEQ:intrinsic (rotated axes) or SEQ:extrinsic (fixed axes), or --intrinsic / --extrinsic"
)


def _euler(exc: EulerSequenceError) -> str:
    seq = exc.seq
    if exc.problem == "no_convention":
        return f"Euler sequence {seq!r} needs a convention: {_CONVENTION}; posekit has no default"
    if exc.problem == "upper_case":
        return (
            f"Euler sequence {seq!r} has upper-case letters; posekit gives letter case no "
            "meaning because libraries disagree (scipy reads upper case as intrinsic, MuJoCo as "
            f"fixed axes): write lower case with :intrinsic or :extrinsic, or {_PRIMED}"
        )
    if exc.problem == "unknown":
        from posekit.ops.euler import SEQUENCES

        return (
            f"unknown Euler sequence {seq!r}; valid: {', '.join(SEQUENCES)} (as "
            f"SEQ:intrinsic|SEQ:extrinsic), or {_PRIMED}"
        )
    if exc.problem == "primed_extrinsic":
        return (
            f"{seq!r} is primed (rotated axes = intrinsic) but --extrinsic / :extrinsic was given"
        )
    if exc.problem == "bad_convention":
        return f"convention must be intrinsic or extrinsic, got {exc.convention!r}"
    return f"primes in {seq!r} must read a b' c'' (e.g. \"zy'x''\")"


def _out_of_range(exc: OutOfRangeError, with_index: bool) -> str:
    unit = ("degrees" if exc.degrees else "radians") if exc.is_angle else "metres"
    text = (
        f"expected {exc.quantity}s {'in ' * exc.allowed.startswith('[')}{exc.allowed}"
        f"{_item(exc.index, with_index)}, "
        f"got {exc.value!r} ({unit})"
    )
    if exc.is_angle and not exc.degrees and abs(exc.value) <= 90.0:
        text += f"; if {exc.value!r} is in degrees, drop --radians"
    return text


def cli_message(exc: BaseException, atol: float | None = None, *, with_index: bool = True) -> str:
    """The message of ``exc`` in command-line terms. ``atol``: the ``--atol`` given, if any (a
    too-small one is not advised again); ``with_index=False`` drops the batch item (a batch
    file's line or row names it)."""
    if isinstance(exc, NotARotationError):
        return _not_a_rotation(exc, atol, with_index)
    if isinstance(exc, EulerSequenceError):
        return _euler(exc)
    if isinstance(exc, OutOfRangeError):
        return _out_of_range(exc, with_index)
    if isinstance(exc, InputError) and exc.what is not None and exc.index is not None:
        return exc.what + _item(exc.index, with_index)  # a zero quaternion, a zero axis, ...
    return str(exc)
