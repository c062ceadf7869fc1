"""Exception types of posekit (the bottom layer: every module may raise them).

Refusals that a caller may want to act on carry their facts as attributes, so that a program
(the command line, say) reads the field rather than parsing the English message:
:class:`NotARotationError` (``err``, ``det``, ``atol``, ``index``),
:class:`EulerSequenceError` (``seq``, ``problem``, ``convention``) and
:class:`OutOfRangeError` (``quantity``, ``value``, ``allowed``, ``degrees``, ``index``; a
latitude, elevation or slant range; :class:`LatitudeError` is one). The message stays the library's
advice in Python terms.
"""

from __future__ import annotations

from posekit._labels_text import monogram

__all__ = [
    "EulerSequenceError",
    "ExtrapolationError",
    "FrameError",
    "InputError",
    "LatitudeError",
    "NotARotationError",
    "OutOfRangeError",
]


def digits(x: float) -> str:
    """``x`` for a message: at most 9 significant digits where they read back as ``x`` (and
    need no exponent), else every digit (so 1700000009.75 s since the epoch keeps its
    fraction and 1700000000 its units, 2.0000001 is not 2)."""
    short = f"{x:.9g}"
    if float(short) == x and "e" not in short:
        return short
    full = repr(float(x))
    return full[:-2] if full.endswith(".0") else full


class InputError(ValueError):
    """A value posekit refuses: a wrong shape, a matrix that is no rotation, a zero quaternion,
    an unreachable setting. Every refusal of the library is one (a ``ValueError``, so callers
    may catch either); a ``ValueError`` of another type raised inside posekit is a bug.

    ``index`` and ``what`` are set where the refusal names one element of a batch
    (:func:`at_index`): its index, and the message without the `` at index ...`` that names it.
    """

    index: tuple[int, ...] | None = None
    what: str | None = None


def index_text(index: tuple[int, ...] | None) -> str:
    """`` at index 3`` or `` at index (1, 2)`` as numpy writes it; nothing for one element."""
    if index is None:
        return ""
    return f" at index {index[0] if len(index) == 1 else index}"


def at_index(message: str, index: tuple[int, ...] | None) -> InputError:
    """The :class:`InputError` ``message`` naming element ``index`` of a batch (None: one
    element, no index), with ``index`` and ``what`` kept as fields (the command line counts
    items from 1)."""
    exc = InputError(message + index_text(index))
    exc.index, exc.what = index, message
    return exc


class FrameError(InputError):
    """Frame labels do not cancel: for example ``X_AB @ X_CB`` or ``X_AB.apply(p_C)``.

    The lecture's *Merkhilfe Indexlöschung*: in ``p^A = T_B^A p^B`` the lower index of
    ``T`` cancels the upper index that follows it. posekit writes ``T_B^A`` as ``X_AB``.
    """


def _beyond(err: float, atol: float) -> str:
    """``err`` in 3 digits, or in every digit where those 3 would not show it above ``atol``
    (an error of 1.0004e-06 against 1e-06 printed as '1e-06')."""
    short = f"{err:.3g}"
    return digits(err) if err > atol and float(short) <= atol else short


class NotARotationError(InputError):
    """A matrix refused as a rotation: ``err`` = max ``|RᵀR − I|``, ``det`` its determinant,
    ``atol`` the tolerance it exceeded, ``index`` the batch index of the first refused matrix
    (None for a single one). NaN ``err``/``det`` mean the matrix had NaN or inf entries."""

    def __init__(
        self,
        err: float,
        det: float,
        atol: float,
        index: tuple[int, ...] | None = None,
        group: str = "SO3",
        accept: str = "pass atol=",
    ) -> None:
        self.err, self.det, self.atol, self.index = float(err), float(det), float(atol), index
        self.group, self.accept = group, accept
        what = "a 2D rotation matrix" if group in ("SO2", "SE2") else "a rotation matrix"
        super().__init__(
            f"expected {what} (orthonormal, det +1, |RᵀR − I| ≤ {atol:g})"
            f"{index_text(index)}, got |RᵀR − I| = {_beyond(err, atol)}, det = {det:.6g}; "
            f"{accept} to accept rounded data (e.g. atol=1e-3 for 4 printed decimals), or use "
            f"{'SO2' if group in ('SO2', 'SE2') else 'SO3'}.nearest(M) to project any matrix "
            "onto the closest rotation"
        )

    def __reduce__(
        self,
    ) -> tuple[type, tuple[float, float, float, tuple[int, ...] | None, str, str]]:
        return type(self), (self.err, self.det, self.atol, self.index, self.group, self.accept)


