"""Exception types of posekit (the bottom layer: every module may raise them)."""

from __future__ import annotations

__all__ = ["FrameError", "InputError"]


class InputError(ValueError):
    """A value posekit refuses: a wrong shape, a matrix that is no rotation, a zero quaternion,
    an unreachable setting. Every refusal of the library is one (a ``ValueError``, so callers
    may catch either); a ``ValueError`` of another type raised inside posekit is a bug.
    """


class FrameError(InputError):
    """Frame labels do not cancel: for example ``X_AB @ X_CB`` or ``X_AB.apply(p_C)``.

    The lecture's *Merkhilfe Indexlöschung*: in ``p^A = T_B^A p^B`` the lower index of
    ``T`` cancels the upper index that follows it. posekit writes ``T_B^A`` as ``X_AB``.
    """
