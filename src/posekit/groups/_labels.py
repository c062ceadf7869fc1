"""Frame labels ``(reference, body)`` of group elements: the monogram rule and its errors.

Frame policy (lecture "Merkhilfe Indexlöschung"): an object labelled ``(A, B)`` is ``X_AB`` =
``T_B^A``. ``X_AB @ X_BC`` is labelled ``(A, C)``; ``X_AB @ X_CB`` raises :class:`FrameError`.
An unlabelled operand is frame-agnostic: composing it with a labelled one gives an
*unlabelled* result (labels are dropped, never invented).
"""

from __future__ import annotations

from typing import Any

from posekit._labels_text import arrow, monogram
from posekit.errors import FrameError
from posekit.groups.points import _Located

Frames = tuple[str, str]

__all__ = [
    "Frames",
    "arrow",
    "check_frames",
    "check_names",
    "compose_frames",
    "frames_from_parts",
    "map_frame",
    "monogram",
    "plain_name",
    "same_frames",
    "unknown_frame",
    "written_out",
]


def written_out(a: str, b: str) -> str:
    """For a message about two different frame names: nothing where both are ASCII, else both
    as code points (``'caf\\xe9'`` and ``'cafe\\u0301'``: another Unicode normalisation prints
    alike, as do look-alike letters of other scripts)."""
    if a.isascii() and b.isascii():
        return ""
    import unicodedata  # only for error messages

    if unicodedata.normalize("NFC", a) == unicodedata.normalize("NFC", b):
        return f" ({a!a} and {b!a} print alike: the same letters in another Unicode normalisation)"
    return f" ({a!a} and {b!a} as code points)"


def plain_name(name: Any) -> Any:
    """A ``str`` subclass (``np.str_``, a ``(str, Enum)`` member) as its plain string, so
    messages, ``repr`` and printed graphs name a frame as it compares; anything else as it is."""
    return str.__str__(name) if isinstance(name, str) else name


def check_names(*names: object) -> None:
    """TypeError naming the first frame name that is no ``str`` (before it is hashed)."""
    for name in names:
        if not isinstance(name, str):
            raise TypeError(f"expected a frame name (str), got {name!r}")


def check_frames(frames: Any) -> Frames | None:
    """Validate a ``frames=(reference, body)`` argument (two non-empty strings, or None),
    stored as plain strings (:func:`plain_name`)."""
    if frames is None:
        return None
    if (
        not isinstance(frames, tuple | list)
        or len(frames) != 2
        or not all(isinstance(f, str) and f for f in frames)
    ):
        raise TypeError(
            f"expected frames=(reference, body) as two non-empty strings, got {frames!r}"
        )
    return (plain_name(frames[0]), plain_name(frames[1]))


def compose_frames(left: Frames | None, right: Frames | None) -> Frames | None:
    """Labels of ``left @ right``; raises :class:`FrameError` when the inner labels differ."""
    if left is None or right is None:
        return None
    a, b = left
    c, d = right
    if b == c:
        return (a, d)
    hint = ""
    if b == d:
        hint = f" {monogram(right)}.inv() gives {monogram((d, c))}: use {monogram(left)} @ {monogram(right)}.inv()."
    elif a == c:
        hint = f" {monogram(left)}.inv() gives {monogram((b, a))}: use {monogram(left)}.inv() @ {monogram(right)}."
    elif d == a:
        hint = f" Did you mean {monogram(right)} @ {monogram(left)} (= {monogram((c, b))})?"
    raise FrameError(
        f"cannot compose {monogram(left)} @ {monogram(right)}: frames {a!r}<-{b!r} then "
        f"{c!r}<-{d!r}; the inner frames {b!r} and {c!r} must be the same{written_out(b, c)} "
        f"(X_AB @ X_BC = X_AC).{hint}"
    )


def same_frames(left: Frames | None, right: Frames | None, what: str) -> Frames | None:
    """Labels of an operation between two poses in one reference frame (interpolation, distance).

    Both labelled: the reference frames must agree (``X_WA`` and ``X_WB`` may be interpolated or
    compared; ``X_WA`` and ``X_VB`` may not). The result keeps the labels only where they are the
    same; otherwise (different bodies, or one unlabelled) it is unlabelled — never invented.
    """
    if left is not None and right is not None and left[0] != right[0]:
        raise FrameError(
            f"cannot {what} {monogram(left)} and {monogram(right)}: they are expressed in "
            f"different frames ({left[0]!r} and {right[0]!r}){written_out(left[0], right[0])}; "
            "express both in one frame first"
        )
    return left if left == right else None


def map_frame(frames: Frames | None, located: _Located) -> str | None:
    """Frame of ``X_AB.apply(p)``: checks that ``p`` is expressed in B, returns A."""
    f = located._frame
    if frames is None or f is None:
        return None
    if f != frames[1]:
        hint = (
            f"; {monogram(frames)}.inv() maps {frames[0]!r} to {frames[1]!r}"
            if f == frames[0]
            else ""
        )
        raise FrameError(
            f"{monogram(frames)} maps coordinates in {frames[1]!r} to {frames[0]!r}, "
            f"got {located._what} expressed in {f!r}{written_out(f, frames[1])}{hint}"
        )
    return frames[0]


def frames_from_parts(part: Frames | None, given: Any, what: str) -> Frames | None:
    """Labels of a transform built from a labelled rotation: the rotation's unless ``frames=``
    is given; both given and different is a :class:`FrameError` (never silently overridden)."""
    frames = check_frames(given)
    if part is not None and frames is not None and part != frames:
        raise FrameError(
            f"the {what} is labelled {monogram(part)} but frames={frames!r} was given: "
            "relabel the rotation first (.with_frames) or leave frames= out"
        )
    return frames if frames is not None else part


def unknown_frame(name: str, known: list[str]) -> FrameError:
    """The refusal of a frame ``name`` that is none of ``known``. A known name that differs
    only in letter case, spaces around it or its Unicode normalisation (``'café'`` typed as
    ``e`` + a combining accent prints as the stored ``'café'``) is named with how it differs,
    since names compare exactly; otherwise close matches (difflib), then the known frames."""
    import difflib  # only for this error message
    import unicodedata

    def fold(s: str) -> str:
        return unicodedata.normalize("NFC", s).strip().casefold()

    same = [k for k in known if fold(k) == fold(name)]
    if same:
        k, n = same[0], name
        nk, nn = unicodedata.normalize("NFC", k), unicodedata.normalize("NFC", n)
        why = [
            "letter case" if nk.strip() != nn.strip() else "",
            "spaces around it" if nk != nk.strip() or nn != nn.strip() else "",
            f"Unicode normalisation ({n!a} and {k!a})" if (nk, nn) != (k, n) else "",
        ]
        hint = (
            f"; did you mean {k!r}? (names compare exactly; they differ in "
            f"{', '.join(w for w in why if w)})"
        )
    else:
        close = difflib.get_close_matches(name, known, n=3, cutoff=0.5)
        hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
    listed = ", ".join(sorted(known)) or "none yet"
    return FrameError(f"unknown frame {name!r}{hint} (frames: {listed})")