class EulerSequenceError(InputError):
    """An Euler sequence (with its convention) posekit cannot read: ``seq`` as given,
    ``convention`` as given, ``problem`` one of :data:`PROBLEMS`."""

    #: ``upper_case``: upper-case letters (case carries no meaning); ``unknown``: not one of the
    #: 12 sequences; ``bad_convention``: neither 'intrinsic' nor 'extrinsic'; ``bad_primes``:
    #: primes other than a b' c''; ``primed_extrinsic``: primes with convention='extrinsic';
    #: ``no_convention``: an unprimed sequence without a convention.
    PROBLEMS = (
        "upper_case",
        "unknown",
        "bad_convention",
        "bad_primes",
        "primed_extrinsic",
        "no_convention",
    )

    def __init__(self, message: str, *, seq: str, problem: str, convention: str | None) -> None:
        if problem not in self.PROBLEMS:
            raise ValueError(f"unknown problem {problem!r}; expected one of {self.PROBLEMS}")
        self.seq, self.problem, self.convention = seq, problem, convention
        super().__init__(message)

    def __reduce__(self) -> tuple[object, ...]:
        return _rebuild, (type(self), str(self), self.__dict__)


class OutOfRangeError(InputError):
    """A finite value outside its valid range: ``quantity`` names it (``"latitude"``,
    ``"elevation"``, ``"slant range"``), ``value`` as given (in degrees if ``degrees`` and the
    quantity is an angle, else radians or metres), ``allowed`` the range in words
    (``"[-90°, 90°]"``, ``"≥ 0"``), ``index`` the batch index of the first one (None when not
    known)."""

    def __init__(
        self,
        message: str,
        *,
        quantity: str,
        value: float,
        allowed: str,
        degrees: bool = False,
        index: tuple[int, ...] | None = None,
    ) -> None:
        self.quantity, self.value, self.allowed = quantity, float(value), allowed
        self.degrees, self.index = bool(degrees), index
        super().__init__(message)

    @property
    def is_angle(self) -> bool:
        """True for angles (latitude, elevation), whose unit follows ``degrees``."""
        return self.quantity != "slant range"

    def __reduce__(self) -> tuple[object, ...]:
        return _rebuild, (type(self), str(self), self.__dict__)


class LatitudeError(OutOfRangeError):
    """A finite latitude outside [-90°, 90°] (an :class:`OutOfRangeError` with ``quantity``
    ``"latitude"``)."""

    def __init__(
        self, message: str, *, value: float, degrees: bool, index: tuple[int, ...] | None = None
    ) -> None:
        super().__init__(
            message,
            quantity="latitude",
            value=value,
            allowed="[-90°, 90°]",
            degrees=degrees,
            index=index,
        )


def _rebuild(cls: type[InputError], message: str, fields: dict[str, object]) -> InputError:
    """Unpickle a keyword-built error (``copy``, ``multiprocessing``)."""
    exc = cls.__new__(cls)
    InputError.__init__(exc, message)
    exc.__dict__.update(fields)
    return exc


class ExtrapolationError(FrameError):
    """A stamped lookup outside an edge's stamps (tf2's ExtrapolationException): ``edge`` the
    ``(reference, body)`` pair as stored, ``time`` asked, ``first``/``last`` its range,
    ``count`` its stamps, ``extrapolate`` the margin (s) that was allowed."""

    def __init__(
        self, edge: tuple[str, str], time: float, first: float, last: float, count: int,
        extrapolate: float = 0.0,
    ) -> None:  # fmt: skip
        self.edge, self.time, self.first, self.last = edge, time, first, last
        self.count, self.extrapolate = count, extrapolate
        side = "before" if time < first else "after"
        gap = first - time if time < first else time - last  # (3 digits: a derived number)
        name = monogram(edge)
        stamps = "one stamp at" if count == 1 else f"{count} stamps in"
        span = digits(first) if count == 1 else f"[{digits(first)}, {digits(last)}]"
        where = f"{name} has {stamps} {span}; t = {digits(time)}"
        them = "it" if count == 1 else "them"
        if extrapolate:  # the caller asked for a margin: say by how much t is beyond it
            super().__init__(
                f"{where} is {gap:.3g} s {side} {them}, {gap - extrapolate:.3g} s beyond "
                f"extrapolate={digits(extrapolate)} s (widen the margin, or add samples that "
                "cover t)"
            )
        else:
            super().__init__(
                f"{where} is {gap:.3g} s {side} {them}: posekit does not extrapolate unless "
                "asked (pass extrapolate=seconds for a margin, or add samples that cover t)"
            )

    def __reduce__(self) -> tuple[object, ...]:
        return type(self), (
            self.edge, self.time, self.first, self.last, self.count, self.extrapolate,
        )  # fmt: skip
