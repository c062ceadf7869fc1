"""RAIM-FDE of :func:`posekit.gnss.positioning.spp` (RTKLIB's ``raim_fde``, with a rule for
exclusions it cannot tell apart) and the validation χ² test it shares with the fix.

Works on the per-epoch fix dictionaries of ``positioning._Model.iterate`` (``model`` here: any
object with that ``iterate`` and ``valid``); loops over satellite columns, never over epochs.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit.gnss._chi2 import chi2_999
from posekit.gnss.wls import norm

__all__ = ["PER_EPOCH", "RESIDUAL_TEST", "chi2_fails", "raim"]

#: the per-epoch fields of a fix, copied from an exclusion's fix where it is kept
PER_EPOCH = ("position", "clock_bias", "residuals", "w", "reason", "az", "el", "iono", "tropo")
RESIDUAL_TEST = "residual_test"

# RAIM: two passing exclusions whose fixes lie more than this many σ apart leave the blunder
# unidentified (a 200 m blunder of a 6-satellite epoch: excluding it or another satellite both
# passed the 1-dof test, 336 m apart, and the wrong one had the smaller χ²)
_AMBIGUOUS = 3.0
# ... when their χ²/dof differ by less than this (χ²(1)'s 1-σ quantile: a likelihood ratio
# above e^-½; the 200 m case above differed by 0.05, a 150 m blunder RAIM tells apart by 2.7)
_TIE = 1.0


def chi2_fails(fix: dict[str, Any]) -> np.ndarray:
    """RTKLIB's ``valsol`` χ² test: Σ w r² over the used satellites > χ²(0.999, n − 4)."""
    w = fix["w"]
    used = (w > 0) & (fix["reason"] == "")[:, None]
    r = np.where(used, fix["residuals"], 0.0)
    nv = np.sum(used, axis=-1)
    with np.errstate(invalid="ignore"):
        return (nv > 4) & ~(np.sum(w * r * r, axis=-1) <= chi2_999(nv - 4))


def raim(
    model: Any, fix: dict[str, Any], rows: np.ndarray, mask: float, gdop: float,
    below_mask: bool = False,
) -> None:  # fmt: skip
    """RAIM-FDE on the failing epochs ``rows`` (whatever the reason: a gross blunder can drag
    the iterate so far that too few satellites stay above the mask): solve without each
    observed satellite in turn (a loop over satellite columns), keep the passing exclusion
    with the smallest χ²/dof among those with at least 5 satellites (RTKLIB's ``raim_fde``:
    4 fit exactly, so every exclusion that leaves 4 passes and one would be kept at random).
    With ``below_mask`` only fixes at which the left-out satellite is below the mask count, 4
    satellites included (the epoch's own fix, as any 4-satellite epoch), and nothing is marked
    excluded (the mask dropped it)."""
    S = fix["w"].shape[-1]
    best = np.full(rows.size, np.inf)
    at_j = np.full((rows.size, S, 3), np.nan)  # each passing exclusion's fix, its score and σ
    score_j, sigma_j = np.full((rows.size, S), np.inf), np.full((rows.size, S), np.nan)
    for j in range(S):
        keep = np.ones((rows.size, S))
        keep[:, j] = 0.0
        f = model.iterate(mask, gdop, rows, keep)
        r = np.where(f["w"] > 0, f["residuals"], 0.0)
        dof = np.sum(f["w"] > 0, -1) - 4
        score = np.sum(f["w"] * r * r, -1) / np.maximum(dof, 1)
        passes = (f["reason"] == "") & ~chi2_fails(f) & model.valid[rows, j]
        passes &= f["el"][:, j] < mask if below_mask else dof >= 1
        at_j[passes, j], score_j[passes, j] = f["position"][passes], score[passes]
        sigma_j[passes, j] = _position_sigma(f)[passes]
        ok = passes & (score < best)
        best[ok] = score[ok]
        at = rows[ok]
        for key in PER_EPOCH:
            fix[key][at] = f[key][ok]
        for key in fix["dop"]:
            fix["dop"][key][at] = f["dop"][key][ok]
        fix["excluded"][at] = False
        fix["excluded"][at, j] = not below_mask
    # another passing exclusion about as good as the best (χ²/dof within _TIE) whose fix lies
    # elsewhere: which satellite is the blunder is not known (with 1 degree of freedom a
    # blunder can hide in the position), so neither fix is given
    k = np.argmin(score_j, axis=-1)[:, None]
    with np.errstate(invalid="ignore"):  # (where nothing passed: NaN and inf - inf, no conflict)
        d = norm(at_j - np.take_along_axis(at_j, k[..., None], 1))
        apart = d > _AMBIGUOUS * (sigma_j + np.take_along_axis(sigma_j, k, 1))
        tie = score_j - np.take_along_axis(score_j, k, 1) < _TIE
    ambiguous = rows[np.any(apart & tie, axis=-1)]
    fix["reason"][ambiguous] = RESIDUAL_TEST
    fix["excluded"][ambiguous] = False


def _position_sigma(f: dict[str, Any]) -> np.ndarray:
    """A generous 1-σ of each fix's position (m): PDOP times the largest σ of a used range."""
    with np.errstate(divide="ignore", invalid="ignore"):  # a failed fix: NaN (inf DOP · 0)
        var = np.where(f["w"] > 0, 1.0 / f["w"], 0.0)
        return np.asarray(f["dop"]["pdop"]) * np.sqrt(np.max(var, axis=-1))
