"""Exception types of posekit (the bottom layer: every module may raise them)."""

from __future__ import annotations

__all__ = ["FrameError"]


class FrameError(ValueError):
    """Frame labels do not cancel: for example ``X_AB @ X_CB`` or ``X_AB.apply(p_C)``.

    The lecture's *Merkhilfe Indexlöschung*: in ``p^A = T_B^A p^B`` the lower index of
    ``T`` cancels the upper index that follows it. posekit writes ``T_B^A`` as ``X_AB``.
    """
