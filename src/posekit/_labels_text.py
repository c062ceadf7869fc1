"""Two frame names written as one (a monogram ``X_AB``, a repr's ``SE3[A←B]``), unambiguous
for every pair of names: the short forms join plain names, and a name that holds the joining
character (``_``, ``←``), spaces or unprintable characters is written quoted, as ``repr``
writes it, so that ``("base_link", "camera")`` and ``("base", "link_camera")`` differ.
Imports nothing: errors (layer 0) and groups use it."""

from __future__ import annotations

__all__ = ["arrow", "monogram"]


def monogram(frames: tuple[str, str]) -> str:
    """``("A", "B")`` -> ``"X_AB"``; longer names separated, ``X_world_base``; a name with an
    underscore (``base_link``: ``X_base_link_camera`` is also ``("base", "link_camera")``),
    a space or an unprintable character: both quoted, ``X['base_link', 'camera']``."""
    a, b = frames
    if not (_plain(a, "_") and _plain(b, "_")):
        return f"X[{a!r}, {b!r}]"
    return f"X_{a}{b}" if len(a) == 1 and len(b) == 1 else f"X_{a}_{b}"


def arrow(frames: tuple[str, str]) -> str:
    """``("A", "B")`` -> ``"A←B"`` (reference ← body, for a repr); a name holding ``←``,
    spaces around it or an unprintable character: both quoted, ``'a←b'←'c'``."""
    a, b = frames
    if _plain(a, "←", inner_spaces=True) and _plain(b, "←", inner_spaces=True):
        return f"{a}←{b}"
    return f"{a!r}←{b!r}"


def _plain(name: str, joint: str, inner_spaces: bool = False) -> bool:
    """``name`` reads back unchanged between the joining characters: printable, no ``joint``
    and no spaces (inside it, where ``inner_spaces``, allowed)."""
    if not name.isprintable() or joint in name:
        return False
    return name == name.strip() if inner_spaces else name.split() == [name]
